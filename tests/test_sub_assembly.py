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
    """At random states and random inertial parameters: the same W_p, W_b (1e-12), and the
    same mass matrices and dynamic bias (M sees the copies body by body)."""
    copies, listed = both
    x, xd, xdd, q, qd, qdd = state
    theta = np.array(list(copies.inertial_parameters.values())) * factors
    for name, extra in (("inertial_wrench", [theta]), ("wrench", [])):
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
    W = copies.functions.inertial_wrench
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
])
def test_bad_sub_assemblies_are_declaration_errors(copy, match):
    with pytest.raises(MechanismDeclarationError, match=match):
        Mechanism(**_declaration(copy))
