"""Singularity analysis of the paper's 5R: the locus, t_s, the condition and eq. (28)."""

from __future__ import annotations

import numpy as np
import pytest

from support import PAPER_LINE
from optsing import LinePath
from optsing.singularity import (
    CrossingKind,
    condition_residual,
    find_crossings,
    null_direction,
    path_condition,
    path_sample,
    point_condition,
    path_wrench_coefficients,
    workspace_map,
)
from optsing_problems.five_bar import FiveBarParameters, five_bar, point_mass_split

LINE = LinePath(*PAPER_LINE)
SYMMETRIC = np.array([0.0, np.sqrt(0.06)])


@pytest.fixture(scope="module", params=["rigid_bodies", "point_masses"])
def robot(request):
    return five_bar(request.param)


def test_crossing_on_the_paper_line(robot):
    """DESIGN.md §7: the line meets the locus at (−5.1e-5, 0.244949), s = 0.500255."""
    (crossing,) = find_crossings(robot, LINE, np.linspace(0.0, 1.0, 101))
    assert crossing.kind == CrossingKind.TRANSVERSAL and crossing.corank == 1
    assert crossing.u == pytest.approx(0.500255, abs=1e-6)
    np.testing.assert_allclose(LINE(crossing.u), [-5.1e-5, 0.244949], atol=1e-6)
    # On the locus to round-off: det A at the root is 1e-16 of its size along the line.
    x = LINE(crossing.u)
    assert abs(robot.det_A(x, robot.inverse_kinematics(x))) < 1e-14


def test_twist_at_the_symmetric_point_is_the_paper_eq26(robot):
    """Eq. (26): t_s = (−sin ψ1, cos ψ1) with ψ1 = 0 (BC horizontal): t_s = (0, 1)."""
    t_s, sigma = null_direction(robot, SYMMETRIC, robot.inverse_kinematics(SYMMETRIC))
    np.testing.assert_allclose(t_s, [0.0, 1.0], atol=1e-14)
    assert sigma[-1] < 1e-14 * sigma[0]


def _paper_eq28_masses(p: FiveBarParameters):
    """m_C1 and m_C2 of eqs. (19), (22) from the three-point split (eq. 12)."""
    m2 = point_mass_split(p.m2, p.I2, p.L2, p.r2)
    m3 = point_mass_split(p.m3, p.I3, p.L3, p.r3)
    m_S2, m_S3, m_C = m2[1], m3[1], m2[2] + m3[2]
    return m_S2 * p.r2 * (1 - p.r2), m_S2 * p.r2**2 + m_C + m_S3 * p.r3**2


def test_condition_at_the_symmetric_point_is_the_paper_eq28(robot):
    """Eq. (28): m_C1 L1 (248 ẋ² − 48 ẏ²) − 3√6 m_C2 ÿ = 0, recovered exactly.

    ``point_condition`` reads the residual t_sᵀW_p as a quadratic form in the velocities
    plus a linear form in the accelerations; its coefficients must be proportional to
    eq. (28)'s, with no ẍ and no ẋẏ term.
    """
    terms = point_condition(robot, SYMMETRIC).terms(robot.platform_coordinates)
    m_C1, m_C2 = _paper_eq28_masses(FiveBarParameters())
    L1 = FiveBarParameters().L1
    paper = {"xd2": m_C1 * L1 * 248, "yd2": -m_C1 * L1 * 48, "ydd": -3 * np.sqrt(6) * m_C2}
    assert terms["1"] == 0.0  # no gravity in the horizontal plane
    assert abs(terms["xdd"]) < 1e-15 and abs(terms["xd*yd"]) < 1e-15
    assert terms["xd^2"] / terms["ydd"] == pytest.approx(paper["xd2"] / paper["ydd"], rel=1e-13)
    assert terms["yd^2"] / terms["ydd"] == pytest.approx(paper["yd2"] / paper["ydd"], rel=1e-13)


def test_path_coefficients_reproduce_the_residual_exactly(robot):
    """W_p is affine in s̈ and ṡ² along a path: α s̈ + β ṡ² + γ = t_sᵀ W_p for any (ṡ, s̈)."""
    (crossing,) = find_crossings(robot, LINE, np.linspace(0.0, 1.0, 101))
    condition = path_condition(robot, LINE, crossing.u)
    sample = path_sample(robot, LINE, crossing.u)
    rng = np.random.default_rng(11)
    for sd, sdd in rng.normal(size=(4, 2)):
        xd, xdd = sample.dx * sd, sample.ddx * sd**2 + sample.dx * sdd
        direct = condition_residual(robot, sample.x, xd, xdd, sample.q, condition.t_s)
        assert condition.residual(sd, sdd) == pytest.approx(direct, rel=1e-12, abs=1e-15)


def test_acceleration_ratio_on_the_line_against_the_paper_eq37(robot):
    """s̈/ṡ² demanded at the crossing: −β/α = −0.25564 (derived at the exact crossing).

    The paper's eq. (37), with the velocity (not the acceleration) squared (DESIGN.md
    §7), evaluates eq. (28) at the symmetric point, 3.6e-5 m off the line: on the line
    ẋ = ẏ = −0.2 ṡ, so s̈/ṡ² = m_C1 L1 (248 − 48)·0.04 / (3 (−0.2) √6 m_C2). The two
    agree to the offset (2e-4 relative here).
    """
    (crossing,) = find_crossings(robot, LINE, np.linspace(0.0, 1.0, 101))
    condition = path_condition(robot, LINE, crossing.u)
    ratio = condition.acceleration_for(1.0)
    assert ratio == pytest.approx(-0.255638172, rel=1e-8)
    m_C1, m_C2 = _paper_eq28_masses(FiveBarParameters())
    paper = m_C1 * 0.25 * (248 - 48) * 0.04 / (3 * (-0.2) * np.sqrt(6) * m_C2)
    assert ratio == pytest.approx(paper, rel=1e-3)
    assert ratio != pytest.approx(paper, rel=1e-6)  # the offset is real: not the same point


def test_path_wrench_coefficients_match_a_finite_difference_in_s(five_bar_rigid):
    """a_p s̈ + b_p ṡ² + c_p against W_p of the motion s(t) = s0 + t + t²/2 at t = 0."""
    sample = path_sample(five_bar_rigid, LINE, 0.3)
    a, b, c = path_wrench_coefficients(five_bar_rigid, sample)
    sd, sdd = 0.7, -1.3
    xd, xdd = sample.dx * sd, sample.dx * sdd
    qd = five_bar_rigid.joint_velocity(sample.x, xd, sample.q)
    qdd = five_bar_rigid.joint_acceleration(sample.x, xd, xdd, sample.q)
    W = five_bar_rigid.platform_wrench(sample.x, xd, xdd, sample.q, qd, qdd)
    np.testing.assert_allclose(a * sdd + b * sd**2 + c, W, rtol=1e-12)


def test_both_models_agree_on_the_condition_at_the_locus():
    """DESIGN.md §1: same t_sᵀW_p on the locus from two Lagrangians (λ differs)."""
    rigid, points = five_bar("rigid_bodies", r2=0.3, r3=0.7), five_bar("point_masses", r2=0.3, r3=0.7)
    s = find_crossings(rigid, LINE, np.linspace(0, 1, 101))[0].u
    a, b = path_condition(rigid, LINE, s), path_condition(points, LINE, s)
    np.testing.assert_allclose([a.alpha, a.beta, a.gamma], [b.alpha, b.beta, b.gamma], atol=1e-14)


def test_tangency_is_detected_without_a_sign_change(five_bar_rigid):
    """y = √0.06 touches the locus at its top (0, √0.06): a tangency, no sign change."""
    touching = LinePath((-0.1, SYMMETRIC[1]), (0.1, SYMMETRIC[1]))
    (crossing,) = find_crossings(five_bar_rigid, touching, np.linspace(0.0, 1.0, 200))
    assert crossing.kind == CrossingKind.TANGENT
    assert crossing.u == pytest.approx(0.5, abs=1e-6)
    above = LinePath((-0.1, SYMMETRIC[1] + 1e-3), (0.1, SYMMETRIC[1] + 1e-3))
    assert find_crossings(five_bar_rigid, above, np.linspace(0.0, 1.0, 200)) == []


def test_workspace_map_loci(five_bar_rigid):
    """Reachable set = both legs' discs (|C − A| ≤ L1 + L2, |C − E| ≤ L3 + L4), and
    the Type-2 zero contour passes through the symmetric point."""
    ws = workspace_map(five_bar_rigid, [(-0.5, 0.5), (-0.3, 0.55)], resolution=121)
    U, V = np.meshgrid(ws.u, ws.v)
    dA = np.hypot(U + 0.2, V)
    dE = np.hypot(U - 0.2, V)
    inside = (dA < 0.5 - 1e-3) & (dE < 0.5 - 1e-3) & (dA > 1e-3) & (dE > 1e-3)
    outside = (dA > 0.5 + 1e-3) | (dE > 0.5 + 1e-3)
    assert np.all(ws.reachable[inside]) and not np.any(ws.reachable[outside])
    column = np.argmin(np.abs(ws.u))  # x = 0
    signs = np.sign(ws.det_A[:, column])
    flips = np.nonzero(signs[:-1] * signs[1:] < 0)[0]
    crossing_y = [ws.v[k] for k in flips]
    assert min(abs(y - SYMMETRIC[1]) for y in crossing_y) < ws.v[1] - ws.v[0]
