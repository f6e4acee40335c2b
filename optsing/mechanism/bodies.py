"""Body kinds and the working mode: the pieces a mechanism declaration is made of.

A declaration lists bodies (:class:`PointMass`, :class:`PlanarRigidBody`,
:class:`RigidBody`) whose poses are CasADi expressions of the platform coordinates
``x`` and the actuated joints ``q``; each body contributes its kinetic and potential
energy to the Lagrangian that :mod:`optsing.mechanism.derive` differentiates. A
:class:`SubAssembly` is a copy of bodies the mechanism repeats (a leg), declared once in
coordinates of its own, so that the derivation differentiates it once and calls it for
each copy. A :class:`WorkingMode` names the inverse-kinematics branch poses must lie in.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, replace
from typing import Callable, Sequence, Union

import casadi as ca
import numpy as np

from ..errors import MechanismDeclarationError

__all__ = ["PointMass", "PlanarRigidBody", "RigidBody", "Payload", "SubAssembly", "WorkingMode",
           "Body", "Expression", "as_column"]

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
    keep_zeros : bool, optional
        List the mass in :meth:`inertial` even where zero (a payload's).
    """

    mass: float
    position: Expression
    name: str = ""
    keep_zeros: bool = False

    def inertial(self) -> tuple[tuple[str, float], ...]:
        """The body's inertial parameters that are not zero, ``(name, value)``: those the
        dynamics are linear in (:func:`optsing.mechanism.derive.derive` makes them
        symbolic)."""
        return _nonzero((("mass", self.mass),), self.keep_zeros)

    def with_inertial(self, values: dict[str, ca.SX]) -> "PointMass":
        """The same body with the named inertial parameters replaced (by symbols)."""
        return replace(self, mass=values.get("mass", 0.0))

    def kinetic_energy(self, velocity_of: Callable[[ca.SX], ca.SX]) -> ca.SX:
        v = velocity_of(as_column(self.position))
        return 0.5 * self.mass * ca.dot(v, v)

    def potential_energy(self, gravity: ca.DM | None) -> ca.SX:
        return _gravity_potential(self.mass, as_column(self.position), gravity)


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
    keep_zeros : bool, optional
        As for :class:`PointMass`.
    """

    mass: float
    inertia: float
    com: Expression
    angle: Expression
    name: str = ""
    keep_zeros: bool = False

    def inertial(self) -> tuple[tuple[str, float], ...]:
        """Mass and moment of inertia, where not zero (see :meth:`PointMass.inertial`)."""
        return _nonzero((("mass", self.mass), ("I", self.inertia)), self.keep_zeros)

    def with_inertial(self, values: dict[str, ca.SX]) -> "PlanarRigidBody":
        return replace(self, mass=values.get("mass", 0.0), inertia=values.get("I", 0.0))

    def kinetic_energy(self, velocity_of: Callable[[ca.SX], ca.SX]) -> ca.SX:
        v = velocity_of(as_column(self.com))
        omega = velocity_of(as_column(self.angle))
        return 0.5 * self.mass * ca.dot(v, v) + 0.5 * self.inertia * omega[0] ** 2

    def potential_energy(self, gravity: ca.DM | None) -> ca.SX:
        return _gravity_potential(self.mass, as_column(self.com), gravity)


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
    keep_zeros : bool, optional
        As for :class:`PointMass`.
    """

    mass: float
    inertia: object
    com: Expression
    rotation: Expression
    name: str = ""
    keep_zeros: bool = False

    def inertial(self) -> tuple[tuple[str, float], ...]:
        """Mass and the inertia tensor's entries ``I_xx, I_yy, I_zz, I_xy, I_xz, I_yz``
        (body frame), where not zero (see :meth:`PointMass.inertial`)."""
        if isinstance(self.inertia, ca.SX):
            raise MechanismDeclarationError(f"RigidBody {self.name!r}: inertia must be numbers")
        I = np.asarray(self.inertia, dtype=float)
        if I.shape != (3, 3):
            raise MechanismDeclarationError(f"RigidBody {self.name!r}: inertia must be 3x3")
        I = 0.5 * (I + I.T)  # the kinetic energy sees only the symmetric part
        return _nonzero((("mass", self.mass), *((f"I_{'xyz'[i]}{'xyz'[j]}", I[i, j])
                                                  for i, j in _TENSOR_ENTRIES)), self.keep_zeros)

    def with_inertial(self, values: dict[str, ca.SX]) -> "RigidBody":
        I = ca.SX.zeros(3, 3)
        for i, j in _TENSOR_ENTRIES:
            I[i, j] = I[j, i] = values.get(f"I_{'xyz'[i]}{'xyz'[j]}", 0.0)
        return replace(self, mass=values.get("mass", 0.0), inertia=I)

    def kinetic_energy(self, velocity_of: Callable[[ca.SX], ca.SX]) -> ca.SX:
        v = velocity_of(as_column(self.com))
        R = ca.SX(self.rotation)
        if R.shape != (3, 3):
            raise MechanismDeclarationError(f"RigidBody {self.name!r}: rotation must be 3x3")
        R_dot = ca.reshape(velocity_of(ca.vec(R)), 3, 3)
        W = ca.mtimes(R.T, R_dot)  # skew-symmetric on the manifold
        omega = 0.5 * ca.vertcat(W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1])
        inertia = (self.inertia if isinstance(self.inertia, ca.SX)
                   else ca.DM(np.asarray(self.inertia, dtype=float)))
        return 0.5 * self.mass * ca.dot(v, v) + 0.5 * ca.dot(omega, ca.mtimes(inertia, omega))

    def potential_energy(self, gravity: ca.DM | None) -> ca.SX:
        return _gravity_potential(self.mass, as_column(self.com), gravity)


Body = Union[PointMass, PlanarRigidBody, RigidBody]


@dataclass(frozen=True, eq=False)
class Payload:
    """A load carried by the platform, as the body :meth:`body` makes of it.

    Parameters
    ----------
    mass : float
        kg, at least 0 (a planner's model may assume none and still vary it).
    com : sequence of float, optional
        Its centre of mass in the platform's frame, m (shape (2,) on a planar platform,
        (3,) on a spatial one); at the platform's reference point by default. A point
        platform (one that declares no orientation, e.g. a 5R's tool point) takes none.
    inertia : float or array_like, optional
        About its centre of mass: kg·m² normal to the plane on a planar platform, a 3x3
        tensor in the platform's frame on a spatial one; 0 by default. A point platform
        takes none.
    """

    mass: float
    com: tuple[float, ...] = ()
    inertia: object = 0.0

    NAME = "payload"

    def body(self, position: ca.SX, orientation: ca.SX | None) -> Body:
        """The payload on a platform at ``position`` with ``orientation`` (None: a point;
        a scalar angle: planar; a 3x3 rotation matrix, platform to base: spatial)."""
        if not (np.isfinite(self.mass) and self.mass >= 0):
            raise MechanismDeclarationError(f"payload: mass must be at least 0, got {self.mass}")
        position = as_column(position)
        try:
            com = np.asarray(self.com, dtype=float).ravel()
            inertia = np.asarray(self.inertia, dtype=float)
        except (TypeError, ValueError):
            raise MechanismDeclarationError("payload: com and inertia must be numbers") from None
        if orientation is None:
            if com.size or np.any(inertia != 0):
                raise MechanismDeclarationError(
                    "payload: this platform is a point (no orientation): give only a mass")
            return PointMass(self.mass, position, self.NAME, keep_zeros=True)
        orientation = ca.SX(orientation)
        if orientation.shape == (1, 1):
            if com.size not in (0, 2) or inertia.size != 1:
                raise MechanismDeclarationError(
                    "payload: on a planar platform com has 2 entries and inertia is a number")
            c, s = ca.cos(orientation), ca.sin(orientation)
            offset = ca.vertcat(c * com[0] - s * com[1], s * com[0] + c * com[1]) if com.size else 0
            return PlanarRigidBody(self.mass, float(inertia.reshape(-1)[0]), position + offset,
                                   orientation, self.NAME, keep_zeros=True)
        if com.size not in (0, 3) or (inertia.size != 1 and inertia.shape != (3, 3)) or (
                inertia.size == 1 and float(inertia.reshape(-1)[0]) != 0):
            raise MechanismDeclarationError(
                "payload: on a spatial platform com has 3 entries and inertia is a 3x3 tensor")
        tensor = np.zeros((3, 3)) if inertia.size == 1 else inertia
        offset = ca.mtimes(orientation, ca.DM(com)) if com.size else 0
        return RigidBody(self.mass, tensor, position + offset, orientation, self.NAME,
                         keep_zeros=True)


@dataclass(frozen=True)
class SubAssembly:
    """One copy of a group of bodies that a mechanism repeats (a leg), in the list that
    ``bodies(x, q)`` returns.

    The copy's bodies are declared once, as a function of the platform coordinates, the
    copy's own actuated joints and the numbers that set one copy apart from another
    (where it sits on the base). Since the Lagrangian is a sum over bodies, so is the
    wrench:

    .. math::

        W = W_{\\text{rest}}(z, \\dot z, \\ddot z) + \\sum_i
            S_i^T\\, W_{\\text{copy}}(x, \\dot x, \\ddot x, q_i, \\dot q_i, \\ddot q_i;\\,
            \\gamma_i, \\theta_i),

    ``S_i`` picking ``(x, q_i)`` out of ``z``: the derivation builds ``W_copy`` once, as
    one CasADi Function, and calls it for each copy that shares ``bodies`` (instead of
    differentiating the same expressions once per copy). Everything else (the mass
    matrix, the energy, the Lagrangian) sees the copies' bodies as if they had been
    listed one by one (:meth:`expanded`).

    Parameters
    ----------
    name : str
        The copy's name: its bodies' inertial parameters are named
        ``"<body>_<name>.<parameter>"`` (``m7_1.mass`` for body ``m7`` of copy ``1``).
    bodies : callable
        ``bodies(x, q, constants)`` returns the copy's bodies (:class:`PointMass`,
        :class:`PlanarRigidBody`, :class:`RigidBody`, with names) as CasADi expressions
        of ``x`` (the platform coordinates, shape (m,)), ``q`` (the copy's own joints,
        shape (k,)) and ``constants`` (shape (c,)) only; the copies that share this
        callable share one Function.
    joints : sequence of int
        The copy's joints: their indices in the mechanism's ``q``, length k.
    constants : sequence of float
        The copy's constants, length c (may be empty).

    Examples
    --------
    Two point masses, each carried by its own drive ``q_i`` at height ``c_i`` above
    the platform's ``x`` (a toy, to show the form):

    >>> import casadi as ca
    >>> def carriage(x, q, c):
    ...     return [PointMass(1.0, ca.vertcat(x[0] + q[0], c[0]), "cart")]
    >>> copies = [SubAssembly(str(i), carriage, [i], [0.5 * i]) for i in (0, 1)]
    >>> [body.name for body in copies[1].expanded(ca.SX.sym("x", 2), ca.SX.sym("q", 2))]
    ['cart_1']
    """

    name: str
    bodies: Callable[[ca.SX, ca.SX, ca.SX], Sequence[Body]]
    joints: tuple[int, ...]
    constants: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        where = f"sub-assembly {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise MechanismDeclarationError("a sub-assembly needs a non-empty name")
        if not callable(self.bodies):
            raise MechanismDeclarationError(f"{where}: bodies must be a callable (x, q, constants)")
        try:
            joints = tuple(operator.index(j) for j in self.joints)
            constants = tuple(float(c) for c in self.constants)
            if any(isinstance(j, bool) for j in self.joints):
                raise TypeError
        except (TypeError, ValueError):
            raise MechanismDeclarationError(
                f"{where}: joints must be integers and constants numbers") from None
        if not joints or len(set(joints)) != len(joints) or min(joints) < 0:
            raise MechanismDeclarationError(
                f"{where}: joints must be distinct indices of q, at least one, got {joints}")
        if not all(np.isfinite(constants)):
            raise MechanismDeclarationError(f"{where}: constants must be finite")
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "constants", constants)

    def declared(self, x, q, constants) -> list[Body]:
        """The copy's bodies on the given expressions, checked: ``bodies(x, q, constants)``."""
        where = f"sub-assembly {self.name!r}"
        listed = list(self.bodies(x, q, constants))
        if not listed:
            raise MechanismDeclarationError(f"{where}: no bodies declared")
        if not all(isinstance(body, (PointMass, PlanarRigidBody, RigidBody)) for body in listed):
            raise MechanismDeclarationError(
                f"{where}: bodies must return point masses and rigid bodies (no sub-assemblies)")
        return listed

    def expanded(self, x, q) -> list[Body]:
        """The copy's bodies on the mechanism's ``x`` and ``q`` (shape (n,)), named
        ``"<body>_<name>"``: what the copy is, listed body by body."""
        if max(self.joints) >= q.numel():
            raise MechanismDeclarationError(
                f"sub-assembly {self.name!r}: joints {self.joints} are not all indices of the "
                f"{q.numel()} joints")
        listed = self.declared(x, q[list(self.joints)], ca.SX(ca.DM(list(self.constants))))
        return [replace(body, name=f"{body.name or f'body{k}'}_{self.name}")
                for k, body in enumerate(listed)]


def as_column(expr) -> ca.SX:
    """A declared expression as CasADi SX: a sequence stacked, an SX matrix as a column."""
    if isinstance(expr, (list, tuple)):
        return ca.vertcat(*expr)
    return ca.SX(expr) if not isinstance(expr, ca.SX) else ca.vec(expr)


#: The independent entries of a symmetric 3x3 inertia tensor, diagonal first.
_TENSOR_ENTRIES = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def _nonzero(pairs, keep_mass: bool = False) -> tuple[tuple[str, float], ...]:
    """The ``(name, value)`` pairs that are not zero, and with ``keep_mass`` the mass even
    where zero (a payload's, which the planner's model may leave at 0 and still vary)."""
    return tuple((name, float(value)) for name, value in pairs
                 if float(value) != 0.0 or (keep_mass and name == "mass"))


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
