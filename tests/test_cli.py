"""The command line: outputs of a good config, one-line errors and exit 2 for bad input."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from optsing.cli import main

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "five_bar_inverse_dynamics.yaml"
ANALYZE_CONFIG = ROOT / "configs" / "five_bar_paper.yaml"
SOLVE_CONFIG = ROOT / "configs" / "five_bar_min_time.yaml"
PAMINSA_CONFIG = ROOT / "configs" / "paminsa_paper.yaml"
COMMAND_CONFIGS = {"inverse-dynamics": CONFIG, "analyze": ANALYZE_CONFIG}


def _config(base=CONFIG, **changes):
    data = yaml.safe_load(base.read_text())
    for dotted, value in changes.items():
        node, *path = dotted.split(".")
        target = data
        keys = [node, *path]
        for key in keys[:-1]:
            target = target[int(key)] if isinstance(target, list) else target[key]
        last = keys[-1]
        if value is _DELETE:
            del target[last]
        elif isinstance(target, list):
            target[int(last)] = value
        else:
            target[last] = value
    return data


_DELETE = object()


def test_inverse_dynamics_writes_csv_per_law_and_summary(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["inverse-dynamics", str(CONFIG), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [e["name"] for e in summary["trajectories"]] == ["paper_eq38", "paper_eq39"]
    assert set(summary["versions"]) >= {"optsing", "casadi", "ipopt", "toppra"}
    assert summary["config"]["schema_version"] == 1
    header = (out / "paper_eq39.csv").read_text().splitlines()[0]
    assert header == "t,x,y,q1,q2,tau_q1,tau_q2,det_A"
    table = np.loadtxt(out / "paper_eq39.csv", delimiter=",", skiprows=1)
    assert table.shape == (401, 8)
    np.testing.assert_allclose(table[[0, -1], 1:3], [[0.1, 0.345], [-0.1, 0.145]], atol=1e-12)
    # The line crosses the Type-2 locus once: det A changes sign once.
    assert np.count_nonzero(np.diff(np.sign(table[:, -1]))) == 1
    assert summary["trajectories"][1]["det_A_sign_changes"] == 1


def _write(tmp_path, text_or_data) -> Path:
    path = tmp_path / "config.yaml"
    text = text_or_data if isinstance(text_or_data, str) else yaml.safe_dump(text_or_data)
    path.write_text(text)
    return path


BAD_CONFIGS = {
    "unknown-key": ({"samplez": 3}, r"samplez: unknown key"),
    "bad-value": ({"laws.0.duration": -1.0}, r"laws\.0\.polynomial\.duration: Input should be greater than 0"),
    "missing-field": ({"path": _DELETE}, r"path: missing field"),
    "wrong-type": ({"path.start": "here"}, r"path\.start: Input should be a valid list"),
    "schema-version": ({"schema_version": 2}, r"schema_version: Input should be 1"),
    "unknown-mechanism": ({"mechanism.name": "six_bar"}, r"mechanism\.name: unknown mechanism 'six_bar'"),
    "bad-option-value": ({"mechanism.options": {"model": "springs"}}, r"mechanism\.options: 'springs' is not a valid FiveBarModel"),
    "unknown-option": ({"mechanism.options": {"L9": 1.0}}, r"mechanism\.options: .*L9"),
    "inconsistent-path": ({"path.goal": [0.0, 0.1, 0.2]}, r"path: Value error, start has 2 coordinates but goal has 3"),
    "wrong-dimension": ({"path.start": [0.0, 0.3, 0.0], "path.goal": [0.0, 0.2, 0.0]}, r"path\.start: 3 coordinates, but .* has 2"),
    "pose-out-of-reach": ({"path.start": [0.0, 0.6]}, r"pose \(0, 0\.6\) .* out of reach"),
    "path-through-type1": ({"path.start": [0.0, 0.3], "path.goal": [0.0, 0.55]}, r"Type-1 singularity"),
    "name-with-a-path": ({"laws.0.name": "../escape"}, r"laws\.0\.polynomial\.name: String should match pattern"),
    "bool-as-number": ({"laws.0.duration": True}, r"laws\.0\.polynomial\.duration: Value error, expected a number, got a boolean"),
    "nan-parameter": ({"mechanism.options": {"m2": float("nan")}}, r"mechanism\.options: five_bar: m2 must be a finite number"),
    "negative-length": ({"mechanism.options": {"L1": -0.25}}, r"mechanism\.options: five_bar: L1 must be positive"),
}
TEXT_CONFIGS = {
    "not-yaml": ("laws: [unclosed", r"not valid YAML at line 1"),
    "not-a-mapping": ("- just\n- a list\n", r"must be a YAML mapping, got list"),
}
ANALYZE_ONLY = {
    "torque-limit-length": ({"torque_limit": [1.0, 2.0, 3.0]}, r"torque_limit: 3 values for 2 drives"),
    "certification-key": ({"certification.sample": 10}, r"certification\.sample: unknown key"),
    "workspace-bounds": ({"workspace.bounds": [[0.5, -0.5], [0, 1]]}, r"workspace\.bounds: Value error, bounds must be increasing"),
    "paper-method-no-crossing": ({"path.goal": [0.05, 0.40]}, r"paper_method: .*one Type-2 crossing, this one has 0"),
    "every-law-out-of-reach": ({"laws": [{"name": "far", "kind": "polynomial", "duration": 2.0, "coefficients": [0, 3.0]}]},
                               r"no trajectory stays in reach: the motion of 'five_bar\[rigid_bodies\]' leaves the reachable set"),
    "law-variable-unknown": ({"laws.0.variable": "w"}, r"laws\.0 \(paper_eq38\): variable: 'w' is not a platform coordinate of 'five_bar\[rigid_bodies\]' \(x, y\)"),
    "law-variable-constant": ({"path.goal": [0.1, 0.145], "laws.0.variable": "x"}, r"laws\.0 \(paper_eq38\): variable: 'x' does not change along the path"),
    "jerk-with-one-piece": ({"laws.2.crossing_jerk": 1.0}, r"laws\.2\.paper_method: Value error, crossing_jerk goes with pieces: 2"),
    "pieces-three": ({"laws.2.pieces": 3}, r"laws\.2\.paper_method\.pieces: Input should be 1 or 2"),
    "piecewise-pieces-vs-breaks": ({"laws.0": {"name": "pw", "kind": "piecewise_polynomial", "breaks": [0, 1, 2], "pieces": [[0, 1]]}},
                                   r"laws\.0\.piecewise_polynomial: Value error, 3 breaks need 2 pieces, got 1"),
    "window-below-fit": ({"certification.window": 1e-7}, r"certification: Value error, fit_range .* below window"),
    "too-few-samples": ({"certification.samples": 3}, r"certification\.samples: Input should be greater than or equal to 101"),
}
CASES = [
    pytest.param(command, changes, message, id=f"{command}-{name}")
    for command in COMMAND_CONFIGS
    for name, (changes, message) in {**BAD_CONFIGS, **(ANALYZE_ONLY if command == "analyze" else {})}.items()
]


def _run_bad(tmp_path, capsys, command, content, message):
    out = tmp_path / "out"
    config = _write(tmp_path, content)
    before = sorted(p.name for p in tmp_path.iterdir())
    code = main([command, str(config), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("optsing: error: ")
    assert re.search(message, err), err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("command, changes, message", CASES)
def test_bad_config_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, command, changes, message):
    content = _config(COMMAND_CONFIGS[command], **changes)
    _run_bad(tmp_path, capsys, command, content, message)


@pytest.mark.parametrize("command", COMMAND_CONFIGS)
@pytest.mark.parametrize("text, message", TEXT_CONFIGS.values(), ids=TEXT_CONFIGS)
def test_unreadable_config_is_one_line_exit_2(tmp_path, capsys, command, text, message):
    _run_bad(tmp_path, capsys, command, text, message)


@pytest.mark.parametrize("command", COMMAND_CONFIGS)
def test_missing_config_file(tmp_path, capsys, command):
    code = main([command, str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    assert code == 2
    assert "no such config file" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_bad_arguments_are_one_line_exit_2(capsys):
    assert main(["inverse-dynamics", str(CONFIG)]) == 2  # --out missing
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err


def test_user_mechanism_from_a_python_file(tmp_path):
    (tmp_path / "mine.py").write_text(
        "from optsing import Mechanism, PointMass\n"
        "def slider(mass=1.0):\n"
        "    return Mechanism('slider', ['x'], ['q'], closure=lambda x, q: x - q,\n"
        "                     bodies=lambda x, q: [PointMass(mass, x)],\n"
        "                     inverse_kinematics=lambda x: x)\n"
    )
    config = {
        "schema_version": 1,
        "mechanism": {"file": "mine.py", "factory": "slider", "options": {"mass": 2.0}},
        "path": {"start": [0.0], "goal": [1.0]},
        "laws": [{"name": "q", "kind": "quintic", "duration": 1.0}],
        "samples": 11,
    }
    out = tmp_path / "out"
    assert main(["inverse-dynamics", str(_write(tmp_path, config)), "--out", str(out)]) == 0
    table = np.loadtxt(out / "q.csv", delimiter=",", skiprows=1)
    t = table[:, 0]
    expected = 2.0 * (60 * t - 180 * t**2 + 120 * t**3)  # m s̈ of the quintic over 1 s
    np.testing.assert_allclose(table[:, 3], expected, atol=1e-9)


def test_python_dash_m_runs_without_traceback(tmp_path):
    bad = _write(tmp_path, _config(samplez=3))
    run = subprocess.run(
        [sys.executable, "-m", "optsing", "inverse-dynamics", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 2
    assert "Traceback" not in run.stderr and "samplez: unknown key" in run.stderr


@pytest.fixture(scope="module")
def analysis(tmp_path_factory):
    out = tmp_path_factory.mktemp("analyze") / "out"
    assert main(["analyze", str(ANALYZE_CONFIG), "--out", str(out)]) == 0
    return out, json.loads((out / "summary.json").read_text())


def test_analyze_writes_summary_csvs_and_plots(analysis):
    out, summary = analysis
    assert sorted(p.name for p in out.iterdir()) == [
        "paper_eq38.csv", "paper_eq39.csv", "paper_method.csv", "summary.json",
        "torques.png", "workspace.png",
    ]
    verdicts = {e["name"]: e["verdict"] for e in summary["trajectories"]}
    assert verdicts == {"paper_eq38": "not_passable", "paper_eq39": "not_passable",
                        "paper_method": "passable"}
    for entry in summary["trajectories"]:
        assert {"name", "duration", "verdict", "peak_torque", "crossing_window", "crossings",
                "coefficients"} <= set(entry)
        (crossing,) = entry["crossings"]
        assert {"t", "x", "t_s", "residual", "condition", "singular_coefficient",
                "torque_before", "torque_after"} <= set(crossing)
        assert set(crossing["condition"]) == {"alpha", "beta", "gamma"}
    method = summary["trajectories"][2]
    assert method["crossing_window"] is None and method["crossings"][0]["torque_before"] is not None
    assert len(method["coefficients"]) == 9
    assert summary["trajectories"][1]["crossings"][0]["torque_before"] is None
    assert set(summary["versions"]) >= {"optsing", "casadi", "ipopt", "toppra"}
    header = (out / "paper_method.csv").read_text().splitlines()[0]
    assert header == "t,x,y,q1,q2,tau_q1,tau_q2,det_A"


def test_analyze_paminsa_writes_the_same_kinds_of_files_and_the_paper_verdicts(tmp_path, capsys):
    """The paper's PAMINSA laws: the quintics and the printed (62)-(63) are not passable,
    the rebuilt two-piece law is, the rebuilt degree-8 law leaves the workspace."""
    out = tmp_path / "out"
    assert main(["analyze", str(PAMINSA_CONFIG), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    verdicts = {e["name"]: e["verdict"] for e in summary["trajectories"]}
    assert verdicts == {"paper_eq66": "not_passable", "quintic": "not_passable",
                        "paper_method_degree8": "out_of_reach",
                        "paper_method_two_piece": "passable", "paper_eq62_63": "not_passable"}
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [f"{name}.csv" for name, v in verdicts.items() if v != "out_of_reach"]
        + ["summary.json", "torques.png", "workspace.png"])
    entries = {e["name"]: e for e in summary["trajectories"]}
    assert entries["paper_method_degree8"]["coordinate_range"]["x"][0] < -6.0
    assert "leaves the reachable set" in entries["paper_method_degree8"]["reason"]
    two_piece = entries["paper_method_two_piece"]
    assert two_piece["breaks"] == [0.0, 2.0, 2.3] and len(two_piece["coefficients"]) == 2
    (crossing,) = two_piece["crossings"]
    assert crossing["t"] == pytest.approx(2.0, abs=1e-9) and crossing["bounded"]
    # x(t) in the config is s(t) on the 0.3 m line: the paper's x_s = 0.25 m is s = 5/6.
    assert crossing["s"] == pytest.approx(0.25 / 0.3, abs=1e-9)
    # The printed (62)-(63) do not join: x_s (8 b3 + 16 b4 + 32 b5 + 64 b6) - x_s at 2 s.
    b = np.array([-3.3033, 5.10456, -2.45207, 0.37844])
    (jump,) = entries["paper_eq62_63"]["breaks_jumps"]
    assert jump["t"] == 2.0
    assert jump["jump"][0] == pytest.approx(0.25 - 0.25 * b @ 2.0 ** np.arange(3, 7), abs=1e-12)
    assert entries["paper_eq62_63"]["variable"]["span"] == pytest.approx(0.3)
    header = (out / "quintic.csv").read_text().splitlines()[0]
    assert header == "t,x,y,z,phi,q1,q2,q3,qv,tau_q1,tau_q2,tau_q3,tau_qv,det_A"
    assert "out_of_reach" in capsys.readouterr().out


def test_analyze_prints_a_table(tmp_path, capsys):
    config = _config(ANALYZE_CONFIG, workspace=_DELETE, **{"certification.samples": 801})
    assert main(["analyze", str(_write(tmp_path, config)), "--out", str(tmp_path / "o")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:3] == ["law", "duration", "verdict"]
    rows = {line.split()[0]: line for line in lines[1:] if line.startswith(" " * 4) and line.split()}
    assert rows["paper_method"].split()[2] == "passable"
    # The printed (38) is rounded: it ends 0.12 % short of the goal, and the table says so.
    eq38 = lines.index(rows["paper_eq38"])
    assert lines[eq38 + 1].split()[:4] == ["note:", "ends", "at", "s"]
    assert "short of the path's goal" in lines[eq38 + 1]
    assert not (tmp_path / "o" / "workspace.png").exists()


@pytest.mark.parametrize("command", COMMAND_CONFIGS)
def test_out_must_not_be_a_file_or_a_foreign_folder(tmp_path, capsys, command):
    target = tmp_path / "taken"
    target.write_text("mine")
    assert main([command, str(COMMAND_CONFIGS[command]), "--out", str(target)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "cat.jpg").write_text("meow")
    assert main([command, str(COMMAND_CONFIGS[command]), "--out", str(folder)]) == 2
    assert "not an optsing output" in capsys.readouterr().err
    assert [p.name for p in folder.iterdir()] == ["cat.jpg"]


def test_a_rerun_replaces_the_earlier_output_whole(tmp_path):
    out = tmp_path / "out"
    assert main(["inverse-dynamics", str(CONFIG), "--out", str(out)]) == 0
    fewer = _config(CONFIG, laws=[yaml.safe_load(CONFIG.read_text())["laws"][1]])
    assert main(["inverse-dynamics", str(_write(tmp_path, fewer)), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["paper_eq39.csv", "summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config.yaml", "out"]


SOLVE_BAD = {
    "no-torque-limit": ({"ocp.torque_limit": _DELETE}, r"ocp\.torque_limit: missing field"),
    "no-weight": ({"ocp.objective": {"time": 0.0}}, r"ocp\.objective: Value error, give at least one positive weight"),
    "free-time-without-time-weight": ({"ocp.objective": {"effort": 1.0}}, r"ocp: Value error, with no final_time"),
    "bad-form": ({"ocp.condition_form": "implicit"}, r"ocp\.condition_form: Input should be 'point' or 'lambda'"),
    "few-nodes": ({"ocp.nodes": 4}, r"ocp\.nodes: Input should be greater than or equal to 8"),
    "limit-length": ({"ocp.torque_limit": [0.3, 0.3, 0.3]}, r"ocp\.torque_limit: 3 values for 2 drives"),
    "unknown-ocp-key": ({"ocp.nodez": 10}, r"ocp\.nodez: unknown key"),
    "guess-no-crossing": ({"path.goal": [0.05, 0.40]}, r"paper_method: .*has 0"),
}


@pytest.mark.parametrize("changes, message", SOLVE_BAD.values(), ids=SOLVE_BAD)
def test_bad_solve_config(tmp_path, capsys, changes, message):
    _run_bad(tmp_path, capsys, "solve", _config(SOLVE_CONFIG, **changes), message)


_ONE_OR_PER_DRIVE = r"\(a number, or a list of numbers\)$"
#: A field typed ``PositiveFloat | list[PositiveFloat]``: pydantic reports one error per
#: union member, located with the member's internal schema tag; one plain line instead.
UNION_BAD = {
    "zero": ("ocp.torque_limit", 0, r"ocp\.torque_limit: Input should be greater than 0 " + _ONE_OR_PER_DRIVE),
    "negative": ("ocp.torque_limit", -1, r"ocp\.torque_limit: Input should be greater than 0 " + _ONE_OR_PER_DRIVE),
    "zero-in-a-list": ("ocp.torque_limit", [0.3, 0], r"ocp\.torque_limit\.1: Input should be greater than 0$"),
    "text": ("ocp.torque_limit", "abc", r"ocp\.torque_limit: Input should be a number, or a list of numbers$"),
    "text-in-a-list": ("ocp.torque_limit", [0.3, "abc"],
                       r"ocp\.torque_limit\.1: Input should be a valid number, unable to parse string as a number$"),
    "boolean": ("ocp.torque_limit", True,
                r"ocp\.torque_limit: Value error, expected a number, got a boolean " + _ONE_OR_PER_DRIVE),
    "mapping": ("ocp.torque_limit", {"q1": 0.3}, r"ocp\.torque_limit: Input should be a number, or a list of numbers$"),
    "null": ("ocp.torque_limit", None, r"ocp\.torque_limit: Input should be a number, or a list of numbers$"),
    "optional-limit": ("ocp.joint_velocity_limit", 0,
                       r"ocp\.joint_velocity_limit: Input should be greater than 0 " + _ONE_OR_PER_DRIVE),
}


@pytest.mark.parametrize("field, value, message", UNION_BAD.values(), ids=UNION_BAD)
def test_union_field_error_is_one_plain_line(tmp_path, capsys, field, value, message):
    out = tmp_path / "out"
    config = _write(tmp_path, _config(SOLVE_CONFIG, **{field: value}))
    assert main(["solve", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"optsing: error: {config}: ")
    assert re.search(message, err), err
    assert "function-after" not in err and "0x" not in err and "(and " not in err, err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config.yaml"]


def test_solve_min_time_writes_a_certified_plan(tmp_path, capsys):
    config = _config(SOLVE_CONFIG, **{"ocp.nodes": 40, "workspace.resolution": 60})
    out = tmp_path / "out"
    assert main(["solve", str(_write(tmp_path, config)), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "nodes.png", "profiles.png", "result.json", "torques.png", "trajectory.csv",
        "workspace.png"]
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "solved" and result["ipopt_status"] == "Solve_Succeeded"
    assert {"iterations", "build_time", "solve_time", "objective", "duration", "versions",
            "config"} <= set(result)
    cert = result["certificate"]
    assert cert["verdict"] == "passable" and cert["crossing_window"] is None
    assert cert["duration"] == pytest.approx(result["duration"])
    assert max(cert["peak_torque"]) <= 0.3435 * (1 + 1e-3)
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert header == "t,x,y,q1,q2,tau_q1,tau_q2,det_A"
    assert "solved and certified passable" in capsys.readouterr().out


def test_solve_infeasible_is_exit_1_with_only_result_json(tmp_path, capsys):
    config = _config(SOLVE_CONFIG, **{"ocp.nodes": 30, "ocp.torque_limit": 0.05,
                                      "ocp.final_time": 2.0, "ocp.objective": {"effort": 1.0}})
    out = tmp_path / "out"
    assert main(["solve", str(_write(tmp_path, config)), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "infeasible" in err
    assert [p.name for p in out.iterdir()] == ["result.json"]
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "infeasible" and "certificate" not in result
    assert result["duration"] is None

RETIME_CONFIG = ROOT / "configs" / "five_bar_retime.yaml"


def test_retime_writes_a_certified_plan(tmp_path, capsys):
    config = _config(RETIME_CONFIG, **{"retime.grid": 150, "workspace.resolution": 60})
    out = tmp_path / "out"
    assert main(["retime", str(_write(tmp_path, config)), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "profiles.png", "result.json", "torques.png", "trajectory.csv", "workspace.png"]
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "solved" and result["command"] == "retime"
    assert result["certificate"]["verdict"] == "passable"
    assert result["duration"] == pytest.approx(1.6, abs=0.01)
    assert "solved and certified passable" in capsys.readouterr().out


RETIME_BAD = {
    "no-limit": ({"retime": {"grid": 100}}, r"retime: Value error, give at least one of"),
    "decel-alone": ({"retime.joint_deceleration_limit": 1.0},
                    r"retime\.joint_deceleration_limit needs joint_acceleration_limit"),
    "old-spelling": ({"retime.velocity_limit": 1.0},
                     r"retime: Value error, 'velocity_limit' is now 'joint_velocity_limit'"),
    "old-backoffs": ({"retime.max_backoffs": 2},
                     r"'max_backoffs' is now 'refinement: \{max_rounds: \.\.\.\}'"),
    "bad-range": ({"retime.joint_range": [[0.0, 1.0], [2.0, 1.0]]},
                  r"retime\.joint_range: each range needs finite min < max"),
    "limit-length": ({"retime.torque_limit": [1.0, 1.0, 1.0]}, r"retime\.torque_limit: 3 values for 2 drives"),
    "tiny-grid": ({"retime.grid": 2}, r"retime\.grid: Input should be greater than or equal to 10"),
}


@pytest.mark.parametrize("changes, message", RETIME_BAD.values(), ids=RETIME_BAD)
def test_bad_retime_config(tmp_path, capsys, changes, message):
    _run_bad(tmp_path, capsys, "retime", _config(RETIME_CONFIG, **changes), message)


def test_retime_infeasible_is_exit_1_with_only_result_json(tmp_path, capsys):
    config = _config(RETIME_CONFIG, **{"mechanism.options": {"gravity": 0.3},
                                        "retime.torque_limit": 1e-3, "retime.grid": 100})
    out = tmp_path / "out"
    assert main(["retime", str(_write(tmp_path, config)), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no parametrization" in err
    assert [p.name for p in out.iterdir()] == ["result.json"]
    assert json.loads((out / "result.json").read_text())["status"] == "infeasible"

SIMULATE_CONFIG = ROOT / "configs" / "five_bar_simulate.yaml"


def test_simulate_writes_metrics_and_plots(tmp_path, capsys):
    data = yaml.safe_load(SIMULATE_CONFIG.read_text())
    data["runs"] = [data["runs"][0], {**data["runs"][3], "duration": 0.3}]
    data["animate"] = False  # the GIF is made by the command, not by the test suite
    data["workspace"]["resolution"] = 40
    out = tmp_path / "out"
    assert main(["simulate", str(_write(tmp_path, data)), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "paper_method_feedforward.csv", "passive_through_the_locus.csv", "result.json",
        "simulation.png"]
    result = json.loads((out / "result.json").read_text())
    first, passive = result["runs"]
    assert first["success"] is True and first["final_assembly_mode"] == "planned"
    assert first["max_deviation"] < 1e-6
    assert passive["success"] is None and passive["energy_error"] < 1e-8
    assert set(result["versions"]) >= {"optsing", "casadi", "ipopt", "toppra"}
    header = (out / "paper_method_feedforward.csv").read_text().splitlines()[0]
    assert header == "t,x,y,q1,q2,x_planned,y_planned,tau_q1,tau_q2"


SIMULATE_BAD = {
    "unknown-parameter": ({"runs.0.parameter_errors": {"m9": 0.1}}, r"runs\.0\.parameter_errors\.m9: not a numeric parameter"),
    "pd-without-gains": ({"runs.0.controller": {"kind": "pd"}}, r"runs\.0\.controller: Value error, a pd controller needs kp and kd"),
    "bad-controller": ({"runs.0.controller": {"kind": "mpc"}}, r"runs\.0\.controller\.kind: Input should be 'feedforward' or 'pd'"),
    "no-runs": ({"runs": []}, r"runs: List should have at least 1 item"),
    "pose-error-length": ({"runs.0.initial_pose_error": [0.001]}, r"runs\.0\.initial_pose_error: needs 2 values"),
}


@pytest.mark.parametrize("changes, message", SIMULATE_BAD.values(), ids=SIMULATE_BAD)
def test_bad_simulate_config(tmp_path, capsys, changes, message):
    _run_bad(tmp_path, capsys, "simulate", _config(SIMULATE_CONFIG, **changes), message)

FREE_PATH_CONFIG = ROOT / "configs" / "five_bar_free_path.yaml"


def test_solve_free_path_writes_both_paths(tmp_path, capsys):
    config = _config(FREE_PATH_CONFIG, **{"ocp.nodes": 40, "free_path.bows": [0.0],
                                          "workspace.resolution": 60})
    out = tmp_path / "out"
    assert main(["solve", str(_write(tmp_path, config)), "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["mode"] == "free_path" and result["status"] == "solved"
    assert result["joinable_without_crossing"] is False
    assert result["certificate"]["verdict"] == "passable"
    assert len(result["local_optima"]) == 1 and result["distinct_optima"] == 1
    assert sorted(p.name for p in out.iterdir()) == ["nodes.png", "result.json", "torques.png",
                                                     "trajectory.csv", "workspace.png"]


def test_free_path_refuses_path_only_options(tmp_path, capsys):
    config = _config(FREE_PATH_CONFIG, **{"ocp.torque_rate_limit": 1.0})
    _run_bad(tmp_path, capsys, "solve", config, r"ocp\.torque_rate_limit: not available in free-path mode")


PAMINSA_RETIME = ROOT / "configs" / "paminsa_retime.yaml"
PAMINSA_MIN_TIME = ROOT / "configs" / "paminsa_min_time.yaml"


def test_retime_paminsa_through_its_singular_circle(tmp_path):
    """toppra on PAMINSA's line: certified passable, every drive within its limit and
    some drive on it (a time-optimal re-timing saturates)."""
    config = _config(PAMINSA_RETIME, **{"retime.grid": 200, "workspace.resolution": 40})
    out = tmp_path / "out"
    assert main(["retime", str(_write(tmp_path, config)), "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    certificate = result["certificate"]
    assert certificate["verdict"] == "passable" and len(certificate["crossings"]) == 1
    peak, limit = np.array(certificate["peak_torque"]), np.array([30.0, 30.0, 30.0, 320.0])
    assert np.all(peak <= limit * (1 + 1e-3)) and np.any(peak >= limit * (1 - 1e-3))
    assert 0.5 < result["duration"] < 0.6


@pytest.mark.slow
def test_min_time_paminsa_agrees_with_toppra(tmp_path):
    """The collocation plan and toppra's re-timing (two methods, same limits) take
    durations within 5 % of each other (measured: 0.5690 s and 0.5500 s)."""
    durations = []
    for command, config in (("solve", PAMINSA_MIN_TIME), ("retime", PAMINSA_RETIME)):
        out = tmp_path / command
        assert main([command, str(config), "--out", str(out)]) == 0
        durations.append(json.loads((out / "result.json").read_text())["duration"])
    assert durations[0] == pytest.approx(durations[1], rel=0.05)


def test_an_unknown_simulation_engine_is_refused(tmp_path, capsys):
    config = _config(SIMULATE_CONFIG, engine="bullet")
    _run_bad(tmp_path, capsys, "simulate", config,
             r"engine: .*unknown engine 'bullet'; known: descriptor, mujoco")


def test_exponents_without_a_dot_are_numbers(tmp_path):
    """PyYAML (YAML 1.1) reads ``1e-3`` as a string; optsing reads it as YAML 1.2 and JSON do."""
    from optsing.config import read_mapping

    path = tmp_path / "c.yaml"
    path.write_text("a: 1e-3\nb: -5E+2\nc: 1.0e-3\nd: 3\ne: 1e3x\nf: '1e-3'\n")
    assert read_mapping(path) == {"a": 1e-3, "b": -500.0, "c": 1e-3, "d": 3, "e": "1e3x", "f": "1e-3"}


def test_a_planned_law_must_plan_this_configs_mechanism_and_path(tmp_path, capsys):
    solve = yaml.safe_load(SOLVE_CONFIG.read_text())
    solve["path"]["goal"] = [-0.1, 0.15]
    (tmp_path / "other.yaml").write_text(yaml.safe_dump(solve))
    planned = {"name": "min_time", "kind": "planned", "config": "other.yaml"}
    config = _config(SIMULATE_CONFIG, runs=[{"name": "replay", "plan": planned}])
    _run_bad(tmp_path, capsys, "simulate", config,
             r"runs\.0\.plan\.config: other\.yaml plans for another mechanism or path")
