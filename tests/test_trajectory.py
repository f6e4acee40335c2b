"""Trajectories: piecewise laws against numpy's polynomials, the chain rule against differences."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from support import five_point_derivative
from optsing import InputError, LinePath, PathTrajectory, PiecewisePolynomialLaw, PolynomialLaw


def test_piecewise_law_matches_numpy_polynomials():
    rng = np.random.default_rng(5)
    breaks = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 0.5, 6))])
    coefficients = rng.normal(size=(6, 4))
    law = PiecewisePolynomialLaw(breaks, coefficients)
    t = np.linspace(0.0, breaks[-1], 301)
    piece = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, 5)
    for order in range(4):
        expected = [Polynomial(coefficients[j]).deriv(order)(v - breaks[j]) for v, j in zip(t, piece)]
        np.testing.assert_allclose(law(t, order)[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_path_trajectory_chain_rule_against_differences():
    law = PolynomialLaw((0.0, 0.2, 0.5, -0.1), 2.0)
    traj = PathTrajectory(LinePath((0.1, 0.3), (-0.2, 0.5)), law)
    t = np.linspace(0.2, 1.8, 9)
    for order in range(1, 4):
        numeric = five_point_derivative(lambda v: traj(v, order - 1), t, 1e-3)
        np.testing.assert_allclose(traj(t, order), numeric, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("breaks, coefficients", [
    ([0.0, 1.0, 1.0], [[0, 1], [1, 1]]),     # not increasing
    ([0.5, 1.0], [[0, 1]]),                  # not from 0
    ([0.0, 1.0], [[0, 1], [1, 1]]),          # too many rows
    ([0.0, 1.0], [[0, np.nan]]),             # not finite
])
def test_bad_piecewise_laws(breaks, coefficients):
    with pytest.raises(InputError):
        PiecewisePolynomialLaw(breaks, coefficients)
