"""The generic mechanism API on mechanisms with closed-form dynamics (analytic oracles)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from optsing import (
    InputError,
    Mechanism,
    MechanismDeclarationError,
    PointMass,
    RigidBody,
    UnreachablePoseError,
)

G = 9.81


def rz(angle):
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


@pytest.fixture(scope="module")
def cartesian_3dof():
    """A point mass driven by three orthogonal linear drives: x = q, τ = m (ẍ − g)."""
    return Mechanism(
        "cartesian",
        ["x", "y", "z"],
        ["q1", "q2", "q3"],
        closure=lambda x, q: x - q,
        bodies=lambda x, q: [PointMass(1.7, x)],
        gravity=(0.0, 0.0, -G),
        inverse_kinematics=lambda x: x,
    )


@pytest.fixture(scope="module")
def pendulum():
    """A spatial rigid body turning about z under gravity along −y.

    τ = (I_zz + m r²) θ̈ + m g r cos θ, with the angle both platform coordinate and joint.
    """
    mass, radius, inertia = 0.8, 0.3, np.diag([0.01, 0.02, 0.05])
    return Mechanism(
        "pendulum",
        ["theta"],
        ["q"],
        closure=lambda x, q: x - q,
        bodies=lambda x, q: [
            RigidBody(mass, inertia, radius * ca.vertcat(ca.cos(x), ca.sin(x), 0), rz(x))
        ],
        gravity=(0.0, -G, 0.0),
        joint_seed=[0.0],
    ), (mass, radius, inertia)


def test_cartesian_torque_is_mass_times_acceleration_minus_gravity(cartesian_3dof):
    x, xd, xdd = np.array([0.1, 0.2, 0.3]), np.array([0.5, -0.2, 0.1]), np.array([1.0, 2.0, -3.0])
    tau = cartesian_3dof.torque(x, xd, xdd, x)
    np.testing.assert_allclose(tau, 1.7 * (xdd - np.array([0.0, 0.0, -G])), rtol=1e-14)


def test_batch_evaluation_matches_pointwise(cartesian_3dof):
    rng = np.random.default_rng(3)
    x, xd, xdd = rng.normal(size=(3, 5, 3))
    batch = cartesian_3dof.torque(x, xd, xdd, x)
    assert batch.shape == (5, 3)
    for k in range(5):
        np.testing.assert_allclose(batch[k], cartesian_3dof.torque(x[k], xd[k], xdd[k], x[k]))
    assert cartesian_3dof.A(x, x).shape == (5, 3, 3)
    assert cartesian_3dof.det_A(x, x).shape == (5,)


def test_rigid_body_pendulum_matches_closed_form(pendulum):
    mech, (mass, radius, inertia) = pendulum
    theta, omega, alpha = 0.7, -1.2, 2.5
    q = mech.inverse_kinematics([theta])  # Newton's method (no closed form declared)
    np.testing.assert_allclose(q, [theta], atol=1e-12)
    tau = mech.torque([theta], [omega], [alpha], q)[0]
    expected = (inertia[2, 2] + mass * radius**2) * alpha + mass * G * radius * np.cos(theta)
    assert tau == pytest.approx(expected, rel=1e-13)
    energy = mech.energy([theta], [omega], q, [omega])
    kinetic = 0.5 * (inertia[2, 2] + mass * radius**2) * omega**2
    assert energy == pytest.approx(kinetic + mass * G * radius * np.sin(theta), rel=1e-13)


def test_descriptor_form_reproduces_the_wrench(pendulum):
    mech, _ = pendulum
    x, xd, xdd = np.array([0.3]), np.array([0.4]), np.array([-0.9])
    M, h = mech.mass_matrix(x, x), mech.dynamic_bias(x, xd, x, xd)
    W = M @ np.concatenate([xdd, xdd]) + h
    np.testing.assert_allclose(W[:1], mech.platform_wrench(x, xd, xdd, x, xd, xdd), rtol=1e-13)
    np.testing.assert_allclose(W[1:], mech.joint_wrench(x, xd, xdd, x, xd, xdd), rtol=1e-13)
    np.testing.assert_allclose(mech.constraint_jacobian(x, x), [[1.0, -1.0]])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"bodies": None, "lagrangian": None}, "exactly one of 'bodies' and 'lagrangian'"),
        ({"inverse_kinematics": None}, "closed-form 'inverse_kinematics' or a 'joint_seed'"),
        ({"closure": lambda x, q: ca.vertcat(x - q, x)}, "closure must return 1 equations"),
        ({"joint_coordinates": ["q1", "q2"]}, "as many actuated joints as platform coordinates"),
        ({"gravity": (0.0, -G)}, "gravity has 2 components"),
    ],
)
def test_declaration_errors(kwargs, match):
    declaration = {
        "name": "bad",
        "platform_coordinates": ["x"],
        "joint_coordinates": ["q"],
        "closure": lambda x, q: x - q,
        "bodies": lambda x, q: [PointMass(1.0, x)],
        "inverse_kinematics": lambda x: x,
    }
    declaration.update(kwargs)
    with pytest.raises(MechanismDeclarationError, match=match):
        Mechanism(**declaration)


def test_pose_of_wrong_size_is_an_input_error(cartesian_3dof):
    with pytest.raises(UnreachablePoseError, match="3 coordinates"):
        cartesian_3dof.inverse_kinematics([0.0, 1.0])


def test_characteristic_length_scales_reported_directions():
    """A rotary platform coordinate: t_s has unit length with the angle scaled by L."""
    from optsing.singularity import null_direction

    def declare(L):
        return Mechanism(
            "singular_slider_rotor", ["x", "phi"], ["q1", "q2"],
            # A ẋ = B q̇ with A singular along (1, 2): x + 2 φ is not controlled.
            closure=lambda x, q: ca.vertcat(2 * x[0] - x[1] - q[0], 4 * x[0] - 2 * x[1] - q[1]),
            bodies=lambda x, q: [PointMass(1.0, x)],
            inverse_kinematics=lambda x: ca.vertcat(2 * x[0] - x[1], 4 * x[0] - 2 * x[1]),
            characteristic_length=L, angular_coordinates=["phi"],
        )

    for L in (1.0, 0.1):
        t_s, _ = null_direction(declare(L), [0.0, 0.0], [0.0, 0.0])
        scaled = t_s * np.array([1.0, L])
        assert np.linalg.norm(scaled) == pytest.approx(1.0)
        assert t_s[1] / t_s[0] == pytest.approx(2.0)


def test_velocity_linear_lagrangian_is_refused_by_the_path_condition():
    from optsing import LinePath
    from optsing.singularity import path_sample, path_wrench_coefficients

    gyro = Mechanism(
        "gyro", ["x", "y"], ["q1", "q2"], closure=lambda x, q: x - q,
        lagrangian=lambda x, xd, q, qd: 0.5 * ca.sumsqr(xd) + 0.3 * (x[0] * xd[1] - x[1] * xd[0]),
        inverse_kinematics=lambda x: x,
    )
    sample = path_sample(gyro, LinePath((0.0, 0.0), (1.0, 2.0)), 0.3)
    with pytest.raises(InputError, match="linear in them"):
        path_wrench_coefficients(gyro, sample)


def test_the_inertial_parameters_are_read_only(five_bar_rigid):
    """They are baked into the numeric Functions: another mass is another mechanism."""
    with pytest.raises(TypeError):
        five_bar_rigid.inertial_parameters["AB.mass"] = 3.0
    assert five_bar_rigid.inertial_parameters["AB.mass"] == pytest.approx(2.81)


def test_evaluate_through_numpy_buffers_gives_casadis_own_call():
    """``evaluate`` moves values through numpy's memory (a mapped Function's buffer), not
    through DM: against CasADi's own call, on a sparse matrix output, a vector output, a
    shared (1-D) input beside a batch, one point, a batch of one row, batches of several
    chunks, no rows; and a call with an input missing is an error, not a read of whatever
    the buffer pointed at before."""
    from optsing.mechanism.derive import evaluate

    x, p = ca.SX.sym("x", 3), ca.SX.sym("p", 2)
    sparse = ca.SX(3, 2)
    sparse[0, 0], sparse[2, 1], sparse[1, 0] = x[0] * p[1], ca.sin(x[2]), x[1] ** 2 + p[0]
    f = ca.Function("f", [x, p], [sparse, ca.vertcat(x[0] * x[1], ca.cos(p[0]) * x[2])])
    assert not f.sparsity_out(0).is_dense()
    rng = np.random.default_rng(3)
    xs, ps = rng.normal(size=(7, 3)), rng.normal(size=(7, 2))
    matrices, vectors = evaluate(f, xs, ps, kind="matrix", all_outputs=True)
    for k in range(7):
        M, v = f(xs[k], ps[k])
        np.testing.assert_array_equal(matrices[k], M.full())
        np.testing.assert_array_equal(vectors[k], v.full())  # every output as a matrix
    shared = evaluate(f, xs, ps[2], kind="vector", all_outputs=True)[1]
    np.testing.assert_array_equal(shared, np.array([f(x_, ps[2])[1].full()[:, 0] for x_ in xs]))
    one = evaluate(f, xs[4], ps[4], kind="matrix")
    assert one.shape == (3, 2)
    np.testing.assert_array_equal(one, f(xs[4], ps[4])[0].full())
    row = evaluate(f, xs[:1], ps[:1], kind="vector", all_outputs=True)[1]
    assert row.shape == (1, 2)
    np.testing.assert_array_equal(row[0], f(xs[0], ps[0])[1].full()[:, 0])
    scalar = ca.Function("g", [x], [x[0] * x[2]])
    assert evaluate(scalar, xs[1], kind="scalar") == float(scalar(xs[1]))
    np.testing.assert_array_equal(evaluate(scalar, xs, kind="scalar"),
                                  [float(scalar(x_)) for x_ in xs])
    over = rng.normal(size=(4097, 3))  # two chunks of 2049 rows, the last padded by one
    np.testing.assert_array_equal(evaluate(scalar, over, kind="scalar"),
                                  scalar.map(4097)(over.T).full().ravel())
    many = rng.normal(size=(9001, 3))  # 3 chunks of 3001 rows
    np.testing.assert_array_equal(evaluate(f, many, ps[0], kind="matrix"),
                                  np.stack(np.split(f.map(9001, [False, True], [False, False])(
                                      many.T, ps[0])[0].full(), 9001, axis=1)))
    assert evaluate(f, np.zeros((0, 3)), ps[0], kind="matrix").shape == (0, 3, 2)
    with pytest.raises(ValueError, match="takes 2 inputs, got 1"):
        evaluate(f, xs)
    np.testing.assert_array_equal(evaluate(f, xs[0], 0.5, kind="vector", all_outputs=True)[1],
                                  f(xs[0], [0.5, 0.5])[1].full()[:, 0])  # a number fills p
