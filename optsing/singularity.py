"""Singularity analysis: the Type-2 locus, its uncontrollable direction, and the condition.

At a Type-2 pose ``A`` is singular; the direction ``t_s`` with ``A t_s = 0`` is the
platform's uncontrollable motion, taken here from a numeric SVD (the right singular
vector of the smallest singular value), oriented to unit length with its largest
component positive. ``Aᵀ λ = W_p`` has a solution there only if

.. math::  t_s^T W_p(x, \\dot x, \\ddot x, q, \\dot q, \\ddot q) = 0

(paper eq. 11). Along a path ``x(s)`` the platform wrench is exactly affine in ``s̈``
and ``ṡ²``, ``W_p = a_p s̈ + b_p ṡ² + c_p``, so the condition at a crossing ``s*`` is
``α s̈ + β ṡ² + γ = 0`` with ``(α, β, γ) = t_sᵀ (a_p, b_p, c_p)``.

Where ``x`` holds orientation parameters the analysis uses the twist Jacobian
``A_t = A E⁻¹`` (:meth:`Mechanism.twist_jacobian`) for detection and ``σ_min``; the
condition is the same scalar either way (``t_sᵀ W_p`` with ``t_s`` in parameter
rates equals the twist direction ``E t_s`` against the wrench ``E⁻ᵀ W_p``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Sequence

import casadi as ca
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .errors import InputError
from .mechanism import Mechanism
from .trajectory import GeometricPath

__all__ = [
    "PathModel",
    "CrossingKind",
    "DetectedCrossing",
    "PathCondition",
    "PathSample",
    "WorkspaceMap",
    "null_direction",
    "condition_residual",
    "path_sample",
    "path_wrench_coefficients",
    "path_condition",
    "PointCondition",
    "point_condition",
    "type2_measures",
    "find_crossings",
    "workspace_map",
]

logger = logging.getLogger(__name__)

#: A local minimum of σ_min(A_t) below this fraction of its scale is a tangency.
TANGENCY_TOLERANCE = 1e-6


def _orient(v: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Unit length in the metric diag(scale), largest scaled component positive."""
    scaled = scale * v
    v = v / np.linalg.norm(scaled)
    return v if scaled[np.argmax(np.abs(scaled))] > 0 else -v


def null_direction(mechanism: Mechanism, x, q) -> tuple[np.ndarray, np.ndarray]:
    """The uncontrollable direction ``t_s`` at a pose, and the singular values of ``A``.

    Parameters
    ----------
    mechanism : Mechanism
    x, q : array_like
        Pose and joints. Shapes (m,) and (n,).

    Returns
    -------
    t_s : ndarray
        Right singular vector of ``A`` for its smallest singular value, in
        platform-parameter rates, of unit length with its largest component positive
        — both measured with angles scaled by the mechanism's characteristic length
        (:attr:`Mechanism.coordinate_scale`). Shape (m,).
    sigma : ndarray
        Singular values of ``A``, decreasing. Shape (m,).
    """
    _, sigma, vt = np.linalg.svd(np.asarray(mechanism.A(x, q)).reshape(mechanism.m, mechanism.m))
    return _orient(vt[-1], mechanism.coordinate_scale), sigma


def condition_residual(mechanism: Mechanism, x, xd, xdd, q, t_s=None) -> float:
    """``t_sᵀ W_p`` at a pose and motion (joint rates from the closure).

    Parameters
    ----------
    mechanism : Mechanism
    x, xd, xdd : array_like
        Platform pose, velocity and acceleration. Shape (m,).
    q : array_like
        Joints. Shape (n,).
    t_s : array_like, optional
        Direction; default :func:`null_direction` at ``(x, q)``.
    """
    if t_s is None:
        t_s, _ = null_direction(mechanism, x, q)
    qd = mechanism.joint_velocity(x, xd, q)
    qdd = mechanism.joint_acceleration(x, xd, xdd, q)
    return float(np.dot(t_s, mechanism.platform_wrench(x, xd, xdd, q, qd, qdd)))


@dataclass(frozen=True)
class PathSample:
    """A path's pose, joints and their first two ``s``-derivatives at one ``s``.

    Attributes
    ----------
    s : float
    x, dx, ddx : ndarray
        ``x(s)``, ``x'(s)``, ``x''(s)``. Shape (m,).
    q, dq, ddq : ndarray
        ``q(s)``, ``q'(s)``, ``q''(s)`` from the closure. Shape (n,).
    """

    s: float
    x: np.ndarray
    dx: np.ndarray
    ddx: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def path_sample(mechanism: Mechanism, path: GeometricPath, s: float, q=None) -> PathSample:
    """Pose and joints along a path with their ``s``-derivatives (``ṡ = 1``, ``s̈ = 0``)."""
    x, dx, ddx = (np.asarray(path(s, k), dtype=float) for k in range(3))
    q = mechanism.inverse_kinematics(x) if q is None else np.asarray(q, dtype=float)
    dq = mechanism.joint_velocity(x, dx, q)
    ddq = mechanism.joint_acceleration(x, dx, ddx, q)
    return PathSample(float(s), x, dx, ddx, q, dq, ddq)


def path_wrench_coefficients(
    mechanism: Mechanism, sample: PathSample
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a_p, b_p, c_p)`` with ``W_p = a_p s̈ + b_p ṡ² + c_p`` at a path sample.

    Exact when ``W_p`` is linear in ``(ẍ, q̈)`` and quadratic in ``(ẋ, q̇)`` (a kinetic
    energy quadratic in the velocities: every body-built Lagrangian; checked, an
    :class:`InputError` otherwise), and along a
    path ``ẋ = x' ṡ``, ``ẍ = x'' ṡ² + x' s̈`` (likewise for ``q``); so three
    evaluations of ``W_p`` at ``(ṡ, s̈) = (0, 0), (0, 1), (1, 0)`` give the three.
    Shapes (m,) each.
    """

    def wrench(sd: float, sdd: float) -> np.ndarray:
        return mechanism.platform_wrench(
            sample.x,
            sample.dx * sd,
            sample.ddx * sd**2 + sample.dx * sdd,
            sample.q,
            sample.dq * sd,
            sample.ddq * sd**2 + sample.dq * sdd,
        )

    c = wrench(0.0, 0.0)
    forward, backward = wrench(1.0, 0.0), wrench(-1.0, 0.0)
    if not np.allclose(forward, backward, rtol=1e-9, atol=1e-12 * (1.0 + np.abs(forward).max())):
        raise InputError(
            "the platform wrench is not even in the velocities (the Lagrangian has terms "
            "linear in them): the path condition is not of the form α s̈ + β ṡ² + γ"
        )
    return wrench(0.0, 1.0) - c, forward - c, c


@dataclass(frozen=True)
class PathCondition:
    """The condition ``α s̈ + β ṡ² + γ = 0`` at a crossing ``s`` of a path.

    Attributes
    ----------
    s : float
    x, q : ndarray
        Pose and joints at the crossing.
    t_s : ndarray
        The direction the coefficients are reported for (unit, largest component
        positive). Shape (m,).
    alpha, beta, gamma : float
        Units of a platform force times the path's ``x'`` units (N for a path in m).
    """

    s: float
    x: np.ndarray
    q: np.ndarray
    t_s: np.ndarray
    alpha: float
    beta: float
    gamma: float

    def acceleration_for(self, sd: float) -> float:
        """The ``s̈`` that satisfies the condition at path rate ``ṡ``."""
        if self.alpha == 0.0:
            raise ZeroDivisionError("alpha = 0: the condition does not involve s̈ here")
        return -(self.beta * sd**2 + self.gamma) / self.alpha

    def residual(self, sd: float, sdd: float) -> float:
        return self.alpha * sdd + self.beta * sd**2 + self.gamma

    def as_dict(self) -> dict[str, float]:
        return {"alpha": self.alpha, "beta": self.beta, "gamma": self.gamma}


def path_condition(mechanism: Mechanism, path: GeometricPath, s: float, t_s=None) -> PathCondition:
    """The condition's coefficients at ``s`` on a path (normally a crossing).

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    s : float
        Path parameter.
    t_s : array_like, optional
        Direction to report the coefficients for; default :func:`null_direction`.

    Returns
    -------
    PathCondition
    """
    sample = path_sample(mechanism, path, s)
    if t_s is None:
        t_s, _ = null_direction(mechanism, sample.x, sample.q)
    a, b, c = path_wrench_coefficients(mechanism, sample)
    t_s = np.asarray(t_s, dtype=float)
    return PathCondition(
        float(s), sample.x, sample.q, t_s, float(t_s @ a), float(t_s @ b), float(t_s @ c)
    )


@dataclass(frozen=True)
class PointCondition:
    """The condition at one Type-2 pose for any motion through it (the paper's eqs. 28, 51):

    .. math::  t_s^T W_p = c + a^T \\ddot x + \\dot x^T Q \\dot x = 0.

    Attributes
    ----------
    x, q : ndarray
        Pose and joints.
    t_s : ndarray
        The direction the coefficients are for. Shape (m,).
    acceleration : ndarray
        ``a``, the coefficients of ``ẍ``. Shape (m,).
    velocity : ndarray
        ``Q``, symmetric: ``ẋ_j²`` has coefficient ``Q_jj`` and ``ẋ_j ẋ_k`` (j < k)
        ``2 Q_jk``. Shape (m, m).
    constant : float
        ``c``: gravity and other forces at rest.
    """

    x: np.ndarray
    q: np.ndarray
    t_s: np.ndarray
    acceleration: np.ndarray
    velocity: np.ndarray
    constant: float

    def residual(self, xd, xdd) -> float:
        xd, xdd = np.asarray(xd, dtype=float), np.asarray(xdd, dtype=float)
        return float(self.constant + self.acceleration @ xdd + xd @ self.velocity @ xd)

    def terms(self, names: Sequence[str]) -> dict[str, float]:
        """The coefficients by monomial, named from the platform coordinates: ``"xdd"``,
        ``"xd^2"``, ``"xd*yd"``, ``"1"`` (the paper's way of printing them)."""
        m = len(names)
        terms = {f"{n}dd": float(a) for n, a in zip(names, self.acceleration)}
        terms["1"] = float(self.constant)
        for j in range(m):
            terms[f"{names[j]}d^2"] = float(self.velocity[j, j])
            for k in range(j + 1, m):
                terms[f"{names[j]}d*{names[k]}d"] = float(2.0 * self.velocity[j, k])
        return terms


def point_condition(mechanism: Mechanism, x, q=None, t_s=None) -> PointCondition:
    """The coefficients of ``t_sᵀ W_p`` at a pose as a polynomial in ``ẋ`` and ``ẍ``.

    ``W_p`` is linear in ``(ẍ, q̈)`` and quadratic in ``(ẋ, q̇)``, and the closure gives
    ``q̇`` linear in ``ẋ`` and ``q̈`` affine in ``ẍ`` and quadratic in ``ẋ``; so the
    scalar is ``c + aᵀẍ + ẋᵀQẋ`` exactly, read off from evaluations at unit rates.
    Where ``A`` is singular the joint rates are still defined (``B`` is regular).

    Parameters
    ----------
    mechanism : Mechanism
    x : array_like
        A pose, normally Type-2 singular. Shape (m,).
    q : array_like, optional
        Its joints; default from the inverse kinematics.
    t_s : array_like, optional
        Direction; default :func:`null_direction`.

    Raises
    ------
    InputError
        The Lagrangian has terms linear in the velocities.
    """
    x = np.asarray(x, dtype=float)
    q = mechanism.inverse_kinematics(x) if q is None else np.asarray(q, dtype=float)
    if t_s is None:
        t_s, _ = null_direction(mechanism, x, q)
    t_s = np.asarray(t_s, dtype=float)
    m = mechanism.m

    def g(xd, xdd) -> float:
        return condition_residual(mechanism, x, xd, xdd, q, t_s)

    zero, unit = np.zeros(m), np.eye(m)
    c = g(zero, zero)
    a = np.array([g(zero, e) - c for e in unit])
    diagonal = np.array([g(e, zero) - c for e in unit])
    if not np.allclose(diagonal, [g(-e, zero) - c for e in unit], rtol=1e-9,
                       atol=1e-12 * (1.0 + np.abs(diagonal).max())):
        raise InputError("the platform wrench is not even in the velocities: the condition "
                         "is not a quadratic form in them")
    Q = np.diag(diagonal)
    for j in range(m):
        for k in range(j + 1, m):
            Q[j, k] = Q[k, j] = 0.5 * (g(unit[j] + unit[k], zero) - c - diagonal[j] - diagonal[k])
    return PointCondition(x, q, t_s, a, Q, float(c))


def type2_measures(mechanism: Mechanism, x, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``det A_t``, ``σ_min(A_t)`` and ``σ_max(A_t)`` at poses ``x`` (N, m), ``q`` (N, n).

    Returns three arrays of shape (N,).
    """
    A_t = np.asarray(mechanism.twist_jacobian(np.atleast_2d(x), np.atleast_2d(q)))
    sigma = np.linalg.svd(A_t, compute_uv=False)
    return np.linalg.det(A_t), sigma[:, -1], sigma[:, 0]


class PathModel:
    """Symbolic kinematics and dynamics of a mechanism along a path ``x(s)``.

    Built once from the path's ``symbolic(s)`` and the mechanism's closed-form inverse
    kinematics; planners make their Functions from these expressions. All attributes
    are CasADi SX expressions of the symbols ``s``, ``sd`` (``ṡ``) and ``sdd`` (``s̈``).

    Attributes
    ----------
    s, sd, sdd : casadi.SX
    x, dx, ddx : casadi.SX
        ``x(s)``, ``x'``, ``x''``. Shape (m, 1).
    q, dq, ddq : casadi.SX
        ``q(s)``, ``q'``, ``q''``. Shape (n, 1).
    xd, xdd, qd, qdd : casadi.SX
        Time derivatives along the motion.
    W_p, W_b : casadi.SX
        Platform and joint wrenches along the motion.
    A, B : casadi.SX
    coefficients : casadi.Function
        ``s -> (a_p, b_p, c_p, a_b, b_b, c_b, A, B, x, q, dq, ddq)`` with
        ``W = a s̈ + b ṡ² + c`` (exact for a kinetic energy quadratic in the velocities);
        evaluate it on a whole grid at once (columns).

    Parameters
    ----------
    mechanism : Mechanism
        With a closed-form inverse kinematics.
    path : GeometricPath
        With a ``symbolic(s)`` method.
    """

    def __init__(self, mechanism: Mechanism, path: GeometricPath) -> None:
        F = mechanism.functions
        if F.closed_form_ik is None:
            raise InputError(f"{mechanism.name!r} declares no closed-form inverse kinematics")
        if not hasattr(path, "symbolic"):
            raise InputError("the path needs a symbolic(s) method (a CasADi expression of s)")
        s, sd, sdd = (ca.SX.sym(name) for name in ("s", "sd", "sdd"))
        x = ca.SX(path.symbolic(s))
        dx, q = ca.jacobian(x, s), F.closed_form_ik(x)
        ddx, dq = ca.jacobian(dx, s), ca.jacobian(q, s)
        ddq = ca.jacobian(dq, s)
        xd, xdd = dx * sd, ddx * sd**2 + dx * sdd
        qd, qdd = dq * sd, ddq * sd**2 + dq * sdd
        self.s, self.sd, self.sdd = s, sd, sdd
        self.x, self.dx, self.ddx, self.q, self.dq, self.ddq = x, dx, ddx, q, dq, ddq
        self.xd, self.xdd, self.qd, self.qdd = xd, xdd, qd, qdd
        self.W_p = F.platform_wrench(x, xd, xdd, q, qd, qdd)
        self.W_b = F.joint_wrench(x, xd, xdd, q, qd, qdd)
        self.A, self.B = F.A(x, q), F.B(x, q)

        def at(expr, sd_value, sdd_value):
            return ca.substitute(expr, ca.vertcat(sd, sdd), ca.vertcat(sd_value, sdd_value))

        outputs = []
        for W in (self.W_p, self.W_b):
            c = at(W, 0, 0)
            outputs += [at(W, 0, 1) - c, at(W, 1, 0) - c, c]
        outputs += [ca.vec(self.A), ca.vec(self.B), x, q, dq, ddq]
        names = ["a_p", "b_p", "c_p", "a_b", "b_b", "c_b", "A", "B", "x", "q", "dq", "ddq"]
        self.coefficients = ca.Function("path_coefficients", [s], [ca.cse(o) for o in outputs],
                                        ["s"], names)
        self._m, self._n = mechanism.m, mechanism.n
        self._mapped: dict[int, ca.Function] = {}
        self._A = ca.Function("A_of_s", [s], [ca.vec(self.A), x])
        self._E = None if mechanism.rates_are_twist else F.rate_to_twist
        self._scale = mechanism.coordinate_scale

    def evaluate(self, s) -> dict[str, np.ndarray]:
        """The coefficients on a grid ``s`` (shape (K,)): arrays with a leading axis K."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if s.size not in self._mapped:
            self._mapped[s.size] = self.coefficients.map(s.size)
        raw = self._mapped[s.size].call([s.reshape(1, -1)])
        out = {}
        for name, value in zip(self.coefficients.name_out(), raw):
            value = np.asarray(value, dtype=float).T
            if name == "A":
                value = value.reshape(-1, self._m, self._m).transpose(0, 2, 1)
            elif name == "B":
                value = value.reshape(-1, self._n, self._m).transpose(0, 2, 1)
            out[name] = value
        return out

    def twist_jacobian(self, s) -> np.ndarray:
        """``A_t = A E⁻¹`` along the path, for :func:`find_crossings`. Shape (K, m, m)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        A_vec, x = self._A.call([s.reshape(1, -1)])
        A = np.asarray(A_vec, dtype=float).T.reshape(-1, self._m, self._m).transpose(0, 2, 1)
        if self._E is None:
            return A
        E = np.stack([np.asarray(self._E(xk), dtype=float) for xk in np.asarray(x, float).T])
        return np.linalg.solve(E.transpose(0, 2, 1), A.transpose(0, 2, 1)).transpose(0, 2, 1)

    def condition(self, s: float, t_s=None) -> "PathCondition":
        """:func:`path_condition` from the model (one evaluation)."""
        v = {k: a[0] for k, a in self.evaluate([s]).items()}
        if t_s is None:
            _, _, vt = np.linalg.svd(v["A"])
            t_s = _orient(vt[-1], self._scale)
        t_s = np.asarray(t_s, dtype=float)
        return PathCondition(float(s), v["x"], v["q"], t_s, float(t_s @ v["a_p"]),
                             float(t_s @ v["b_p"]), float(t_s @ v["c_p"]))


class CrossingKind:
    """How a motion meets the Type-2 locus."""

    TRANSVERSAL = "transversal"  #: det A changes sign
    TANGENT = "tangent"  #: σ_min has a local minimum near zero, det A keeps its sign


@dataclass(frozen=True)
class DetectedCrossing:
    """Where a motion meets the Type-2 locus.

    Attributes
    ----------
    u : float
        The motion's parameter there (time, or path parameter).
    kind : str
        :class:`CrossingKind`.
    sigma_min : float
        ``σ_min(A_t)`` at ``u``.
    corank : int
        Number of singular values of ``A_t`` below the tangency tolerance (at least 1
        for a transversal crossing); above 1, one condition is not enough.
    """

    u: float
    kind: str
    sigma_min: float
    corank: int


def find_crossings(
    mechanism: Mechanism,
    pose_of: Callable[[np.ndarray], np.ndarray],
    grid: Sequence[float],
    joints: np.ndarray | None = None,
    twist_jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
) -> list[DetectedCrossing]:
    """Crossings of the Type-2 locus by a motion ``u -> x(u)`` sampled on ``grid``.

    Sign changes of ``det A_t`` between grid points are refined by Brent's method
    (to ``|Δu| ≈ 1e-15`` of the range); local minima of ``σ_min(A_t)`` below
    :data:`TANGENCY_TOLERANCE` of its scale (the largest ``σ_max`` along the motion)
    without a sign change are refined by a bounded scalar minimisation and reported
    as tangencies.

    Parameters
    ----------
    mechanism : Mechanism
    pose_of : callable
        ``pose_of(u)`` for an array ``u`` of shape (N,) returns poses of shape (N, m),
        e.g. a :class:`~optsing.Trajectory` or :class:`~optsing.GeometricPath`.
    grid : sequence of float
        Increasing parameters. Shape (N,).
    joints : ndarray, optional
        Joints on the grid, if already known. Shape (N, n).
    twist_jacobian : callable, optional
        ``twist_jacobian(u)`` for an array ``u`` returns ``A_t`` there, shape (N, m, m)
        (e.g. :meth:`PathModel.twist_jacobian`); by default from inverse kinematics of
        ``pose_of(u)``.

    Returns
    -------
    list of DetectedCrossing
        In increasing ``u``.
    """
    u = np.asarray(grid, dtype=float)
    if twist_jacobian is None:
        def twist_jacobian(v):
            xs = np.atleast_2d(pose_of(v))
            qs = mechanism.joint_path(xs) if joints is None or v is not u else joints
            return np.asarray(mechanism.twist_jacobian(xs, qs)).reshape(-1, mechanism.m, mechanism.m)

    A_t = twist_jacobian(u)
    sigma_grid = np.linalg.svd(A_t, compute_uv=False)
    det, smin, smax = np.linalg.det(A_t), sigma_grid[:, -1], sigma_grid[:, 0]
    scale = float(np.max(smax))
    span = float(u[-1] - u[0])

    def measures_at(v: float) -> tuple[float, float, np.ndarray]:
        A = twist_jacobian(np.array([v]))[0]
        sigma = np.linalg.svd(A, compute_uv=False)
        return float(np.linalg.det(A)), float(sigma[-1]), sigma

    found: list[DetectedCrossing] = []
    exact = np.nonzero(det == 0.0)[0]
    signs = np.sign(det)
    changes = np.nonzero(signs[:-1] * signs[1:] < 0)[0]
    for k in changes:
        root = brentq(lambda v: measures_at(v)[0], u[k], u[k + 1], xtol=1e-15 * span, rtol=1e-15)
        _, s_min, sigma = measures_at(root)
        found.append(_crossing(root, CrossingKind.TRANSVERSAL, s_min, sigma, scale))
    for k in exact:  # a grid point exactly on the locus: the neighbours tell the kind
        before, after = signs[max(k - 1, 0)], signs[min(k + 1, u.size - 1)]
        kind = CrossingKind.TRANSVERSAL if before * after < 0 else CrossingKind.TANGENT
        _, s_min, sigma = measures_at(u[k])
        found.append(_crossing(u[k], kind, s_min, sigma, scale))
    interior = np.arange(1, u.size - 1)
    minima = interior[(smin[interior] <= smin[interior - 1]) & (smin[interior] <= smin[interior + 1])]
    for k in minima:
        if signs[k - 1] * signs[k + 1] < 0 or any(abs(c.u - u[k]) <= u[k + 1] - u[k - 1] for c in found):
            continue
        # σ_min is smooth: the parabola through the three grid values tells, to O(h³),
        # whether the minimum can come near zero; far from it, there is nothing to refine.
        left, mid, right = smin[k - 1], smin[k], smin[k + 1]
        curvature = left - 2 * mid + right
        estimate = mid - (right - left) ** 2 / (8 * curvature) if curvature > 0 else mid
        if estimate > 1e3 * TANGENCY_TOLERANCE * scale:
            continue
        result = minimize_scalar(
            lambda v: measures_at(v)[1], bounds=(u[k - 1], u[k + 1]), method="bounded",
            options={"xatol": 1e-14 * span},
        )
        if result.fun < TANGENCY_TOLERANCE * scale:
            _, s_min, sigma = measures_at(result.x)
            found.append(_crossing(float(result.x), CrossingKind.TANGENT, s_min, sigma, scale))
    found.sort(key=lambda c: c.u)
    logger.debug("crossings: %s", found)
    return found


def _crossing(u: float, kind: str, s_min: float, sigma: np.ndarray, scale: float) -> DetectedCrossing:
    corank = max(1, int(np.count_nonzero(sigma < TANGENCY_TOLERANCE * scale)))
    return DetectedCrossing(float(u), kind, float(s_min), corank)


@dataclass(frozen=True)
class WorkspaceMap:
    """The loci of a working mode over a plane of two platform coordinates.

    Attributes
    ----------
    axes : tuple of int
        Indices of the two platform coordinates on the map's axes.
    fixed : ndarray
        The pose whose other coordinates are held fixed. Shape (m,).
    u, v : ndarray
        Grid values along the two axes. Shapes (nu,) and (nv,).
    reachable : ndarray of bool
        Poses with an inverse-kinematics solution in the working mode. Shape (nv, nu).
        Its boundary is the Type-1 locus (``det B = 0``, or a leg at the end of its reach).
    det_A, det_B, type2_ratio : ndarray
        ``det A_t``, ``det B`` and ``σ_min(A_t)/σ_max(A_t)``; NaN where unreachable.
        Shape (nv, nu). The zero contour of ``det_A`` is the Type-2 locus.
    """

    axes: tuple[int, int]
    fixed: np.ndarray
    u: np.ndarray
    v: np.ndarray
    reachable: np.ndarray
    det_A: np.ndarray
    det_B: np.ndarray
    type2_ratio: np.ndarray


def workspace_map(
    mechanism: Mechanism,
    bounds: Sequence[Sequence[float]],
    resolution: int = 200,
    axes: tuple[int, int] = (0, 1),
    fixed=None,
) -> WorkspaceMap:
    """Sample the Type-2 and Type-1 loci of the working mode on a grid.

    Parameters
    ----------
    mechanism : Mechanism
    bounds : ((u_min, u_max), (v_min, v_max))
        Ranges of the two mapped coordinates.
    resolution : int, optional
        Grid points per axis.
    axes : (int, int), optional
        Which platform coordinates are mapped.
    fixed : array_like, optional
        Values of all platform coordinates (the mapped ones are overwritten); zeros by
        default. Shape (m,).
    """
    fixed = np.zeros(mechanism.m) if fixed is None else np.asarray(fixed, dtype=float).copy()
    (u0, u1), (v0, v1) = bounds
    u, v = np.linspace(u0, u1, resolution), np.linspace(v0, v1, resolution)
    U, V = np.meshgrid(u, v)
    xs = np.tile(fixed, (U.size, 1))
    xs[:, axes[0]], xs[:, axes[1]] = U.ravel(), V.ravel()
    qs, ok = mechanism.reachable(xs)
    det_A = np.full(U.size, np.nan)
    det_B = np.full(U.size, np.nan)
    ratio = np.full(U.size, np.nan)
    if ok.any():
        d, s_min, s_max = type2_measures(mechanism, xs[ok], qs[ok])
        det_A[ok], ratio[ok] = d, s_min / s_max
        det_B[ok] = np.atleast_1d(mechanism.det_B(xs[ok], qs[ok]))
    shape = U.shape
    return WorkspaceMap(
        tuple(axes), fixed, u, v, ok.reshape(shape),
        det_A.reshape(shape), det_B.reshape(shape), ratio.reshape(shape),
    )
