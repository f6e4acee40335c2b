"""The Type-2 locus: ``det A_t``, the uncontrollable direction ``t_s``, where a motion
crosses the locus, and the loci over a plane of the workspace."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from enum import Enum
from typing import Callable, Sequence

import numpy as np

from ..mechanism import Mechanism

__all__ = ["TANGENCY_TOLERANCE", "null_direction", "type2_measures", "CrossingKind",
           "DetectedCrossing", "find_crossings", "WorkspaceMap", "workspace_map"]

logger = logging.getLogger(__name__)

#: A local minimum of σ_min(A_t) below this fraction of its scale is a tangency.
TANGENCY_TOLERANCE = 1e-6


def _orient(v: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Unit length in the metric diag(scale), largest scaled component positive."""
    scaled = scale * v
    v = v / np.linalg.norm(scaled)
    # (The first of the largest, to rounding: two equal components do not flip the sign.)
    largest = np.flatnonzero(np.abs(scaled) >= (1.0 - 1e-9) * np.abs(scaled).max())[0]
    return v if scaled[largest] > 0 else -v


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
    _, sigma, vt = np.linalg.svd(np.atleast_2d(mechanism.A(x, q)))
    return _orient(vt[-1], mechanism.direction_scale), sigma


def type2_measures(mechanism: Mechanism, x, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``det A_t``, ``σ_min(A_t)`` and ``σ_max(A_t)`` at poses ``x`` (N, m), ``q`` (N, n).

    Returns three arrays of shape (N,).
    """
    A_t = np.asarray(mechanism.twist_jacobian(np.atleast_2d(x), np.atleast_2d(q)))
    sigma = np.linalg.svd(A_t, compute_uv=False)
    return np.linalg.det(A_t), sigma[:, -1], sigma[:, 0]


class CrossingKind(str, Enum):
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
    kind : CrossingKind
        :class:`CrossingKind`.
    sigma_min : float
        ``σ_min(A_t)`` at ``u``.
    corank : int
        Number of singular values of ``A_t`` below the tangency tolerance (at least 1
        for a transversal crossing); above 1, one condition is not enough.
    """

    u: float
    kind: CrossingKind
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
        (e.g. :meth:`~optsing.singularity.PathModel.twist_jacobian`); by default from
        inverse kinematics of ``pose_of(u)``.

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
            A_t = np.asarray(mechanism.twist_jacobian(xs, qs))
            return A_t.reshape(-1, *A_t.shape[-2:]) if A_t.ndim > 1 else A_t.reshape(-1, 1, 1)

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
    from scipy.optimize import brentq, minimize_scalar  # 0.4 s to import: here, not with optsing

    for k in changes:
        # det A_t alone in the steps (its singular values only at the root).
        root = brentq(lambda v: float(np.linalg.det(twist_jacobian(np.array([v]))[0])),
                      u[k], u[k + 1], xtol=1e-15 * span, rtol=1e-15)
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


def _crossing(u: float, kind: CrossingKind, s_min: float, sigma: np.ndarray, scale: float) -> DetectedCrossing:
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
