"""Repeated sub-assemblies (:class:`optsing.SubAssembly`): bodies declared once and called
per copy give the wrench of the same bodies listed one by one, with fewer nodes."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from optsing import Mechanism, MechanismDeclarationError, PlanarRigidBody, PointMass, SubAssembly

#: Where the two copies sit (their constants), m.
OFFSETS = (0.3, -0.5)


def arm(x, q, c):
    """A copy: a link turned by its drive, its tip carried by the platform's x."""
    tip = ca.vertcat(x[0] + c[0] + 0.2 * ca.cos(q[0]), x[1] + 0.2 * ca.sin(q[0] + x[1]))
    return [PointMass(0.3, tip, "tip"),
            PlanarRigidBody(0.2, 0.01, 0.5 * tip + 0.1 * c[0], q[0] + c[0] * x[0], "link")]


def declared(copies: bool) -> Mechanism:
    """The toy, with its two arms as sub-assembly copies or listed body by body."""
    def bodies(x, q):
        parts = [PointMass(1.1, x, "platform")]
        for i, c in enumerate(OFFSETS):
            if copies:
                parts.append(SubAssembly(str(i), arm, [i], [c]))
            else:
                parts += [replace(body, name=f"{body.name}_{i}") for body in arm(x, q[i], ca.DM([c]))]
        return parts

    return Mechanism("arms", ["x", "y"], ["q1", "q2"], closure=lambda x, q: x - q,
                     bodies=bodies, gravity=(0.0, -9.81), inverse_kinematics=lambda x: x)


@pytest.fixture(scope="module")
def both():
    return declared(True), declared(False)


def _states(seed, count=5):
    """Random states (x, xd, xdd, q, qd, qdd) and factors of the inertial parameters."""
    rng = np.random.default_rng(seed)
    return [(tuple(rng.normal(size=2) for _ in range(6)), rng.uniform(0.5, 1.5, 7))
            for _ in range(count)]


def test_copies_name_their_parameters_as_listed_bodies(both):
    copies, listed = both
    assert dict(copies.inertial_parameters) == dict(listed.inertial_parameters)
    assert "tip_1.mass" in copies.inertial_parameters


@pytest.mark.parametrize("state, factors", _states(11))
def test_the_wrench_of_copies_is_that_of_the_listed_bodies(both, state, factors):
    """At random states and random inertial parameters: the same W_p, W_b (1e-12) through
    the calls and inlined, and the same mass matrices and dynamic bias (M sees the copies
    body by body)."""
    copies, listed = both
    x, xd, xdd, q, qd, qdd = state
    theta = np.array(list(copies.inertial_parameters.values())) * factors
    for name, extra in (("inertial_wrench_calls", [theta]), ("inertial_wrench", [theta]),
                        ("wrench", [])):
        ours = np.concatenate([np.ravel(np.asarray(w)) for w in
                               getattr(copies.functions, name)(x, xd, xdd, q, qd, qdd, *extra)])
        theirs = np.concatenate([np.ravel(np.asarray(w)) for w in
                                 getattr(listed.functions, name)(x, xd, xdd, q, qd, qdd, *extra)])
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12 * np.abs(theirs).max())
    np.testing.assert_allclose(copies.mass_matrix(x, q), listed.mass_matrix(x, q), atol=1e-14)
    M = copies.functions.inertial_mass_matrix
    np.testing.assert_allclose(M(x, q, theta), listed.functions.inertial_mass_matrix(x, q, theta),
                               atol=1e-14)
    declared_theta = list(copies.inertial_parameters.values())
    np.testing.assert_allclose(M(x, q, declared_theta), copies.mass_matrix(x, q), atol=1e-14)
    np.testing.assert_allclose(copies.dynamic_bias(x, xd, q, qd), listed.dynamic_bias(x, xd, q, qd),
                               atol=1e-12)


def test_the_copies_share_one_function_called_once_each(both):
    copies, _ = both
    W = copies.functions.inertial_wrench_calls
    called = W.find_functions()
    assert [f.name() for f in called] == ["sub_assembly0_arm"]
    calls = sum(W.instruction_id(k) == ca.OP_CALL for k in range(W.n_instructions()))
    assert calls == len(OFFSETS)


def _declaration(copy):
    return dict(name="bad", platform_coordinates=["x"], joint_coordinates=["q"],
                closure=lambda x, q: x - q, inverse_kinematics=lambda x: x,
                bodies=lambda x, q: [PointMass(1.0, x), copy()])


@pytest.mark.parametrize("copy, match", [
    (lambda: SubAssembly("a", arm, [1]), r"joints \(1,\) are not all indices of the 1 joints"),
    (lambda: SubAssembly("a", arm, [0, 0]), "distinct indices"),
    (lambda: SubAssembly("", arm, [0]), "non-empty name"),
    (lambda: SubAssembly("a", arm, [0], [np.nan]), "constants must be finite"),
    (lambda: SubAssembly("a", lambda x, q, c: [], [0]), "no bodies declared"),
    (lambda: SubAssembly("a", lambda x, q, c: [SubAssembly("b", arm, [0])], [0]),
     "no sub-assemblies"),
    (lambda: SubAssembly("a", "arm", [0]), "bodies must be a callable"),
    (lambda: SubAssembly("a", arm, [0.5]), "joints must be integers"),
    (lambda: SubAssembly("a", arm, [True]), "joints must be integers"),
    (lambda: SubAssembly("a", lambda x, q, c: [PointMass(1.0, x * ca.SX.sym("stray"))], [0]),
     r"depend on symbols other than its own x, q and constants: \[stray\]"),
])
def test_bad_sub_assemblies_are_declaration_errors(copy, match):
    with pytest.raises(MechanismDeclarationError, match=match):
        Mechanism(**_declaration(copy))


def test_two_copies_with_one_name_are_a_declaration_error():
    def bodies(x, q):
        return [PointMass(1.0, x), SubAssembly("a", arm, [0], [0.1]), SubAssembly("a", arm, [1], [0.2])]

    with pytest.raises(MechanismDeclarationError, match="two sub-assemblies are named 'a'"):
        Mechanism("twice", ["x", "y"], ["q1", "q2"], closure=lambda x, q: x - q, bodies=bodies,
                  inverse_kinematics=lambda x: x)


def pair(x, q, c):
    """A copy with two joints (q[0] a slide, q[1] a turn) and a constant."""
    elbow = ca.vertcat(x[0] + q[0] * c[0], x[1] - 0.3 * ca.cos(q[1]))
    return [PointMass(0.4, elbow, "elbow"),
            PlanarRigidBody(0.25, 0.02, 0.5 * (elbow + x[:2]), q[1] + x[2], "bar")]


def test_copies_on_permuted_joints_with_a_potential_are_the_listed_bodies():
    """Two-joint copies on joints (3, 1) and (0, 2), beside a declared potential: the
    wrench with θ, the mass matrix and the energy are those of the bodies listed one by
    one (a joint mapped to the wrong row, or the potential lost, would show here)."""
    def mechanism(copies):
        def bodies(x, q):
            parts = [PointMass(1.3, x[:2], "platform")]
            for name, joints, c in (("a", [3, 1], 0.7), ("b", [0, 2], -0.4)):
                if copies:
                    parts.append(SubAssembly(name, pair, joints, [c]))
                else:
                    parts += [replace(body, name=f"{body.name}_{name}")
                              for body in pair(x, q[joints], ca.DM([c]))]
            return parts

        return Mechanism("pairs", ["x", "y", "phi", "w"], ["q1", "q2", "q3", "q4"],
                         closure=lambda x, q: x - q, bodies=bodies, gravity=(0.0, -9.81),
                         potential=lambda x, q: 3.0 * q[1] ** 2 + x[3] * q[0],
                         inverse_kinematics=lambda x: x)

    copied, listed = mechanism(True), mechanism(False)
    assert copied.inertial_parameters == listed.inertial_parameters
    theta = np.array(list(listed.inertial_parameters.values())) * 1.3
    rng = np.random.default_rng(11)
    for _ in range(4):
        x, xd, xdd, q, qd, qdd = (rng.normal(size=4) for _ in range(6))
        for got, expected in zip(copied.functions.inertial_wrench(x, xd, xdd, q, qd, qdd, theta),
                                 listed.functions.inertial_wrench(x, xd, xdd, q, qd, qdd, theta)):
            np.testing.assert_allclose(np.asarray(got), np.asarray(expected), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.asarray(copied.functions.mass_matrix(x, q)),
                                   np.asarray(listed.functions.mass_matrix(x, q)), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(float(copied.functions.energy(x, xd, q, qd)),
                                   float(listed.functions.energy(x, xd, q, qd)), rtol=1e-12)


def test_a_descriptor_mechanism_takes_bodies_not_sub_assemblies():
    """Its joints are one configuration z: a :class:`~optsing.SubAssembly` (copies in a
    mechanism's own q) is refused in one line, not with a message about indices of no
    joints."""
    from optsing.mechanism import DescriptorMechanism

    z = ca.SX.sym("z", 2)
    leg = SubAssembly("a", lambda x, q, c: [PointMass(1.0, ca.vertcat(q[0], x[0]))], [0])
    with pytest.raises(MechanismDeclarationError, match="takes bodies, not sub-assemblies"):
        DescriptorMechanism("slider", z, ["q", "p"], ["q"], z[1] - z[0], z[1], ["x"],
                            [PointMass(1.0, ca.vertcat(z[1], 0.0)), leg], reference=[0.1, 0.1])
