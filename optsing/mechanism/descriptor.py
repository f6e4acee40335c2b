"""A mechanism in descriptor form: every joint a coordinate, the loops as constraints.

A robot described as the field describes robots — a kinematic tree whose loops are closed
by constraints, such as an MJCF file — has passive joints that are functions of the
platform pose and the actuated joints only implicitly, and usually no closed-form inverse
kinematics. In descriptor form its coordinates are ``z = (q, p)``, the actuated joints
``q ∈ R^n`` and the passive ones ``p ∈ R^k``, with

.. math::

    \\varphi(z) = 0 \\;(k \\text{ loop closures}), \\qquad x = \\mathrm{FK}(z)
    \\;(m = n \\text{ platform coordinates}),

and the Lagrangian ``L(z, ż)`` of the tree's bodies. Everything the (x, q) form derives
has its counterpart here (DESIGN.md §1 with ``x`` replaced by ``p``):

.. math::

    A = \\partial\\varphi/\\partial p, \\quad B = -\\partial\\varphi/\\partial q, \\quad
    W = \\frac{d}{dt}\\frac{\\partial L}{\\partial \\dot z} - \\frac{\\partial L}{\\partial z},
    \\quad A^T \\mu = W_p, \\quad \\tau = W_q + B^T \\mu .

Type-2 singularities are the poses where ``A`` — the closure's passive Jacobian with
``q`` held — loses rank: its null vector ``t_p`` is the uncontrollable motion of the
passive joints, ``t_x = ∂FK/∂p · t_p`` the platform's, and a crossing needs
``t_pᵀ W_p = 0`` (the virtual power of the inertial and applied forces along the
uncontrollable motion, the same number in any coordinates). Type-1 singularities are the
poses where the inverse kinematics, ``Ψ(z; x) = (φ(z), FK(z) − x) = 0`` solved for ``z``,
has a singular Jacobian ``J = ∂Ψ/∂z`` (a motion of the joints that leaves the platform
still). The inverse kinematics is Newton's method on ``Ψ``, continued along a path from
the mechanism's reference configuration, which picks the working mode.

:func:`optsing.mechanism.mjcf_tree.read_mjcf` and :meth:`DescriptorMechanism.from_mjcf`
build one from an MJCF file; :meth:`DescriptorMechanism.of_mechanism` writes a declared
(x, q) mechanism in this form (``p = x``, ``FK(z) = x``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Sequence

import casadi as ca
import numpy as np

from ..errors import MechanismDeclarationError
from .bodies import Body, SubAssembly, as_column
from .derive import evaluate
from .lagrangian import lagrangian_sums, wrench
from .descriptor_kinematics import DescriptorKinematics

__all__ = ["DescriptorMechanism", "DescriptorFunctions"]


@dataclass(frozen=True)
class DescriptorFunctions:
    """The named CasADi Functions of a descriptor mechanism.

    Those the planners compose take the (x, q) form's inputs with ``q`` standing for all
    the joints ``z`` (and ``qd, qdd`` for ``ż, z̈``): ``A, B, inertial_wrench,
    passive_joints`` mean here what they mean there, with the passive joints in the place
    of the platform coordinates. ``closed_form_ik`` is None: the joints are found by
    Newton's method (:attr:`DescriptorMechanism.newton`).

    Attributes
    ----------
    closure : ca.Function
        (x, z) -> Ψ = (φ(z), FK(z) − x), shape (k + m,)
    platform : ca.Function
        (z) -> FK(z)
    A, B : ca.Function
        (x, z) -> ∂φ/∂p (k, k), −∂φ/∂q (k, n)
    G : ca.Function
        (x, z) -> ∂φ/∂z (k, n+k)
    type2_jacobian : ca.Function
        (x, z) -> A with its rows scaled to unit rows of ∂φ/∂z
    J : ca.Function
        (x, z) -> ∂Ψ/∂z, shape (n+k, n+k)
    det_B : ca.Function
        (x, z) -> det J, zero on the Type-1 locus (the (x, q) form's det B; MX: an LU
        at evaluation, differentiable)
    J_bias : ca.Function
        (z, zd) -> d/dt (J) ż
    wrench : ca.Function
        (z, zd, zdd) -> W, shape (n+k,)
    inertial_wrench, inertial_wrench_calls : ca.Function
        (x, xd, xdd, z, zd, zdd, theta) -> W_p = W[passive], W_b = W[actuated] (one
        Function: this form has no sub-assemblies)
    energy : ca.Function
        (z, zd) -> T + V
    rates, inverse_dynamics, torque_rate : ca.Function
        (x, xd, xdd, z) -> zd, zdd; (x, xd, xdd, z) -> zd, zdd, W, mu, tau;
        (x, xd, xdd, xddd, z) -> dτ/dt
    passive_joints : ca.Function
        (x, z) -> p
    skeleton : ca.Function | None
        (x, z) -> polylines
    """

    closure: ca.Function
    platform: ca.Function
    A: ca.Function
    B: ca.Function
    G: ca.Function
    type2_jacobian: ca.Function
    J: ca.Function
    det_B: ca.Function
    J_bias: ca.Function
    wrench: ca.Function
    inertial_wrench: ca.Function
    inertial_wrench_calls: ca.Function
    energy: ca.Function
    rates: ca.Function
    inverse_dynamics: ca.Function
    torque_rate: ca.Function
    passive_joints: ca.Function
    skeleton: ca.Function | None
    closed_form_ik: None = None


class DescriptorMechanism(DescriptorKinematics):
    """A parallel mechanism in descriptor form, derived once with CasADi.

    It answers what :class:`optsing.Mechanism` answers, with the same names, so that the
    analyses, the path planner and the certificate take either: where a Mechanism takes
    or returns the actuated joints ``q`` (``inverse_kinematics``, ``joint_path``, the
    ``q`` of ``A(x, q)``, ``torque(x, xd, xdd, q)``), this one takes or returns all the
    joints ``z`` — its configuration — and ``joint_velocity`` gives ``ż``;
    :meth:`actuated_joints` picks ``q`` out of ``z``. ``A``, ``platform_wrench`` and
    ``multipliers`` are the passive joints' (size k), ``det_B`` is ``det J`` (the Type-1
    test), and the passive joints are :meth:`passive_joint_values`.

    Parameters
    ----------
    name : str
    z : casadi.SX
        The coordinates, a column of symbols, length n + k.
    coordinate_names : sequence of str
        One per coordinate.
    actuated : sequence of str
        The actuated joints' coordinate names, in the order of ``τ`` (length n).
    closure : casadi.SX
        The k loop closures ``φ(z)``, a column.
    platform : casadi.SX
        The m = n platform coordinates ``FK(z)``, a column.
    platform_coordinates : sequence of str
        Their names.
    bodies : sequence of Body
        Bodies whose poses are expressions of ``z``.
    gravity : sequence of float, optional
        Gravitational acceleration, m/s², in the bodies' positions' frame.
    reference : array_like, optional
        A configuration of the working mode, shape (n + k,): the inverse kinematics
        continues from it (zeros by default).
    closure_labels : sequence of str, optional
        What each closure row closes, for the messages.
    skeleton : sequence, optional
        Polylines drawing the mechanism, each a sequence of points (expressions of ``z``).
    angular_coordinates : sequence of str, optional
        The platform coordinates that are angles; scaled by ``characteristic_length``
        where a deviation mixes metres and radians (:attr:`coordinate_scale`).
    characteristic_length : float, optional
        m.
    parameters : mapping, optional
        What the mechanism was built from, for reports.
    type1_tolerance : float, optional
        A configuration with :meth:`type1_measure` below this is Type-1 singular.
    where : str, optional
        What the messages name (a config field).
    potential : casadi.SX, optional
        An extra potential energy (springs), J, an expression of ``z``.

    Raises
    ------
    MechanismDeclarationError
        The counts do not close: k closures for k passive joints, as many platform
        coordinates as actuated joints.
    """

    #: The platform coordinates' rates are the twist used by the analyses (the Type-2
    #: test is on the passive joints' A, which needs no rate map).
    rates_are_twist = True
    payload = None
    platform_frame = None
    working_mode = None
    mjcf = None
    #: The :class:`~optsing.mechanism.mjcf_tree.MjcfTree` it was read from (None if declared).
    tree = None
    #: Why :attr:`mjcf` is None for a mechanism read from MJCF (what a replay lacks).
    mjcf_missing = None
    #: How the joints follow the platform, as results say it: Newton's method on the loops
    #: (continued along a path; inside a planner's problem, an implicit function).
    kinematics = "implicit (Newton)"

    def __init__(self, name: str, z: ca.SX, coordinate_names: Sequence[str],
                 actuated: Sequence[str], closure: ca.SX, platform: ca.SX,
                 platform_coordinates: Sequence[str], bodies: Sequence[Body],
                 gravity: Sequence[float] | None = None, reference=None,
                 skeleton=None, angular_coordinates: Sequence[str] = (),
                 characteristic_length: float = 1.0, closure_labels: Sequence[str] = (),
                 parameters: dict | None = None, type1_tolerance: float = 1e-9,
                 where: str | None = None, potential: ca.SX | None = None) -> None:
        self.name = str(name)
        self.coordinate_names = tuple(coordinate_names)
        self.joint_coordinates = tuple(actuated)
        self.platform_coordinates = tuple(platform_coordinates)
        where = where or f"mechanism {self.name!r}"
        unknown = [a for a in self.joint_coordinates if a not in self.coordinate_names]
        if unknown:
            raise MechanismDeclarationError(f"{where}: no joint {unknown[0]!r} among "
                                            f"{list(self.coordinate_names)}")
        if len(set(self.joint_coordinates)) != len(self.joint_coordinates):
            raise MechanismDeclarationError(f"{where}: a joint is actuated twice")
        self.actuated_index = np.array([self.coordinate_names.index(a) for a in self.joint_coordinates], int)
        self.passive_index = np.array([i for i in range(len(self.coordinate_names))
                                       if i not in set(self.actuated_index)], int)
        #: The passive joints' coordinate names, in the order of ``p``.
        self.passive_joint_names = tuple(self.coordinate_names[i] for i in self.passive_index)
        self.n, self.k = len(self.actuated_index), len(self.passive_index)
        self.m = len(self.platform_coordinates)
        phi, fk = as_column(closure), as_column(platform)
        if phi.numel() != self.k:
            raise MechanismDeclarationError(
                f"{where}: {phi.numel()} independent loop closures for {self.k} passive joints: "
                f"the mechanism has {self.n + self.k - phi.numel()} degrees of freedom and "
                f"{self.n} actuated joints")
        if self.k == 0:
            raise MechanismDeclarationError(
                f"{where}: every joint is actuated: no loop, no passive joint, no Type-2 "
                "singularity to plan through")
        if fk.numel() != self.m or self.m != self.n:
            raise MechanismDeclarationError(
                f"{where}: {self.m} platform coordinates for {self.n} actuated joints "
                "(a non-redundant mechanism has as many)")
        self.reference = (np.zeros(self.n + self.k) if reference is None
                          else np.asarray(reference, float).ravel())
        if self.reference.size != self.n + self.k:
            raise MechanismDeclarationError(f"{where}: the reference has {self.reference.size} "
                                            f"values for {self.n + self.k} joints")
        self.parameters = dict(parameters or {})
        self.type1_tolerance = float(type1_tolerance)
        self.characteristic_length = float(characteristic_length)
        #: Per platform coordinate: 1 for a length, L for an angle.
        self.coordinate_scale = np.array([self.characteristic_length if c in angular_coordinates
                                          else 1.0 for c in self.platform_coordinates])
        #: The metric of the null direction ``t_p`` (passive joints' rates): ones.
        self.direction_scale = np.ones(self.k)
        if not np.all(np.isfinite(self.reference)):
            raise MechanismDeclarationError(f"{where}: the reference configuration is not finite")
        self._derive(z, phi, fk, list(bodies), gravity, skeleton, potential, where)
        self.reference = self._closed(self.reference, tuple(closure_labels), where)
        self._reference_pose = np.asarray(self.functions.platform(self.reference), float).ravel()
        #: The sign of ``det J`` in the reference's working mode: kept along every path.
        det, measure = self._type1(self._reference_pose, self.reference)
        self.mode_sign = float(np.sign(det))
        if self.mode_sign == 0 or measure < self.type1_tolerance:
            raise MechanismDeclarationError(f"{where}: the reference configuration is at a "
                                            "Type-1 singularity (no working mode to keep)")

    # ---------------------------------------------------------------- derivation

    def _derive(self, z, phi, fk, bodies, gravity, skeleton, potential, where) -> None:
        N, act, pas = self.n + self.k, self.actuated_index.tolist(), self.passive_index.tolist()
        zd, zdd = ca.SX.sym("zd", N), ca.SX.sym("zdd", N)
        x, xd, xdd = (ca.SX.sym(s, self.m) for s in ("x", "xd", "xdd"))
        empty = ca.SX(0, 1)
        if any(isinstance(body, SubAssembly) for body in bodies):
            raise MechanismDeclarationError(f"{where}: takes bodies, not sub-assemblies (its "
                                            "joints are one configuration z: list their bodies)")
        energy = lagrangian_sums(
            self.name, (z, zd, empty, empty), lambda *_: bodies, None, gravity,
            None if potential is None else (lambda *_: potential))
        L, theta, names, values = energy.L, energy.theta, energy.names, energy.values
        W_theta = ca.cse(wrench(L, z, zd, zdd))
        W = ca.substitute(W_theta, theta, ca.DM(values)) if names else W_theta
        L = ca.substitute(L, theta, ca.DM(values)) if names else L
        #: The bodies' non-zero inertial parameters, as :attr:`Mechanism.inertial_parameters`.
        self.inertial_parameters = MappingProxyType(dict(zip(names, values)))
        G = ca.jacobian(phi, z)
        A, B = G[:, pas], -G[:, act]
        psi = ca.vertcat(phi, fk - x)
        J = ca.jacobian(psi, z)
        if ca.sprank(J) < N:  # (CasADi's rootfinder refuses it, with a traceback)
            raise MechanismDeclarationError(
                f"{where}: the platform coordinates and the loops do not determine the joints "
                "(structurally): the platform or its coordinates cannot be this robot's")
        bias = ca.jtimes(ca.mtimes(J, zd), z, zd)  # d/dt (J ż) at z̈ = 0
        norms = ca.sqrt(ca.sum2(G * G))
        fn = ca.Function
        xz, xz_names = [x, z], ["x", "q"]
        F_A, F_B, F_J = (fn(label, xz, [value], xz_names, [label])
                         for label, value in (("A", A), ("B", B), ("J", J)))
        F_bias, F_W = fn("J_bias", [z, zd], [bias]), fn("wrench", [z, zd, zdd], [W])
        drawing = None
        if skeleton:
            lines = [ca.horzcat(*[as_column(point) for point in line]).T for line in skeleton]
            drawing = fn("skeleton", xz, lines, xz_names, [f"line{k}" for k in range(len(lines))])

        # The composed quantities, linear solves in MX (as the (x, q) form's).
        X, Xd, Xdd, Xddd = (ca.MX.sym(s, self.m) for s in ("x", "xd", "xdd", "xddd"))
        Z = ca.MX.sym("z", N)
        J_ = F_J(X, Z)
        lift = ca.MX(self.k, 1)
        Zd = ca.solve(J_, ca.vertcat(lift, Xd))
        Zdd = ca.solve(J_, ca.vertcat(lift, Xdd) - F_bias(Z, Zd))
        W_ = F_W(Z, Zd, Zdd)
        mu = ca.solve(F_A(X, Z).T, W_[pas])
        tau = W_[act] + ca.mtimes(F_B(X, Z).T, mu)
        tau_rate = ca.jtimes(tau, ca.vertcat(X, Xd, Xdd, Z), ca.vertcat(Xd, Xdd, Xddd, Zd))
        motion, motion_names = [X, Xd, Xdd, Z], ["x", "xd", "xdd", "q"]
        F_W_theta = fn("inertial_wrench", [x, xd, xdd, z, zd, zdd, theta],
                       [W_theta[pas], W_theta[act]],
                       ["x", "xd", "xdd", "q", "qd", "qdd", "theta"], ["W_p", "W_b"])
        self.functions = DescriptorFunctions(
            closure=fn("closure", xz, [psi], xz_names, ["f"]),
            platform=fn("platform", [z], [fk], ["q"], ["x"]),
            A=F_A, B=F_B, G=fn("G", xz, [G], xz_names, ["G"]),
            type2_jacobian=fn("type2_jacobian", xz, [A / ca.repmat(norms, 1, self.k)],
                              xz_names, ["A"]),
            J=F_J, det_B=fn("det_B", [X, Z], [ca.det(J_)], xz_names, ["det_B"]),
            J_bias=F_bias, wrench=F_W,
            inertial_wrench=F_W_theta, inertial_wrench_calls=F_W_theta,
            energy=fn("energy", [z, zd], [ca.cse(ca.dot(zd, ca.gradient(L, zd)) - L)]),
            rates=fn("rates", motion, [Zd, Zdd], motion_names, ["qd", "qdd"]),
            inverse_dynamics=fn("inverse_dynamics", motion, [Zd, Zdd, W_[pas], W_[act], mu, tau],
                                motion_names, ["qd", "qdd", "W_p", "W_b", "lambda", "tau"]),
            torque_rate=fn("torque_rate", [X, Xd, Xdd, Xddd, Z], [tau_rate],
                           ["x", "xd", "xdd", "xddd", "q"], ["tau_rate"]),
            passive_joints=fn("passive_joints", xz, [z[pas]], xz_names, ["passive"]),
            skeleton=drawing,
        )
        #: Newton's method on ``Ψ(x, z) = 0`` for ``z``: ``(x0 = z seed, p = x) → z``; it
        #: does not raise on failure (check ``stats()["success"]``).
        self.newton = ca.rootfinder("descriptor_ik", "newton", {"x": z, "p": x, "g": psi},
                                    {"error_on_fail": False, "abstol": 1e-12, "max_iter": 50,
                                     "show_eval_warnings": False})

    def _closed(self, z: np.ndarray, labels: tuple[str, ...], where: str) -> np.ndarray:
        """The configuration nearest ``z`` that closes the loops (Gauss–Newton, minimum
        norm steps): a reference given in part, or rounded, is made exact."""
        G, closure = self.functions.G, self.functions.closure
        x = np.zeros(self.m)
        tolerance = 1e-13 * max(1.0, float(np.abs(z).max()))
        for _ in range(50):
            residual = np.asarray(closure(x, z), float).ravel()[:self.k]
            if np.max(np.abs(residual)) < tolerance:
                return z
            step = np.linalg.lstsq(np.asarray(G(x, z), float), -residual, rcond=None)[0]
            z = z + step
        worst = int(np.argmax(np.abs(residual)))
        label = labels[worst] if worst < len(labels) else f"closure row {worst}"
        raise MechanismDeclarationError(
            f"{where}: the reference configuration does not close the loops ({label} is "
            f"{residual[worst]:.3g} off): give one in the working mode (a keyframe, or "
            "'reference')")

    # ---------------------------------------------------------------- constructors

    @classmethod
    def of_mechanism(cls, mechanism, at) -> "DescriptorMechanism":
        """A declared (x, q) mechanism written in this form: ``z = (q, x)``, its passive
        joints its platform coordinates, ``φ = f(x, q)``, ``FK(z) = x``, the same bodies
        (and payload), gravity and springs; the working mode of the joints at pose ``at``.
        (A check of this form's machinery on any declared robot: the same A, the same
        torques through other equations.)"""
        d = mechanism._declaration
        if d["bodies"] is None:
            raise MechanismDeclarationError(f"mechanism {mechanism.name!r} declares a Lagrangian, "
                                            "not bodies: its descriptor form needs bodies")
        n, m = mechanism.n, mechanism.m
        z = ca.SX.sym("z", n + m)
        q, x = z[:n], z[n:]
        # (a sub-assembly's copies listed body by body: this form derives them inlined)
        bodies = [part for item in d["bodies"](x, q) for part in (
            item.expanded(x, q) if isinstance(item, SubAssembly) else [item])]
        if mechanism.payload is not None:
            bodies.append(mechanism.payload.body(*mechanism.platform_frame(x)))
        potential = None if d["potential"] is None else ca.SX(d["potential"](x, q))
        skeleton = None if d["skeleton"] is None else d["skeleton"](x, q)
        at = np.asarray(at, float).ravel()
        return cls(mechanism.name, z, [*mechanism.joint_coordinates, *mechanism.platform_coordinates],
                   mechanism.joint_coordinates, as_column(d["closure"](x, q)), x,
                   mechanism.platform_coordinates, bodies, d["gravity"],
                   np.concatenate([mechanism.inverse_kinematics(at), at]), skeleton=skeleton,
                   angular_coordinates=d["angular_coordinates"],
                   characteristic_length=mechanism.characteristic_length,
                   parameters=dict(mechanism.parameters), potential=potential)

    @classmethod
    def from_mjcf(cls, source: str | Path, platform: str, actuated: Sequence[str],
                  coordinates: Sequence[str], **options) -> "DescriptorMechanism":
        """A mechanism read from an MJCF file: :func:`~optsing.mechanism.mjcf_tree.mjcf_mechanism`."""
        from .mjcf_tree import mjcf_mechanism

        return mjcf_mechanism(source, platform, actuated, coordinates, **options)

    # ---------------------------------------------------------------- numpy wrappers

    def __repr__(self) -> str:
        return (f"DescriptorMechanism({self.name!r}, x={list(self.platform_coordinates)}, "
                f"q={list(self.joint_coordinates)}, p={list(self.passive_joint_names)})")

    def actuated_joints(self, q) -> np.ndarray:
        """The actuated joints of configurations ``z`` (shape (n+k,) or (N, n+k)); a CasADi
        column gives its rows."""
        if isinstance(q, (ca.SX, ca.MX, ca.DM)):
            return q[self.actuated_index.tolist()]
        return np.asarray(q, float)[..., self.actuated_index]

    def platform(self, q) -> np.ndarray:
        """``x = FK(z)``. Shape (m,) or (N, m)."""
        return evaluate(self.functions.platform, q)

    def closure(self, x, q) -> np.ndarray:
        """``Ψ(x, z) = (φ(z), FK(z) − x)``. Shape (k+m,) or (N, k+m)."""
        return evaluate(self.functions.closure, x, q)

    def A(self, x, q) -> np.ndarray:
        """``∂φ/∂p``. Shape (k, k) or (N, k, k)."""
        return evaluate(self.functions.A, x, q, kind="matrix")

    def B(self, x, q) -> np.ndarray:
        """``−∂φ/∂q``. Shape (k, n) or (N, k, n)."""
        return evaluate(self.functions.B, x, q, kind="matrix")

    def twist_jacobian(self, x, q) -> np.ndarray:
        """``A`` with each closure row scaled to a unit row of ``∂φ/∂z`` (full rank at Type-2
        poses): its singular values do not depend on how the closures are written. Shape
        (k, k) or (N, k, k)."""
        return evaluate(self.functions.type2_jacobian, x, q, kind="matrix")

    def det_A(self, x, q):
        """``det A``; zero on the Type-2 locus. A float or shape (N,)."""
        det = np.linalg.det(self.A(x, q))
        return float(det) if np.ndim(det) == 0 else det

    def det_B(self, x, q):
        """``det J``: zero on the Type-1 locus (the (x, q) form's ``det B``). A float or (N,)."""
        return self._type1(x, q)[0]

    def type1_measure(self, x, q):
        """The smallest singular value of ``J`` with its rows scaled to unit length: 0 at a
        Type-1 pose. A float or shape (N,)."""
        return self._type1(x, q)[1]

    def _type1(self, x, q):
        """``(det J, Type-1 measure)`` from one evaluation of ``J``."""
        J = evaluate(self.functions.J, x, q, kind="matrix")
        det = np.linalg.det(J)
        norms = np.linalg.norm(J, axis=-1, keepdims=True)
        J = J / np.where(norms > 0, norms, 1.0)  # (a row that vanishes is a singular row)
        measure = np.linalg.svd(J, compute_uv=False)[..., -1]
        return (float(det), float(measure)) if np.ndim(det) == 0 else (det, measure)

    def in_working_mode(self, x, q):
        """True: the working mode is the reference configuration's, kept by continuation."""
        return True if np.ndim(x) == 1 else np.ones(np.shape(x)[0], dtype=bool)

    def joint_velocity(self, x, xd, q) -> np.ndarray:
        """``ż`` with ``J ż = (0, ẋ)``. Shape (n+k,) or (N, n+k)."""
        zero = np.zeros_like(np.asarray(xd, float))
        return evaluate(self.functions.rates, x, xd, zero, q, all_outputs=True)[0]

    def joint_acceleration(self, x, xd, xdd, q) -> np.ndarray:
        """``z̈``. Shape (n+k,) or (N, n+k)."""
        return evaluate(self.functions.rates, x, xd, xdd, q, all_outputs=True)[1]

    def platform_wrench(self, x, xd, xdd, q, qd, qdd) -> np.ndarray:
        """The passive joints' ``W_p``. Shape (k,) or (N, k)."""
        return evaluate(self.functions.wrench, q, qd, qdd)[..., self.passive_index]

    def joint_wrench(self, x, xd, xdd, q, qd, qdd) -> np.ndarray:
        """The actuated joints' ``W_b``. Shape (n,) or (N, n)."""
        return evaluate(self.functions.wrench, q, qd, qdd)[..., self.actuated_index]

    def _inverse_dynamics(self, x, xd, xdd, q) -> dict[str, np.ndarray]:
        function = self.functions.inverse_dynamics
        with np.errstate(all="ignore"):
            outputs = evaluate(function, x, xd, xdd, q, all_outputs=True)
        return dict(zip(function.name_out(), outputs))

    def multipliers(self, x, xd, xdd, q) -> np.ndarray:
        """``μ = A⁻ᵀ W_p``. Shape (k,) or (N, k)."""
        return self._inverse_dynamics(x, xd, xdd, q)["lambda"]

    def torque(self, x, xd, xdd, q) -> np.ndarray:
        """``τ = W_b + Bᵀ μ``; undefined (inf or NaN) exactly on the Type-2 locus. Shape (n,)
        or (N, n)."""
        return self._inverse_dynamics(x, xd, xdd, q)["tau"]

    def torque_rate(self, x, xd, xdd, xddd, q) -> np.ndarray:
        """``dτ/dt`` along a motion with jerk ``xddd``. Shape (n,) or (N, n)."""
        with np.errstate(all="ignore"):
            return evaluate(self.functions.torque_rate, x, xd, xdd, xddd, q)

    def energy(self, x, xd, q, qd):
        """``T + V``, J. A float or shape (N,)."""
        return evaluate(self.functions.energy, q, qd, kind="scalar")

    def passive_joint_values(self, x, q) -> np.ndarray:
        """The passive joints ``p``, in the order of :attr:`passive_joint_names`."""
        return np.asarray(q, float)[..., self.passive_index]

    def skeleton(self, x, q) -> list[np.ndarray]:
        """Polylines drawing the mechanism at one configuration (empty if none)."""
        if self.functions.skeleton is None:
            return []
        outputs = self.functions.skeleton.call([np.asarray(x, float), np.asarray(q, float)])
        return [np.asarray(o, dtype=float) for o in outputs]

    def with_payload(self, payload):
        """Refused: a payload goes into the MJCF file (a body on the platform)."""
        raise MechanismDeclarationError(
            f"mechanism {self.name!r} is read from MJCF: put the payload in the file, as a body")

    # ---------------------------------------------------------------- along a trajectory

    def inverse_dynamics_along(self, trajectory, t):
        """Inverse kinematics and dynamics of a trajectory on a time grid, as
        :meth:`optsing.Mechanism.inverse_dynamics_along`: a
        :class:`~optsing.mechanism.MotionSamples` whose ``q, qd, qdd`` are the actuated
        joints', with the whole configurations in ``configuration``."""
        from . import MotionSamples

        t = np.asarray(t, dtype=float).ravel()
        x, xd, xdd = (np.atleast_2d(trajectory(t, k)).reshape(t.size, self.m) for k in range(3))
        z = self.joint_path(x, what="motion")
        out = self._inverse_dynamics(x, xd, xdd, z)
        act = self.actuated_index
        return MotionSamples(
            t=t, x=x, xd=xd, xdd=xdd, q=z[:, act], qd=out["qd"][:, act], qdd=out["qdd"][:, act],
            tau=out["tau"], det_A=np.atleast_1d(self.det_A(x, z)),
            det_B=np.atleast_1d(self.det_B(x, z)), passive=self.passive_joint_values(x, z),
            configuration=z)

