"""Certification of the paper's 5R laws (DESIGN.md §4) and of its verdict logic."""

from __future__ import annotations

import numpy as np
import pytest

from support import PAPER_EQ38, PAPER_LINE
from optsing import LinePath, PathTrajectory, PolynomialLaw, rest_to_rest_quintic
from optsing.laws import paper_method_law
from optsing.singularity import null_direction
from optsing.verify import Verdict, certify

LINE = LinePath(*PAPER_LINE)


@pytest.fixture(scope="module")
def laws(five_bar_rigid):
    method = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    return {
        "eq38": PathTrajectory(LINE, PolynomialLaw(PAPER_EQ38, 2.0, "eq38")),
        "eq39": PathTrajectory(LINE, rest_to_rest_quintic(2.0, "eq39")),
        "method": PathTrajectory(LINE, method),
    }


@pytest.fixture(scope="module")
def certificates(five_bar_rigid, laws):
    return {name: certify(five_bar_rigid, traj) for name, traj in laws.items()}


def test_quintic_eq39_is_not_passable(certificates):
    cert = certificates["eq39"]
    assert cert.verdict is Verdict.NOT_PASSABLE
    (crossing,) = cert.crossings
    assert not crossing.bounded and crossing.torque_before is None
    # k = (7.48890e-3, 7.48941e-3) N·m·s: confirmed by an independent review in
    # 40-digit arithmetic (δ·τ at δ → 1e-9); the fit is good to ~1e-6 relative.
    np.testing.assert_allclose(crossing.singular_coefficient, [7.48890e-3, 7.48941e-3], rtol=2e-5)
    ((lo, hi),) = cert.crossing_window
    assert lo == pytest.approx(crossing.t - 0.02) and hi == pytest.approx(crossing.t + 0.02)


def test_singular_coefficient_matches_the_first_order_expansion(five_bar_rigid, laws, certificates):
    """Independent k: near t_c, τ ≈ Bᵀ u (t_sᵀW_p) / (uᵀ (dA/dt) t_s (t − t_c)),

    with u, t_s the left and right null vectors of A at the crossing and dA/dt from a
    central difference of A along the trajectory."""
    traj, crossing = laws["eq39"], certificates["eq39"].crossings[0]
    x, q = crossing.x, crossing.q
    U, _, Vt = np.linalg.svd(five_bar_rigid.A(x, q))
    u, t_s = U[:, -1], Vt[-1]
    h = 1e-6

    def A_at(t):
        xt = traj(t)
        return five_bar_rigid.A(xt, five_bar_rigid.inverse_kinematics(xt))

    dA = (A_at(crossing.t + h) - A_at(crossing.t - h)) / (2 * h)
    residual = crossing.residual * np.dot(t_s, crossing.t_s)  # same t_s up to sign
    k = np.abs(five_bar_rigid.B(x, q).T @ u * residual / (u @ dA @ t_s))
    np.testing.assert_allclose(crossing.singular_coefficient, k, rtol=1e-4)


def test_printed_eq38_is_strictly_not_passable_with_a_small_k(certificates):
    """(38) misses the condition by 0.7 %: k = 5.715e-5 N·m·s, 131× smaller than
    (39)'s but 83× the threshold 1e-6 · τ_ref · duration (τ_ref = 0.3430 N·m)."""
    cert, quintic = certificates["eq38"], certificates["eq39"]
    assert cert.verdict is Verdict.NOT_PASSABLE
    k = cert.crossings[0].singular_coefficient.max()
    assert k == pytest.approx(5.715e-5, rel=1e-3)
    threshold = cert.settings.bounded_tolerance * cert.torque_reference * cert.duration
    assert k / threshold == pytest.approx(83.3, rel=2e-3)
    assert quintic.crossings[0].singular_coefficient.max() / k == pytest.approx(131.0, rel=2e-3)


def test_paper_method_is_passable_with_equal_one_sided_limits(five_bar_rigid, certificates):
    cert = certificates["method"]
    assert cert.verdict is Verdict.PASSABLE
    (crossing,) = cert.crossings
    assert crossing.bounded and abs(crossing.residual) < 1e-12
    assert crossing.singular_coefficient.max() < 1e-3 * cert.torque_reference * 1e-6 * cert.duration
    np.testing.assert_allclose(crossing.torque_before, crossing.torque_after, atol=1e-8)
    # An independent estimate of the limit: the mean of τ(t_c − δ) and τ(t_c + δ), in
    # which the 1/δ and δ terms cancel (error O(δ²) + round-off / δ), δ = 1e-7 s.
    traj = PathTrajectory(LINE, paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law)
    tau = five_bar_rigid.inverse_dynamics_along(traj, crossing.t + np.array([-1e-7, 1e-7])).tau
    np.testing.assert_allclose(crossing.torque_after, tau.mean(axis=0), atol=1e-8)
    assert np.all(cert.peak_torque >= np.abs(crossing.torque_after))


def test_crossing_reports_the_condition_for_the_reported_twist(certificates, laws):
    crossing, law = certificates["eq39"].crossings[0], laws["eq39"].law
    sd, sdd = law(crossing.t, 1)[0], law(crossing.t, 2)[0]
    assert crossing.condition.residual(sd, sdd) == pytest.approx(crossing.residual, rel=1e-10)
    assert crossing.t_s[np.argmax(np.abs(crossing.t_s))] > 0


def test_both_models_give_the_same_certificate(laws):
    from optsing_problems.five_bar import five_bar

    rigid = certify(five_bar("rigid_bodies"), laws["eq39"])
    points = certify(five_bar("point_masses"), laws["eq39"])
    assert rigid.verdict is points.verdict
    np.testing.assert_allclose(
        rigid.crossings[0].singular_coefficient, points.crossings[0].singular_coefficient, rtol=1e-9
    )
    np.testing.assert_allclose(rigid.peak_torque, points.peak_torque, rtol=1e-9)


@pytest.mark.parametrize("limit, verdict", [(0.2, Verdict.LIMITS_EXCEEDED), (0.5, Verdict.PASSABLE)])
def test_limits_decide_after_boundedness(five_bar_rigid, laws, limit, verdict):
    cert = certify(five_bar_rigid, laws["method"], torque_limit=limit)
    assert cert.verdict is verdict
    np.testing.assert_allclose(cert.margin, limit - cert.peak_torque)


def test_unbounded_before_limits(five_bar_rigid, laws):
    cert = certify(five_bar_rigid, laws["eq39"], torque_limit=0.01)
    assert cert.verdict is Verdict.NOT_PASSABLE


def test_no_crossing(five_bar_rigid):
    inside = PathTrajectory(LinePath((0.1, 0.345), (0.05, 0.40)), rest_to_rest_quintic(1.0))
    cert = certify(five_bar_rigid, inside)
    assert cert.verdict is Verdict.NO_CROSSING and cert.crossings == []
    assert cert.to_dict()["crossing_window"] is None


def test_a_tangency_is_not_passable(five_bar_rigid):
    """y = √0.06 touches the locus: det A ~ δ², τ ~ 1/δ² unless planned for it."""
    y = np.sqrt(0.06)
    touching = PathTrajectory(LinePath((-0.1, y), (0.1, y)), rest_to_rest_quintic(1.0))
    cert = certify(five_bar_rigid, touching)
    (crossing,) = cert.crossings
    assert crossing.kind == "tangent" and not crossing.bounded
    assert cert.verdict is Verdict.NOT_PASSABLE


def test_a_zero_rate_crossing_is_judged_without_infinities(five_bar_rigid):
    """ṡ = 0 at the crossing: det A ~ δ³, the torque cannot be fitted right at it."""
    law = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 0.0).law
    cert = certify(five_bar_rigid, PathTrajectory(LINE, law))
    assert cert.verdict is Verdict.NOT_PASSABLE
    assert np.all(np.isfinite(cert.peak_torque))


def test_a_motion_starting_on_the_locus(five_bar_rigid):
    s_star = 0.5002551560732234
    start = LINE(s_star)
    cert = certify(five_bar_rigid, PathTrajectory(LinePath(tuple(start), PAPER_LINE[1]),
                                                  rest_to_rest_quintic(1.0)))
    assert len(cert.crossings) == 1 and cert.crossings[0].t < 1e-4
    assert np.all(np.isfinite(cert.peak_torque))


def test_the_peak_is_found_between_coarse_grid_points(five_bar_rigid, laws):
    """A grid of 101 samples misses the top of the torque; the refined peak does not."""
    from optsing.verify import CertificationSettings

    coarse = certify(five_bar_rigid, laws["method"], settings=CertificationSettings(samples=101))
    fine = certify(five_bar_rigid, laws["method"], settings=CertificationSettings(samples=20001))
    grid_peak = np.abs(coarse.motion.tau).max(axis=0)
    np.testing.assert_allclose(coarse.peak_torque, fine.peak_torque, rtol=1e-9)
    assert np.all(coarse.peak_torque >= grid_peak)


def test_a_law_that_ends_short_of_the_goal_says_so(five_bar_rigid):
    """s(t) = 0.6 t² − 0.2 t³ stops at rest at s = 0.8 after 2 s: a finding, not silence."""
    from optsing import PolynomialLaw, api

    law = PathTrajectory(LINE, PolynomialLaw((0.0, 0.0, 0.6, -0.2), 2.0, "short"), "short")
    report = api.analyze(five_bar_rigid, [law], settings={"samples": 401})
    (entry,) = report.summary["trajectories"]
    assert entry["notes"] == ["ends at s = 0.8, short of the path's goal (s = 1)"]
    assert entry["verdict"] == "not_passable"  # it crosses s* = 0.5003 at no particular rate
