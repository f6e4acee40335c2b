"""Helpers shared by the tests (importable: tests/ is on pytest's pythonpath)."""

from __future__ import annotations

#: r_i away from 0.5, where the misprints of eqs. 12-13 would show (DESIGN.md §7).
OFF_CENTRE_R = {"r1": 0.4, "r2": 0.3, "r3": 0.65, "r4": 0.45}


def five_point_derivative(f, t, h):
    """Fourth-order central difference of ``f`` (a function of an array of times)."""
    return (f(t - 2 * h) - 8 * f(t - h) + 8 * f(t + h) - f(t + 2 * h)) / (12 * h)


#: The paper's eq. (38) as printed, ascending powers of t (s), over 2 s.
PAPER_EQ38 = (0.0, 0.0, 0.0, -0.25851, 3.84228, -5.72792, 3.58909, -1.07101, 0.12606)
#: The paper's line C0 -> Cf, m.
PAPER_LINE = ((0.1, 0.345), (-0.1, 0.145))
