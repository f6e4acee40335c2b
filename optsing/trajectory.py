"""Trajectories: one interface for every motion optsing produces or consumes.

A :class:`Trajectory` maps time to platform coordinates and their derivatives,
``traj(t, order)``; a :class:`GeometricPath` maps a path parameter ``s`` to
platform coordinates, ``path(s, order)``. A time law ``s(t)`` is a trajectory
with one degree of freedom, and :class:`PathTrajectory` composes a path with a
time law by the chain rule. Producers (reference laws, optimal control,
re-timing) return trajectories; consumers (inverse dynamics, certification,
plots) accept any of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.polynomial import Polynomial

from .errors import InputError

__all__ = [
    "Trajectory",
    "GeometricPath",
    "PolynomialLaw",
    "PiecewisePolynomialLaw",
    "PiecewisePolynomialTrajectory",
    "LinePath",
    "BowedPath",
    "PathTrajectory",
    "rest_to_rest_quintic",
]

#: Highest derivative order that every trajectory provides (jerk).
MAX_ORDER = 3


@runtime_checkable
class Trajectory(Protocol):
    """A motion ``t -> x(t)`` on ``[0, duration]``.

    ``traj(t, order)`` returns the ``order``-th time derivative (0 to 3). For a
    scalar ``t`` the result has shape ``(dof,)``; for an array of shape ``(N,)``
    it has shape ``(N, dof)``.
    """

    @property
    def duration(self) -> float: ...

    @property
    def dof(self) -> int: ...

    def __call__(self, t, order: int = 0) -> np.ndarray: ...


@runtime_checkable
class GeometricPath(Protocol):
    """A path ``s -> x(s)`` on ``s ∈ [0, 1]``; ``path(s, order)`` as for trajectories.

    A path is a value: it must not change once used (a planner keeps what it derived from
    it for later plans on it, :mod:`optsing.ocp.path_nodes`)."""

    @property
    def dof(self) -> int: ...

    def __call__(self, s, order: int = 0) -> np.ndarray: ...


def _check_order(order: int) -> None:
    if order not in range(MAX_ORDER + 1):
        raise InputError(f"derivative order must be 0..{MAX_ORDER}, got {order!r}")


def _shape_like(t, values: np.ndarray) -> np.ndarray:
    """Return ``values`` (shape (N, dof)) as (dof,) when ``t`` was a scalar."""
    return values[0] if np.ndim(t) == 0 else values


@dataclass(frozen=True)
class PolynomialLaw:
    """A scalar time law ``s(t) = Σ c_k t^k`` on ``[0, duration]``.

    Parameters
    ----------
    coefficients : sequence of float
        Ascending powers of ``t`` (``t`` in seconds). Shape (K+1,).
    duration : float
        Length of the time interval, s.
    name : str, optional
        A label for reports.

    Examples
    --------
    >>> law = PolynomialLaw([0.0, 0.0, 1.0], duration=1.0)
    >>> float(law(0.5)[0]), float(law(0.5, order=1)[0])
    (0.25, 1.0)
    """

    coefficients: tuple[float, ...]
    duration: float
    name: str = "polynomial"
    _polys: tuple[Polynomial, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        coefficients = tuple(float(c) for c in np.atleast_1d(self.coefficients))
        if not coefficients or not all(np.isfinite(coefficients)):
            raise InputError("polynomial coefficients must be a non-empty list of finite numbers")
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise InputError(f"duration must be a positive number, got {self.duration!r}")
        object.__setattr__(self, "coefficients", coefficients)
        object.__setattr__(self, "duration", float(self.duration))
        p = Polynomial(coefficients)
        object.__setattr__(self, "_polys", tuple(p.deriv(k) for k in range(MAX_ORDER + 1)))

    @property
    def dof(self) -> int:
        return 1

    def __call__(self, t, order: int = 0) -> np.ndarray:
        _check_order(order)
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        return _shape_like(t, self._polys[order](tt)[:, None])


@dataclass(frozen=True)
class PiecewisePolynomialLaw:
    """A scalar time law made of polynomial pieces, ``s(t) = Σ_k c_jk (t − t_j)^k`` on piece j.

    Parameters
    ----------
    breaks : sequence of float
        Increasing times ``t_0 = 0 < t_1 < ... < t_J``, s. Shape (J+1,).
    coefficients : array_like
        Per piece, ascending powers of the local time ``t − t_j``. Shape (J, K+1).
    name : str, optional

    Notes
    -----
    At a break the piece on its right is used (the last piece at the end time).

    Examples
    --------
    >>> law = PiecewisePolynomialLaw([0.0, 1.0, 2.0], [[0, 0, 1], [1, 2, -1]])
    >>> float(law(1.5)[0]), float(law(1.5, 1)[0])
    (1.75, 1.0)
    """

    breaks: tuple[float, ...]
    coefficients: tuple[tuple[float, ...], ...]
    name: str = "piecewise_polynomial"
    _tables: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        breaks = np.asarray(self.breaks, dtype=float).ravel()
        coefficients = np.atleast_2d(np.asarray(self.coefficients, dtype=float))
        if breaks.size < 2 or np.any(np.diff(breaks) <= 0) or breaks[0] != 0.0:
            raise InputError("breaks must increase strictly from 0")
        if coefficients.shape[0] != breaks.size - 1 or not np.all(np.isfinite(coefficients)):
            raise InputError("one finite row of coefficients per piece is needed")
        object.__setattr__(self, "breaks", tuple(breaks.tolist()))
        object.__setattr__(self, "coefficients", tuple(map(tuple, coefficients.tolist())))
        # Coefficients of every derivative, per piece (ascending powers), for Horner.
        tables = [coefficients]
        for _ in range(MAX_ORDER):
            previous = tables[-1]
            if previous.shape[1] > 1:
                tables.append(previous[:, 1:] * np.arange(1, previous.shape[1]))
            else:
                tables.append(np.zeros((previous.shape[0], 1)))
        object.__setattr__(self, "_tables", (np.asarray(breaks), *tables))

    @property
    def duration(self) -> float:
        return self.breaks[-1]

    @property
    def dof(self) -> int:
        return 1

    def piece(self, t) -> np.ndarray:
        """Index of the piece that evaluates each time. Shape (N,)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        return np.clip(np.searchsorted(self._tables[0], tt, side="right") - 1, 0,
                       len(self.coefficients) - 1)

    def __call__(self, t, order: int = 0) -> np.ndarray:
        _check_order(order)
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        index = self.piece(tt)
        local = tt - self._tables[0][index]
        table = self._tables[1 + order][index]  # (N, K)
        values = table[:, -1].copy()
        for column in range(table.shape[1] - 2, -1, -1):
            values = values * local + table[:, column]
        return _shape_like(t, values[:, None])


@dataclass(frozen=True)
class PiecewisePolynomialTrajectory:
    """A platform motion made of polynomial pieces in every coordinate.

    Parameters
    ----------
    breaks : sequence of float
        Increasing times from 0, s. Shape (J+1,).
    coefficients : array_like
        Per piece, ascending powers of the local time, per coordinate. Shape (J, K+1, m).
    name : str, optional
    """

    breaks: tuple[float, ...]
    coefficients: np.ndarray = field(repr=False)
    name: str = "piecewise_trajectory"
    _laws: tuple[PiecewisePolynomialLaw, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        coefficients = np.asarray(self.coefficients, dtype=float)
        if coefficients.ndim != 3:
            raise InputError("coefficients must have shape (pieces, order + 1, coordinates)")
        laws = tuple(PiecewisePolynomialLaw(self.breaks, coefficients[:, :, i])
                     for i in range(coefficients.shape[2]))
        object.__setattr__(self, "breaks", laws[0].breaks)
        object.__setattr__(self, "coefficients", coefficients)
        object.__setattr__(self, "_laws", laws)

    @property
    def duration(self) -> float:
        return self.breaks[-1]

    @property
    def dof(self) -> int:
        return len(self._laws)

    @property
    def law(self) -> PiecewisePolynomialLaw:
        """The first coordinate's law (its breaks are the trajectory's)."""
        return self._laws[0]

    def __call__(self, t, order: int = 0) -> np.ndarray:
        values = np.column_stack([law(np.atleast_1d(t), order)[:, 0] for law in self._laws])
        return _shape_like(t, values)


def rest_to_rest_quintic(duration: float, name: str = "quintic") -> PolynomialLaw:
    """The rest-to-rest quintic ``s = 10τ³ − 15τ⁴ + 6τ⁵``, ``τ = t / duration``.

    Zero velocity and acceleration at both ends, ``s(0) = 0``, ``s(T) = 1``.
    With ``duration = 2`` it is the paper's eq. (39).

    Parameters
    ----------
    duration : float
        Duration T of the motion, s.
    name : str, optional
        A label for reports.

    Returns
    -------
    PolynomialLaw

    Examples
    --------
    >>> law = rest_to_rest_quintic(2.0)
    >>> [round(c, 4) for c in law.coefficients[3:]]
    [1.25, -0.9375, 0.1875]
    """
    if not (np.isfinite(duration) and duration > 0):
        raise InputError(f"duration must be a positive number, got {duration!r}")
    T = float(duration)
    return PolynomialLaw((0.0, 0.0, 0.0, 10.0 / T**3, -15.0 / T**4, 6.0 / T**5), T, name)


@dataclass(frozen=True)
class LinePath:
    """The straight line ``x(s) = start + s (goal − start)``, ``s ∈ [0, 1]``.

    Parameters
    ----------
    start, goal : sequence of float
        Platform coordinates at ``s = 0`` and ``s = 1``. Shape (m,).
    """

    start: tuple[float, ...]
    goal: tuple[float, ...]

    def __post_init__(self) -> None:
        start = np.asarray(self.start, dtype=float).ravel()
        goal = np.asarray(self.goal, dtype=float).ravel()
        if start.shape != goal.shape or start.size == 0:
            raise InputError(
                f"path start and goal must have the same length, got {start.size} and {goal.size}"
            )
        if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))):
            raise InputError("path start and goal must be finite numbers")
        object.__setattr__(self, "start", tuple(start))
        object.__setattr__(self, "goal", tuple(goal))

    @property
    def dof(self) -> int:
        return len(self.start)

    def symbolic(self, s):
        """``x(s)`` as a CasADi expression of a symbolic ``s`` (for optimal control)."""
        import casadi as ca

        return ca.DM(self.start) + s * ca.DM(np.subtract(self.goal, self.start))

    def __call__(self, s, order: int = 0) -> np.ndarray:
        _check_order(order)
        ss = np.atleast_1d(np.asarray(s, dtype=float))
        start, delta = np.asarray(self.start), np.subtract(self.goal, self.start)
        if order == 0:
            values = start + ss[:, None] * delta
        elif order == 1:
            values = np.broadcast_to(delta, (ss.size, delta.size)).copy()
        else:
            values = np.zeros((ss.size, delta.size))
        return _shape_like(s, values)


@dataclass(frozen=True)
class BowedPath:
    """The line from ``start`` to ``goal`` bent sideways by a half sine (an initial guess).

    ``x(s) = start + s d + bow |d| sin(π s) n``, with ``d = goal − start`` and ``n`` the
    unit normal to ``d`` in the plane of the first two coordinates.

    Parameters
    ----------
    start, goal : sequence of float
        Shape (m,), m ≥ 2.
    bow : float
        Sideways excursion at mid-path, as a fraction of the line's length (either sign).
    """

    start: tuple[float, ...]
    goal: tuple[float, ...]
    bow: float

    def __post_init__(self) -> None:
        line = LinePath(self.start, self.goal)
        if line.dof < 2:
            raise InputError("a bowed path needs at least two coordinates")
        object.__setattr__(self, "start", line.start)
        object.__setattr__(self, "goal", line.goal)

    @property
    def dof(self) -> int:
        return len(self.start)

    def __call__(self, s, order: int = 0) -> np.ndarray:
        _check_order(order)
        ss = np.atleast_1d(np.asarray(s, dtype=float))
        line = LinePath(self.start, self.goal)(ss, order)
        d = np.subtract(self.goal, self.start)
        normal = np.zeros_like(d)
        normal[:2] = np.array([-d[1], d[0]]) / np.hypot(d[0], d[1])
        amplitude = self.bow * np.linalg.norm(d)
        phase = np.pi * ss
        wave = [np.sin(phase), np.pi * np.cos(phase), -np.pi**2 * np.sin(phase),
                -np.pi**3 * np.cos(phase)][order]
        return _shape_like(s, line + amplitude * wave[:, None] * normal)


@dataclass(frozen=True)
class PathTrajectory:
    """A path followed with a time law: ``x(t) = path(law(t))``.

    Derivatives follow from the chain rule (Faà di Bruno up to the jerk):

    .. math::

        \\dot x = x' \\dot s, \\quad
        \\ddot x = x'' \\dot s^2 + x' \\ddot s, \\quad
        \\dddot x = x''' \\dot s^3 + 3 x'' \\dot s \\ddot s + x' \\dddot s.

    Parameters
    ----------
    path : GeometricPath
        The geometric path ``x(s)``.
    law : Trajectory
        A one-degree-of-freedom time law ``s(t)``.
    name : str, optional
        A label for reports; defaults to the law's name.
    """

    path: GeometricPath
    law: Trajectory
    name: str = ""

    def __post_init__(self) -> None:
        if self.law.dof != 1:
            raise InputError(f"a time law has one degree of freedom, got {self.law.dof}")
        if not self.name:
            object.__setattr__(self, "name", getattr(self.law, "name", "trajectory"))

    @property
    def duration(self) -> float:
        return self.law.duration

    @property
    def dof(self) -> int:
        return self.path.dof

    def path_parameter(self, t, order: int = 0) -> np.ndarray:
        """The time law's ``order``-th derivative, shape (N,) (or a float for scalar t)."""
        return self.law(t, order)[..., 0]

    def __call__(self, t, order: int = 0) -> np.ndarray:
        _check_order(order)
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        s = [self.law(tt, k)[:, 0:1] for k in range(order + 1)]
        d = [self.path(s[0][:, 0], k) for k in range(order + 1)]
        if order == 0:
            values = d[0]
        elif order == 1:
            values = d[1] * s[1]
        elif order == 2:
            values = d[2] * s[1] ** 2 + d[1] * s[2]
        else:
            values = d[3] * s[1] ** 3 + 3.0 * d[2] * s[1] * s[2] + d[1] * s[3]
        return _shape_like(t, values)
