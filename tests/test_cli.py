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


def _config(**changes):
    data = yaml.safe_load(CONFIG.read_text())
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


@pytest.mark.parametrize(
    "content, message",
    [
        (_config(samplez=3), r"samplez: unknown key"),
        (_config(samples="many"), r"samples: Input should be a valid integer"),
        (_config(**{"laws.0.duration": -1.0}), r"laws\.0\.polynomial\.duration: Input should be greater than 0"),
        (_config(path=_DELETE), r"path: missing field"),
        (_config(schema_version=2), r"schema_version: Input should be 1"),
        (_config(**{"mechanism.name": "six_bar"}), r"mechanism\.name: unknown mechanism 'six_bar'"),
        (_config(**{"mechanism.options": {"model": "springs"}}), r"mechanism\.options: 'springs' is not a valid FiveBarModel"),
        (_config(**{"mechanism.options": {"L9": 1.0}}), r"mechanism\.options: .*L9"),
        (_config(**{"path.goal": [0.0, 0.1, 0.2]}), r"path: Value error, start has 2 coordinates but goal has 3"),
        (_config(**{"path.start": [0.0, 0.6]}), r"pose \(0, 0\.6\) .* out of reach"),
        (_config(**{"path.start": [0.0, 0.3], "path.goal": [0.0, 0.55]}), r"Type-1 singularity"),
        ("laws: [unclosed", r"not valid YAML at line 1"),
        ("- just\n- a list\n", r"must be a YAML mapping, got list"),
    ],
    ids=[
        "unknown-key", "wrong-type", "bad-value", "missing-field", "schema-version",
        "unknown-mechanism", "bad-option-value", "unknown-option", "inconsistent-path",
        "pose-out-of-reach", "path-through-type1", "not-yaml", "not-a-mapping",
    ],
)
def test_bad_config_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, content, message):
    out = tmp_path / "out"
    code = main(["inverse-dynamics", str(_write(tmp_path, content)), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("optsing: error: ")
    assert re.search(message, err), err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config.yaml"]


def test_missing_config_file(tmp_path, capsys):
    code = main(["inverse-dynamics", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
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
