"""Certification: re-evaluate any trajectory on a fine grid and judge its crossings.

Nothing optsing reports as passable rests on a planner's nodes (DESIGN.md §4). A
trajectory is sampled uniformly (``samples`` points) and, around each Type-2
crossing, geometrically down to ``δ = 1e-6`` of its duration. At each crossing the
torque of every drive is fitted on each side as

.. math::  \\delta\\,\\tau_i(t_c \\pm \\delta) \\approx k_i + c_i\\,\\delta + b_i\\,\\delta^2,

over ``δ ∈ [1e-6, 1e-3] · duration``: ``k_i`` is the coefficient of the unbounded part
(``|τ_i| ≈ k_i/δ``). The crossing is bounded iff ``max_i k_i ≤ 1e-6 · τ_ref ·
duration``, with ``τ_ref`` the largest torque limit if limits are given, else the
peak ``|τ|`` outside ``|t − t_c| < 1 %`` of the duration. Bounded crossings report
their one-sided limits (``c_i``, refitted without the ``1/δ`` term) and the jump
between them; ``peak_torque`` includes them. Unbounded ones report ``k_i``, and the
peak is taken outside the window they exclude (``crossing_window``). Verdicts, in
order of precedence: ``joint_range_exceeded`` (a joint leaves its range),
``not_passable`` (some crossing unbounded), ``limits_exceeded`` (``|τ_i| > τ_max,i (1 +
1e-3)`` somewhere, or another limit of :class:`~optsing.limits.DriveLimits`), ``passable``
or ``no_crossing``.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from .errors import InputError
from .limits import RANGE_LIMITS, DriveLimits
from .mechanism import Mechanism, MotionSamples
from .singularity import (
    CrossingKind,
    PathCondition,
    condition_residual,
    find_crossings,
    null_direction,
    path_condition,
)
from .trajectory import PathTrajectory, Trajectory

__all__ = ["Verdict", "CertificationSettings", "CrossingReport", "LimitCheck", "Certificate",
           "certify"]

logger = logging.getLogger(__name__)


class Verdict(str, Enum):
    """The judgement of a trajectory."""

    PASSABLE = "passable"  #: crosses the Type-2 locus with bounded efforts, within limits
    NOT_PASSABLE = "not_passable"  #: some crossing needs unbounded efforts
    LIMITS_EXCEEDED = "limits_exceeded"  #: bounded, but some effort exceeds its limit
    NO_CROSSING = "no_crossing"  #: never meets the Type-2 locus, within limits
    OUT_OF_REACH = "out_of_reach"  #: leaves the reachable set: not a motion of the robot
    #: leaves a joint's range (actuated or passive): not a motion of this robot either
    JOINT_RANGE_EXCEEDED = "joint_range_exceeded"


@dataclass(frozen=True)
class CertificationSettings:
    """Tolerances of the certificate (DESIGN.md §4); always reported with it.

    Attributes
    ----------
    samples : int
        Uniform samples over the duration, end points included.
    bounded_tolerance : float
        A crossing is bounded iff ``max k_i ≤ bounded_tolerance · τ_ref · duration``.
    limit_tolerance : float
        A limit is exceeded iff ``|τ_i| > τ_max,i (1 + limit_tolerance)``.
    window : float
        Half-width, as a fraction of the duration, of the neighbourhood of an
        unbounded crossing left out of the peak.
    fit_range : (float, float)
        Range of ``δ / duration`` over which the one-sided fits are made.
    fit_points : int
        Geometrically spaced ``δ`` per side in the fits.
    """

    samples: int = 4001
    #: Fewest uniform samples accepted: the peak search needs a grid that sees the peaks.
    MIN_SAMPLES = 101
    bounded_tolerance: float = 1e-6
    limit_tolerance: float = 1e-3
    window: float = 0.01
    fit_range: tuple[float, float] = (1e-6, 1e-3)
    fit_points: int = 16

    def __post_init__(self) -> None:
        if self.samples < self.MIN_SAMPLES:
            raise InputError(f"certification.samples must be at least {self.MIN_SAMPLES}")
        lo, hi = self.fit_range
        if not 0.0 < lo < hi < self.window:
            raise InputError(
                f"certification: the fit range [{lo:g}, {hi:g}] must lie inside the window "
                f"{self.window:g} (fit_range = [lo, hi] with 0 < lo < hi < window)"
            )
        if self.fit_points < 8:
            raise InputError("certification.fit_points must be at least 8")


@dataclass(frozen=True)
class CrossingReport:
    """What happens at one crossing of the Type-2 locus.

    Attributes
    ----------
    t : float
        Crossing time, s.
    x, q : ndarray
        Pose and joints there.
    s : float or None
        Path parameter there, for a trajectory on a path.
    kind : CrossingKind
    corank : int
        Rank deficiency of ``A_t`` there.
    t_s : ndarray
        Uncontrollable direction (unit, largest component positive). Shape (m,).
    residual : float
        ``t_sᵀ W_p`` at the crossing.
    condition : PathCondition or None
        ``α s̈ + β ṡ² + γ`` for the reported ``t_s``, for a trajectory on a path.
    singular_coefficient : ndarray
        ``k_i = lim |τ_i| |t − t_c|``, the larger of the two sides; NaN (null in
        JSON) where the torque could not be evaluated close enough to fit (for a tangency,
        where ``τ`` may grow like ``1/δ²``, plus that part's size at the smallest
        ``δ``: ``k₂/δ_min``). Shape (n,).
    bounded : bool
    torque_before, torque_after : ndarray or None
        One-sided limits of τ (None where unbounded). Shape (n,).
    configuration : ndarray or None
        All the joints there, for a mechanism in descriptor form (whose ``t_s`` is then
        the passive joints' direction, shape (k,)); None otherwise.
    """

    t: float
    x: np.ndarray
    q: np.ndarray
    s: float | None
    kind: CrossingKind
    corank: int
    t_s: np.ndarray
    residual: float
    condition: PathCondition | None
    singular_coefficient: np.ndarray
    bounded: bool
    torque_before: np.ndarray | None
    torque_after: np.ndarray | None
    configuration: np.ndarray | None = None

    @property
    def torque_jump(self) -> np.ndarray | None:
        if self.torque_before is None or self.torque_after is None:
            return None
        return self.torque_after - self.torque_before

    def to_dict(self) -> dict[str, Any]:
        out = {key: getattr(self, key) for key in ("t", "s", "corank", "residual", "bounded")}
        out["kind"] = CrossingKind(self.kind).value
        for key in ("x", "q", "t_s", "singular_coefficient", "torque_before", "torque_after",
                    "torque_jump"):
            value = getattr(self, key)
            out[key] = None if value is None else np.asarray(value, float).tolist()
        out["condition"] = None if self.condition is None else self.condition.as_dict()
        if self.configuration is not None:
            out["configuration"] = np.asarray(self.configuration, float).tolist()
        return out


@dataclass(frozen=True)
class LimitCheck:
    """One limit checked on the fine grid.

    Attributes
    ----------
    name : str
        The limit's name (:data:`optsing.limits.LIMIT_NAMES`).
    components : tuple of str
        What each entry is about: the drives, or the passive joints.
    peak : ndarray
        Rate limits: the peak of the bounded quantity per component (``|τ_i|``,
        ``|q̇_i|`` …; for accelerations with a deceleration limit, of ``± sign(q̇_i)
        q̈_i``). Ranges: ``[min, max]`` reached per component, shape (k, 2).
    limit : ndarray
        Shape (k,), or (k, 2) for a range.
    margin : ndarray
        ``limit − peak`` per component; for a range the distance to the nearer bound,
        ``min(q − lo, hi − q)`` over the motion. Negative: exceeded. Shape (k,).
    exceeded : bool
        Beyond the limit tolerance somewhere on the grid (relative to the limit; for a
        range relative to its width).
    overshoot_times : ndarray
        Grid times where it is exceeded, s (empty when it is not).
    """

    name: str
    components: tuple[str, ...]
    peak: np.ndarray
    limit: np.ndarray
    margin: np.ndarray
    exceeded: bool
    overshoot_times: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        times = self.overshoot_times
        return {
            "components": list(self.components),
            "peak": self.peak.tolist(),
            "limit": self.limit.tolist(),
            "margin": self.margin.tolist(),
            "exceeded": self.exceeded,
            "overshoot_span": [float(times.min()), float(times.max())] if times.size else None,
        }


@dataclass(frozen=True)
class Certificate:
    """The verdict on one trajectory, with the figures behind it.

    Attributes
    ----------
    name : str
    duration : float
        s.
    verdict : Verdict
    peak_torque : ndarray
        Peak ``|τ_i|`` (outside the windows of unbounded crossings). Shape (n,).
    torque_limit : ndarray or None
        ``τ_max,i``. Shape (n,).
    margin : ndarray or None
        ``τ_max,i − peak_i`` (negative: exceeded). Shape (n,).
    crossing_window : list of (float, float)
        Time windows left out of the peak (one per unbounded crossing), s; in JSON a
        list of ``[start, end]`` pairs, or null.
    crossings : list of CrossingReport
    torque_reference : float
        ``τ_ref`` of the boundedness test.
    settings : CertificationSettings
    motion : MotionSamples
        The fine-grid motion the figures come from (crossing instants excluded).
    limits : DriveLimits
        What the plan was checked against.
    checks : dict of str to LimitCheck
        One per limit imposed, by its name (``"torque_limit"``, ``"joint_range"`` …).
    notes : tuple of str
        Findings that are no verdict but a reader must see (a law that ends short of
        its path's goal).
    """

    name: str
    duration: float
    verdict: Verdict
    peak_torque: np.ndarray
    torque_limit: np.ndarray | None
    margin: np.ndarray | None
    crossing_window: list[tuple[float, float]]
    crossings: list[CrossingReport]
    torque_reference: float
    settings: CertificationSettings
    motion: MotionSamples = field(repr=False)
    limits: DriveLimits | None = None
    checks: dict[str, LimitCheck] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def passable(self) -> bool:
        return self.verdict in (Verdict.PASSABLE, Verdict.NO_CROSSING)

    @property
    def exceeded(self) -> dict[str, LimitCheck]:
        """The checks that fail, by limit name."""
        return {name: check for name, check in self.checks.items() if check.exceeded}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the form of one entry of ``summary.json``'s ``"trajectories"``."""
        window = self.crossing_window
        return {
            "name": self.name,
            "duration": self.duration,
            "verdict": self.verdict.value,
            "peak_torque": self.peak_torque.tolist(),
            "torque_limit": None if self.torque_limit is None else self.torque_limit.tolist(),
            "margin": None if self.margin is None else self.margin.tolist(),
            "crossing_window": [list(w) for w in window] if window else None,
            "crossings": [c.to_dict() for c in self.crossings],
            "torque_reference": self.torque_reference,
            "limits": {name: check.to_dict() for name, check in self.checks.items()},
            "notes": list(self.notes),
            "tolerances": {
                k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self.settings).items()
            },
            "grid_samples": int(self.motion.t.size),
        }


def certify(
    mechanism: Mechanism,
    trajectory: Trajectory,
    limits: DriveLimits | None = None,
    settings: CertificationSettings | None = None,
    name: str | None = None,
    **limit_values: Any,
) -> Certificate:
    """Certify a trajectory: crossings, their boundedness, every limit, a verdict.

    Parameters
    ----------
    mechanism : Mechanism
    trajectory : Trajectory
        Any trajectory of the platform (``dof == m``).
    limits : DriveLimits, optional
        The limits the plan was made under; every one of them is checked on the fine
        grid, and exceeding one by more than the limit tolerance is ``limits_exceeded``.
    settings : CertificationSettings, optional
    name : str, optional
        Defaults to the trajectory's ``name``.
    **limit_values : Any
        Instead of ``limits``: the limits by their names (``torque_limit=0.3435``,
        ``joint_range=[...]``, see :mod:`optsing.limits`).

    Returns
    -------
    Certificate

    Examples
    --------
    >>> from optsing import LinePath, PathTrajectory, rest_to_rest_quintic
    >>> from optsing_problems.five_bar import five_bar
    >>> line = LinePath((0.1, 0.345), (-0.1, 0.145))
    >>> cert = certify(five_bar(), PathTrajectory(line, rest_to_rest_quintic(2.0)))
    >>> cert.verdict.value
    'not_passable'
    """
    settings = settings or CertificationSettings()
    name = name or getattr(trajectory, "name", "trajectory")
    T = float(trajectory.duration)
    limits = DriveLimits.resolve(mechanism, limits=limits, **limit_values)
    limit = limits.torque_limit

    uniform = np.linspace(0.0, T, settings.samples)
    x_uniform = np.atleast_2d(trajectory(uniform))
    q_uniform = mechanism.joint_path(x_uniform, what="motion")
    detected = find_crossings(mechanism, trajectory, uniform, joints=q_uniform)

    lo, hi = settings.fit_range
    deltas = T * np.geomspace(lo, hi, settings.fit_points)
    refine = T * np.geomspace(lo, settings.window * 2, 40)
    extra = [c.u + sign * refine for c in detected for sign in (-1.0, 1.0)]
    grid = np.unique(np.concatenate([uniform, *extra])) if extra else uniform
    grid = grid[(grid >= 0.0) & (grid <= T)]
    for c in detected:  # the crossing instant itself: τ is undefined there
        grid = grid[np.abs(grid - c.u) > 0.5 * lo * T]
    motion = mechanism.inverse_dynamics_along(trajectory, grid)

    window_half = settings.window * T
    outside = np.ones(grid.size, dtype=bool)
    for c in detected:
        outside &= np.abs(grid - c.u) >= window_half
    finite = np.all(np.isfinite(motion.tau), axis=1)
    tau_outside = np.abs(motion.tau[outside & finite])
    peak_outside = tau_outside.max(axis=0) if tau_outside.size else np.zeros(mechanism.n)
    tau_ref = float(limit.max()) if limit is not None else float(peak_outside.max())
    threshold = settings.bounded_tolerance * max(tau_ref, np.finfo(float).tiny) * T

    reports = [
        _crossing_report(mechanism, trajectory, c, deltas, threshold,
                         q_uniform[np.argmin(np.abs(uniform - c.u))]) for c in detected
    ]

    keep = finite.copy()
    windows: list[tuple[float, float]] = []
    for report in reports:
        if not report.bounded:
            keep &= np.abs(grid - report.t) >= window_half
            windows.append((max(0.0, report.t - window_half), min(T, report.t + window_half)))
    peak, peak_times = _refined_peak(mechanism, trajectory, grid, motion.tau, keep)
    for report in reports:  # a bounded crossing's one-sided limits count, at its time
        for limit_value in (report.torque_before, report.torque_after):
            if report.bounded and limit_value is not None:
                higher = np.abs(limit_value) > peak
                peak, peak_times = np.where(higher, np.abs(limit_value), peak), np.where(
                    higher, report.t, peak_times)
    torque = np.where(keep[:, None], np.abs(np.nan_to_num(motion.tau)), 0.0)
    checks = _limit_checks(mechanism, trajectory, limits, settings, motion, detected,
                           torque, peak, peak_times)
    if any(checks[k].exceeded for k in RANGE_LIMITS if k in checks):
        verdict = Verdict.JOINT_RANGE_EXCEEDED
    elif any(not r.bounded for r in reports):
        verdict = Verdict.NOT_PASSABLE
    elif any(check.exceeded for check in checks.values()):
        verdict = Verdict.LIMITS_EXCEEDED
    elif reports:
        verdict = Verdict.PASSABLE
    else:
        verdict = Verdict.NO_CROSSING
    logger.info("%s: %s, %d crossing(s)", name, verdict.value, len(reports))
    return Certificate(
        name=name,
        duration=T,
        verdict=verdict,
        peak_torque=peak,
        torque_limit=limit,
        margin=None if limit is None else limit - peak,
        crossing_window=windows,
        crossings=reports,
        torque_reference=tau_ref,
        settings=settings,
        motion=motion,
        limits=limits,
        checks=checks,
        notes=_notes(trajectory),
    )


def _limit_checks(mechanism, trajectory, limits: DriveLimits, settings, motion, detected,
                  torque, peak_torque, peak_times) -> dict[str, LimitCheck]:
    """Every imposed limit against the fine-grid motion (module doc, DESIGN.md §4)."""
    t, over = motion.t, 1.0 + settings.limit_tolerance
    drives = limits.drives

    def rate(name, values, limit, peak=None, extra_times=()):
        peak = np.max(values, axis=0) if peak is None else peak
        beyond = np.any(values > limit * over, axis=1)
        times = np.unique(np.concatenate([t[beyond], extra_times]))
        return LimitCheck(name, drives, peak, limit, limit - peak,
                          bool(np.any(peak > limit * over)), times)

    def span(name, components, values, bounds):
        width = bounds[:, 1] - bounds[:, 0]
        outside = np.maximum(bounds[:, 0] - values, values - bounds[:, 1])
        margin = -np.max(outside, axis=0)
        beyond = np.any(outside > settings.limit_tolerance * width, axis=1)
        reached = np.column_stack([values.min(axis=0), values.max(axis=0)])
        return LimitCheck(name, components, reached, bounds, margin,
                          bool(np.any(beyond)), t[beyond])

    checks: dict[str, LimitCheck] = {}
    if limits.torque_limit is not None:
        limit = limits.torque_limit
        late = [peak_times[i] for i in range(limit.size) if peak_torque[i] > limit[i] * over]
        checks["torque_limit"] = rate("torque_limit", torque, limit, peak_torque, late)
    if limits.torque_rate_limit is not None:
        away = np.ones(t.size, dtype=bool)
        for c in detected:
            away &= np.abs(t - c.u) >= settings.fit_range[1] * trajectory.duration
        xddd = np.atleast_2d(trajectory(t, 3))
        value = np.abs(mechanism.torque_rate(motion.x, motion.xd, motion.xdd, xddd,
                                             motion.configurations))
        value = np.where(away[:, None], np.nan_to_num(value), 0.0)
        checks["torque_rate_limit"] = rate("torque_rate_limit", value, limits.torque_rate_limit)
    if limits.joint_velocity_limit is not None:
        checks["joint_velocity_limit"] = rate("joint_velocity_limit", np.abs(motion.qd),
                                              limits.joint_velocity_limit)
    if limits.joint_acceleration_limit is not None:
        if limits.joint_deceleration_limit is None:
            checks["joint_acceleration_limit"] = rate(
                "joint_acceleration_limit", np.abs(motion.qdd), limits.joint_acceleration_limit)
        else:  # signed: speeding up / slowing down
            along = np.sign(motion.qd) * motion.qdd
            checks["joint_acceleration_limit"] = rate(
                "joint_acceleration_limit", np.maximum(along, 0.0), limits.joint_acceleration_limit)
            checks["joint_deceleration_limit"] = rate(
                "joint_deceleration_limit", np.maximum(-along, 0.0), limits.joint_deceleration_limit)
    if limits.joint_range is not None:
        checks["joint_range"] = span("joint_range", drives, motion.q, limits.joint_range)
    if limits.passive_joint_range:
        names = tuple(limits.passive_joint_range)
        columns = [mechanism.passive_joint_names.index(j) for j in names]
        values = np.atleast_2d(mechanism.passive_joint_values(motion.x, motion.configurations))[:, columns]
        bounds = np.array([limits.passive_joint_range[j] for j in names])
        checks["passive_joint_range"] = span("passive_joint_range", names, values, bounds)
    return checks


def _notes(trajectory) -> tuple[str, ...]:
    """A law on a path that does not end at the path's goal (or start at its start)."""
    if not isinstance(trajectory, PathTrajectory):
        return ()
    notes = []
    s0, s1 = (float(trajectory.path_parameter(v)) for v in (0.0, trajectory.duration))
    if abs(s0) > 1e-6:
        notes.append(f"starts at s = {s0:.6g}, not at the path's start (s = 0)")
    if abs(s1 - 1.0) > 1e-6:
        notes.append(f"ends at s = {s1:.6g}, {'short of' if s1 < 1 else 'past'} the path's goal "
                     "(s = 1)")
    return tuple(notes)


def _fit_side(tau: np.ndarray, d: np.ndarray, tangent: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fit ``τ(δ) = k₂/δ² + k/δ + c + b δ + e δ²`` (k₂ only for a tangency) on one side.

    Least squares in τ itself, with every column scaled to unit norm: the singular
    terms are then fixed by the smallest δ and the finite part is not biased by the
    curvature at the largest δ. Returns ``(k, k₂, c)``, each of shape (n,).
    """
    columns = ([d**-2.0] if tangent else []) + [1.0 / d, np.ones_like(d), d, d**2]
    basis = np.column_stack(columns)
    scale = np.linalg.norm(basis, axis=0)
    fit = np.linalg.lstsq(basis / scale, tau, rcond=None)[0] / scale[:, None]
    if tangent:
        return fit[1], fit[0], fit[2]
    return fit[0], np.zeros_like(fit[0]), fit[1]


def _crossing_report(mechanism, trajectory, crossing, deltas, threshold, seed) -> CrossingReport:
    t_c = crossing.u
    x, xd, xdd = (np.asarray(trajectory(t_c, k), dtype=float) for k in range(3))
    q = mechanism.inverse_kinematics(x, seed)  # (from the nearest sample: its working mode)
    t_s, _ = null_direction(mechanism, x, q)
    residual = condition_residual(mechanism, x, xd, xdd, q, t_s)
    s, condition = None, None
    if isinstance(trajectory, PathTrajectory):
        s = float(trajectory.path_parameter(t_c))
        condition = path_condition(mechanism, trajectory.path, s, t_s)

    tangent = crossing.kind is not CrossingKind.TRANSVERSAL
    k_sides, finite_part, k2_sides = [], {}, []
    breaks = _breaks(trajectory)
    for label, sign in (("before", -1.0), ("after", 1.0)):
        # Stay on the smooth piece next to the crossing: a break of a piecewise law
        # inside the fit range would put a kink into a fit that assumes none.
        ahead = sign * (breaks - t_c)
        ahead = ahead[ahead > 1e-9 * trajectory.duration]
        reach = 0.9 * ahead.min() if ahead.size else np.inf
        side = deltas if reach >= deltas[-1] else np.geomspace(
            deltas[0], max(reach, 4 * deltas[0]), deltas.size)
        times = t_c + sign * side
        inside = (times >= 0.0) & (times <= trajectory.duration)
        if np.count_nonzero(inside) < 6:  # a crossing at an end of the motion: one side
            continue
        d, times = side[inside], times[inside]
        tau = mechanism.inverse_dynamics_along(trajectory, times).tau
        finite = np.all(np.isfinite(tau), axis=1)  # A is numerically singular very close
        if np.count_nonzero(finite) < 6:
            k_sides.append(np.full(mechanism.n, np.nan))
            continue
        k, k2, c = _fit_side(tau[finite], d[finite], tangent)
        k_sides.append(np.abs(k))
        k2_sides.append(np.abs(k2))
        finite_part[label] = c
    k = np.max(k_sides, axis=0)  # NaN (no finite fit) propagates: then not bounded
    # A tangency's 1/δ² part counts with its size at the smallest δ.
    k_total = k + (np.max(k2_sides, axis=0) / deltas[0] if tangent and k2_sides else 0.0)
    bounded = bool(np.all(np.isfinite(k_total)) and np.max(k_total) <= threshold)
    if crossing.corank > 1:
        logger.warning("crossing at t = %.6g has corank %d", t_c, crossing.corank)
    limits = finite_part if bounded else {}
    joints = mechanism.actuated_joints(q)
    return CrossingReport(
        t=float(t_c), x=x, q=joints, s=s, kind=crossing.kind, corank=crossing.corank,
        t_s=t_s, residual=residual, condition=condition, singular_coefficient=k_total,
        bounded=bounded, torque_before=limits.get("before"), torque_after=limits.get("after"),
        configuration=None if joints is q else q)


def _breaks(trajectory) -> np.ndarray:
    """Times where a piecewise time law changes piece (none for a smooth trajectory)."""
    law = getattr(trajectory, "law", trajectory)
    return np.asarray(getattr(law, "breaks", ()), dtype=float)


def _refined_peak(mechanism, trajectory, t, tau, keep, candidates: int = 3
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Peak |τ_i| refined between grid points around the largest local maxima, and when.

    The grid value is a lower bound; a bounded scalar maximisation on the two grid
    intervals around each of the ``candidates`` largest local maxima (per drive, in
    the kept region) makes the reported peak the torque's actual maximum. Returns the
    peaks and their times, each of shape (n,).
    """
    peak, when = np.zeros(mechanism.n), np.zeros(mechanism.n)
    for i in range(mechanism.n):
        values = np.where(keep, np.abs(tau[:, i]), -np.inf)
        if not np.any(np.isfinite(values)):
            continue
        k_max = int(np.argmax(values))
        peak[i], when[i] = values[k_max], t[k_max]
        interior = np.arange(1, t.size - 1)
        local = interior[(values[interior] >= values[interior - 1]) & (values[interior] >= values[interior + 1])]
        local = local[np.isfinite(values[local])]
        for k in local[np.argsort(values[local])[::-1][:candidates]]:
            if not (keep[k - 1] and keep[k + 1]):
                continue

            def negative(v, i=i):
                return -abs(mechanism.inverse_dynamics_along(trajectory, np.array([v])).tau[0, i])

            from scipy.optimize import minimize_scalar  # 0.4 s to import: when needed

            result = minimize_scalar(negative, bounds=(t[k - 1], t[k + 1]), method="bounded",
                                     options={"xatol": 1e-12 * trajectory.duration})
            if -result.fun > peak[i]:
                peak[i], when[i] = -result.fun, result.x
    return peak, when
