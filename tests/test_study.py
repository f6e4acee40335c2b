"""`optsing study`: cases from axes, validation before anything runs, Dask (embedded and
by address), resuming, failures kept, a worker killed mid-case, the table and its figure."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import yaml

from optsing import progress
from optsing.cli import main
from optsing.config import MechanismSpec
from optsing.errors import InputError
from optsing.study import Case, StudySpec, load_study, prepare_cases, run_study
from optsing.study import run as study_run
from optsing.study.run import version_mismatches
from optsing.study.spec import axis_points, get_field, set_field, validate_cases

#: A user's mechanism file (the 5R): a study ships it to the workers.
ROBOT = '''
from optsing_problems.five_bar import five_bar

def robot(model="rigid_bodies"):
    return five_bar(model)
'''
#: The base: re-time the paper's line under a torque limit (a case takes about 2 s).
BASE = {
    "schema_version": 1,
    "mechanism": {"file": "robot.py", "factory": "robot"},
    "path": {"kind": "line", "start": [0.1, 0.345], "goal": [-0.1, 0.145]},
    "retime": {"torque_limit": 0.3435, "grid": 200},
    "certification": {"samples": 1001},
}
LIMITS = [0.2, 0.3, 0.4, 0.5]


def _study(tmp_path: Path, **changes) -> Path:
    """A study file in ``tmp_path`` (with the robot file beside it)."""
    (tmp_path / "robot.py").write_text(ROBOT)
    study = {"schema_version": 1, "command": "retime", "base": BASE,
             "axes": [{"field": "retime.torque_limit", "values": LIMITS}],
             "collect": {"duration": "duration", "verdict": "certificate.verdict",
                         "peak": "certificate.peak_torque"}}
    study.update(changes)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study, sort_keys=False))
    return path


def _table(out: Path) -> list[list[str]]:
    """study.csv without its timing column."""
    rows = [line.split(",") for line in (out / "study.csv").read_text().splitlines()]
    keep = [k for k, name in enumerate(rows[0]) if name != "wall_time"]
    return [[row[k] for k in keep] for row in rows]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """An undisturbed study, run once on the embedded cluster: (study file, out, report)."""
    folder = tmp_path_factory.mktemp("study")
    study = _study(folder)
    out = folder / "out"
    report = run_study(study, out, workers=2)
    return study, out, report


# --- cases from axes -----------------------------------------------------------------


def _spec(**changes) -> StudySpec:
    data = {"schema_version": 1, "command": "solve", "base": "x.yaml",
            "axes": [{"field": "a", "values": [1, 2]}, {"field": "b", "values": [10, 20, 30]}]}
    return StudySpec.model_validate({**data, **changes})


def test_grid_runs_every_combination_last_axis_fastest():
    points = axis_points(_spec())
    assert [(p["a"], p["b"]) for p in points] == [(1, 10), (1, 20), (1, 30), (2, 10), (2, 20), (2, 30)]


def test_zip_runs_the_axes_side_by_side_and_needs_one_length():
    spec = _spec(combine="zip", axes=[{"field": "a", "values": [1, 2]}, {"field": "b", "values": [5, 6]}])
    assert axis_points(spec) == [{"a": 1, "b": 5}, {"a": 2, "b": 6}]
    with pytest.raises(ValueError, match="zipped axes need one length"):
        _spec(combine="zip")


def test_ranges_and_seeded_samples():
    spec = _spec(axes=[{"field": "a", "range": {"start": 1.0, "stop": 100.0, "num": 3, "log": True}}])
    assert np.allclose([p["a"] for p in axis_points(spec)], [1.0, 10.0, 100.0])
    draw = {"distribution": "normal", "mean": 1.0, "std": 0.1, "count": 500}
    first = [p["a"] for p in axis_points(_spec(axes=[{"field": "a", "samples": {**draw, "seed": 3}}]))]
    again = [p["a"] for p in axis_points(_spec(axes=[{"field": "a", "samples": {**draw, "seed": 3}}]))]
    other = [p["a"] for p in axis_points(_spec(axes=[{"field": "a", "samples": {**draw, "seed": 4}}]))]
    assert first == again and first != other
    assert abs(np.mean(first) - 1.0) < 4 * 0.1 / np.sqrt(500) and abs(np.std(first) - 0.1) < 0.01
    uniform = axis_points(_spec(axes=[{"field": "a", "samples": {"distribution": "uniform", "low": -1,
                                                                  "high": 2, "count": 200, "seed": 0}}]))
    assert all(-1 <= p["a"] <= 2 for p in uniform)
    with pytest.raises(ValueError, match="takes exactly mean and std"):
        _spec(axes=[{"field": "a", "samples": {"distribution": "normal", "low": 0, "high": 1,
                                               "count": 2, "seed": 0}}])


def test_fields_by_dotted_path_index_and_name():
    config = {"ocp": {"limit": 1}, "laws": [{"name": "a", "rate": 1}, {"name": "b", "rate": 2}]}
    set_field(config, "laws.1.rate", 3)
    set_field(config, "laws.a.rate", 4)
    set_field(config, "mechanism.options.m2", 0.5)  # created: the config's schema decides
    assert config["laws"] == [{"name": "a", "rate": 4}, {"name": "b", "rate": 3}]
    assert get_field(config, "mechanism.options.m2") == 0.5 and get_field(config, "laws.b.rate") == 3
    for path, message in [("laws.2.rate", "past the end"), ("laws.c.rate", "no list item named 'c'"),
                          ("ocp.limit.x", "inside a int")]:
        with pytest.raises(InputError, match=message):
            set_field(config, path, 0)
    with pytest.raises(KeyError):
        get_field(config, "ocp.other")


def test_a_grid_value_is_each_case_s_own(tmp_path):
    """A mapping value serves several cases of a grid: each case gets (and ships) a copy."""
    (tmp_path / "mech").mkdir()
    (tmp_path / "mech" / "robot.py").write_text(ROBOT)
    mechanism = {"file": "mech/robot.py", "factory": "robot"}
    study = _study(tmp_path, axes=[{"field": "mechanism", "values": [mechanism]},
                                   {"field": "retime.torque_limit", "values": [0.2, 0.4]}])
    spec, base = load_study(study)
    cases = prepare_cases(spec, base)
    assert [c.config["mechanism"]["file"] for c in cases] == ["robot.py", "robot.py"]
    assert [list(c.files) for c in cases] == [["robot.py"], ["robot.py"]]
    assert spec.axes[0].values == [mechanism]  # the spec as given


def test_a_case_id_is_its_config_and_shipped_files(tmp_path):
    study = _study(tmp_path)
    spec, base = load_study(study)
    ids = [case.id for case in prepare_cases(spec, base)]
    assert len(set(ids)) == len(LIMITS)
    assert ids == [case.id for case in prepare_cases(spec, base)]  # stable
    (tmp_path / "robot.py").write_text(ROBOT + "\n# another robot file\n")
    assert set(ids).isdisjoint(case.id for case in prepare_cases(spec, base))
    config = {"laws": [{"name": "quintic", "kind": "quintic", "duration": 2.0}]}
    assert Case(0, {}, "analyze", config).id != Case(0, {}, "inverse-dynamics", config).id


#: The shipped studies; the Monte Carlos of robust plans read two plans solved first (their
#: base configs say which): tests/test_robust.py solves the 5R's (N = 40) and runs its study.
STUDIES = sorted(p for p in (Path(__file__).resolve().parents[1] / "configs").glob("study_*.yaml")
                 if p.stem not in ("study_five_bar_robust_monte_carlo", "study_paminsa_robust_monte_carlo"))


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_the_shipped_studies_are_valid(path):
    spec, base = load_study(path)
    cases = prepare_cases(spec, base)
    validate_cases(spec, base, cases)
    assert len({case.id for case in cases}) == len(cases) > 1


def test_validation_builds_each_distinct_mechanism_once(tmp_path, monkeypatch):
    built = []
    real = MechanismSpec._build
    monkeypatch.setattr(MechanismSpec, "_build", lambda self, *a: built.append(self) or real(self, *a))
    study = _study(tmp_path, axes=[{"field": "retime.torque_limit", "values": LIMITS},
                                   {"field": "mechanism.options.model",
                                    "values": ["rigid_bodies", "point_masses"]}])
    spec, base = load_study(study)
    cases = prepare_cases(spec, base)
    assert len(cases) == 2 * len(LIMITS)
    validate_cases(spec, base, cases)
    assert sorted(b.options["model"] for b in built) == ["point_masses", "rigid_bodies"]


# --- bad studies: one line, exit 2, nothing run ---------------------------------------

BAD_STUDIES = {
    "unknown-field": ({"axes": [{"field": "retime.torque_limitt", "values": [0.3]}]},
                      r"case 0 \(retime\.torque_limitt = 0\.3\): retime\.torque_limitt: unknown key"),
    "wrong-type": ({"axes": [{"field": "retime.torque_limit", "values": [0.3, "strong"]}]},
                   r"case 1 \(retime\.torque_limit = 'strong'\): retime\.torque_limit: "),
    "empty-axis": ({"axes": [{"field": "retime.torque_limit", "values": []}]},
                   r"axes\.0\.values: List should have at least 1 item"),
    "no-axes": ({"axes": []}, r"axes: List should have at least 1 item"),
    "past-a-list": ({"axes": [{"field": "path.start.5", "values": [0.1]}]},
                    r"axes\.0\.field: path\.start\.5: 5 is past the end of a list of 2"),
    "unknown-option": ({"axes": [{"field": "mechanism.options.mass", "values": [1.0]}]},
                       r"case 0 \(mechanism\.options\.mass = 1\.0\): mechanism\.options: "
                       r".*unexpected keyword argument 'mass'"),
    "out-of-reach": ({"axes": [{"field": "path.goal", "values": [[-0.1, 0.145], [0.9, 0.9]]}]},
                     r"case 1 \(path\.goal = \[0\.9, 0\.9\]\): .*reach"),
    "unknown-command": ({"command": "plot"}, r"command: Input should be 'inverse-dynamics', "),
    "both-axis-and-fixed": ({"fixed": {"retime.torque_limit": 0.3}},
                            r"the axis .retime.torque_limit. would overwrite the fixed"),
    "collect-clash": ({"collect": {"status": "status"}}, r"collect\.status: the name of a column"),
    "same-case-twice": ({"axes": [{"field": "retime.torque_limit", "values": [0.3, 0.3]}]},
                        r"cases 0 and 1 are the same config"),
    "negative-seed": ({"axes": [{"field": "retime.torque_limit", "samples": {
        "distribution": "uniform", "low": 0.2, "high": 0.4, "count": 2, "seed": -1}}]},
                      r"axes\.0\.samples\.seed: Input should be greater than or equal to 0"),
    "infinite-range": ({"axes": [{"field": "retime.torque_limit", "range": {"start": 0.2, "stop": float("inf"), "num": 2}}]},
                       r"axes\.0\.range\.stop: Input should be a finite number"),
    "too-many-cases": ({"axes": [{"field": "retime.torque_limit", "range": {"start": 0.2, "stop": 0.4, "num": 1000}},
                                 {"field": "retime.grid", "range": {"start": 100, "stop": 200, "num": 1000}}]},
                       r"1000000 cases; a study may have at most 100000"),
    "zip-lengths": ({"combine": "zip", "axes": [{"field": "retime.torque_limit", "values": [0.3]},
                                                {"field": "retime.grid", "values": [100, 200]}]},
                    r"zipped axes need one length"),
}


@pytest.mark.parametrize("changes, message", BAD_STUDIES.values(), ids=BAD_STUDIES)
def test_bad_study_is_one_line_exit_2_and_runs_nothing(tmp_path, capsys, monkeypatch, changes, message):
    monkeypatch.setattr(study_run, "_client", _no_cluster)
    out = tmp_path / "out"
    code = main(["study", str(_study(tmp_path, **changes)), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("optsing: error: "), err
    assert re.search(message, err), err
    assert not out.exists()


def test_a_planned_law_is_refused_in_a_study(tmp_path, capsys):
    """Its solve config is another file, which the workers would not have."""
    base = str(Path(__file__).resolve().parents[1] / "configs" / "five_bar_mujoco.yaml")
    study = _study(tmp_path, command="simulate", base=base,
                   axes=[{"field": "tolerance", "values": [1e-3, 2e-3]}], collect={})
    code = main(["study", str(study), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "runs.0.plan: a planned law names another config file" in err, err


def test_an_unanswering_scheduler_is_a_bad_argument(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(study_run, "CONNECT_TIMEOUT", 1.0)
    code = main(["study", str(_study(tmp_path)), "--out", str(tmp_path / "out"),
                 "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("optsing: error: --scheduler tcp://127.0.0.1:9: no Dask scheduler answered")
    assert not (tmp_path / "out").exists()


def _no_cluster(*args, **kwargs):
    raise AssertionError("a cluster was started")


# --- running, resuming ------------------------------------------------------------------


def test_a_study_runs_each_case_certified_into_one_table(finished):
    _, out, report = finished
    assert report.ran == len(LIMITS) and report.reused == 0 and report.counts == {"ok": len(LIMITS)}
    assert report.workers == 2
    rows = report.rows
    assert [r["retime.torque_limit"] for r in rows] == LIMITS
    assert all(r["verdict"] == "passable" for r in rows)
    durations = [r["duration"] for r in rows]
    assert all(a > b for a, b in zip(durations, durations[1:]))  # a higher limit, a faster motion
    for r in rows:  # the re-timed motion uses the limit it was given, to the certificate's tolerance
        assert max(r["peak.0"], r["peak.1"]) == pytest.approx(r["retime.torque_limit"], rel=2e-3)
    header = (out / "study.csv").read_text().splitlines()[0].split(",")
    assert header == ["case", "id", "retime.torque_limit", "status", "duration", "verdict",
                      "peak.0", "peak.1", "reason", "wall_time"]
    for r in rows:  # each case folder holds the command's own output and its record
        files = {p.name for p in (out / "cases" / r["id"]).iterdir()}
        assert {"case.json", "result.json", "trajectory.csv", "torques.png"} <= files
    assert (out / "study.png").is_file()


def test_a_finished_study_resumes_without_a_cluster_or_a_mechanism(finished, monkeypatch):
    study, out, report = finished
    before = (out / "study.csv").read_text()
    monkeypatch.setattr(study_run, "_client", _no_cluster)
    monkeypatch.setattr(MechanismSpec, "_build", lambda *a: pytest.fail("a mechanism was built"))
    again = run_study(study, out)
    assert again.ran == 0 and again.reused == len(LIMITS)
    assert (out / "study.csv").read_text() == before  # wall times are the cases' own
    runs = yaml.safe_load((out / "runs.json").read_text())
    assert runs[-1]["scheduler"] is None and runs[-1]["ran"] == 0


def test_a_collected_field_missing_from_a_finished_case_stops_before_running(finished, tmp_path, capsys):
    study, out, _ = finished
    data = yaml.safe_load(study.read_text())
    data["collect"]["verdict"] = "certificate.verdit"
    data["axes"][0]["values"] = [*LIMITS, 0.6]  # a case to run, if anything ran
    changed = study.with_name("changed.yaml")
    changed.write_text(yaml.safe_dump(data, sort_keys=False))
    before = (out / "study.csv").read_text()
    cases_before = sorted(p.name for p in (out / "cases").iterdir())
    code = main(["study", str(changed), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and re.match(r"optsing: error: collect\.verdict: case \w+'s result has no "
                                  r"field 'certificate\.verdit'\n$", err), err
    assert (out / "study.csv").read_text() == before
    assert sorted(p.name for p in (out / "cases").iterdir()) == cases_before


def test_a_new_collected_column_needs_no_rerun(finished, tmp_path, monkeypatch):
    study, out, report = finished
    spec, base = load_study(study)
    more = spec.model_copy(update={"collect": {**spec.collect, "points": "grid_points"}})
    import shutil
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    monkeypatch.setattr(study_run, "_client", _no_cluster)
    again = run_study(more, copy, study_dir=base)
    assert again.ran == 0 and [r["points"] for r in again.rows] == [201] * len(LIMITS)


def test_a_case_over_its_time_limit_is_kept_failed_until_retried(tmp_path):
    study = _study(tmp_path, case_time_limit=0.05,
                   axes=[{"field": "retime.torque_limit", "values": [0.3]}])
    out = tmp_path / "out"
    shown = io.StringIO()
    with progress.to_stream(shown):
        first = run_study(study, out, workers=1)
    assert "study" in shown.getvalue() and "case" in shown.getvalue()  # the shared progress bar
    assert first.counts == {"timeout": 1}
    assert first.rows[0]["reason"] == "stopped at the case time limit of 0.05 s"
    again = run_study(study, out, workers=1)
    assert again.ran == 0 and again.counts == {"timeout": 1}
    relaxed = _study(tmp_path, case_time_limit=300.0,
                     axes=[{"field": "retime.torque_limit", "values": [0.3]}])
    retried = run_study(relaxed, out, workers=1, retry_failed=True)
    assert retried.ran == 1 and retried.counts == {"ok": 1}


def test_a_failed_case_keeps_its_status_and_reason_until_retried(tmp_path):
    """IPOPT stopped after one iteration: the command exits 1, the case is ``failed``."""
    base = str(Path(__file__).resolve().parents[1] / "configs" / "five_bar_min_time.yaml")
    study = _study(tmp_path, command="solve", base=base, fixed={"workspace": None},
                   axes=[{"field": "ocp.ipopt", "values": [{"max_iter": 1}, {}]}],
                   collect={"duration": "duration"})
    out = tmp_path / "out"
    first = run_study(study, out, workers=2)
    assert [r["status"] for r in first.rows] == ["failed", "ok"]
    assert "Maximum_Iterations_Exceeded" in first.rows[0]["reason"]
    assert first.rows[0]["duration"] is None and first.rows[1]["duration"] > 1.0
    again = run_study(study, out, workers=2)
    assert again.ran == 0 and [r["status"] for r in again.rows] == ["failed", "ok"]
    retried = run_study(study, out, workers=2, retry_failed=True)
    assert retried.ran == 1 and retried.reused == 1
    assert [r["reason"] for r in retried.rows] == [r["reason"] for r in first.rows]


def test_a_new_value_on_an_axis_runs_only_that_case(finished, tmp_path):
    study, out, report = finished
    spec, base = load_study(study)
    wider = spec.model_copy(update={"axes": [spec.axes[0].model_copy(
        update={"values": [*LIMITS, 0.6]})]})
    import shutil
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    grown = run_study(wider, copy, study_dir=base, workers=1)
    assert grown.ran == 1 and grown.reused == len(LIMITS)
    assert [r["duration"] for r in grown.rows[:-1]] == [r["duration"] for r in report.rows]
    assert grown.rows[-1]["duration"] < grown.rows[-2]["duration"]


# --- a cluster started apart: the same table; a worker killed mid-case -----------------


@contextlib.contextmanager
def _cluster(folder: Path, workers: int, preload: Path | None = None):
    """A Dask scheduler and ``workers`` single-threaded workers, each its own process:
    yields (address, worker processes); all are killed after."""
    scheduler_file = folder / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    processes = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                   "--no-dashboard", "--scheduler-file", str(scheduler_file)], **quiet)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        extra = ["--preload", str(preload)] if preload else []
        started = [subprocess.Popen([*dask, "worker", "--scheduler-file", str(scheduler_file),
                                     "--nthreads", "1", "--no-nanny", "--no-dashboard", *extra],
                                    **quiet) for _ in range(workers)]
        processes += started
        address = json.loads(scheduler_file.read_text())["address"]
        _wait_for_workers(address, workers)
        yield address, started
    finally:
        for process in processes:
            process.kill()
            process.wait()


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two workers started apart: (address, worker processes)."""
    with _cluster(tmp_path, 2) as started:
        yield started


def _wait_for_workers(address: str, count: int) -> None:
    from distributed import Client

    with Client(address, timeout=30) as client:
        client.wait_for_workers(count, timeout=60)


def test_a_cluster_by_address_gives_the_same_table(finished, cluster, tmp_path):
    address, _ = cluster
    study, out, _ = finished
    report = run_study(study, tmp_path / "out", scheduler=address)
    assert report.workers == 2 and report.ran == len(LIMITS)
    assert _table(tmp_path / "out") == _table(out)


def _case_child(worker: subprocess.Popen) -> psutil.Process | None:
    """The command a worker runs now (its child on ``case.yaml``), if any."""
    try:
        for child in psutil.Process(worker.pid).children():
            if "case.yaml" in " ".join(child.cmdline()):
                return child
    except psutil.Error:
        pass
    return None


def test_a_worker_killed_mid_case_loses_nothing(finished, cluster, tmp_path):
    address, workers = cluster
    study, reference, _ = finished
    result = {}
    runner = threading.Thread(target=lambda: result.update(
        report=run_study(study, tmp_path / "out", scheduler=address)))
    runner.start()
    victim = child = None
    deadline = time.monotonic() + 120
    while victim is None and time.monotonic() < deadline:
        for worker in workers:
            if (child := _case_child(worker)) is not None:
                victim = worker
                break
        time.sleep(0.05)
    assert victim is not None, "no case started"
    os.kill(victim.pid, signal.SIGKILL)
    runner.join(timeout=300)
    assert not runner.is_alive()
    report = result["report"]
    assert report.complete and report.counts == {"ok": len(LIMITS)}
    assert report.retried >= 1
    assert _table(tmp_path / "out") == _table(reference)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and _alive(child):
        time.sleep(0.1)
    assert not _alive(child)  # the killed worker's command died with it


def _alive(process: psutil.Process) -> bool:
    try:
        return process.is_running() and process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def test_the_shipped_torque_limit_study(tmp_path, capsys):
    """20 rows, each certified, the minimum time falling as the limit rises as the time
    scaling says; run again, it runs nothing and writes the same table."""
    study = Path(__file__).resolve().parents[1] / "configs" / "study_five_bar_torque_limit.yaml"
    out = tmp_path / "out"
    assert main(["study", str(study), "--out", str(out)]) == 0
    first = (out / "study.csv").read_text()
    rows = [dict(zip(first.splitlines()[0].split(","), line.split(",")))
            for line in first.splitlines()[1:]]
    assert len(rows) == 20 and {r["status"] for r in rows} == {"ok"}
    assert {r["verdict"] for r in rows} == {"passable"}
    limits = [float(r["ocp.torque_limit"]) for r in rows]
    durations = [float(r["duration"]) for r in rows]
    assert limits == sorted(limits) and durations == sorted(durations, reverse=True)
    # No gravity on the 5R: τ is quadratic in the time scale, so s(t/T) needs τ_max ∝ 1/T²
    # and the minimum time is T·√τ_max = const — across the 20 independent plans.
    scaled = [d * np.sqrt(limit) for d, limit in zip(durations, limits)]
    assert max(scaled) - min(scaled) < 1e-6 * min(scaled)
    capsys.readouterr()
    assert main(["study", str(study), "--out", str(out)]) == 0
    assert "20 ok (20 kept from earlier)" in capsys.readouterr().out
    assert (out / "study.csv").read_text() == first


def test_versions_are_compared_between_client_and_workers():
    found = {"client": {"packages": {"optsing": "0.1.0", "numpy": "2.0"}},
             "workers": {"tcp://a": {"packages": {"optsing": "0.1.0", "numpy": "2.0"}},
                         "tcp://b": {"packages": {"optsing": "0.2.0", "numpy": "2.0"}}}}
    assert version_mismatches(found) == ["optsing (client 0.1.0, tcp://b: 0.2.0)"]
    found["workers"]["tcp://b"]["packages"]["optsing"] = "0.1.0"
    assert version_mismatches(found) == []


#: A worker plugin that reports another optsing (what a worker of another install says).
OTHER_OPTSING = """
import distributed.versions as versions
if not hasattr(versions, "real_version"):  # Dask may import a preload twice
    versions.real_version = versions._version_cached
versions._version_cached = lambda name: "0.0.0-other" if name == "optsing" else versions.real_version(name)
"""


def test_a_worker_with_other_software_stops_the_study_before_any_case(finished, tmp_path, capsys):
    plugin = tmp_path / "other_optsing.py"
    plugin.write_text(OTHER_OPTSING)
    study, _, _ = finished
    with _cluster(tmp_path, 1, preload=plugin) as (address, _):
        code = main(["study", str(study), "--out", str(tmp_path / "out"), "--scheduler", address])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1, err
    assert re.match(r"optsing: failed: the workers' software differs from the client's: optsing "
                    r"\(client [^,]+, tcp://[\d.:]+: 0\.0\.0-other\)$", err.strip()), err
    assert not (tmp_path / "out").exists()


# --- the figure ---------------------------------------------------------------------------


def test_the_figure_of_two_axes_maps_each_output_on_the_grid():
    from optsing.plots import study_figure

    rows = [{"a": a, "b": b, "status": "ok", "y": 10 * a + b, "verdict": "passable" if b < 3 else "not_passable"}
            for a in (1, 2) for b in (1, 2, 3)]
    figure = study_figure(["a", "b"], ["y", "verdict"], rows, "grid")
    numeric = figure.axes[0].collections[0].get_array().reshape(2, 3)
    assert np.array_equal(numeric, [[11, 12, 13], [21, 22, 23]])  # rows: a, columns: b
    category = [ax for ax in figure.axes if ax.get_title() == "verdict"][0]
    kinds = category.collections[0].get_array().reshape(2, 3)
    assert np.array_equal(kinds, [[0, 0, 1], [0, 0, 1]])
    line = study_figure(["a"], ["y"], [{"a": a, "status": "ok", "y": a * a} for a in (3, 1, 2)], "grid")
    x, y = line.axes[0].lines[0].get_data()
    assert list(x) == [1, 2, 3] and list(y) == [1, 4, 9]  # drawn in the axis' order


def test_a_monte_carlos_histograms_are_coloured_by_their_own_flags():
    """Two plans' deviations, each histogram split by that plan's success flag (the flag
    whose name starts like the output's), over the same bins."""
    from optsing.plots import study_figure

    rows = [{"e": e, "status": "ok", "robust_success": True, "nominal_success": e < 0.5,
             "robust_deviation": 0.1 * e, "nominal_deviation": e}
            for e in (k / 39 for k in range(40))]
    figure = study_figure(["e"], ["robust_success", "nominal_success", "robust_deviation",
                                  "nominal_deviation"], [{**r, "e": 0.0} for r in rows], "zip")
    robust, nominal = figure.axes[:2]
    assert robust.get_legend().get_title().get_text() == "robust_success"
    assert nominal.get_legend().get_title().get_text() == "nominal_success"
    assert [t.get_text() for t in nominal.get_legend().get_texts()] == ["True", "False"]
    assert [sum(p.get_height() for p in c.patches) for c in nominal.containers] == [20, 20]
    widths = {round(p.get_width(), 12) for c in nominal.containers for p in c.patches}
    assert len(widths) == 1  # the same bins for both kinds
