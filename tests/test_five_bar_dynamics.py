"""The paper's 5R: both dynamic models, the λ-form against independent formulations."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from support import OFF_CENTRE_R, closure_jacobians_by_differences, five_point_derivative
from optsing import Type1SingularityError, UnreachablePoseError
from optsing_problems.five_bar import FiveBarParameters, five_bar, point_mass_split

T = np.linspace(0.0, 3.0, 61)


def _motion_samples(mech, motion, t=T):
    x, xd, xdd = motion(t)
    return x, xd, xdd, mech.joint_path(x)


# ----------------------------------------------------------------- the two models


@pytest.mark.parametrize("r", [{}, OFF_CENTRE_R], ids=["r=0.5", "r!=0.5"])
def test_rigid_and_point_mass_models_give_the_same_torque(r, smooth_motion):
    rigid, points = five_bar("rigid_bodies", **r), five_bar("point_masses", **r)
    x, xd, xdd, q = _motion_samples(rigid, smooth_motion)
    tau_rigid = rigid.torque(x, xd, xdd, q)
    tau_points = points.torque(x, xd, xdd, q)
    # Round-off: the two Lagrangians are different expressions of the same energy.
    np.testing.assert_allclose(tau_points, tau_rigid, rtol=0, atol=1e-11 * np.abs(tau_rigid).max())
    # ... but not the same off the constraint manifold, so their λ differ (DESIGN.md §1).
    lam_rigid = rigid.multipliers(x, xd, xdd, q)
    lam_points = points.multipliers(x, xd, xdd, q)
    assert np.abs(lam_rigid - lam_points).max() > 1e-3 * np.abs(lam_rigid).max()


@pytest.mark.parametrize("r", [0.5, 0.3, 0.8])
def test_point_mass_split_preserves_mass_centre_and_inertia(r):
    mass, inertia, length = 1.41, 0.01, 0.25
    m = point_mass_split(mass, inertia, length, r)
    positions = np.array([0.0, r * length, length])  # joint, centre of mass, other joint
    assert m.sum() == pytest.approx(mass, rel=1e-14)
    assert m @ positions / mass == pytest.approx(r * length, rel=1e-14)
    assert m @ (positions - r * length) ** 2 == pytest.approx(inertia, rel=1e-13)


# ----------------------------------------------------------------- independent formulations


def _forward_kinematics(p, q, elbow_sign):
    """C from the joints: the intersection of the circles about B and D (symbolic)."""
    B = ca.vertcat(-p.a + p.L1 * ca.cos(q[0]), p.L1 * ca.sin(q[0]))
    D = ca.vertcat(p.a + p.L4 * ca.cos(q[1]), p.L4 * ca.sin(q[1]))
    u = D - B
    d = ca.norm_2(u)
    e = u / d
    along = (p.L2**2 - p.L3**2 + d**2) / (2 * d)
    across = ca.sqrt(p.L2**2 - along**2)
    return B + along * e + elbow_sign * across * ca.vertcat(-e[1], e[0])


@pytest.mark.parametrize("model", ["rigid_bodies", "point_masses"])
@pytest.mark.parametrize("r", [{}, OFF_CENTRE_R], ids=["r=0.5", "r!=0.5"])
def test_lambda_form_matches_reduced_lagrangian_in_q(model, r):
    """τ from Aᵀλ = W_p, τ = W_b + Bᵀλ against τ = d/dt ∂L_r/∂q̇ − ∂L_r/∂q with x = FK(q)."""
    mech = five_bar(model, **r)
    p = FiveBarParameters(**r)
    q, qd, qdd = ca.SX.sym("q", 2), ca.SX.sym("qd", 2), ca.SX.sym("qdd", 2)
    # A pose well inside a Type-2-free region (σ_min/σ_max of A is 0.93 there);
    # the assembly branch of the forward kinematics is the one the IK pose lies on.
    x_ref = np.array([0.0, 0.42])
    q_ref = mech.inverse_kinematics(x_ref)
    upper = ca.Function("fk", [q], [_forward_kinematics(p, q, 1.0)])
    sign = 1.0 if np.allclose(np.asarray(upper(q_ref)).ravel(), x_ref, atol=1e-9) else -1.0
    x = _forward_kinematics(p, q, sign)
    xd = ca.jtimes(x, q, qd)
    xdd = ca.jtimes(xd, q, qd) + ca.jtimes(xd, qd, qdd)
    L = mech.functions.lagrangian(x, xd, q, qd)
    dL_dqd = ca.gradient(L, qd)
    tau_reduced = ca.jtimes(dL_dqd, q, qd) + ca.jtimes(dL_dqd, qd, qdd) - ca.gradient(L, q)
    reduced = ca.Function("reduced", [q, qd, qdd], [tau_reduced, x, xd, xdd])

    # An arbitrary smooth joint motion around q_ref.
    t = np.linspace(0.0, 2.0, 41)[:, None]
    amp, freq = np.array([0.05, -0.04]), np.array([1.7, 2.3])
    qs = q_ref + amp * np.sin(freq * t)
    qds = amp * freq * np.cos(freq * t)
    qdds = -amp * freq**2 * np.sin(freq * t)
    tau_r, xs, xds, xdds = (np.asarray(v).T for v in reduced(qs.T, qds.T, qdds.T))
    assert np.all(np.isfinite(tau_r))
    tau = mech.torque(xs, xds, xdds, qs)
    np.testing.assert_allclose(tau, tau_r, rtol=0, atol=1e-10 * np.abs(tau_r).max())


@pytest.mark.parametrize("gravity", [0.0, 9.81], ids=["horizontal", "vertical"])
@pytest.mark.parametrize("model", ["rigid_bodies", "point_masses"])
def test_power_balance_along_a_smooth_motion(model, gravity, smooth_motion):
    """Σ τ_i q̇_i = dE/dt, dE/dt by a 4th-order central difference (h = 1e-3 s)."""
    mech = five_bar(model, gravity=gravity, **OFF_CENTRE_R)
    h = 1e-3

    def energy(t):
        x, xd, _ = smooth_motion(t)
        q = mech.joint_path(x)
        return mech.energy(x, xd, q, mech.joint_velocity(x, xd, q))

    x, xd, xdd, q = _motion_samples(mech, smooth_motion)
    power = np.sum(mech.torque(x, xd, xdd, q) * mech.joint_velocity(x, xd, q), axis=1)
    dE_dt = five_point_derivative(energy, T, h)
    # The difference's truncation error is ~h⁴·E⁽⁵⁾: below 1e-8 of the peak power here.
    np.testing.assert_allclose(power, dE_dt, rtol=0, atol=1e-8 * np.abs(power).max())


# ----------------------------------------------------------------- kinematics


def test_joint_rates_match_finite_differences_of_inverse_kinematics(five_bar_rigid, smooth_motion):
    mech, h = five_bar_rigid, 1e-4
    x, xd, xdd, q = _motion_samples(mech, smooth_motion)

    def joints(t):
        return mech.joint_path(smooth_motion(t)[0])

    def joint_rates(t):
        xs, xds, _ = smooth_motion(t)
        return mech.joint_velocity(xs, xds, mech.joint_path(xs))

    qd = mech.joint_velocity(x, xd, q)
    qdd = mech.joint_acceleration(x, xd, xdd, q)
    np.testing.assert_allclose(qd, five_point_derivative(joints, T, h), atol=1e-9)
    np.testing.assert_allclose(qdd, five_point_derivative(joint_rates, T, h), atol=1e-8)


def test_A_and_B_match_finite_differences_of_the_closure(five_bar_rigid):
    mech = five_bar_rigid
    rng = np.random.default_rng(7)
    for _ in range(5):
        x, q = rng.uniform(-0.3, 0.3, 2), rng.uniform(0.0, 3.0, 2)
        A_fd, B_fd = closure_jacobians_by_differences(mech, x, q)
        np.testing.assert_allclose(mech.A(x, q), A_fd, atol=1e-9)
        np.testing.assert_allclose(mech.B(x, q), B_fd, atol=1e-9)
        assert mech.det_A(x, q) == pytest.approx(np.linalg.det(A_fd), abs=1e-9)


def test_A_and_B_match_the_paper_eqs_24_25(five_bar_rigid):
    """Eqs. (24)-(25): A = 2 [C − B; C − D], B = −diag(L1(a11 sin q1 − a12 cos q1), ...)."""
    p, x = FiveBarParameters(), np.array([0.03, 0.31])
    q = five_bar_rigid.inverse_kinematics(x)
    a11, a12 = 2 * (x[0] - p.L1 * np.cos(q[0]) + p.a), 2 * (x[1] - p.L1 * np.sin(q[0]))
    a21, a22 = 2 * (x[0] - p.L4 * np.cos(q[1]) - p.a), 2 * (x[1] - p.L4 * np.sin(q[1]))
    np.testing.assert_allclose(five_bar_rigid.A(x, q), [[a11, a12], [a21, a22]], rtol=1e-14)
    B_paper = -np.diag([p.L1 * (a11 * np.sin(q[0]) - a12 * np.cos(q[0])),
                        p.L4 * (a21 * np.sin(q[1]) - a22 * np.cos(q[1]))])
    np.testing.assert_allclose(five_bar_rigid.B(x, q), B_paper, rtol=1e-14, atol=1e-16)


def test_closed_form_and_newton_inverse_kinematics_agree(five_bar_rigid):
    newton = five_bar(newton_ik=True)
    xs = np.linspace([0.1, 0.345], [-0.1, 0.145], 41)  # the paper's line, through the locus
    np.testing.assert_allclose(newton.joint_path(xs), five_bar_rigid.joint_path(xs), atol=1e-11)


def test_paper_line_meets_the_type2_locus_in_the_crossing_mode(five_bar_rigid):
    xs = np.linspace([0.1, 0.345], [-0.1, 0.145], 201)
    det_A = five_bar_rigid.det_A(xs, five_bar_rigid.joint_path(xs))
    assert np.count_nonzero(np.diff(np.sign(det_A))) == 1


def test_type2_pose_has_legs_bc_and_cd_aligned(five_bar_rigid):
    """At (0, √0.06) B, C, D are aligned: B = (−0.25, √0.06), D = (0.25, √0.06)."""
    x = np.array([0.0, np.sqrt(0.06)])
    q = five_bar_rigid.inverse_kinematics(x)
    B = np.array([-0.2 + 0.25 * np.cos(q[0]), 0.25 * np.sin(q[0])])
    D = np.array([0.2 + 0.25 * np.cos(q[1]), 0.25 * np.sin(q[1])])
    np.testing.assert_allclose(B, [-0.25, np.sqrt(0.06)], atol=1e-12)
    np.testing.assert_allclose(D, [0.25, np.sqrt(0.06)], atol=1e-12)
    assert five_bar_rigid.det_A(x, q) == pytest.approx(0.0, abs=1e-14)


# ----------------------------------------------------------------- errors


def test_pose_out_of_reach(five_bar_rigid):
    with pytest.raises(UnreachablePoseError, match=r"pose \(0, 0.6\).*out of reach"):
        five_bar_rigid.inverse_kinematics([0.0, 0.6])


def test_pose_on_the_type1_locus():
    """C at full stretch of leg A–B–C: (B − A) ∥ (C − B), det B = 0."""
    mech = five_bar()
    angle = np.radians(50.0)
    x = np.array([-0.2, 0.0]) + 0.5 * np.array([np.cos(angle), np.sin(angle)])
    with pytest.raises(Type1SingularityError, match="Type-1 singularity"):
        mech.inverse_kinematics(x)


def test_path_through_the_type1_locus(five_bar_rigid):
    xs = np.linspace([0.0, 0.3], [0.0, 0.55], 30)
    with pytest.raises(Type1SingularityError, match="leaves the reachable set"):
        five_bar_rigid.joint_path(xs)
