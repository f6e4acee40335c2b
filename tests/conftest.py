"""Shared fixtures: the mechanisms every test uses, built once per session."""

from __future__ import annotations

import numpy as np
import pytest

from optsing_problems.five_bar import five_bar

@pytest.fixture(scope="session")
def five_bar_rigid():
    return five_bar("rigid_bodies")


@pytest.fixture(scope="session")
def five_bar_points():
    return five_bar("point_masses")


@pytest.fixture(scope="session")
def smooth_motion():
    """An arbitrary smooth motion of C inside the crossing mode, away from both loci.

    Returns ``motion(t) -> (x, xd, xdd)``, each of shape (N, 2): a Lissajous curve
    around (0.02, 0.32) with analytic derivatives.
    """
    centre = np.array([0.02, 0.32])
    amp = np.array([0.05, 0.03])
    freq = np.array([1.3, 2.1])
    phase = np.array([0.2, 0.7])

    def motion(t):
        t = np.asarray(t, dtype=float)[:, None]
        arg = freq * t + phase
        x = centre + amp * np.sin(arg)
        xd = amp * freq * np.cos(arg)
        xdd = -amp * freq**2 * np.sin(arg)
        return x, xd, xdd

    return motion

