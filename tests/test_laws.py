"""Reference laws: polynomials from boundary conditions and the paper's method."""

from __future__ import annotations

import numpy as np
import pytest

from support import PAPER_EQ38, PAPER_LINE
from optsing import InputError, LinePath, PolynomialLaw, rest_to_rest_quintic
from optsing.laws import DerivativeCondition, paper_method_law, polynomial_through

LINE = LinePath(*PAPER_LINE)


@pytest.fixture(scope="module")
def paper_method(five_bar_rigid):
    return paper_method_law(five_bar_rigid, LINE, duration=2.0, crossing_time=1.0, crossing_rate=1.0)


def test_quintic_from_its_boundary_conditions_is_eq39():
    conditions = [DerivativeCondition(t, k, v) for t, v in ((0.0, 0.0), (2.0, 1.0))
                  for k, v in ((0, v), (1, 0.0), (2, 0.0))]
    law = polynomial_through(conditions, 2.0)
    np.testing.assert_allclose(law.coefficients, [0, 0, 0, 1.25, -0.9375, 0.1875], atol=1e-12)
    np.testing.assert_allclose(law.coefficients, rest_to_rest_quintic(2.0).coefficients, atol=1e-12)


def test_underdetermined_conditions_are_an_error():
    twice = [DerivativeCondition(0.0, 0, 0.0), DerivativeCondition(0.0, 0, 0.0)]
    with pytest.raises(InputError, match="unique polynomial"):
        polynomial_through(twice, 1.0)


def test_paper_method_meets_its_nine_conditions(paper_method):
    law, cond = paper_method.law, paper_method.condition
    assert len(law.coefficients) == 9  # degree 8, like eq. (38)
    for t, k, expected in [(0, 0, 0), (2, 0, 1), (0, 1, 0), (2, 1, 0), (0, 2, 0), (2, 2, 0),
                           (1, 0, cond.s), (1, 1, 1.0)]:
        assert law(float(t), k)[0] == pytest.approx(expected, abs=1e-12)
    sdd = law(1.0, 2)[0]
    assert cond.residual(1.0, sdd) == pytest.approx(0.0, abs=1e-13)  # |α| = 0.2


def test_paper_method_is_close_to_the_printed_eq38(paper_method):
    """(38) was built at the rounded crossing s = 0.5 (not 0.500255): the two laws
    differ by at most 1.2e-3 in s over the motion, and (38) ends at 0.9988, not 1."""
    printed = PolynomialLaw(PAPER_EQ38, 2.0)
    t = np.linspace(0.0, 2.0, 2001)
    gap = np.abs(paper_method.law(t) - printed(t)).max()
    assert 1e-4 < gap < 1.5e-3
    assert printed(2.0)[0] == pytest.approx(0.9988, abs=1e-4)


def test_paper_method_needs_one_crossing(five_bar_rigid):
    no_crossing = LinePath((0.1, 0.345), (0.05, 0.40))
    with pytest.raises(InputError, match="has 0"):
        paper_method_law(five_bar_rigid, no_crossing, 2.0, 1.0, 1.0)
    with pytest.raises(InputError, match="crossing_time"):
        paper_method_law(five_bar_rigid, LINE, 2.0, 2.5, 1.0)
