"""The tutorial runs and its plans are what it says they are (STYLE: examples run in CI)."""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np

from optsing.verify import Verdict

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "declare_your_own.py"


def test_tutorial_declares_analyses_and_plans_a_biglide(capsys):
    namespace = runpy.run_path(str(EXAMPLE))
    quintic, paper, fastest = namespace["main"]()
    assert quintic.verdict is Verdict.NOT_PASSABLE
    assert paper.verdict is Verdict.PASSABLE and fastest.verdict is Verdict.PASSABLE
    assert fastest.duration < paper.duration
    assert np.all(fastest.peak_torque <= paper.peak_torque.max() * (1 + 1e-3))
    assert "minimum time" in capsys.readouterr().out
    assert len(EXAMPLE.read_text().splitlines()) < 80  # "about 50 lines" of declaration and use
