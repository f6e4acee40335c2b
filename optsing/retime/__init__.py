"""Re-timing along a path with toppra, through the Type-2 crossings (DESIGN.md §3).

Along a fixed path ``x(s)`` the efforts are exactly ``τ = a(s) s̈ + b(s) ṡ² + c(s)``,
toppra's canonical linear form in ``u = s̈`` and ``x = ṡ²`` — except that ``a, b, c``
grow like ``1/(s − s*)`` near a crossing and do not exist at it. So this module bounds

.. math::  |N_i(s)| \\le \\tau_{max,i}\\, |\\det A(s)|, \\qquad
           N = \\det A\\, W_b + B^T \\operatorname{adj}(A)^T W_p
           \\quad (\\tau = N / \\det A),

which is linear in ``(u, x)`` with bounded coefficients everywhere (the adjugate is
taken from an SVD, so it exists on the locus too). At each crossing ``s*``, a grid
point, the torque is replaced by

- the condition ``α u + β x + γ = 0``, and
- the one-sided torque ``τ(s*) = N'(s*) / det A'(s*)`` (L'Hôpital along the path, with
  ``u`` constant on the segment: ``N' = a_N' u + b_N' x + 2 b_N u + c_N'``), bounded.

Every constraint uses toppra's *interpolation* discretisation, which imposes the
constraint of grid point ``i + 1`` on the segment before it too (``x_{i+1} = x_i +
2Δ u_i``): the condition then holds on both segments next to ``s*``, so ``s̈`` is the
same on both sides and the one-sided torques agree. Drive limits: joint velocity
``|q'_i| ṡ ≤ v_i``; acceleration and deceleration ``−d_i ≤ sign(q̇_i) q̈_i ≤ a_i`` with
``sign(q̇_i) = sign(q'_i)`` for ``ṡ ≥ 0``. The output keeps toppra's
piecewise-constant acceleration (what ``ParametrizeConstAccel`` represents) as a
:class:`~optsing.PiecewisePolynomialLaw`: a spline refit would break the condition.

This package is the only one that imports toppra, and only in :mod:`~optsing.retime.engine`,
when a re-timing runs (toppra brings matplotlib's pyplot: ``import optsing`` does not).
"""

from __future__ import annotations

import logging
import time
import weakref
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import InputError, OptsingError
from ..limits import DriveLimits
from ..mechanism import Mechanism
from ..singularity import CrossingKind, PathModel, find_crossings
from ..trajectory import GeometricPath, PathTrajectory, PiecewisePolynomialLaw

__all__ = ["PathCoefficients", "path_coefficients", "RetimeResult", "RetimeFailure", "retime",
           "stock_torque_constraint", "Tabulated", "RateBound"]

logger = logging.getLogger(__name__)

#: Half-width of the condition's equality band, relative to the condition's scale.
CONDITION_BAND = 1e-10


class RetimeFailure(OptsingError):
    """toppra found no parametrization under the constraints."""


def stock_torque_constraint(mechanism: Mechanism, tau_max):
    """toppra's own ``JointTorqueConstraint`` on the platform path, for comparison.

    Its coefficients come from inverse dynamics, ``τ(x, ẋ, ẍ)``, which divides by
    ``det A``: huge next to a crossing and undefined on it.
    """
    from . import engine

    return engine.stock_torque_constraint(mechanism, tau_max)


@dataclass(frozen=True)
class PathCoefficients:
    """Everything the constraints need at the grid points of a path.

    Attributes
    ----------
    s : ndarray
        Grid, shape (K,).
    a_N, b_N, c_N : ndarray
        ``N = a_N s̈ + b_N ṡ² + c_N`` (``τ = N / det A``). Shape (K, n).
    det_A : ndarray
        Shape (K,).
    dq, ddq : ndarray
        ``q'(s)``, ``q''(s)``. Shape (K, n).
    crossing_index : list of int
        Grid indices of the crossings.
    crossing_rows : list of dict
        Per crossing: ``alpha, beta, gamma`` (the condition) and the one-sided torque
        ``τ = lim_a u + lim_b x + lim_c`` (arrays of shape (n,)).
    """

    s: np.ndarray
    a_N: np.ndarray
    b_N: np.ndarray
    c_N: np.ndarray
    det_A: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    crossing_index: list[int]
    crossing_rows: list[dict]


def _adjugate(A: np.ndarray, det: np.ndarray | None = None) -> np.ndarray:
    """Adjugates of a stack of square matrices (N, m, m), valid for singular ones too
    (``det``: their determinants, if known).

    With ``A = U Σ Vᵀ``: ``adj(A) = det(U) det(V) V adj(Σ) Uᵀ``, ``adj(Σ)_ii = Π_{j≠i} σ_j``.
    """
    det = np.linalg.det(A) if det is None else det
    size = np.linalg.norm(A, axis=(1, 2)) ** A.shape[1]
    regular = np.abs(det) > 1e-6 * size  # well conditioned: det · A⁻¹ is exact enough
    adj = np.empty_like(A)
    if regular.any():
        adj[regular] = det[regular, None, None] * np.linalg.inv(A[regular])
    if (~regular).any():
        U, S, Vt = np.linalg.svd(A[~regular])
        m = S.shape[1]
        others = np.stack([np.prod(np.delete(S, i, axis=1), axis=1) for i in range(m)], axis=1)
        sign = np.linalg.det(U) * np.linalg.det(Vt)
        adj[~regular] = sign[:, None, None] * np.einsum("nji,nj,nkj->nik", Vt, others, U)
    return adj


def _N_coefficients(v: dict[str, np.ndarray]):
    """``a_N, b_N, c_N, det A, q', q''`` on a grid, from the path model's values there
    (:meth:`~optsing.singularity.PathModel.evaluate`; no inversion of A)."""
    A, B = v["A"], v["B"]
    D = np.linalg.det(A)
    # N = D W_b + Bᵀ adj(A)ᵀ W_p: the matrix Bᵀ adj(A)ᵀ, once per grid point.
    M = np.einsum("nji,nkj->nik", B, _adjugate(A, D))

    def N(wp, wb):
        return D[:, None] * wb + np.einsum("nij,nj->ni", M, wp)

    return (N(v["a_p"], v["a_b"]), N(v["b_p"], v["b_b"]), N(v["c_p"], v["c_b"]), D,
            v["dq"], v["ddq"])


def path_coefficients(
    mechanism: Mechanism, path: GeometricPath, grid: int | Sequence[float] = 400,
    fd_step: float = 1e-6, crossings_on_grid: bool = True, model: PathModel | None = None,
) -> PathCoefficients:
    """The path's torque coefficients on a grid that has every crossing as a grid point.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    grid : int or sequence of float, optional
        A number of uniform intervals, or the grid itself (in ``[0, 1]``); crossings are
        inserted, and uniform points closer than half an interval to one are dropped.
    fd_step : float, optional
        Step of the central difference for ``N'`` and ``det A'`` at the crossings.
    crossings_on_grid : bool, optional
        Insert the crossings into the grid (and treat them); False only to reproduce
        what a stock re-timing does.
    model : PathModel, optional
        The path model to evaluate (built here if not given; pass one to reuse it, and
        the coefficients computed on it before for the same grid are reused too).
    """
    model = model or PathModel(mechanism, path)
    if np.ndim(grid) == 0:
        base = np.linspace(0.0, 1.0, int(grid) + 1)
    else:
        base = np.unique(np.clip(np.asarray(grid, dtype=float), 0.0, 1.0))
    # The coefficients do not depend on the limits: a model re-timed again on the same
    # grid (other limits, a study's next case) reuses them.
    key = (id(mechanism), id(path), base.tobytes(), float(fd_step), bool(crossings_on_grid))
    known = _COMPUTED.setdefault(model, {})
    if key not in known:
        computed = _path_coefficients(mechanism, path, base, fd_step, crossings_on_grid, model)
        for value in vars(computed).values():  # shared by later calls: not to be edited
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
        known[key] = computed
    return known[key]


#: Per path model, the coefficients computed on it, by grid (freed with the model).
_COMPUTED: "weakref.WeakKeyDictionary[PathModel, dict]" = weakref.WeakKeyDictionary()


def _path_coefficients(mechanism, path, base, fd_step, crossings_on_grid, model) -> PathCoefficients:
    crossings = (find_crossings(mechanism, path, base, twist_jacobian=model.twist_jacobian)
                 if crossings_on_grid else [])
    for c in crossings:
        if c.kind is not CrossingKind.TRANSVERSAL or c.corank != 1:
            raise InputError(f"the path meets the locus at s = {c.u:.6g} as a {c.kind.value} "
                             f"(corank {c.corank}): one condition is not enough there")
    s = base
    for c in crossings:  # drop a grid point closer than half its segment to the crossing
        k = int(np.clip(np.searchsorted(base, c.u), 1, base.size - 1))
        s = s[np.abs(s - c.u) > 0.5 * (base[k] - base[k - 1])]
    s = np.unique(np.concatenate([s, [0.0, 1.0], [c.u for c in crossings]]))
    values = model.evaluate(s)  # one mapped call
    a_N, b_N, c_N, D, dq, ddq = _N_coefficients(values)
    index = [int(np.argmin(np.abs(s - c.u))) for c in crossings]
    # Each crossing needs its own two neighbouring segments, away from the path's ends
    # (their ṡ² is fixed): the condition is restored on them after toppra.
    if any(k < 2 or k > s.size - 3 for k in index) or np.any(np.diff(index) < 3):
        raise InputError("the grid is too coarse around a crossing (it needs two grid "
                         "points on each side, not shared with another crossing)")
    rows = []
    for k, c in zip(index, crossings):
        # (contiguous, as one point's evaluation gives them: BLAS sums a strided row in
        # another order, and the result would differ in its last bits)
        cond = model.condition(c.u, at={name: np.ascontiguousarray(value[k])
                                        for name, value in values.items()})
        h = fd_step
        a2, b2, c2, D2, *_ = _N_coefficients(model.evaluate(np.array([c.u - h, c.u + h])))
        da, db, dc = ((v[1] - v[0]) / (2 * h) for v in (a2, b2, c2))
        dD = (D2[1] - D2[0]) / (2 * h)
        # τ(s*) = N'/D' with N' = a_N' u + b_N' x + 2 b_N u + c_N' (u constant on the segment).
        rows.append({
            "alpha": cond.alpha, "beta": cond.beta, "gamma": cond.gamma,
            "lim_a": (da + 2 * b_N[k]) / dD, "lim_b": db / dD, "lim_c": dc / dD,
        })
    return PathCoefficients(s, a_N, b_N, c_N, D, dq, ddq, index, rows)


@dataclass(frozen=True)
class Tabulated:
    """A canonical linear constraint ``a u + b x + c = v``, ``F v ≤ g`` tabulated on the
    grid (toppra's form; :mod:`~optsing.retime.engine` hands it to toppra).

    Attributes
    ----------
    a, b, c : ndarray
        Shape (K, k).
    F : ndarray
        Shape (K, r, k).
    g : ndarray
        Shape (K, r).
    name : str
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    F: np.ndarray
    g: np.ndarray
    name: str


@dataclass(frozen=True)
class RateBound:
    """``x = ṡ² ≤ xbound`` per grid point: ``xbound`` of shape (K, 2) as ``[0, upper]``."""

    xbound: np.ndarray
    name: str = "joint_velocity"


def _box(values_a, values_b, values_c, lower, upper):
    """``lower ≤ a u + b x + c ≤ upper`` as toppra's ``F v ≤ g`` (rows: v ≤ up, −v ≤ −lo)."""
    K, k = values_a.shape
    F = np.concatenate([np.eye(k), -np.eye(k)])
    g = np.concatenate([upper, -lower], axis=1)
    return values_a, values_b, values_c, np.broadcast_to(F, (K, 2 * k, k)).copy(), g


def _torque_constraint(coeff: PathCoefficients, tau_max: np.ndarray | None) -> Tabulated:
    """Rows: the torque (n, none without a torque limit) and the condition (1).

    Off the crossings the torque rows are ``|N| ≤ τ_max |det A|`` and the condition row
    is idle (``0 ∈ [−1, 1]``); at a crossing the torque rows are the one-sided torque
    ``τ(s*) = lim_a u + lim_b x + lim_c`` within ``±τ_max`` and the condition row is
    ``|α u + β x + γ| ≤ band`` (normalised by the coefficients' size). Every torque row is
    divided by its bound (within ±1 then): ``det A`` has another scale in another form of
    the same robot (a descriptor mechanism's, of its passive joints, is 8–17 times the
    3-RRR's), and toppra's LPs are not scale-free. The condition
    is imposed whatever the limits: without it a plan limited only in its joint rates
    would cross with unbounded torques (and restoring it afterwards would move the
    neighbours' ṡ² far from what toppra bounded).
    """
    K = coeff.a_N.shape[0]
    n = 0 if tau_max is None else coeff.a_N.shape[1]
    a, b, c = np.zeros((K, n + 1)), np.zeros((K, n + 1)), np.zeros((K, n + 1))
    lower, upper = np.full((K, n + 1), -1.0), np.full((K, n + 1), 1.0)
    if n:
        bound = tau_max[None, :] * np.abs(coeff.det_A)[:, None]
        a[:, :n], b[:, :n], c[:, :n] = coeff.a_N, coeff.b_N, coeff.c_N
        lower[:, :n], upper[:, :n] = -bound, bound
    for k, row in zip(coeff.crossing_index, coeff.crossing_rows):
        if n:
            a[k, :n], b[k, :n], c[k, :n] = row["lim_a"], row["lim_b"], row["lim_c"]
            lower[k, :n], upper[k, :n] = -tau_max, tau_max
        scale = max(abs(row["alpha"]), abs(row["beta"]), abs(row["gamma"]))
        a[k, n], b[k, n], c[k, n] = row["alpha"] / scale, row["beta"] / scale, row["gamma"] / scale
        lower[k, n], upper[k, n] = -CONDITION_BAND, CONDITION_BAND
    if n:  # the torque rows within ±1 (where a bound is zero, as it is)
        size = np.where(upper[:, :n] > 0, upper[:, :n], 1.0)
        for values in (a, b, c, lower, upper):
            values[:, :n] /= size
    return Tabulated(*_box(a, b, c, lower, upper), name="torque" if n else "condition")


def _acceleration_constraint(coeff, accel, decel) -> Tabulated:
    """``−d_i ≤ sign(q'_i) q̈_i ≤ a_i`` with ``q̈ = q' u + q'' x``."""
    sign = np.sign(coeff.dq)
    a = np.abs(coeff.dq)
    b = sign * coeff.ddq
    lower = np.broadcast_to(-decel, a.shape).copy()
    upper = np.broadcast_to(accel, a.shape).copy()
    still = sign == 0  # q'_i = 0: q̈_i = q''_i x, the tighter of the two bounds both ways
    b[still] = coeff.ddq[still]
    tight = np.broadcast_to(np.minimum(accel, decel), a.shape)
    lower[still], upper[still] = -tight[still], tight[still]
    return Tabulated(*_box(a, b, np.zeros_like(a), lower, upper), name="joint_acceleration")


@dataclass(frozen=True)
class RetimeResult:
    """A re-timed path.

    Attributes
    ----------
    law : PiecewisePolynomialLaw
        ``s(t)``, piecewise quadratic (constant acceleration between grid points).
    trajectory : PathTrajectory
    duration : float
        s.
    grid : ndarray
        The grid in ``s``, crossings included. Shape (K,).
    sd : ndarray
        ``ṡ`` at the grid points. Shape (K,).
    coefficient_time, solve_time : float
        Seconds to evaluate the coefficients, and in toppra.
    condition_correction : float
        Largest relative change of ``ṡ²`` made to restore the condition exactly at the
        crossings after toppra (see :func:`_restore_conditions`).
    coefficients : PathCoefficients
    """

    law: PiecewisePolynomialLaw
    trajectory: PathTrajectory
    duration: float
    grid: np.ndarray
    sd: np.ndarray
    coefficient_time: float
    solve_time: float
    condition_correction: float
    coefficients: PathCoefficients = field(repr=False)

    #: A re-timing that returns has succeeded (toppra's failures raise RetimeFailure).
    success = True
    status = "solved"
    message = "toppra: Ok"


def retime(
    mechanism: Mechanism,
    path: GeometricPath,
    limits: DriveLimits | None = None,
    grid: int | Sequence[float] = 400,
    stock_torque: bool = False,
    model: PathModel | None = None,
    compile: bool = False,
    **limit_values,
) -> RetimeResult:
    """Time-optimal re-timing of a path under drive limits, through its crossings.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    limits : DriveLimits, optional
        Or the limits by name as keywords: ``torque_limit`` (``τ_max,i``),
        ``joint_velocity_limit`` (``|q̇_i| ≤ v_i``), ``joint_acceleration_limit`` (``a_i``:
        the bound on ``q̈_i`` while ``|q̇_i|`` grows) and ``joint_deceleration_limit``
        (``d_i``: while ``|q̇_i|`` decreases; the acceleration limit if omitted). Joint
        ranges are checks of the path (see :func:`~optsing.feasibility.check_path_ranges`).
    grid : int or sequence of float, optional
        Uniform intervals in ``s``, or the grid (crossings are inserted).
    stock_torque : bool, optional
        Use toppra's own torque constraint on a grid that ignores the crossings, as a
        stock re-timing would (it breaks there: for comparison only).
    model : PathModel, optional
        A path model built before, to reuse (its construction is ~10 ms).
    compile : bool, optional
        Build the path model (when none is given) with its coefficients compiled to C.
    **limit_values : Any
        The limits by name, instead of ``limits``.

    Returns
    -------
    RetimeResult

    Raises
    ------
    RetimeFailure
        toppra finds the path not parametrizable under the limits.
    InputError
        No limit is given, or one that re-timing cannot impose (a torque-rate limit).

    Examples
    --------
    >>> from optsing import LinePath
    >>> from optsing_problems.five_bar import five_bar
    >>> result = retime(five_bar(), LinePath((0.1, 0.345), (-0.1, 0.145)), torque_limit=0.3435)
    >>> round(result.duration, 2)
    1.6
    """
    from . import engine  # toppra, imported when a re-timing runs

    limits = DriveLimits.resolve(mechanism, limits=limits, **limit_values)
    tau_max, vel = limits.torque_limit, limits.joint_velocity_limit
    acc, dec = limits.joint_acceleration_limit, limits.deceleration
    if limits.torque_rate_limit is not None:
        raise InputError("torque_rate_limit: re-timing cannot impose it (toppra bounds s̈ and "
                         "ṡ²; plan with solve instead)")
    if tau_max is None and vel is None and acc is None:
        raise InputError("give at least one limit (torque, joint velocity or joint acceleration)")

    t0 = time.perf_counter()
    model = model or PathModel(mechanism, path, compile=compile)
    coeff = path_coefficients(mechanism, path, grid, crossings_on_grid=not stock_torque,
                              model=model)
    constraints: list = []
    if stock_torque:
        if tau_max is not None:
            constraints.append(engine.stock_torque_constraint(mechanism, tau_max))
    elif tau_max is not None or coeff.crossing_index:
        constraints.append(_torque_constraint(coeff, tau_max))
    if vel is not None:
        with np.errstate(divide="ignore"):
            bound = np.min(np.where(np.abs(coeff.dq) > 0, (vel / np.abs(coeff.dq)) ** 2, np.inf), axis=1)
        constraints.append(RateBound(np.column_stack([np.zeros_like(bound), bound])))
    if acc is not None:
        constraints.append(_acceleration_constraint(coeff, acc, dec))
    coefficient_time = time.perf_counter() - t0

    t1 = time.perf_counter()
    sd, failure = engine.parametrize(constraints, path, coeff.s)
    solve_time = time.perf_counter() - t1
    if failure:
        raise RetimeFailure(f"toppra finds no parametrization under the limits ({failure})")
    sd, correction = _restore_conditions(coeff, np.asarray(sd, dtype=float))
    law = _constant_acceleration_law(coeff.s, sd)
    return RetimeResult(law, PathTrajectory(path, law, "retimed"), law.duration, coeff.s, sd,
                        coefficient_time, solve_time, correction, coeff)


def _restore_conditions(coeff: PathCoefficients, sd: np.ndarray) -> tuple[np.ndarray, float]:
    """Make the condition hold exactly on both segments next to each crossing.

    toppra's LP keeps the condition's equality band only to its solver tolerance (a
    relative residual of ~1e-6, which leaves a small 1/δ torque). With ``x_k = ṡ²`` at
    the crossing kept, ``u* = −(β x_k + γ)/α`` on both segments fixes the neighbours:
    ``x_{k∓1} = x_k ∓ 2Δ u*``. Returns the new ``ṡ`` and the largest relative change
    of ``ṡ²`` (reported). The neighbours' other constraints are not re-solved: the
    change is of toppra's tolerance, and the result is certified against every limit.
    """
    x = sd**2
    new = x.copy()
    ds = np.diff(coeff.s)
    for k, row in zip(coeff.crossing_index, coeff.crossing_rows):  # 2 ≤ k ≤ K − 3
        u = -(row["beta"] * x[k] + row["gamma"]) / row["alpha"]
        new[k - 1] = x[k] - 2 * ds[k - 1] * u
        new[k + 1] = x[k] + 2 * ds[k] * u
    if np.any(new < 0):
        raise RetimeFailure("restoring the condition at a crossing would need ṡ² < 0")
    change = float(np.max(np.abs(new - x) / np.maximum(x, 1e-300), initial=0.0))
    return np.sqrt(new), change


def _constant_acceleration_law(s: np.ndarray, sd: np.ndarray) -> PiecewisePolynomialLaw:
    """``s(t)`` with constant ``s̈`` on each grid segment (toppra's ParametrizeConstAccel)."""
    ds = np.diff(s)
    mean_rate = 0.5 * (sd[:-1] + sd[1:])
    if np.any(mean_rate <= 0):
        raise RetimeFailure("the re-timed path stops inside the motion (ṡ = 0 at two grid points)")
    dt = ds / mean_rate
    u = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)
    breaks = np.concatenate([[0.0], np.cumsum(dt)])
    coefficients = np.column_stack([s[:-1], sd[:-1], u / 2])
    # The arrays as they are (the law makes its tuples once): a tuple of each numpy row
    # first was 0.4 ms of a re-timing on 400 points.
    return PiecewisePolynomialLaw(breaks, coefficients, "retimed")
