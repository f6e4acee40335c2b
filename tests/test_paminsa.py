"""PAMINSA (the paper's Section 3.2, appendices A–D): the model, its loci, its condition."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from support import closure_jacobians_by_differences, power_and_energy_rate, sine_motion
from optsing import (LinePath, PathTrajectory, condition_residual,
                     find_crossings, null_direction, paper_method_law, path_condition,
                     point_condition, rest_to_rest_quintic, rest_to_rest_through,
                     workspace_map)
from optsing.simulate import Controller, simulate
from optsing_problems.paminsa import (GAMMA, PaminsaParameters, _legs, leg_lines, paminsa,
                                      singular_circle_radius)

PARAMS = PaminsaParameters()
HOME = np.array([0.04, -0.03, -0.45, 0.12])
P_S = np.array([0.25, 0.0, -0.45, 0.0])
#: Case (b): every position is singular at this orientation.
PHI_B = float(np.arccos(PARAMS.R_pl / PARAMS.R_b))


@pytest.fixture(scope="module")
def robot():
    return paminsa()


#: A smooth motion of all four coordinates around HOME, inside one Type-2-free region.
MOTION = sine_motion(HOME, np.array([0.04, 0.03, 0.05, 0.15]), np.array([1.3, 1.9, 2.3, 1.1]),
                     0.4)


def test_power_balance_with_gravity_along_a_4dof_motion(robot):
    """Σ τ_i q̇_i = dE/dt, E the bodies' kinetic plus potential energy."""
    power, energy_rate = power_and_energy_rate(robot, MOTION, np.linspace(0.0, 2.5, 26))
    np.testing.assert_allclose(power, energy_rate, rtol=0, atol=1e-8 * np.abs(power).max())
    assert np.abs(power).max() > 1.0  # the test moves the robot against gravity


def test_the_wrench_by_forward_products_is_the_descriptor_form(robot):
    """W = d/dt ∂L/∂ż − ∂L/∂z is formed without M; M z̈ + h (M by m + n columns) is a
    second derivation of it."""
    rng = np.random.default_rng(3)
    x = np.tile(HOME, (5, 1)) + rng.normal(scale=[0.02, 0.02, 0.02, 0.05], size=(5, 4))
    q = robot.joint_path(x)
    xd, xdd, qd, qdd = (rng.normal(size=(5, 4)) for _ in range(4))
    for k in range(5):
        M = robot.mass_matrix(x[k], q[k])
        h = robot.dynamic_bias(x[k], xd[k], q[k], qd[k])
        W = M @ np.concatenate([xdd[k], qdd[k]]) + h
        args = (x[k], xd[k], xdd[k], q[k], qd[k], qdd[k])
        np.testing.assert_allclose(robot.platform_wrench(*args), W[:4], rtol=1e-10,
                                   atol=1e-10 * np.abs(W).max())
        np.testing.assert_allclose(robot.joint_wrench(*args), W[4:], rtol=1e-10,
                                   atol=1e-10 * np.abs(W).max())


def _called_nodes(function: ca.Function) -> int:
    """SX nodes of a Function and of every Function it calls (each counted once)."""
    return function.n_nodes() + sum(f.n_nodes() for f in function.find_functions())


def test_the_three_pantographs_are_one_function_called_three_times(robot):
    """The legs are a :class:`optsing.SubAssembly`: the wrench to compile (with the
    inertial parameters) calls one pantograph Function three times; the wrench CasADi's
    virtual machine evaluates has the calls inlined (numeric, and with the parameters).
    All equal the wrench derived from the Lagrangian with the legs listed body by body (the
    mechanism's ``lagrangian`` sees them so) at random states, to 1e-12; with the
    pantograph counted once the planners' form is under half the inlined wrench's nodes."""
    F = robot.functions
    planners = F.inertial_wrench_calls
    assert [f.name() for f in planners.find_functions()] == ["sub_assembly0_pantograph"]
    assert sum(planners.instruction_id(k) == ca.OP_CALL for k in range(planners.n_instructions())) == 3
    for inlined_form in (F.wrench, F.inertial_wrench):
        assert not any(inlined_form.instruction_id(k) == ca.OP_CALL
                       for k in range(inlined_form.n_instructions()))
    x, xd, xdd, q, qd, qdd = (ca.SX.sym(s, 4) for s in ("x", "xd", "xdd", "q", "qd", "qdd"))
    z, zd, zdd = ca.vertcat(x, q), ca.vertcat(xd, qd), ca.vertcat(xdd, qdd)
    L = F.lagrangian(x, xd, q, qd)
    p = ca.gradient(L, zd)
    W = ca.cse(ca.jtimes(p, zd, zdd) + ca.jtimes(p, z, zd) - ca.gradient(L, z))
    inlined = ca.Function("inlined", [x, xd, xdd, q, qd, qdd], [W])
    assert 2 * _called_nodes(planners) < inlined.n_nodes()
    theta = np.array(list(robot.inertial_parameters.values()))
    rng = np.random.default_rng(8)
    for _ in range(5):
        pose = HOME + rng.normal(scale=[0.02, 0.02, 0.02, 0.05])
        args = (pose, *rng.normal(size=(2, 4)), robot.inverse_kinematics(pose),
                *rng.normal(size=(2, 4)))
        expected = np.asarray(inlined(*args), dtype=float).ravel()
        for ours in (F.wrench(*args), planners(*args, theta), F.inertial_wrench(*args, theta)):
            ours = np.concatenate([np.asarray(w, dtype=float).ravel() for w in ours])
            np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_the_wrench_is_linear_in_the_inertial_parameters(robot):
    """The planners' compiled form takes the bodies' masses and inertias as an input:
    at the declared values it is the mechanism's wrench, and it is linear in them (no
    potential is declared beyond gravity's, which is linear in the masses too)."""
    names, theta = list(robot.inertial_parameters), np.array(list(robot.inertial_parameters.values()))
    assert len(names) == len(set(names)) and "platform.mass" in names and "m7_1.mass" in names
    q = robot.inverse_kinematics(HOME)
    args = (HOME, [0.1, -0.2, 0.05, 0.3], [0.5, 0.2, -0.4, 1.0], q, [0.2, -0.1, 0.3, 0.05],
            [-0.3, 0.6, 0.1, -0.2])
    W = robot.functions.inertial_wrench
    both = np.concatenate([robot.platform_wrench(*args), robot.joint_wrench(*args)])
    at_declared = np.concatenate([np.asarray(w).ravel() for w in W(*args, theta)])
    np.testing.assert_allclose(at_declared, both, rtol=1e-12, atol=1e-12 * np.abs(both).max())
    rng = np.random.default_rng(5)
    one, two = rng.uniform(0.5, 1.5, theta.size) * theta, rng.uniform(0.5, 1.5, theta.size) * theta

    def wrench(values):
        return np.concatenate([np.asarray(w).ravel() for w in W(*args, values)])

    np.testing.assert_allclose(wrench(2.0 * one - 0.5 * two), 2.0 * wrench(one) - 0.5 * wrench(two),
                               atol=1e-11 * np.abs(both).max())


def test_A_and_B_match_finite_differences_of_the_closure(robot):
    q = robot.inverse_kinematics(HOME)
    A_fd, B_fd = closure_jacobians_by_differences(robot, HOME, q)
    np.testing.assert_allclose(robot.A(HOME, q), A_fd, atol=1e-9)
    np.testing.assert_allclose(robot.B(HOME, q), B_fd, atol=1e-9)


def _appendix_d(x, q):
    """Appendix D's 6 × 6 A and 6 × 4 B as printed, twist ``(v_x, v_y, v_z, ω_x, ω_y, ω_z)``."""
    A, rho = np.zeros((6, 6)), []
    for i, g in enumerate(GAMMA):
        PC = np.array([PARAMS.R_pl * np.cos(x[3] + g), PARAMS.R_pl * np.sin(x[3] + g),
                       PARAMS.L_c])
        d = np.array([np.cos(q[i]), np.sin(q[i]), 0.0])
        A[i] = [np.sin(q[i]), -np.cos(q[i]), 0.0, -PC[2] * d[0], -PC[2] * d[1], -PC @ d]
        A[3 + i] = [0.0, 0.0, -1.0, PC[1], -PC[0], 0.0]
        C = x[:3] + PC
        rho.append(np.hypot(C[0] - PARAMS.R_b * np.cos(g), C[1] - PARAMS.R_b * np.sin(g)))
    B = np.zeros((6, 4))
    B[:3, :3] = np.diag(rho)
    B[3:, 3] = PARAMS.k
    return A, B


@pytest.mark.parametrize("x", [HOME, P_S, np.array([0.3, 0.0, -0.45, 0.0]),
                               np.array([-0.06, 0.08, -0.38, -0.3])])
def test_appendix_d_matrices_are_recovered(robot, x):
    """optsing's A and B are appendix D's, rows 1–4 and columns (v_x, v_y, v_z, ω_z), with
    B's sign flipped (the appendix writes A v + B q̇ = 0). (Its rows 5–6 are row 4 again
    when ω_x = ω_y = 0: nothing to check.)"""
    q = robot.inverse_kinematics(x)
    A_d, B_d = _appendix_d(x, q)
    np.testing.assert_allclose(robot.A(x, q), A_d[:4][:, [0, 1, 2, 5]], atol=1e-12)
    np.testing.assert_allclose(robot.B(x, q), -B_d[:4], atol=1e-12)


def _velocity(expr, X, Q, XD, QD):
    return ca.jtimes(expr, ca.vertcat(X, Q), ca.vertcat(XD, QD))


def test_kinetic_and_potential_energy_match_appendices_b_and_c(robot):
    """The bodies' T and V against eqs. (42)–(49) with appendix B's C_v and appendix C's
    C_c, corrected as DESIGN.md §7 says (C_c6 on q̇_v², C_c11 on ε̇², 2 m_7 in C_c4).
    The paper's formulas only see points 5 and 9 and the angles: an independent sum."""
    p, k = PARAMS, PARAMS.k
    X, Q, XD, QD = (ca.SX.sym(n, 4) for n in ("x", "q", "xd", "qd"))
    legs = _legs(p, X, Q)
    Cc1 = 0.5 * (p.m_4 / k**2 + p.m_5 + p.m_7 / (k * (k - 1)) ** 2 + p.m_8 / (k - 1) ** 2
                 + p.m_B3 * (k - 2) ** 2 / (2 * k * (k - 1)) ** 2 + p.m_B4 / 4
                 + p.m_B7 * (k + 1) ** 2 / (2 * k * (k - 1)) ** 2 + p.m_B8 / (2 * (k - 1)) ** 2)
    Cc2 = 0.5 * ((p.m_2 + p.m_3 + p.m_4 + p.m_7) / k**2 + p.m_5 + (p.m_B1 + p.m_B7) / (4 * k**2)
                 + (p.m_B2 + p.m_B3) / k**2 + p.m_B4 / 4)
    Cc3 = 0.5 * ((k - 1) ** 2 * p.m_4 / k**2 + p.m_7 / k**2 + p.m_9
                 + p.m_B3 * (k - 2) ** 2 / (4 * k**2) + p.m_B4 / 4 + p.m_B7 / (4 * k**2)
                 + p.m_B8 / 4)
    Cc4 = 0.5 * (2 * (k - 1) * p.m_4 / k**2 + 2 * p.m_7 / (k**2 * (k - 1))  # printed: m_7
                 + p.m_B3 * (k - 2) ** 2 / (2 * k**2 * (k - 1)) + p.m_B4 / 2
                 + p.m_B7 * (k + 1) / (2 * k**2 * (k - 1)) - p.m_B8 / (2 * (k - 1)))
    Cc5 = 0.5 * ((4 * ((k - 1) * p.m_4 - p.m_7) - p.m_B7 + 2 * p.m_B3 * (k - 2)) / (2 * k**2)
                 + p.m_B4 / 2)
    Cc6, Cc7, Cc8 = p.m_B1 / 8, p.m_B1 / (4 * k), p.m_B10 * p.L_B10**2 / 8
    Cc9, Cc10 = (p.I_YY_B4 + p.I_YY_B7) / 2, (p.I_XX_B4 + p.I_XX_B7) / 2
    Cc11, Cc12 = (p.I_YY_B3 + p.I_YY_B8) / 2, (p.I_XX_B3 + p.I_XX_B8) / 2
    Cc13 = (p.I_B2 + p.I_B10) / 2
    Cv1 = p.gravity * (p.m_5 + (p.m_2 + p.m_3 + p.m_4 + p.m_7) / k + p.m_B4 / 2
                       + (p.m_B1 + p.m_B7) / (2 * k) + (p.m_B2 + p.m_B3) / k)
    Cv2 = p.gravity * (((k - 1) * p.m_4 - p.m_7 + k * p.m_9) / k
                       + ((k - 2) * p.m_B3 - p.m_B7) / (2 * k) + (p.m_B4 + p.m_B8) / 2)
    Cv3 = p.gravity * p.m_B1 / 2
    T = 0.5 * (p.m_pl * ca.sumsqr(XD[:3]) + p.I_pl * XD[3] ** 2)
    V = p.m_pl * p.gravity * X[2] + 3 * Cv3 * Q[3]
    for i, leg in enumerate(legs):
        v5, v9 = (_velocity(leg[n], X, Q, XD, QD) for n in ("5", "9"))
        in_plane = lambda a, b: ca.atan2(-(b - a)[2], ca.dot(b - a, leg["d"]))  # noqa: E731
        eps, zeta = in_plane(leg["8"], leg["9"]), in_plane(leg["9"], leg["5"])
        eps_d, zeta_d = (_velocity(a, X, Q, XD, QD) for a in (eps, zeta))
        qd = QD[i]
        T += (Cc1 * ca.sumsqr(v5[:2]) + Cc2 * v5[2] ** 2 + Cc3 * ca.sumsqr(v9)
              + Cc4 * ca.dot(v5[:2], v9[:2]) + Cc5 * v5[2] * v9[2] + Cc6 * QD[3] ** 2
              + Cc7 * v5[2] * QD[3] + Cc8 * qd**2
              + Cc9 * zeta_d**2 + Cc11 * eps_d**2
              + qd**2 * (Cc13 + Cc10 * ca.sin(zeta) ** 2 + Cc9 * ca.cos(zeta) ** 2
                         + Cc12 * ca.sin(eps) ** 2 + Cc11 * ca.cos(eps) ** 2))
        V += Cv1 * leg["5"][2] + Cv2 * leg["9"][2]
    paper = ca.Function("paper", [X, XD, Q, QD], [T - V])
    rng = np.random.default_rng(7)
    lagrangian = robot.functions.lagrangian
    for x in (HOME, P_S, np.array([-0.05, 0.1, -0.5, -0.2])):
        q = robot.inverse_kinematics(x)
        xd = rng.normal(size=4) * [0.3, 0.3, 0.2, 1.0]
        qd = robot.joint_velocity(x, xd, q)
        kinetic = float(lagrangian(x, xd, q, qd) - lagrangian(x, 0 * xd, q, 0 * qd))
        expected = float(paper(x, xd, q, qd) - paper(x, 0 * xd, q, 0 * qd))
        assert kinetic == pytest.approx(expected, rel=1e-12)
        # V up to appendix B's constant C_v4: compare differences between poses.
        potential = -float(lagrangian(x, 0 * xd, q, 0 * qd) - lagrangian(HOME, 0 * xd,
                           robot.inverse_kinematics(HOME), 0 * qd))
        expected_v = -float(paper(x, 0 * xd, q, 0 * qd) - paper(HOME, 0 * xd,
                            robot.inverse_kinematics(HOME), 0 * qd))
        assert potential == pytest.approx(expected_v, rel=1e-12, abs=1e-12)


def test_pantograph_points_satisfy_the_legs_geometry(robot):
    """The points the bodies sit on, checked against the geometry they must have: link
    lengths, the parallelogram, 8 in its guide at height 0, 5 = k·3 − (k − 1)·8, and each
    leg in the vertical plane of its drive."""
    X, Q = ca.SX.sym("x", 4), ca.SX.sym("q", 4)
    points = ca.Function("points", [X, Q], [ca.horzcat(*[leg[n] for leg in _legs(PARAMS, X, Q)
                                                          for n in ("3", "4", "5", "7", "8", "9")])])
    for x in (HOME, P_S, np.array([-0.05, 0.1, -0.5, -0.2])):
        q = robot.inverse_kinematics(x)
        P = np.asarray(points(x, q)).T.reshape(3, 6, 3)
        for i, (p3, p4, p5, p7, p8, p9) in enumerate(P):
            length = np.linalg.norm
            np.testing.assert_allclose([length(p9 - p8), length(p5 - p9), length(p4 - p7),
                                        length(p7 - p8)],
                                       [PARAMS.L_B3, PARAMS.L_B4, PARAMS.L_B3,
                                        PARAMS.L_B4 / PARAMS.k], atol=1e-12)
            np.testing.assert_allclose(p4 - p9, p7 - p8, atol=1e-12)
            np.testing.assert_allclose(p5, PARAMS.k * p3 - (PARAMS.k - 1) * p8, atol=1e-12)
            assert p8[2] == pytest.approx(0.0, abs=1e-15)
            normal = np.array([-np.sin(q[i]), np.cos(q[i]), 0.0])
            base = PARAMS.R_b * np.array([np.cos(GAMMA[i]), np.sin(GAMMA[i]), 0.0])
            np.testing.assert_allclose([(p - base) @ normal for p in (p3, p4, p5, p7, p8, p9)],
                                       0.0, atol=1e-12)


@pytest.mark.parametrize("phi", [0.0, 0.4, -0.7, 0.9])
def test_the_circle_of_eq_40_is_found_by_the_locus_search(robot, phi):
    """Along rays from the base centre, optsing's crossing search (det A sign changes,
    Brent) lands on x² + y² = R_pl² + R_b² − 2 R_pl R_b cos φ, and nowhere else."""
    radius = singular_circle_radius(PARAMS, phi)
    for theta in np.linspace(0.0, 2 * np.pi, 5, endpoint=False) + 0.3:
        ray = np.array([np.cos(theta), np.sin(theta), 0.0, 0.0])
        start = np.array([0.0, 0.0, -0.45, phi]) + 0.7 * radius * ray
        path = LinePath(tuple(start), tuple(start + 0.38 * radius * ray))
        crossings = find_crossings(robot, path, np.linspace(0.0, 1.0, 41))
        assert len(crossings) == 1
        x = path(crossings[0].u)
        assert np.hypot(x[0], x[1]) == pytest.approx(radius, abs=1e-9)


def test_case_b_every_position_is_singular_at_phi_acos_rpl_over_rb(robot):
    """At φ = acos(R_pl/R_b) A is singular wherever the platform is; a degree away, not."""
    rng = np.random.default_rng(3)
    for xy in rng.uniform(-0.12, 0.12, size=(6, 2)):
        for phi, singular in ((PHI_B, True), (PHI_B - np.radians(1.0), False)):
            x = np.array([xy[0], xy[1], -0.45, phi])
            sigma = np.linalg.svd(robot.twist_jacobian(x, robot.inverse_kinematics(x)),
                                  compute_uv=False)
            assert (sigma[-1] / sigma[0] < 1e-12) == singular


def test_the_uncontrollable_motion_at_ps_is_a_rotation_about_the_wrenches_meeting_point(robot):
    """t_s at P_s = (0.25, 0) is a rotation about the vertical axis through the point
    where the legs' wrench lines meet, computed from the geometry alone (leg_lines)."""
    q = robot.inverse_kinematics(P_S)
    t_s, sigma = null_direction(robot, P_S, q)
    assert sigma[-1] / sigma[0] < 1e-14
    assert t_s[2] == pytest.approx(0.0, abs=1e-14)
    # Lines through 5_i along n_i: W × n_i = 5_i × n_i (planar cross products).
    lines = leg_lines(PARAMS, P_S)
    W, *_ = np.linalg.lstsq(np.column_stack([lines[:, 1], -lines[:, 0]]),
                            lines[:, 2] + P_S[0] * lines[:, 1] - P_S[1] * lines[:, 0],
                            rcond=None)
    np.testing.assert_allclose(W, [0.15, 0.0], atol=1e-12)
    # The platform point's velocity is ω e_z × (P − W): the paper's (v_y, ω_z) = (0.1, 1).
    omega = t_s[3]
    np.testing.assert_allclose(t_s[:2], omega * np.array([-(P_S[1] - W[1]), P_S[0] - W[0]]),
                               atol=1e-12)
    np.testing.assert_allclose(t_s / omega, [0.0, 0.1, 0.0, 1.0], atol=1e-12)


def test_locus_map_in_the_plane_phi_0_shows_the_circle(robot):
    """The workspace map at φ = 0 (the paper's Fig. 8–9 plane): det A changes sign on
    the circle of radius R_b − R_pl = 0.25 m and only there."""
    ws = workspace_map(robot, ((-0.3, 0.3), (-0.3, 0.3)), 61, (0, 1), [0.0, 0.0, -0.45, 0.0])
    U, V = np.meshgrid(ws.u, ws.v)
    r = np.hypot(U, V)
    inside, outside = ws.reachable & (r < 0.23), ws.reachable & (r > 0.27)
    assert inside.sum() > 100 and outside.sum() > 100
    assert np.all(np.sign(ws.det_A[inside]) == np.sign(ws.det_A[inside][0]))
    assert np.all(np.sign(ws.det_A[outside]) == -np.sign(ws.det_A[inside][0]))


def test_an_out_of_reach_pose_is_reported(robot):
    """Beyond the pantograph's reach (|9 − 8| + |9 − 5| < |8 − 5|) the pose is unreachable."""
    _, ok = robot.reachable(np.array([[0.0, 0.0, -0.45, 0.0], [0.0, 0.0, -1.2, 0.0]]))
    assert ok.tolist() == [True, False]


# --------------------------------------------------------------------------------------
# The condition at P_s beside the paper's eq. (51), and the laws (52)-(66)
# --------------------------------------------------------------------------------------

#: Eq. (51) as printed, with the "0.06827 ψ̈" read as the constant (DESIGN.md §7).
PAPER_EQ51 = {"xdd": 0.06441, "ydd": 1.2115, "zdd": -0.14649, "phidd": 0.04425, "1": 0.06827,
              "xd^2": 6.85084, "yd^2": 0.11720, "zd^2": -0.18482, "phid^2": 0.02947,
              "xd*phid": -0.85175, "yd*phid": 0.05643, "zd*phid": 0.19423,
              "xd*yd": -5.17625, "xd*zd": 0.46477, "yd*zd": 2.94694}
PAPER_LINE = LinePath((0.0, 0.0, -0.45, 0.0), (0.3, 0.0, -0.45, 0.0))


@pytest.fixture(scope="module")
def condition_at_ps(robot):
    return point_condition(robot, P_S)


def test_point_condition_agrees_with_the_path_condition(robot, condition_at_ps):
    """Two formulations: the quadratic form in (ẋ, ẍ) restricted to the line
    (α = a·x', β = x'ᵀQx', γ = c) and path_condition's three evaluations along it."""
    (crossing,) = find_crossings(robot, PAPER_LINE, np.linspace(0.0, 1.0, 61))
    along = path_condition(robot, PAPER_LINE, crossing.u, t_s=condition_at_ps.t_s)
    tangent = PAPER_LINE(crossing.u, 1)
    assert along.alpha == pytest.approx(condition_at_ps.acceleration @ tangent, rel=1e-9)
    assert along.beta == pytest.approx(tangent @ condition_at_ps.velocity @ tangent, rel=1e-9)
    assert along.gamma == pytest.approx(condition_at_ps.constant, rel=1e-9)
    xd, xdd = np.array([0.1, -0.2, 0.05, 0.7]), np.array([0.3, 0.1, -0.2, 2.0])
    assert condition_at_ps.residual(xd, xdd) == pytest.approx(
        condition_residual(robot, P_S, xd, xdd, condition_at_ps.q, condition_at_ps.t_s),
        rel=1e-9)


def test_condition_beside_eq_51(condition_at_ps):
    """What agrees with eq. (51) and what does not (the table in docs/paminsa.md).

    Scaled to the paper's t_s (φ̇ component 1), optsing's coefficients are ~1.15 times the
    paper's throughout the translational terms; normalised by the ÿ coefficient,
    ẋ², z̈ and ẋẏ agree to 2 %. The φ terms and the gravity constant do not."""
    terms = condition_at_ps.terms(["x", "y", "z", "phi"])
    ours = {k: v / terms["ydd"] for k, v in terms.items()}
    paper = {k: v / PAPER_EQ51["ydd"] for k, v in PAPER_EQ51.items()}
    for key, tolerance in (("xd^2", 0.005), ("zdd", 0.01), ("xd*yd", 0.02)):
        assert ours[key] == pytest.approx(paper[key], rel=tolerance), key
    assert ours["phidd"] / paper["phidd"] > 2.0  # 2.58: the rotational terms differ
    assert ours["1"] / paper["1"] < 0.2  # 0.17: the gravity term, see the next test


def test_the_gravity_term_at_ps_is_a_near_cancellation(condition_at_ps):
    """PAMINSA is nearly statically balanced (m_7 = 3.08 kg acts as a counterweight): the
    constant of the condition is a ~1 % residue of its mass-by-mass parts, which is why
    it is the least robust coefficient of eq. (51)."""
    without_m7 = point_condition(paminsa(m_7=1e-12), P_S)
    scale = 1.0 / condition_at_ps.t_s[3]
    part_m7 = (condition_at_ps.constant - without_m7.constant) * scale
    assert abs(condition_at_ps.constant * scale) < 0.01 * abs(part_m7)


#: (52)–(60) in s on the 0.3 m line: x_s = 0.25 m at t_s = 2 s, ẋ_s = 0.05 m/s and the
#: printed ẍ_s = −1.32583 m/s².
PAPER_CROSSING = (0.25 / 0.3, 0.05 / 0.3, -1.32583 / 0.3)


def test_the_method_rebuilds_the_printed_degree8_law_which_leaves_the_workspace(robot):
    """(52)–(60) with the printed ẍ_s give (61) to its printed digits; that law swings to
    x = −9.1 m before it reaches P_s (its printed, rounded coefficients give x(2) = 1.52)."""
    law = rest_to_rest_through(2.0, 2.4, PAPER_CROSSING)
    printed = [0, 0, 0, -175.27, 400.63, -365.23, 166.05, -37.65, 3.41]
    np.testing.assert_allclose(0.3 * np.array(law.coefficients), printed, atol=0.006)
    x = 0.3 * law(np.linspace(0.0, 2.4, 2401))
    assert x.min() < -9.0
    assert not robot.reachable(np.array([[x.min(), 0.0, -0.45, 0.0]]))[1][0]


def test_the_method_rebuilds_the_printed_two_piece_law():
    """(62)–(63) are the two-piece law with the printed ẍ_s, zero jerk at t_s and
    t_f = 2.3 s: x = x_s Σ b_k t^k, then x_s + (x_f − x_s) Σ c_k (t − t_s)^k."""
    law = rest_to_rest_through(2.0, 2.3, PAPER_CROSSING, pieces=2)
    first, second = (0.3 * np.array(c) for c in law.coefficients)
    np.testing.assert_allclose(first[:3], 0.0, atol=1e-12)
    np.testing.assert_allclose(first[3:] / 0.25, [-3.3033, 5.10456, -2.45207, 0.37844],
                               rtol=1e-4)
    c = (second - [0.25, 0, 0, 0, 0, 0, 0]) / 0.05
    np.testing.assert_allclose(c[[1, 2, 4, 5, 6]],
                               [1, -13.25829, 2365.3672, -11953.07236, 16158.76157], rtol=1e-4)
    assert c[0] == pytest.approx(0.0, abs=1e-12) and c[3] == pytest.approx(0.0, abs=1e-6)


def test_two_piece_paper_method_meets_its_conditions(robot):
    """The two-piece law from the derived condition is C³ at the crossing, rests at both
    ends, and has the s̈ that the derived condition asks for."""
    built = paper_method_law(robot, PAPER_LINE, 2.3, 2.0, 0.05 / 0.3, pieces=2)
    law = built.law
    for order in range(4):
        left, right = law(2.0 - 1e-12, order)[0], law(2.0, order)[0]
        assert left == pytest.approx(right, abs=1e-7 * max(1.0, abs(right)))
    assert law(2.0)[0] == pytest.approx(0.25 / 0.3, abs=1e-9)
    assert built.condition.residual(law(2.0, 1)[0], law(2.0, 2)[0]) == pytest.approx(
        0.0, abs=1e-12 * abs(built.condition.alpha))
    np.testing.assert_allclose([law(t, k)[0] for t in (0.0, 2.3) for k in range(3)],
                               [0, 0, 0, 1, 0, 0], atol=1e-9)
    # What it asks for, in the paper's units: ẍ_s = 0.3 s̈ (m/s²), cf. the printed −1.32583.
    assert 0.3 * built.crossing_acceleration == pytest.approx(-0.3952, abs=1e-4)


def test_simulated_crossing_planned_law_passes_the_quintic_does_not(robot):
    """The paper's experiment (Fig. 13–14) in simulation, near the crossing: the rebuilt
    two-piece law in feed-forward stays on the plan; the quintic with its efforts saturated
    at 30 N·m leaves it (the drives cannot give the unbounded efforts it asks for)."""
    planned = PathTrajectory(PAPER_LINE, paper_method_law(robot, PAPER_LINE, 2.3, 2.0, 0.05 / 0.3,
                                                          pieces=2).law)
    run = simulate(robot, planned, controller=Controller(dt=2e-3), start_time=1.9,
                   duration=0.2, tolerance=1e-3)
    assert run.success and run.max_deviation < 1e-5
    quintic = PathTrajectory(PAPER_LINE, rest_to_rest_quintic(2.4))  # crosses at 1.6735 s
    run = simulate(robot, quintic, controller=Controller(torque_limit=(30.0, 30.0, 30.0, 320.0),
                                                         dt=2e-3),
                   start_time=1.6, duration=0.15, tolerance=1e-3)
    assert not run.success and run.max_deviation > 1e-3


def _counterweight_run(robot, error_percent: float):
    """The config's PD run from t = 1.6 s with m_7 off by ``error_percent`` (docs/paminsa.md)."""
    planned = PathTrajectory(PAPER_LINE, paper_method_law(robot, PAPER_LINE, 2.3, 2.0, 0.05 / 0.3,
                                                          pieces=2).law)
    pd = Controller(kp=(2000.0, 2000.0, 2000.0, 20000.0), kd=(100.0, 100.0, 100.0, 1000.0),
                    torque_limit=(30.0, 30.0, 30.0, 320.0))
    plant = paminsa(m_7=PaminsaParameters().m_7 * (1.0 + error_percent / 100.0))
    return simulate(plant, planned, model=robot, controller=pd, start_time=1.6, tolerance=1e-3)


def test_the_counterweight_error_that_breaks_the_crossing_is_under_one_percent(robot):
    """docs/paminsa.md: with joint PD the crossing passes within 1 mm at m_7 + 0.625 %
    (0.88 mm) and fails at + 0.781 % (1.10 mm); the slow test bisects between them."""
    passes, fails = _counterweight_run(robot, 0.625), _counterweight_run(robot, 0.781)
    assert passes.success and passes.max_deviation == pytest.approx(0.877e-3, rel=0.01)
    assert not fails.success and fails.max_deviation == pytest.approx(1.096e-3, rel=0.01)


@pytest.mark.slow
def test_bisection_of_the_counterweight_error_the_crossing_survives(robot):
    """The largest m_7 error (%) that PD still carries through the crossing within 1 mm,
    bisected from [0.25, 2.5] % to 0.02 %: docs/paminsa.md says between 0.63 and 0.78 %."""
    low, high = 0.25, 2.5
    assert _counterweight_run(robot, low).success and not _counterweight_run(robot, high).success
    while high - low > 0.02:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if _counterweight_run(robot, middle).success else (low, middle)
    assert 0.63 <= low < high <= 0.78
