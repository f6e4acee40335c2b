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

Only this package declares the model's symbols. Everything it derives is a named
:class:`casadi.Function` in :attr:`Mechanism.functions`; the methods of
:class:`Mechanism` are numpy-friendly wrappers around them that accept one pose
(shape ``(m,)``) or a batch (shape ``(N, m)``). A mechanism may also declare its
passive-joint angles as expressions of ``(x, q)``, for reports and joint limits
(:meth:`Mechanism.passive_joint_values`).

The package: :mod:`~optsing.mechanism.bodies` (body kinds, working mode),
:mod:`~optsing.mechanism.lagrangian` (the bodies' Lagrangian and its wrench, a
sub-assembly's once), :mod:`~optsing.mechanism.derive` (declaration → named CasADi Functions),
:mod:`~optsing.mechanism.kinematics` (closed-form / Newton inverse kinematics, reach,
Type-1) and this façade, :class:`Mechanism`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from ..errors import MechanismDeclarationError, UnreachablePoseError
from ..trajectory import Trajectory
from .bodies import (Body, Expression, Payload, PlanarRigidBody, PointMass, RigidBody, SubAssembly,
                     WorkingMode)
from .mjcf import MjcfDescription, PlatformReading
from .derive import MechanismFunctions, build_newton, derive, evaluate
from .kinematics import Kinematics
from .descriptor import DescriptorMechanism

__all__ = [
    "PointMass",
    "PlanarRigidBody",
    "RigidBody",
    "Payload",
    "SubAssembly",
    "WorkingMode",
    "Mechanism",
    "MechanismFunctions",
    "MotionSamples",
    "MjcfDescription",
    "PlatformReading",
    "DescriptorMechanism",
]

logger = logging.getLogger(__name__)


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
    passive : ndarray
        The declared passive-joint angles (:attr:`Mechanism.passive_joint_names`),
        rad. Shape (N, p); p = 0 when none are declared.
    configuration : ndarray, optional
        What the mechanism's methods take for ``q``, where that is more than ``q``: all
        the joints of a :class:`~optsing.mechanism.descriptor.DescriptorMechanism`.
        Shape (N, n + k); None for a mechanism in (x, q) form.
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
    passive: np.ndarray
    configuration: np.ndarray | None = None

    @property
    def configurations(self) -> np.ndarray:
        """What the mechanism's methods take for ``q`` at each sample: ``configuration``,
        or else ``q``."""
        return self.q if self.configuration is None else self.configuration


class Mechanism(Kinematics):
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
        ``x`` and ``q``, and of :class:`SubAssembly` copies (bodies the mechanism
        repeats, such as identical legs: derived once, called per copy). Give either
        ``bodies`` or ``lagrangian``.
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
    passive_joints : callable, optional
        ``passive_joints(x, q)`` returns a mapping from names to the passive-joint
        angles, rad, each a scalar CasADi expression of ``x`` and ``q`` (e.g. a 5R's
        elbow angles). They are outputs for reports and limits, not coordinates of
        the dynamics. None declared by default.
    mjcf : MjcfDescription, optional
        The mechanism as MJCF, for MuJoCo (``engine: mujoco`` in a simulate config).
    platform_frame : callable, optional
        ``platform_frame(x)`` returns ``(position, orientation)`` of the platform's
        reference frame, expressions of ``x``: ``orientation`` None for a point platform
        (a 5R's tool point), a scalar angle for a planar one, a 3x3 rotation matrix
        (platform to base) for a spatial one. Needed to carry a payload.
    payload : Payload, optional
        A load on the platform, added to the bodies as ``payload`` (its inertial
        parameters ``payload.mass`` … then in :attr:`inertial_parameters`); needs
        ``platform_frame``. :meth:`with_payload` gives the same mechanism with another.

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

    #: The MJCF tree a mechanism was read from (:mod:`~optsing.mechanism.mjcf_tree`):
    #: None for a declared one.
    tree = None
    #: Why :attr:`mjcf` is None where a replay needs it (None: nothing to say).
    mjcf_missing = None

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
        passive_joints: Callable[[ca.SX, ca.SX], Mapping[str, Expression]] | None = None,
        mjcf: MjcfDescription | None = None,
        platform_frame: Callable[[ca.SX], tuple] | None = None,
        payload: Payload | None = None,
    ) -> None:
        #: What this mechanism was declared with (:meth:`with_payload` declares it again).
        self._declaration = {key: value for key, value in locals().items()
                             if key not in ("self", "__class__")}
        self.name = str(name)
        #: The mechanism as MJCF, with its mapping (None if not described).
        self.mjcf = mjcf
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
        #: The load the platform carries (None: none declared).
        self.payload = payload
        #: ``x -> (position, orientation)`` of the platform's frame (None: not declared).
        self.platform_frame = platform_frame
        if payload is not None:
            if platform_frame is None:
                raise MechanismDeclarationError(
                    f"mechanism {self.name!r} declares no platform_frame: it cannot carry a "
                    "payload")
            if bodies is None:
                raise MechanismDeclarationError(
                    f"mechanism {self.name!r}: a payload needs a mechanism declared by bodies")
            declared_bodies = bodies

            def bodies(x, q):
                return [*declared_bodies(x, q), payload.body(*platform_frame(x))]
        derived = derive(
            self.name, self.m, self.n, closure,
            bodies=bodies, lagrangian=lagrangian, gravity=gravity, potential=potential,
            working_mode=working_mode, inverse_kinematics=inverse_kinematics,
            rate_to_twist=rate_to_twist, skeleton=skeleton, passive_joints=passive_joints,
        )
        self.functions = derived.functions
        #: Names of the declared passive joints, in the order of :meth:`passive_joint_values`.
        self.passive_joint_names = derived.passive_joint_names
        #: The bodies' non-zero inertial parameters, ``{"<body>.<parameter>": value}``
        #: (kg, kg·m²), in the order of ``functions.inertial_wrench``'s ``theta``.
        #: Read-only: the numeric Functions have these values in them (another mass is
        #: another mechanism, e.g. ``paminsa(m_7=…)``).
        self.inertial_parameters = MappingProxyType(
            dict(zip(derived.inertial_names, derived.inertial_values)))
        self._newton = None if inverse_kinematics is not None else build_newton(
            self.functions.closure
        )

    @property
    def newton(self) -> ca.Function:
        """Newton's method on the closure, ``(x0 = q seed, p = x) → q`` (it does not raise
        on failure: check ``stats()["success"]``); what planners solve inside their
        problems when no closed form is declared."""
        if self._newton is None:
            self._newton = build_newton(self.functions.closure)
        return self._newton

    @property
    def kinematics(self) -> str:
        """How the joints follow the platform, as results say it."""
        if self.functions.closed_form_ik is not None:
            return "closed form"
        return "implicit (Newton)"

    @property
    def direction_scale(self) -> np.ndarray:
        """The metric of the null direction ``t_s``: :attr:`coordinate_scale`."""
        return self.coordinate_scale

    def actuated_joints(self, q):
        """The actuated joints of what the methods take for ``q``: ``q`` itself (a
        :class:`~optsing.mechanism.descriptor.DescriptorMechanism` picks them out of ``z``)."""
        return q

    def with_payload(self, payload: Payload | None) -> "Mechanism":
        """The same mechanism carrying ``payload`` instead of its own (None: no payload).

        Declared and derived again (its compiled functions are other cache entries: the
        payload is another body; other payload masses then share them, being inputs).
        """
        return Mechanism(**{**self._declaration, "payload": payload})

    def __repr__(self) -> str:
        return (
            f"Mechanism({self.name!r}, x={list(self.platform_coordinates)}, "
            f"q={list(self.joint_coordinates)})"
        )

    # ---------------------------------------------------------------- numpy wrappers

    def closure(self, x, q) -> np.ndarray:
        """Closure residual ``f(x, q)``. Shape (m,) or (N, m)."""
        return evaluate(self.functions.closure, x, q)

    def A(self, x, q) -> np.ndarray:
        """``A = ∂f/∂x``. Shape (m, m) or (N, m, m)."""
        return evaluate(self.functions.A, x, q, kind="matrix")

    def B(self, x, q) -> np.ndarray:
        """``B = −∂f/∂q``. Shape (m, n) or (N, m, n)."""
        return evaluate(self.functions.B, x, q, kind="matrix")

    def det_A(self, x, q):
        """``det A``; zero on the Type-2 locus. A float or shape (N,)."""
        return evaluate(self.functions.det_A, x, q, kind="scalar")

    def det_B(self, x, q):
        """``det B``; zero on the Type-1 locus. A float or shape (N,)."""
        return evaluate(self.functions.det_B, x, q, kind="scalar")

    def twist_jacobian(self, x, q) -> np.ndarray:
        """``A_t = A E(x)⁻¹``, acting on the twist. Shape (m, m) or (N, m, m)."""
        return evaluate(self.functions.twist_jacobian, x, q, kind="matrix")

    def joint_velocity(self, x, xd, q) -> np.ndarray:
        """``q̇ = B⁻¹ A ẋ``. Shape (n,) or (N, n)."""
        return evaluate(self.functions.joint_velocity, x, xd, q)

    def joint_acceleration(self, x, xd, xdd, q) -> np.ndarray:
        """``q̈ = B⁻¹ (A ẍ + c)`` from the second derivative of the closure. Shape (n,) or (N, n)."""
        return evaluate(self.functions.joint_acceleration, x, xd, xdd, q)

    def platform_wrench(self, x, xd, xdd, q, qd, qdd) -> np.ndarray:
        """``W_p = d/dt ∂L/∂ẋ − ∂L/∂x``. Shape (m,) or (N, m)."""
        return evaluate(self.functions.platform_wrench, x, xd, xdd, q, qd, qdd)

    def joint_wrench(self, x, xd, xdd, q, qd, qdd) -> np.ndarray:
        """``W_b = d/dt ∂L/∂q̇ − ∂L/∂q``. Shape (n,) or (N, n)."""
        return evaluate(self.functions.joint_wrench, x, xd, xdd, q, qd, qdd)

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
            return evaluate(self.functions.torque_rate, x, xd, xdd, xddd, q)
        except RuntimeError:
            rows = [np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, xd, xdd, xddd, q)]
            N = max(r.shape[0] for r in rows)
            out = np.full((N, self.n), np.nan)
            for i in range(N):
                try:
                    out[i] = evaluate(self.functions.torque_rate, *(r[min(i, r.shape[0] - 1)] for r in rows))
                except RuntimeError:
                    pass
            return out if np.ndim(x) == 2 else out[0]

    def mass_matrix(self, x, q) -> np.ndarray:
        """Mass matrix ``M = ∂²L/∂ż²`` of the descriptor form, ``z = (x, q)``. Shape (m+n, m+n)."""
        return evaluate(self.functions.mass_matrix, x, q, kind="matrix")

    def dynamic_bias(self, x, xd, q, qd) -> np.ndarray:
        """``h`` with ``W_z = M z̈ + h`` (Coriolis, centrifugal, gravity). Shape (m+n,)."""
        return evaluate(self.functions.dynamic_bias, x, xd, q, qd)

    def constraint_jacobian(self, x, q) -> np.ndarray:
        """``G = ∂f/∂z = [A, −B]``. Shape (m, m+n) or (N, m, m+n)."""
        return evaluate(self.functions.constraint_jacobian, x, q, kind="matrix")

    def energy(self, x, xd, q, qd):
        """Mechanical energy ``E = żᵀ ∂L/∂ż − L`` (``T + V``), J. A float or shape (N,)."""
        return evaluate(self.functions.energy, x, xd, q, qd, kind="scalar")

    def passive_joint_values(self, x, q) -> np.ndarray:
        """The declared passive-joint angles, rad, in the order of :attr:`passive_joint_names`.

        Parameters
        ----------
        x : array_like
            Platform pose, shape (m,), or poses, shape (N, m).
        q : array_like
            Actuated joints, shape (n,) or (N, n).

        Returns
        -------
        ndarray
            Shape (p,) or (N, p); p = 0 when none are declared.

        Examples
        --------
        >>> mech = Mechanism(
        ...     "slider", ["x"], ["q"],
        ...     closure=lambda x, q: x - q,
        ...     bodies=lambda x, q: [PointMass(2.0, x)],
        ...     inverse_kinematics=lambda x: x,
        ...     passive_joints=lambda x, q: {"twice": 2 * q[0]},
        ... )
        >>> mech.passive_joint_names
        ('twice',)
        >>> mech.passive_joint_values([[0.1], [0.2]], [[0.1], [0.2]]).tolist()
        [[0.2], [0.4]]
        """
        return evaluate(self.functions.passive_joints, x, q)

    def _inverse_dynamics(self, x, xd, xdd, q) -> dict[str, np.ndarray]:
        function = self.functions.inverse_dynamics
        try:
            outputs = evaluate(function, x, xd, xdd, q, all_outputs=True)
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
                values = evaluate(function, *(r[i] for r in rows), all_outputs=True)
            except RuntimeError:
                # q̇ and q̈ need only B: keep them, leave λ and τ undefined.
                values = [self.joint_velocity(rows[0][i], rows[1][i], rows[3][i]),
                          self.joint_acceleration(*(r[i] for r in rows))]
            for k, value in enumerate(values):
                outputs[k][i] = value
        if np.ndim(x) == 1:
            return [o[0] for o in outputs]
        return outputs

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
            passive=self.passive_joint_values(x, q),
        )
