"""Declare a parallel mechanism once; derive its kinematics and dynamics with CasADi.

A non-redundant parallel manipulator is declared by its platform coordinates
``x ∈ R^m``, its actuated joint coordinates ``q ∈ R^n`` (``n = m``), the closure
equations ``f(x, q) = 0``, and either a list of bodies (point masses, planar or
spatial rigid bodies whose poses are expressions of ``x`` and ``q``) or a
Lagrangian ``L(x, ẋ, q, q̇)`` written with no passive joint variables. From that
declaration this module derives, symbolically and once (DESIGN.md §1):

.. math::

    A = \\partial f/\\partial x, \\qquad B = -\\partial f/\\partial q, \\qquad
    A \\dot x = B \\dot q, \\qquad A \\ddot x + c(x, \\dot x, q, \\dot q) = B \\ddot q,

    W_p = \\frac{d}{dt}\\frac{\\partial L}{\\partial \\dot x} - \\frac{\\partial L}{\\partial x},
    \\qquad
    W_b = \\frac{d}{dt}\\frac{\\partial L}{\\partial \\dot q} - \\frac{\\partial L}{\\partial q},
    \\qquad A^T \\lambda = W_p, \\qquad \\tau = W_b + B^T \\lambda,

and the descriptor form used by forward simulation: with ``z = (x, q)``,
``W_z = M(z) z̈ + h(z, ż)`` and the constraint Jacobian ``G = ∂f/∂z = [A, −B]``.

Only this module declares the model's symbols. Everything it derives is a named
:class:`casadi.Function` in :attr:`Mechanism.functions`; the methods of
:class:`Mechanism` are numpy-friendly wrappers around them that accept one pose
(shape ``(m,)``) or a batch (shape ``(N, m)``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence, Union

import casadi as ca
import numpy as np

from .errors import (
    InputError,
    MechanismDeclarationError,
    Type1SingularityError,
    UnreachablePoseError,
)
from .trajectory import Trajectory

__all__ = [
    "PointMass",
    "PlanarRigidBody",
    "RigidBody",
    "WorkingMode",
    "Mechanism",
    "MechanismFunctions",
    "MotionSamples",
]

logger = logging.getLogger(__name__)

Expression = Union[ca.SX, float]


# --------------------------------------------------------------------------------------
# Bodies: the building blocks of a Lagrangian
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PointMass:
    """A point mass whose position is an expression of ``x`` and ``q``.

    Parameters
    ----------
    mass : float
        Mass, kg.
    position : casadi.SX or sequence
        Position in the base frame, m. Shape (2,) in a planar mechanism, (3,) in a
        spatial one.
    name : str, optional
    """

    mass: float
    position: Expression
    name: str = ""

    def kinetic_energy(self, velocity_of: Callable[[ca.SX], ca.SX]) -> ca.SX:
        v = velocity_of(_column(self.position))
        return 0.5 * self.mass * ca.dot(v, v)

    def potential_energy(self, gravity: ca.DM | None) -> ca.SX:
        return _gravity_potential(self.mass, _column(self.position), gravity)


@dataclass(frozen=True)
class PlanarRigidBody:
    """A rigid body moving in the plane.

    Parameters
    ----------
    mass : float
        Mass, kg.
    inertia : float
        Moment of inertia about the centre of mass, normal to the plane, kg·m².
    com : casadi.SX or sequence
        Centre of mass, m. Shape (2,).
    angle : casadi.SX
        Orientation angle in the plane, rad (any expression whose time derivative
        is the body's angular velocity, e.g. ``atan2`` of a link's direction).
    name : str, optional
    """

    mass: float
    inertia: float
    com: Expression
    angle: Expression
    name: str = ""

    def kinetic_energy(self, velocity_of: Callable[[ca.SX], ca.SX]) -> ca.SX:
        v = velocity_of(_column(self.com))
        omega = velocity_of(_column(self.angle))
        return 0.5 * self.mass * ca.dot(v, v) + 0.5 * self.inertia * omega[0] ** 2

    def potential_energy(self, gravity: ca.DM | None) -> ca.SX:
        return _gravity_potential(self.mass, _column(self.com), gravity)


@dataclass(frozen=True)
class RigidBody:
    """A rigid body moving in space.

    Parameters
    ----------
    mass : float
        Mass, kg.
    inertia : array_like
        Inertia tensor about the centre of mass in the body frame, kg·m². Shape (3, 3).
    com : casadi.SX or sequence
        Centre of mass in the base frame, m. Shape (3,).
    rotation : casadi.SX
        Rotation matrix from body to base frame, an expression of ``x`` and ``q``.
        Shape (3, 3). The body angular velocity is ``vee(Rᵀ Ṙ)``.
    name : str, optional
    """

    mass: float
    inertia: object
    com: Expression
    rotation: Expression
    name: str = ""

    def kinetic_energy(self, velocity_of: Callable[[ca.SX], ca.SX]) -> ca.SX:
        v = velocity_of(_column(self.com))
        R = ca.SX(self.rotation)
        if R.shape != (3, 3):
            raise MechanismDeclarationError(f"RigidBody {self.name!r}: rotation must be 3x3")
        R_dot = ca.reshape(velocity_of(ca.vec(R)), 3, 3)
        W = ca.mtimes(R.T, R_dot)  # skew-symmetric on the manifold
        omega = 0.5 * ca.vertcat(W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1])
        inertia = ca.DM(np.asarray(self.inertia, dtype=float))
        return 0.5 * self.mass * ca.dot(v, v) + 0.5 * ca.dot(omega, ca.mtimes(inertia, omega))

    def potential_energy(self, gravity: ca.DM | None) -> ca.SX:
        return _gravity_potential(self.mass, _column(self.com), gravity)


Body = Union[PointMass, PlanarRigidBody, RigidBody]


def _column(expr) -> ca.SX:
    if isinstance(expr, (list, tuple)):
        return ca.vertcat(*expr)
    return ca.SX(expr) if not isinstance(expr, ca.SX) else ca.vec(expr)


def _gravity_potential(mass: float, position: ca.SX, gravity: ca.DM | None) -> ca.SX:
    if gravity is None:
        return ca.SX(0)
    if gravity.numel() != position.numel():
        raise MechanismDeclarationError(
            f"gravity has {gravity.numel()} components but a body position has {position.numel()}"
        )
    return -mass * ca.dot(gravity, position)


# --------------------------------------------------------------------------------------
# Working mode
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WorkingMode:
    """An inverse-kinematics branch, declared as the signs of scalar functions.

    Parameters
    ----------
    name : str
        A label, used in messages.
    functions : callable
        ``functions(x, q)`` returns a sequence of scalar CasADi expressions, e.g. the
        elbow cross products of a 5R.
    signs : sequence of int
        The sign (+1 or −1) each function has in this mode.
    """

    name: str
    functions: Callable[[ca.SX, ca.SX], Sequence[Expression]]
    signs: tuple[int, ...]

    def __post_init__(self) -> None:
        signs = tuple(int(s) for s in self.signs)
        if any(s not in (-1, 1) for s in signs):
            raise MechanismDeclarationError(f"working mode {self.name!r}: signs must be +1 or -1")
        object.__setattr__(self, "signs", signs)


# --------------------------------------------------------------------------------------
# The derived functions
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MechanismFunctions:
    """The named CasADi Functions derived from a declaration.

    Inputs are named ``x, xd, xdd`` (platform coordinates and their first two time
    derivatives, shape (m,)) and ``q, qd, qdd`` (actuated joints, shape (n,)).

    Attributes
    ----------
    closure : ca.Function
        (x, q) -> f, shape (m,)
    A : ca.Function
        (x, q) -> ∂f/∂x, shape (m, m)
    B : ca.Function
        (x, q) -> −∂f/∂q, shape (m, n)
    det_A : ca.Function
        (x, q) -> det A
    det_B : ca.Function
        (x, q) -> det B
    closure_bias : ca.Function
        (x, xd, q, qd) -> c with A ẍ + c = B q̈
    joint_velocity : ca.Function
        (x, xd, q) -> q̇ = B⁻¹ A ẋ
    joint_acceleration : ca.Function
        (x, xd, xdd, q) -> q̈
    platform_wrench : ca.Function
        (x, xd, xdd, q, qd, qdd) -> W_p
    joint_wrench : ca.Function
        (x, xd, xdd, q, qd, qdd) -> W_b
    inverse_dynamics : ca.Function
        (x, xd, xdd, q) -> qd, qdd, W_p, W_b, lambda, tau
    torque_rate : ca.Function
        (x, xd, xdd, xddd, q) -> dτ/dt along the motion
    mass_matrix : ca.Function
        (x, q) -> M, shape (m+n, m+n)
    dynamic_bias : ca.Function
        (x, xd, q, qd) -> h with W_z = M z̈ + h
    constraint_jacobian : ca.Function
        (x, q) -> G = [A, −B], shape (m, m+n)
    lagrangian : ca.Function
        (x, xd, q, qd) -> L
    energy : ca.Function
        (x, xd, q, qd) -> E = żᵀ ∂L/∂ż − L
    rate_to_twist : ca.Function
        (x) -> E(x), parameter rates to twist, shape (m, m)
    twist_jacobian : ca.Function
        (x, q) -> A_t = A E⁻¹, shape (m, m)
    mode_values : ca.Function | None
        (x, q) -> working-mode functions
    closed_form_ik : ca.Function | None
        (x) -> q, the declared closed form
    skeleton : ca.Function | None
        (x, q) -> polylines (P, 2 or 3) that draw the mechanism
    """

    closure: ca.Function
    A: ca.Function
    B: ca.Function
    det_A: ca.Function
    det_B: ca.Function
    closure_bias: ca.Function
    joint_velocity: ca.Function
    joint_acceleration: ca.Function
    platform_wrench: ca.Function
    joint_wrench: ca.Function
    inverse_dynamics: ca.Function
    torque_rate: ca.Function
    mass_matrix: ca.Function
    dynamic_bias: ca.Function
    constraint_jacobian: ca.Function
    lagrangian: ca.Function
    energy: ca.Function
    rate_to_twist: ca.Function
    twist_jacobian: ca.Function
    mode_values: ca.Function | None
    closed_form_ik: ca.Function | None
    skeleton: ca.Function | None

    def __iter__(self):
        return (getattr(self, name) for name in self.__dataclass_fields__)


# --------------------------------------------------------------------------------------
# Sampled motion
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MotionSamples:
    """A motion evaluated by inverse kinematics and inverse dynamics on a time grid.

    Attributes
    ----------
    t : ndarray
        Times, s. Shape (N,).
    x, xd, xdd : ndarray
        Platform coordinates and their derivatives. Shape (N, m).
    q, qd, qdd : ndarray
        Actuated joint coordinates and their derivatives. Shape (N, n).
    tau : ndarray
        Input efforts (N·m for revolute, N for prismatic drives). Shape (N, n).
    det_A, det_B : ndarray
        Determinants of A and B. Shape (N,).
    """

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    det_A: np.ndarray
    det_B: np.ndarray


# --------------------------------------------------------------------------------------
# The mechanism
# --------------------------------------------------------------------------------------

class Mechanism:
    """A parallel mechanism, declared once, with its derived CasADi Functions.

    Parameters
    ----------
    name : str
        A label for reports.
    platform_coordinates : sequence of str
        Names of the platform coordinates ``x``, length m.
    joint_coordinates : sequence of str
        Names of the actuated joint coordinates ``q``, length n = m.
    closure : callable
        ``closure(x, q)`` returns the m closure equations ``f(x, q)`` as CasADi
        expressions (a sequence or a column).
    bodies : callable, optional
        ``bodies(x, q)`` returns a sequence of :class:`PointMass`,
        :class:`PlanarRigidBody` or :class:`RigidBody` whose poses are expressions of
        ``x`` and ``q``. Give either ``bodies`` or ``lagrangian``.
    lagrangian : callable, optional
        ``lagrangian(x, xd, q, qd)`` returns ``L = T − V`` as a CasADi scalar.
    gravity : sequence of float, optional
        Gravitational acceleration in the base frame, m/s² (e.g. ``(0, 0, -9.81)``),
        used with ``bodies``. Shape matches the bodies' positions.
    potential : callable, optional
        ``potential(x, q)``: an extra potential energy (springs), J, used with ``bodies``.
    working_mode : WorkingMode, optional
        The inverse-kinematics branch that poses must lie in.
    inverse_kinematics : callable, optional
        ``inverse_kinematics(x)`` returns ``q`` in the working mode as CasADi
        expressions (a closed form); NaN where the pose is out of reach. Without it,
        Newton's method on the closure is used from ``joint_seed``.
    joint_seed : sequence of float, optional
        Starting point of Newton's method, shape (n,).
    rate_to_twist : callable, optional
        ``rate_to_twist(x)`` returns the matrix ``E(x)`` (the paper's D) mapping
        parameter rates ``ẋ`` to twist coordinates, shape (m, m). Identity by default.
        Type-2 singularities are ``det(A E⁻¹) = 0``; ``det E = 0`` is a singularity of
        the parametrisation.
    characteristic_length : float, optional
        Length L, m, by which angular components are scaled when a direction mixes
        metres and radians, so that condition coefficients are comparable: reported
        directions ``t_s`` have unit length in the metric ``diag(1 or L)``.
    angular_coordinates : sequence of str, optional
        Names of the platform coordinates that are angles (rad).
    parameters : mapping, optional
        The numeric parameters the declaration was built with, for reports.
    type1_tolerance : float, optional
        A pose is taken as Type-1 singular when :meth:`type1_measure` is below this
        value.
    skeleton : callable, optional
        ``skeleton(x, q)`` returns polylines, each a sequence of points (CasADi
        expressions of ``x`` and ``q``), that draw the mechanism (plots, animations).

    Examples
    --------
    A point mass on a linear drive (``x = q``, so ``τ = m (ẍ − g)``):

    >>> import casadi as ca
    >>> mech = Mechanism(
    ...     "slider", ["x"], ["q"],
    ...     closure=lambda x, q: x - q,
    ...     bodies=lambda x, q: [PointMass(2.0, x)],
    ...     gravity=[-9.81],
    ...     inverse_kinematics=lambda x: x,
    ... )
    >>> float(mech.torque([0.1], [0.0], [1.0], [0.1])[0])
    21.62
    """

    def __init__(
        self,
        name: str,
        platform_coordinates: Sequence[str],
        joint_coordinates: Sequence[str],
        closure: Callable[[ca.SX, ca.SX], Sequence[Expression] | ca.SX],
        *,
        bodies: Callable[[ca.SX, ca.SX], Sequence[Body]] | None = None,
        lagrangian: Callable[[ca.SX, ca.SX, ca.SX, ca.SX], Expression] | None = None,
        gravity: Sequence[float] | None = None,
        potential: Callable[[ca.SX, ca.SX], Expression] | None = None,
        working_mode: WorkingMode | None = None,
        inverse_kinematics: Callable[[ca.SX], Sequence[Expression] | ca.SX] | None = None,
        joint_seed: Sequence[float] | None = None,
        rate_to_twist: Callable[[ca.SX], ca.SX] | None = None,
        characteristic_length: float = 1.0,
        angular_coordinates: Sequence[str] = (),
        parameters: Mapping[str, object] | None = None,
        type1_tolerance: float = 1e-9,
        skeleton: Callable[[ca.SX, ca.SX], Sequence[Sequence[Expression]]] | None = None,
    ) -> None:
        self.name = str(name)
        self.platform_coordinates = tuple(str(c) for c in platform_coordinates)
        self.joint_coordinates = tuple(str(c) for c in joint_coordinates)
        self.m = len(self.platform_coordinates)
        self.n = len(self.joint_coordinates)
        if self.m == 0 or self.m != self.n:
            raise MechanismDeclarationError(
                f"mechanism {self.name!r}: a non-redundant mechanism needs as many actuated "
                f"joints as platform coordinates (got m={self.m}, n={self.n})"
            )
        if (bodies is None) == (lagrangian is None):
            raise MechanismDeclarationError(
                f"mechanism {self.name!r}: give exactly one of 'bodies' and 'lagrangian'"
            )
        if lagrangian is not None and (gravity is not None or potential is not None):
            raise MechanismDeclarationError(
                f"mechanism {self.name!r}: 'gravity' and 'potential' go with 'bodies'; "
                "a Lagrangian includes its potential"
            )
        if not (characteristic_length > 0):
            raise MechanismDeclarationError("characteristic_length must be positive")
        self.working_mode = working_mode
        self.characteristic_length = float(characteristic_length)
        unknown = set(angular_coordinates) - set(self.platform_coordinates)
        if unknown:
            raise MechanismDeclarationError(f"angular_coordinates {sorted(unknown)} are not "
                                            "platform coordinates")
        #: Per platform coordinate: 1 for a length, L for an angle (see characteristic_length).
        self.coordinate_scale = np.array([
            self.characteristic_length if name in angular_coordinates else 1.0
            for name in self.platform_coordinates
        ])
        self.parameters = dict(parameters or {})
        self.type1_tolerance = float(type1_tolerance)
        self.joint_seed = None if joint_seed is None else np.asarray(joint_seed, float).ravel()
        if self.joint_seed is not None and self.joint_seed.size != self.n:
            raise MechanismDeclarationError(f"joint_seed must have {self.n} entries")
        if inverse_kinematics is None and self.joint_seed is None:
            raise MechanismDeclarationError(
                f"mechanism {self.name!r}: give a closed-form 'inverse_kinematics' or a "
                "'joint_seed' for Newton's method"
            )
        #: True when the platform coordinates' rates are the twist (``E = I``).
        self.rates_are_twist = rate_to_twist is None
        self.functions = self._derive(
            closure, bodies, lagrangian, gravity, potential, inverse_kinematics, rate_to_twist,
            skeleton,
        )
        self._newton = None if inverse_kinematics is not None else self._build_newton()

    def __repr__(self) -> str:
        return (
            f"Mechanism({self.name!r}, x={list(self.platform_coordinates)}, "
            f"q={list(self.joint_coordinates)})"
        )

    # ---------------------------------------------------------------- derivation

    def _derive(
        self, closure, bodies, lagrangian, gravity, potential, ik, rate_to_twist, skeleton
    ):
        m, n = self.m, self.n
        x, xd, xdd = (ca.SX.sym(s, m) for s in ("x", "xd", "xdd"))
        q, qd, qdd = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
        z, zd, zdd = ca.vertcat(x, q), ca.vertcat(xd, qd), ca.vertcat(xdd, qdd)
        self._symbols = {"x": x, "xd": xd, "q": q, "qd": qd}

        f = _column(closure(x, q))
        if f.shape != (m, 1):
            raise MechanismDeclarationError(
                f"mechanism {self.name!r}: closure must return {m} equations, got {f.numel()}"
            )
        A = ca.jacobian(f, x)
        B = -ca.jacobian(f, q)
        # d/dt (A ẋ − B q̇) = A ẍ − B q̈ + c,   c = ∂(A ẋ − B q̇)/∂z · ż
        c = ca.jtimes(ca.mtimes(A, xd) - ca.mtimes(B, qd), z, zd)

        if lagrangian is not None:
            L = ca.SX(lagrangian(x, xd, q, qd))
        else:
            g = None if gravity is None else ca.DM(np.asarray(gravity, float).ravel())

            def velocity_of(expr: ca.SX) -> ca.SX:
                return ca.jtimes(expr, z, zd)

            T = ca.SX(0)
            V = ca.SX(0) if potential is None else ca.SX(potential(x, q))
            body_list = list(bodies(x, q))
            if not body_list:
                raise MechanismDeclarationError(f"mechanism {self.name!r}: no bodies declared")
            for body in body_list:
                T += body.kinetic_energy(velocity_of)
                V += body.potential_energy(g)
            L = T - V
        if L.numel() != 1:
            raise MechanismDeclarationError(f"mechanism {self.name!r}: the Lagrangian must be scalar")

        p = ca.gradient(L, zd)
        M = ca.jacobian(p, zd)
        h = ca.jtimes(p, z, zd) - ca.gradient(L, z)
        W = ca.mtimes(M, zdd) + h
        W_p, W_b = W[:m], W[m:]
        energy = ca.dot(zd, p) - L
        G = ca.horzcat(A, -B)

        fn = ca.Function
        xq, xq_names = [x, q], ["x", "q"]
        state, state_names = [x, xd, q, qd], ["x", "xd", "q", "qd"]
        full, full_names = [x, xd, xdd, q, qd, qdd], ["x", "xd", "xdd", "q", "qd", "qdd"]
        F_A = fn("A", xq, [A], xq_names, ["A"])
        F_B = fn("B", xq, [B], xq_names, ["B"])
        F_c = fn("closure_bias", state, [c], state_names, ["c"])
        F_Wp = fn("platform_wrench", full, [ca.cse(W_p)], full_names, ["W_p"])
        F_Wb = fn("joint_wrench", full, [ca.cse(W_b)], full_names, ["W_b"])

        # The composed quantities: linear solves in MX, so that they scale to 6 DOF.
        X, Xd, Xdd = (ca.MX.sym(s, m) for s in ("x", "xd", "xdd"))
        Q = ca.MX.sym("q", n)
        A_, B_ = F_A(X, Q), F_B(X, Q)
        Qd = ca.solve(B_, ca.mtimes(A_, Xd))
        Qdd = ca.solve(B_, ca.mtimes(A_, Xdd) + F_c(X, Xd, Q, Qd))
        Wp_, Wb_ = F_Wp(X, Xd, Xdd, Q, Qd, Qdd), F_Wb(X, Xd, Xdd, Q, Qd, Qdd)
        lam = ca.solve(A_.T, Wp_)
        tau = Wb_ + ca.mtimes(B_.T, lam)
        Xddd = ca.MX.sym("xddd", m)
        tau_rate = ca.jtimes(tau, ca.vertcat(X, Xd, Xdd, Q), ca.vertcat(Xd, Xdd, Xddd, Qd))

        if rate_to_twist is None:
            E = ca.SX.eye(m)
        else:
            E = ca.SX(rate_to_twist(x))
            if E.shape != (m, m):
                raise MechanismDeclarationError(f"rate_to_twist must return a {m}x{m} matrix")
        F_E = fn("rate_to_twist", [x], [E], ["x"], ["E"])
        A_t = ca.solve(F_E(X).T, A_.T).T

        mode_values = None
        if self.working_mode is not None:
            values = _column(self.working_mode.functions(x, q))
            if values.numel() != len(self.working_mode.signs):
                raise MechanismDeclarationError(
                    f"working mode {self.working_mode.name!r}: {values.numel()} functions "
                    f"but {len(self.working_mode.signs)} signs"
                )
            mode_values = fn("mode_values", xq, [values], xq_names, ["values"])
        closed_form = None
        if ik is not None:
            q_of_x = _column(ik(x))
            if q_of_x.shape != (n, 1):
                raise MechanismDeclarationError(f"inverse_kinematics must return {n} joints")
            closed_form = fn("inverse_kinematics", [x], [q_of_x], ["x"], ["q"])
        drawing = None
        if skeleton is not None:
            lines = [ca.horzcat(*[_column(point) for point in line]).T for line in skeleton(x, q)]
            drawing = fn("skeleton", xq, lines, xq_names, [f"line{k}" for k in range(len(lines))])

        return MechanismFunctions(
            closure=fn("closure", xq, [f], xq_names, ["f"]),
            A=F_A,
            B=F_B,
            det_A=fn("det_A", xq, [ca.det(A)], xq_names, ["det_A"]),
            det_B=fn("det_B", xq, [ca.det(B)], xq_names, ["det_B"]),
            closure_bias=F_c,
            joint_velocity=fn("joint_velocity", [X, Xd, Q], [Qd], ["x", "xd", "q"], ["qd"]),
            joint_acceleration=fn(
                "joint_acceleration", [X, Xd, Xdd, Q], [Qdd], ["x", "xd", "xdd", "q"], ["qdd"]
            ),
            platform_wrench=F_Wp,
            joint_wrench=F_Wb,
            inverse_dynamics=fn(
                "inverse_dynamics",
                [X, Xd, Xdd, Q],
                [Qd, Qdd, Wp_, Wb_, lam, tau],
                ["x", "xd", "xdd", "q"],
                ["qd", "qdd", "W_p", "W_b", "lambda", "tau"],
            ),
            torque_rate=fn(
                "torque_rate", [X, Xd, Xdd, Xddd, Q], [tau_rate],
                ["x", "xd", "xdd", "xddd", "q"], ["tau_rate"],
            ),
            mass_matrix=fn("mass_matrix", xq, [ca.cse(M)], xq_names, ["M"]),
            dynamic_bias=fn("dynamic_bias", state, [ca.cse(h)], state_names, ["h"]),
            constraint_jacobian=fn("constraint_jacobian", xq, [G], xq_names, ["G"]),
            lagrangian=fn("lagrangian", state, [L], state_names, ["L"]),
            energy=fn("energy", state, [ca.cse(energy)], state_names, ["E"]),
            rate_to_twist=F_E,
            twist_jacobian=fn("twist_jacobian", [X, Q], [A_t], ["x", "q"], ["A_t"]),
            mode_values=mode_values,
            closed_form_ik=closed_form,
            skeleton=drawing,
        )

    def _build_newton(self) -> ca.Function:
        x, q = self._symbols["x"], self._symbols["q"]
        f = self.functions.closure(x, q)
        return ca.rootfinder(
            "newton_ik",
            "newton",
            {"x": q, "p": x, "g": f},
            {"error_on_fail": False, "abstol": 1e-12, "max_iter": 50},
        )

    # ---------------------------------------------------------------- numpy wrappers

    def closure(self, x, q) -> np.ndarray:
        """Closure residual ``f(x, q)``. Shape (m,) or (N, m)."""
        return _evaluate(self.functions.closure, x, q)

    def A(self, x, q) -> np.ndarray:
        """``A = ∂f/∂x``. Shape (m, m) or (N, m, m)."""
        return _evaluate(self.functions.A, x, q, kind="matrix")

    def B(self, x, q) -> np.ndarray:
        """``B = −∂f/∂q``. Shape (m, n) or (N, m, n)."""
        return _evaluate(self.functions.B, x, q, kind="matrix")

    def det_A(self, x, q):
        """``det A``; zero on the Type-2 locus. A float or shape (N,)."""
        return _evaluate(self.functions.det_A, x, q, kind="scalar")

    def det_B(self, x, q):
        """``det B``; zero on the Type-1 locus. A float or shape (N,)."""
        return _evaluate(self.functions.det_B, x, q, kind="scalar")

    def twist_jacobian(self, x, q) -> np.ndarray:
        """``A_t = A E(x)⁻¹``, acting on the twist. Shape (m, m) or (N, m, m)."""
        return _evaluate(self.functions.twist_jacobian, x, q, kind="matrix")

    def joint_velocity(self, x, xd, q) -> np.ndarray:
        """``q̇ = B⁻¹ A ẋ``. Shape (n,) or (N, n)."""
        return _evaluate(self.functions.joint_velocity, x, xd, q)

    def joint_acceleration(self, x, xd, xdd, q) -> np.ndarray:
        """``q̈ = B⁻¹ (A ẍ + c)`` from the second derivative of the closure. Shape (n,) or (N, n)."""
        return _evaluate(self.functions.joint_acceleration, x, xd, xdd, q)

    def platform_wrench(self, x, xd, xdd, q, qd, qdd) -> np.ndarray:
        """``W_p = d/dt ∂L/∂ẋ − ∂L/∂x``. Shape (m,) or (N, m)."""
        return _evaluate(self.functions.platform_wrench, x, xd, xdd, q, qd, qdd)

    def joint_wrench(self, x, xd, xdd, q, qd, qdd) -> np.ndarray:
        """``W_b = d/dt ∂L/∂q̇ − ∂L/∂q``. Shape (n,) or (N, n)."""
        return _evaluate(self.functions.joint_wrench, x, xd, xdd, q, qd, qdd)

    def multipliers(self, x, xd, xdd, q) -> np.ndarray:
        """``λ = A⁻ᵀ W_p`` (paper eq. 2). Shape (m,) or (N, m)."""
        return self._inverse_dynamics(x, xd, xdd, q)["lambda"]

    def torque(self, x, xd, xdd, q) -> np.ndarray:
        """Input efforts ``τ = W_b + Bᵀ λ`` (paper eqs. 1, 6). Shape (n,) or (N, n).

        Undefined (inf or NaN) exactly on the Type-2 locus, where ``A`` is singular.
        """
        return self._inverse_dynamics(x, xd, xdd, q)["tau"]

    def torque_rate(self, x, xd, xdd, xddd, q) -> np.ndarray:
        """``dτ/dt`` along a motion with jerk ``xddd`` (NaN where A is singular). Shape (n,) or (N, n)."""
        try:
            return _evaluate(self.functions.torque_rate, x, xd, xdd, xddd, q)
        except RuntimeError:
            rows = [np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, xd, xdd, xddd, q)]
            N = max(r.shape[0] for r in rows)
            out = np.full((N, self.n), np.nan)
            for i in range(N):
                try:
                    out[i] = _evaluate(self.functions.torque_rate, *(r[min(i, r.shape[0] - 1)] for r in rows))
                except RuntimeError:
                    pass
            return out if np.ndim(x) == 2 else out[0]

    def mass_matrix(self, x, q) -> np.ndarray:
        """Mass matrix ``M = ∂²L/∂ż²`` of the descriptor form, ``z = (x, q)``. Shape (m+n, m+n)."""
        return _evaluate(self.functions.mass_matrix, x, q, kind="matrix")

    def dynamic_bias(self, x, xd, q, qd) -> np.ndarray:
        """``h`` with ``W_z = M z̈ + h`` (Coriolis, centrifugal, gravity). Shape (m+n,)."""
        return _evaluate(self.functions.dynamic_bias, x, xd, q, qd)

    def constraint_jacobian(self, x, q) -> np.ndarray:
        """``G = ∂f/∂z = [A, −B]``. Shape (m, m+n) or (N, m, m+n)."""
        return _evaluate(self.functions.constraint_jacobian, x, q, kind="matrix")

    def energy(self, x, xd, q, qd):
        """Mechanical energy ``E = żᵀ ∂L/∂ż − L`` (``T + V``), J. A float or shape (N,)."""
        return _evaluate(self.functions.energy, x, xd, q, qd, kind="scalar")

    def _inverse_dynamics(self, x, xd, xdd, q) -> dict[str, np.ndarray]:
        function = self.functions.inverse_dynamics
        try:
            outputs = _evaluate(function, x, xd, xdd, q, all_outputs=True)
        except RuntimeError:
            # A linear solve failed: some pose is (numerically) on the Type-2 locus.
            # Evaluate pose by pose; where A cannot be solved, λ and τ are undefined.
            outputs = self._inverse_dynamics_rows(x, xd, xdd, q)
        return dict(zip(function.name_out(), outputs))

    def _inverse_dynamics_rows(self, x, xd, xdd, q) -> list[np.ndarray]:
        function = self.functions.inverse_dynamics
        rows = [np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, xd, xdd, q)]
        N = max(r.shape[0] for r in rows)
        rows = [np.broadcast_to(r, (N, r.shape[1])) for r in rows]
        outputs = [np.full((N, function.size1_out(k)), np.nan) for k in range(function.n_out())]
        for i in range(N):
            try:
                values = _evaluate(function, *(r[i] for r in rows), all_outputs=True)
            except RuntimeError:
                # q̇ and q̈ need only B: keep them, leave λ and τ undefined.
                values = [self.joint_velocity(rows[0][i], rows[1][i], rows[3][i]),
                          self.joint_acceleration(*(r[i] for r in rows))]
            for k, value in enumerate(values):
                outputs[k][i] = value
        if np.ndim(x) == 1:
            return [o[0] for o in outputs]
        return outputs

    # ---------------------------------------------------------------- inverse kinematics

    def inverse_kinematics(self, x, seed=None) -> np.ndarray:
        """Joint coordinates of a pose in the working mode.

        Uses the declared closed form, else Newton's method on the closure from
        ``seed`` (default: the declared ``joint_seed``).

        Parameters
        ----------
        x : array_like
            Platform pose. Shape (m,).
        seed : array_like, optional
            Starting point for Newton's method. Shape (n,).

        Returns
        -------
        ndarray
            Shape (n,).

        Raises
        ------
        UnreachablePoseError
            No solution in the working mode.
        Type1SingularityError
            The solution is (numerically) on the Type-1 locus, ``det B = 0``, where
            working modes meet.
        """
        x = _pose(x, self.m)
        qs, ok = self._solve_ik(x[None, :], seed)
        if not ok[0]:
            raise UnreachablePoseError(
                f"pose {_fmt(x)} of {self.name!r} is out of reach{self._in_mode()}"
            )
        return qs[0]

    def joint_path(self, xs, what: str = "path") -> np.ndarray:
        """Inverse kinematics along an ordered sequence of poses (a sampled path).

        Newton's method continues from the previous sample. The path must stay in the
        working mode and away from Type-1 singularities between samples: a sign change
        of ``det B``, a sample near ``det B = 0``, or a pose that becomes unreachable
        after a reachable one (a working mode's reachable set is bounded by the Type-1
        locus) raises :class:`Type1SingularityError`.

        Parameters
        ----------
        xs : array_like
            Poses in path order. Shape (N, m).
        what : str, optional
            What the poses sample, for the messages (``"path"``, ``"motion"``).

        Returns
        -------
        ndarray
            Shape (N, n).
        """
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        if xs.shape[1] != self.m:
            raise UnreachablePoseError(f"poses must have {self.m} coordinates, got {xs.shape[1]}")
        qs, ok = self._solve_ik(xs, None)
        if not ok[0]:
            raise UnreachablePoseError(
                f"pose {_fmt(xs[0])} of {self.name!r} is out of reach{self._in_mode()}"
            )
        if not ok.all():
            k = int(np.argmin(ok))
            raise Type1SingularityError(
                f"the {what} of {self.name!r} leaves the reachable set{self._in_mode()} "
                f"between {_fmt(xs[k - 1])} and {_fmt(xs[k])}: it reaches a Type-1 "
                "singularity (a leg at the end of its reach) there"
            )
        det_B = np.atleast_1d(self.det_B(xs, qs))
        flips = np.nonzero(np.sign(det_B[1:]) != np.sign(det_B[:-1]))[0]
        if flips.size:
            k = int(flips[0])
            raise Type1SingularityError(
                f"the {what} of {self.name!r} crosses a Type-1 singularity (det B = 0) between "
                f"{_fmt(xs[k])} and {_fmt(xs[k + 1])}"
            )
        return qs

    def per_drive(self, value, name: str) -> np.ndarray | None:
        """A limit for every drive: a scalar or a sequence of n positive numbers.

        Returns None for None; raises :class:`InputError` naming ``name`` otherwise.
        """
        if value is None:
            return None
        try:
            array = np.broadcast_to(np.asarray(value, dtype=float), (self.n,)).copy()
        except ValueError:
            raise InputError(f"{name}: {np.size(value)} values for {self.n} drives") from None
        if np.any(array <= 0) or not np.all(np.isfinite(array)):
            raise InputError(f"{name} must be positive numbers")
        return array

    def type1_measure(self, x, q):
        """Distance-like measure to the Type-1 locus: 0 there, at most 1. Float or (N,).

        The smallest singular value of ``B`` after each closure equation is scaled to a
        unit row of ``G = [A, −B]`` (which keeps full rank at Type-2 poses): it does
        not depend on how the closure equations are scaled.
        """
        batch = np.ndim(x) == 2
        G = np.asarray(self.constraint_jacobian(x, q)).reshape(-1, self.m, self.m + self.n)
        row_norms = np.linalg.norm(G, axis=2, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            B = -G[:, :, self.m :] / row_norms
        measure = np.linalg.svd(np.nan_to_num(B), compute_uv=False)[:, -1]
        return measure if batch else float(measure[0])

    def in_working_mode(self, x, q):
        """Whether ``(x, q)`` has the working mode's signs (True when no mode is declared).

        A bool for one pose, shape (N,) for a batch.
        """
        batch = np.ndim(x) == 2
        if self.functions.mode_values is None:
            inside = np.ones(np.atleast_2d(x).shape[0], dtype=bool)
        else:
            values = np.atleast_2d(_evaluate(self.functions.mode_values, x, q))
            inside = np.all(np.sign(values) == np.asarray(self.working_mode.signs), axis=1)
        return inside if batch else bool(inside[0])

    def _solve_ik(self, xs: np.ndarray, seed) -> tuple[np.ndarray, np.ndarray]:
        """Candidate joints for poses ``xs`` (N, m) and which of them are valid (N,).

        A candidate is valid when it is finite, closes the loop and lies in the working
        mode. A valid-looking candidate on the Type-1 locus raises.
        """
        if self.functions.closed_form_ik is not None:
            qs = np.atleast_2d(_evaluate(self.functions.closed_form_ik, xs))
        else:
            qs = np.full((xs.shape[0], self.n), np.nan)
            start = self.joint_seed if seed is None else np.asarray(seed, float).ravel()
            for k, x in enumerate(xs):
                q = np.asarray(self._newton(start, x), dtype=float).ravel()
                if self._newton.stats()["success"]:
                    qs[k] = start = q
        ok = np.all(np.isfinite(qs), axis=1)
        safe = np.where(ok[:, None], qs, 0.0)
        residual = np.max(np.abs(np.atleast_2d(self.closure(xs, safe))), axis=1)
        ok &= residual <= 1e-9 * np.maximum(1.0, np.max(np.abs(xs), axis=1))
        measure = self.type1_measure(xs, safe)
        singular = ok & (measure < self.type1_tolerance)
        if singular.any():
            k = int(np.argmax(singular))
            raise Type1SingularityError(
                f"pose {_fmt(xs[k])} of {self.name!r} is at a Type-1 singularity "
                f"(Type-1 measure {measure[k]:.1e} below {self.type1_tolerance:.0e})"
            )
        ok &= self.in_working_mode(xs, safe)
        return qs, ok

    def reachable(self, xs) -> tuple[np.ndarray, np.ndarray]:
        """Inverse kinematics of independent poses, without raising (for workspace maps).

        Parameters
        ----------
        xs : array_like
            Shape (N, m).

        Returns
        -------
        q : ndarray
            Shape (N, n); NaN rows where the pose is out of reach in the working mode
            or on the Type-1 locus.
        ok : ndarray of bool
            Shape (N,).
        """
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        if self.functions.closed_form_ik is None:
            rows = [self._solve_ik_or_none(x) for x in xs]
            ok = np.array([r is not None for r in rows])
            qs = np.array([r if r is not None else np.full(self.n, np.nan) for r in rows])
            return qs, ok
        try:
            qs, ok = self._solve_ik(xs, None)
        except Type1SingularityError:
            ok_rows = [self._solve_ik_or_none(x) is not None for x in xs]
            qs, ok = np.atleast_2d(_evaluate(self.functions.closed_form_ik, xs)), np.array(ok_rows)
        qs = np.where(ok[:, None], qs, np.nan)
        return qs, ok

    def _solve_ik_or_none(self, x: np.ndarray) -> np.ndarray | None:
        try:
            qs, ok = self._solve_ik(x[None, :], None)
        except Type1SingularityError:
            return None
        return qs[0] if ok[0] else None

    def skeleton(self, x, q) -> list[np.ndarray]:
        """The declared drawing of the mechanism at one pose: polylines of points.

        Returns
        -------
        list of ndarray
            Each of shape (P, 2) or (P, 3), m; empty if no skeleton was declared.
        """
        if self.functions.skeleton is None:
            return []
        outputs = self.functions.skeleton.call([np.asarray(x, float), np.asarray(q, float)])
        return [np.asarray(o, dtype=float) for o in outputs]

    def _in_mode(self) -> str:
        return "" if self.working_mode is None else f" in working mode {self.working_mode.name!r}"

    # ---------------------------------------------------------------- along a trajectory

    def inverse_dynamics_along(self, trajectory: Trajectory, t) -> MotionSamples:
        """Inverse kinematics and inverse dynamics of a trajectory on a time grid.

        Parameters
        ----------
        trajectory : Trajectory
            Platform motion, ``dof == m``.
        t : array_like
            Increasing times in ``[0, trajectory.duration]``, s. Shape (N,).

        Returns
        -------
        MotionSamples
            The torque is inf or NaN at a sample exactly on the Type-2 locus.
        """
        if trajectory.dof != self.m:
            raise UnreachablePoseError(
                f"trajectory has {trajectory.dof} coordinates, {self.name!r} has {self.m}"
            )
        t = np.asarray(t, dtype=float).ravel()
        x, xd, xdd = (np.atleast_2d(trajectory(t, k)) for k in range(3))
        q = self.joint_path(x)
        with np.errstate(all="ignore"):
            out = self._inverse_dynamics(x, xd, xdd, q)
        return MotionSamples(
            t=t,
            x=x,
            xd=xd,
            xdd=xdd,
            q=q,
            qd=out["qd"],
            qdd=out["qdd"],
            tau=out["tau"],
            det_A=np.atleast_1d(self.det_A(x, q)),
            det_B=np.atleast_1d(self.det_B(x, q)),
        )


# --------------------------------------------------------------------------------------
# Evaluation helpers
# --------------------------------------------------------------------------------------


def _pose(x, m: int) -> np.ndarray:
    x = np.asarray(x, dtype=float).ravel()
    if x.size != m:
        raise UnreachablePoseError(f"a pose has {m} coordinates, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise UnreachablePoseError(f"pose {_fmt(x)} is not finite")
    return x


def _fmt(x) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in np.ravel(x)) + ")"


def _evaluate(function: ca.Function, *args, kind: str = "vector", all_outputs: bool = False):
    """Call a CasADi Function on one point (1-D inputs) or a batch (2-D inputs, rows).

    ``kind`` says what every output is: ``"scalar"`` (a float, or shape (N,)),
    ``"vector"`` (shape (k,) or (N, k)) or ``"matrix"`` (shape (r, c) or (N, r, c)).
    """
    arrays = [np.asarray(a, dtype=float) for a in args]
    batch = [a.shape[0] for a in arrays if a.ndim == 2]
    N = max(batch) if batch else None
    columns = [a.T if a.ndim == 2 else a.reshape(-1, 1) for a in arrays]
    raw = function.call(columns)
    shaped = []
    for k, value in enumerate(raw):
        rows, cols = function.size_out(k)
        value = np.asarray(value, dtype=float).reshape(rows, N or 1, cols).transpose(1, 0, 2)
        if kind == "scalar":
            value = value.reshape(-1)
        elif kind == "vector":
            value = value.reshape(value.shape[0], -1)
        shaped.append(value if N is not None else (float(value[0]) if kind == "scalar" else value[0]))
    return shaped if all_outputs else shaped[0]
