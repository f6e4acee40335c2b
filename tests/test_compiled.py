"""Compiled node functions: a disk cache that hits, the same numbers, no compiler needed."""

from __future__ import annotations

import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from support import PAPER_LINE
from optsing import LinePath, paper_method_law
from optsing.compiled import cache_folder, clear, compiled, compiler
from optsing.ocp import PathOcp
from optsing_problems.five_bar import five_bar

needs_compiler = pytest.mark.skipif(compiler() is None, reason="no C compiler here")


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("OPTSING_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _function(name="f"):
    x = ca.SX.sym("x", 2)
    return ca.Function(name, [x], [ca.vertcat(ca.sin(x[0]) * x[1] ** 3, ca.exp(x[0] * x[1]))])


@needs_compiler
def test_a_function_is_compiled_once_then_loaded(empty_cache):
    first, miss = compiled(_function())
    again, hit = compiled(_function())  # built anew: the same graph, the same key
    assert (miss.cache, hit.cache) == ("miss", "hit") and miss.key == hit.key
    assert again is first  # loaded once in a process: it keeps the derivatives made of it
    assert len(list((cache_folder() / "functions").glob("*.so"))) == 1
    x = ca.MX.sym("x", 2)

    def value_gradient_hessian(function):
        out = ca.sum1(function(x) ** 2)
        return ca.Function("check", [x], [out, ca.gradient(out, x), ca.hessian(out, x)[0]])(
            [0.3, -0.7])

    expected = value_gradient_hessian(_function())  # interpreted
    for function in (first, again):  # through the generated derivatives
        for got, want in zip(value_gradient_hessian(function), expected):
            np.testing.assert_allclose(np.asarray(got), np.asarray(want), rtol=1e-13)
    assert clear() == 1 and not list((cache_folder() / "functions").glob("*.so"))


@needs_compiler
def test_a_compile_over_its_budget_falls_back_to_O0_and_is_kept(empty_cache, caplog):
    with caplog.at_level("WARNING", logger="optsing.compiled"):
        quick, record = compiled(_function("slow"), budget=0.0)  # -O1 cannot finish in 0 s
    assert record.cache == "miss" and record.flags.startswith("-O0") and "took over" in record.reason
    assert any("compiled with -O0" in r.getMessage() for r in caplog.records)
    again, hit = compiled(_function("slow"))  # the -O0 entry serves later runs
    assert hit.cache == "hit" and hit.flags.startswith("-O0") and hit.key == record.key
    for function in (quick, again):
        np.testing.assert_allclose(np.asarray(function([0.3, -0.7])),
                                   np.asarray(_function()([0.3, -0.7])), rtol=1e-14)


@needs_compiler
def test_the_plan_is_the_same_compiled_and_counts_its_compiles(empty_cache, five_bar_rigid):
    line = LinePath(*PAPER_LINE)
    guess = paper_method_law(five_bar_rigid, line, 2.0, 1.0, 1.0).law
    plain = PathOcp(five_bar_rigid, line, torque_limit=0.3435, nodes=30).solve(guess)
    cold = PathOcp(five_bar_rigid, line, torque_limit=0.3435, nodes=30, compile=True)
    warm = PathOcp(five_bar_rigid, line, torque_limit=0.3, nodes=44, compile=True)  # other limits, N
    assert [r.cache for r in cold.compilation] == ["miss"]
    assert [r.cache for r in warm.compilation] == ["hit"]  # limits and N are not in the code
    assert cold.solve(guess).duration == pytest.approx(plain.duration, rel=1e-12)
    # Other masses: the inertial parameters are an input of the compiled code, not in it.
    heavier = five_bar(m2=2.0, I2=0.015)
    other = PathOcp(heavier, line, torque_limit=0.3435, nodes=30, compile=True)
    assert [r.cache for r in other.compilation] == ["hit"]
    expected = PathOcp(heavier, line, torque_limit=0.3435, nodes=30).solve(guess).duration
    assert other.solve(guess).duration == pytest.approx(expected, rel=1e-12)
    assert abs(expected - plain.duration) > 1e-3  # the masses matter


def test_without_a_compiler_it_runs_interpreted(empty_cache, monkeypatch, five_bar_rigid, caplog):
    import optsing.compiled

    monkeypatch.setenv("CC", "no-such-compiler")
    monkeypatch.setattr(optsing.compiled, "_TOLD", False)
    line = LinePath(*PAPER_LINE)
    guess = paper_method_law(five_bar_rigid, line, 2.0, 1.0, 1.0).law
    with caplog.at_level("WARNING", logger="optsing.compiled"):
        ocp = PathOcp(five_bar_rigid, line, torque_limit=0.3435, nodes=30, compile=True)
    assert {r.cache for r in ocp.compilation} == {"interpreted"}
    said = [r.getMessage() for r in caplog.records if r.name == "optsing.compiled"]
    assert len(said) == 1 and "no C compiler" in said[0]  # one line, not one per Function
    plain = PathOcp(five_bar_rigid, line, torque_limit=0.3435, nodes=30).solve(guess)
    assert ocp.solve(guess).duration == pytest.approx(plain.duration, rel=1e-12)


@needs_compiler
def test_two_processes_on_an_empty_cache_both_succeed(empty_cache):
    code = ("import casadi as ca; from optsing.compiled import compiled; x = ca.SX.sym('x', 2); "
            "f, r = compiled(ca.Function('race', [x], [ca.vertcat(ca.sin(x[0]) * x[1] ** 3, x[0])])); "
            "print(r.cache, float(f([1.0, 2.0])[0]))")
    runs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
            for _ in range(2)]
    outs = [run.communicate(timeout=120)[0].split() for run in runs]
    assert all(run.returncode == 0 for run in runs)
    assert all(float(out[1]) == pytest.approx(np.sin(1.0) * 8.0) for out in outs)
    assert len(list((empty_cache / "functions").glob("race-*.so"))) == 1


@needs_compiler
def test_the_cli_reports_and_clears_the_cache(empty_cache, tmp_path, capsys):
    import json

    import yaml

    from optsing.cli import main

    config = yaml.safe_load(open("configs/five_bar_min_time.yaml"))
    config["ocp"].update(compile=True, nodes=30)
    config.pop("workspace")
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(config))
    assert main(["--quiet", "solve", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o")]) == 0
    result = json.loads((tmp_path / "o" / "result.json").read_text())
    records = result["compilation"]
    # The node torque, and the λ-form once a refinement round bounds intervals inside.
    assert records[0]["name"] == "node_point" and {r["cache"] for r in records} == {"miss"}
    assert [r["name"] for r in records[1:]] in ([], ["node_lambda"])
    assert main(["clear-cache"]) == 0
    assert f"removed {len(records)} compiled function(s)" in capsys.readouterr().out


@needs_compiler
def test_the_free_path_plan_is_the_same_compiled(empty_cache, five_bar_rigid):
    from optsing import PathTrajectory, rest_to_rest_quintic
    from optsing.ocp import FreePathOcp

    line = LinePath(*PAPER_LINE)
    guess = PathTrajectory(line, rest_to_rest_quintic(2.0))
    plain = FreePathOcp(five_bar_rigid, *PAPER_LINE, torque_limit=0.3435, nodes=30).solve(guess)
    fast = FreePathOcp(five_bar_rigid, *PAPER_LINE, torque_limit=0.3435, nodes=30, compile=True)
    assert [r.cache for r in fast.compilation] == ["miss"]
    assert fast.solve(guess).duration == pytest.approx(plain.duration, rel=1e-10)


@needs_compiler
def test_retiming_through_compiled_coefficients_is_the_same(empty_cache, five_bar_rigid):
    from optsing.retime import retime

    line = LinePath(*PAPER_LINE)
    plain = retime(five_bar_rigid, line, torque_limit=0.3435, grid=200)
    fast = retime(five_bar_rigid, line, torque_limit=0.3435, grid=200, compile=True)
    assert fast.duration == pytest.approx(plain.duration, rel=1e-12)
    np.testing.assert_allclose(fast.sd, plain.sd, rtol=1e-10, atol=1e-12)
    again = retime(five_bar_rigid, line, torque_limit=0.3, grid=200, compile=True)
    assert again.duration > fast.duration  # another limit, the same compiled entries
    assert len(list((cache_folder() / "functions").glob("*.so"))) == 2  # coefficients, A(s)


def _simulated(robot, plan, compile: bool, **options):
    from optsing.simulate import simulate

    return simulate(robot, plan, duration=0.4, compile=compile, **options)


@pytest.fixture(scope="module")
def quintic():
    from optsing import PathTrajectory, PolynomialLaw

    return PathTrajectory(LinePath(*PAPER_LINE),
                          PolynomialLaw((0, 0, 0, 1.25, -0.9375, 0.1875), 2.0, "quintic"), "quintic")


@needs_compiler
def test_the_simulation_is_the_same_compiled_and_other_masses_hit_the_entry(empty_cache, quintic):
    """The right-hand side compiled once serves a plant with other masses (its inertial
    parameters are an input) and gives the interpreted numbers."""
    from optsing.simulate import Controller

    nominal, heavier = five_bar(), five_bar(m2=2.0, I2=0.015)
    pd = {"controller": Controller(kp=(50.0, 50.0), kd=(5.0, 5.0), torque_limit=(0.3435, 0.3435))}
    entries = lambda: sorted((cache_folder() / "functions").glob("plant_ode-*.so"))  # noqa: E731
    compiled_nominal = _simulated(nominal, quintic, True, **pd)
    assert len(entries()) == 1
    compiled_heavier = _simulated(heavier, quintic, True, model=nominal, **pd)
    assert len(entries()) == 1  # the same entry: no compile for other masses
    for got, plant in ((compiled_nominal, nominal), (compiled_heavier, heavier)):
        want = _simulated(plant, quintic, False, model=nominal, **pd)
        np.testing.assert_allclose(got.x, want.x, rtol=0, atol=1e-12)
    assert abs(compiled_heavier.max_deviation - compiled_nominal.max_deviation) > 1e-6


def test_the_simulation_runs_interpreted_where_nothing_can_be_compiled(tmp_path, monkeypatch,
                                                                      quintic, caplog):
    """No compiler, or a cache folder that cannot be written: one warning, the same motion."""
    import optsing.compiled

    reference = _simulated(five_bar(), quintic, False)
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    for setting in ({"CC": "no-such-compiler", "OPTSING_CACHE_DIR": str(tmp_path / "c")},
                    {"OPTSING_CACHE_DIR": str(blocker / "cache")}):
        for name, value in setting.items():
            monkeypatch.setenv(name, value)
        monkeypatch.setattr(optsing.compiled, "_TOLD", False)
        caplog.clear()
        with caplog.at_level("WARNING", logger="optsing.compiled"):
            result = _simulated(five_bar(), quintic, True)
        said = [r.getMessage() for r in caplog.records if r.name == "optsing.compiled"]
        assert len(said) == 1 and ("no C compiler" in said[0] or "cannot be written" in said[0])
        np.testing.assert_array_equal(result.x, reference.x)
        monkeypatch.delenv("CC", raising=False)
