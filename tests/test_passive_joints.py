"""Passive joints declared by a mechanism: the 5R's elbow angles, shapes, errors."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from optsing import (
    LinePath,
    Mechanism,
    MechanismDeclarationError,
    PathTrajectory,
    PointMass,
    rest_to_rest_quintic,
)
from optsing_problems.five_bar import PAPER_PATH, FiveBarParameters

P = FiveBarParameters()
#: Poses of C in the crossing mode: the paper's path ends, points on and off it.
POSES = [(0.1, 0.345), (-0.1, 0.145), (0.0, 0.245), (0.05, 0.3), (-0.05, 0.2), (0.08, 0.22),
         (-0.06, 0.33)]


def _slider(**declaration) -> Mechanism:
    return Mechanism(
        "slider", ["x"], ["q"],
        closure=lambda x, q: x - q,
        bodies=lambda x, q: [PointMass(1.0, x)],
        inverse_kinematics=lambda x: x,
        **declaration,
    )


def _elbows_by_law_of_cosines(C):
    """Elbow angles from C alone: ``π − interior angle`` of each leg's triangle, signed
    by the crossing mode (elbow at B clockwise, at D counter-clockwise)."""
    C = np.asarray(C, dtype=float)
    A, E = np.array([-P.a, 0.0]), np.array([P.a, 0.0])

    def bend(base, proximal, distal):
        d2 = np.sum((C - base) ** 2)
        interior = np.arccos((proximal**2 + distal**2 - d2) / (2 * proximal * distal))
        return np.pi - interior

    return np.array([-bend(A, P.L1, P.L2), bend(E, P.L4, P.L3)])


def _elbows_from_link_angles(C, q):
    """Elbow angles as differences of the links' absolute angles, wrapped to (−π, π]."""
    C = np.asarray(C, dtype=float)
    B = np.array([-P.a, 0.0]) + P.L1 * np.array([np.cos(q[0]), np.sin(q[0])])
    D = np.array([P.a, 0.0]) + P.L4 * np.array([np.cos(q[1]), np.sin(q[1])])
    distal = np.array([np.arctan2(*(C - B)[::-1]), np.arctan2(*(C - D)[::-1])])
    return np.angle(np.exp(1j * (distal - np.asarray(q))))


@pytest.mark.parametrize("pose", POSES)
def test_five_bar_elbow_angles_match_the_joint_geometry(five_bar_rigid, pose):
    q = five_bar_rigid.inverse_kinematics(pose)
    values = five_bar_rigid.passive_joint_values(pose, q)
    assert five_bar_rigid.passive_joint_names == ("elbow_B", "elbow_D")
    np.testing.assert_allclose(values, _elbows_by_law_of_cosines(pose), atol=1e-12)
    np.testing.assert_allclose(values, _elbows_from_link_angles(pose, q), atol=1e-12)
    assert -np.pi < values[0] < 0 < values[1] < np.pi  # the crossing mode's signs


def test_both_five_bar_models_declare_the_same_elbows(five_bar_rigid, five_bar_points):
    xs = np.array(POSES)
    qs = np.array([five_bar_rigid.inverse_kinematics(x) for x in xs])
    assert five_bar_points.passive_joint_names == five_bar_rigid.passive_joint_names
    np.testing.assert_array_equal(five_bar_points.passive_joint_values(xs, qs),
                                  five_bar_rigid.passive_joint_values(xs, qs))


def test_batch_matches_single_poses(five_bar_rigid):
    xs = np.array(POSES)
    qs = np.array([five_bar_rigid.inverse_kinematics(x) for x in xs])
    batch = five_bar_rigid.passive_joint_values(xs, qs)
    assert batch.shape == (len(POSES), 2)
    single = five_bar_rigid.passive_joint_values(xs[0], qs[0])
    assert single.shape == (2,)
    for k in range(len(POSES)):
        np.testing.assert_array_equal(batch[k], five_bar_rigid.passive_joint_values(xs[k], qs[k]))


def test_motion_samples_carry_the_passive_joints(five_bar_rigid):
    traj = PathTrajectory(LinePath(*PAPER_PATH), rest_to_rest_quintic(2.0))
    t = np.linspace(0.0, 2.0, 21)
    samples = five_bar_rigid.inverse_dynamics_along(traj, t)
    assert samples.passive.shape == (21, 2)
    np.testing.assert_array_equal(samples.passive,
                                  five_bar_rigid.passive_joint_values(samples.x, samples.q))


def test_elbow_rates_by_finite_differences_match_the_jacobian(five_bar_rigid, smooth_motion):
    """``d(elbow)/dt = ∂θ/∂x ẋ + ∂θ/∂q q̇`` (CasADi jacobians) vs central differences."""
    mech, h = five_bar_rigid, 1e-6
    t = np.linspace(0.0, 3.0, 7)
    x, xd, _ = smooth_motion(t)
    q = mech.joint_path(x)
    qd = mech.joint_velocity(x, xd, q)
    X, Q = ca.SX.sym("x", 2), ca.SX.sym("q", 2)
    theta = mech.functions.passive_joints(X, Q)
    rate = ca.Function("rate", [X, Q],
                       [ca.jacobian(theta, X), ca.jacobian(theta, Q)])
    analytic = np.array([
        np.asarray(rate(x[k], q[k])[0]) @ xd[k] + np.asarray(rate(x[k], q[k])[1]) @ qd[k]
        for k in range(t.size)
    ])
    after, before = smooth_motion(t + h)[0], smooth_motion(t - h)[0]
    numeric = (mech.passive_joint_values(after, mech.joint_path(after))
               - mech.passive_joint_values(before, mech.joint_path(before))) / (2 * h)
    np.testing.assert_allclose(numeric, analytic, rtol=1e-6, atol=1e-8)


def test_none_declared_by_default():
    mech = _slider()
    assert mech.passive_joint_names == ()
    assert mech.functions.passive_joints.size_out(0) == (0, 1)
    assert mech.passive_joint_values([0.1], [0.1]).shape == (0,)
    assert mech.passive_joint_values(np.zeros((4, 1)), np.zeros((4, 1))).shape == (4, 0)
    traj = PathTrajectory(LinePath((0.0,), (0.2,)), rest_to_rest_quintic(1.0))
    assert mech.inverse_dynamics_along(traj, np.linspace(0, 1, 5)).passive.shape == (5, 0)


def test_an_empty_mapping_is_none_declared():
    assert _slider(passive_joints=lambda x, q: {}).passive_joint_names == ()


def test_names_keep_the_declared_order():
    mech = _slider(passive_joints=lambda x, q: {"b": 2 * x[0], "a": 3 * q[0], "c": 1.5})
    assert mech.passive_joint_names == ("b", "a", "c")
    np.testing.assert_allclose(mech.passive_joint_values([0.1], [0.1]), [0.2, 0.3, 1.5])


@pytest.mark.parametrize(
    "declaration, match",
    [
        (lambda x, q: {"v": ca.vertcat(x[0], q[0])}, r"'v' must be a scalar expression, got 2"),
        (lambda x, q: {"m": ca.SX.zeros(2, 2) + x[0]}, r"'m' must be a scalar.*shape 2x2"),
        (lambda x, q: {"s": "elbow"}, r"'s' is not a CasADi expression"),
        (lambda x, q: [x[0]], r"must return a mapping of names to scalar.*got list"),
        (lambda x, q: {1: x[0]}, r"names must be non-empty strings, got 1"),
        (lambda x, q: {"free": ca.SX.sym("y")}, r"must depend on x and q only"),
        ("elbow", r"passive_joints must be a callable"),
    ],
    ids=["vector", "matrix", "string", "list", "name", "free-symbol", "not-callable"],
)
def test_bad_declarations_are_rejected(declaration, match):
    with pytest.raises(MechanismDeclarationError, match=match):
        _slider(passive_joints=declaration)
