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
order of precedence: ``not_passable`` (some crossing unbounded), ``limits_exceeded``
(``|τ_i| > τ_max,i (1 + 1e-3)`` somewhere), ``passable`` or ``no_crossing``.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import Any, Sequence

import numpy as np
from scipy.optimize import minimize_scalar

from .errors import InputError
from .mechanism import Mechanism, MotionSamples
from .singularity import (
    PathCondition,
    condition_residual,
    find_crossings,
    null_direction,
    path_condition,
)
from .trajectory import PathTrajectory, Trajectory

__all__ = ["Verdict", "CertificationSettings", "CrossingReport", "Certificate", "certify"]

logger = logging.getLogger(__name__)


class Verdict(str, Enum):
    """The judgement of a trajectory."""

    PASSABLE = "passable"  #: crosses the Type-2 locus with bounded efforts, within limits
    NOT_PASSABLE = "not_passable"  #: some crossing needs unbounded efforts
    LIMITS_EXCEEDED = "limits_exceeded"  #: bounded, but some effort exceeds its limit
    NO_CROSSING = "no_crossing"  #: never meets the Type-2 locus, within limits
    OUT_OF_REACH = "out_of_reach"  #: leaves the reachable set: not a motion of the robot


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
    kind : str
        ``"transversal"`` or ``"tangent"``.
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
    """

    t: float
    x: np.ndarray
    q: np.ndarray
    s: float | None
    kind: str
    corank: int
    t_s: np.ndarray
    residual: float
    condition: PathCondition | None
    singular_coefficient: np.ndarray
    bounded: bool
    torque_before: np.ndarray | None
    torque_after: np.ndarray | None

    @property
    def torque_jump(self) -> np.ndarray | None:
        if self.torque_before is None or self.torque_after is None:
            return None
        return self.torque_after - self.torque_before

    def to_dict(self) -> dict[str, Any]:
        def listed(a):
            return None if a is None else np.asarray(a, dtype=float).tolist()

        return {
            "t": self.t,
            "x": listed(self.x),
            "q": listed(self.q),
            "s": self.s,
            "kind": self.kind,
            "corank": self.corank,
            "t_s": listed(self.t_s),
            "residual": self.residual,
            "condition": None if self.condition is None else self.condition.as_dict(),
            "singular_coefficient": listed(self.singular_coefficient),
            "bounded": self.bounded,
            "torque_before": listed(self.torque_before),
            "torque_after": listed(self.torque_after),
            "torque_jump": listed(self.torque_jump),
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
    drive_peaks : dict of str to ndarray
        Peak ``|q̇_i|`` and ``|q̈_i|`` on the fine grid (``"joint_velocity"``,
        ``"joint_acceleration"``; with a deceleration limit, the peaks of
        ``± sign(q̇_i) q̈_i``: ``"joint_acceleration"`` and ``"joint_deceleration"``),
        and peak ``|τ̇_i|`` (``"torque_rate"``, exact, from
        the trajectory's jerk; left out within ``fit_range[1]`` of a crossing) when a
        torque-rate limit is given.
    drive_limits : dict of str to ndarray
        The limits they were checked against (same keys; only those given).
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
    drive_peaks: dict[str, np.ndarray] = field(default_factory=dict)
    drive_limits: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def passable(self) -> bool:
        return self.verdict in (Verdict.PASSABLE, Verdict.NO_CROSSING)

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
            "drive_peaks": {k: v.tolist() for k, v in self.drive_peaks.items()},
            "drive_limits": {k: v.tolist() for k, v in self.drive_limits.items()},
            "tolerances": {
                k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self.settings).items()
            },
            "grid_samples": int(self.motion.t.size),
        }


def certify(
    mechanism: Mechanism,
    trajectory: Trajectory,
    torque_limit: Sequence[float] | float | None = None,
    settings: CertificationSettings | None = None,
    name: str | None = None,
    joint_velocity_limit: Sequence[float] | float | None = None,
    joint_acceleration_limit: Sequence[float] | float | None = None,
    torque_rate_limit: Sequence[float] | float | None = None,
    joint_deceleration_limit: Sequence[float] | float | None = None,
) -> Certificate:
    """Certify a trajectory: crossings, their boundedness, peaks, limits, a verdict.

    Parameters
    ----------
    mechanism : Mechanism
    trajectory : Trajectory
        Any trajectory of the platform (``dof == m``).
    torque_limit : float or sequence of float, optional
        ``τ_max,i`` per drive (a scalar applies to all), in the drives' units.
    settings : CertificationSettings, optional
    name : str, optional
        Defaults to the trajectory's ``name``.
    joint_velocity_limit, joint_acceleration_limit, torque_rate_limit : float or sequence, optional
        Further drive limits the plan was made under; exceeding one by more than the
        limit tolerance anywhere on the fine grid is ``limits_exceeded`` too.
    joint_deceleration_limit : float or sequence, optional
        With it, the acceleration limit applies while ``|q̇_i|`` grows and this one while
        it shrinks: ``−d_i ≤ sign(q̇_i) q̈_i ≤ a_i`` (DESIGN.md §3).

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

    limit = mechanism.per_drive(torque_limit, "torque_limit")
    drive_limits = {
        key: value for key, value in (
            ("joint_velocity", mechanism.per_drive(joint_velocity_limit, "joint_velocity_limit")),
            ("joint_acceleration",
             mechanism.per_drive(joint_acceleration_limit, "joint_acceleration_limit")),
            ("torque_rate", mechanism.per_drive(torque_rate_limit, "torque_rate_limit")),
            ("joint_deceleration",
             mechanism.per_drive(joint_deceleration_limit, "joint_deceleration_limit")),
        ) if value is not None
    }
    if "joint_deceleration" in drive_limits and "joint_acceleration" not in drive_limits:
        raise InputError("joint_deceleration_limit needs joint_acceleration_limit")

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
        _crossing_report(mechanism, trajectory, c, deltas, threshold) for c in detected
    ]

    keep = finite.copy()
    windows: list[tuple[float, float]] = []
    for report in reports:
        if not report.bounded:
            keep &= np.abs(grid - report.t) >= window_half
            windows.append((max(0.0, report.t - window_half), min(T, report.t + window_half)))
    peak = _refined_peak(mechanism, trajectory, grid, motion.tau, keep)
    for report in reports:
        if report.bounded:
            for limit_value in (report.torque_before, report.torque_after):
                if limit_value is not None:
                    peak = np.maximum(peak, np.abs(limit_value))

    drive_peaks = {
        "joint_velocity": np.abs(motion.qd).max(axis=0),
        "joint_acceleration": np.abs(motion.qdd).max(axis=0),
    }
    if "joint_deceleration" in drive_limits:  # signed: speeding up / slowing down
        along = np.sign(motion.qd) * motion.qdd
        drive_peaks["joint_acceleration"] = np.maximum(along.max(axis=0), 0.0)
        drive_peaks["joint_deceleration"] = np.maximum(-along.min(axis=0), 0.0)
    if "torque_rate" in drive_limits:
        away = np.ones(grid.size, dtype=bool)
        for c in detected:
            away &= np.abs(grid - c.u) >= hi * T
        xddd = np.atleast_2d(trajectory(grid[away], 3))
        rate = mechanism.torque_rate(motion.x[away], motion.xd[away], motion.xdd[away], xddd,
                                     motion.q[away])
        drive_peaks["torque_rate"] = np.nanmax(np.abs(rate), axis=0)
    over = 1.0 + settings.limit_tolerance
    exceeded = (limit is not None and np.any(peak > limit * over)) or any(
        np.any(drive_peaks[key] > value * over) for key, value in drive_limits.items()
    )
    if any(not r.bounded for r in reports):
        verdict = Verdict.NOT_PASSABLE
    elif exceeded:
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
        drive_peaks=drive_peaks,
        drive_limits=drive_limits,
    )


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


def _crossing_report(mechanism, trajectory, crossing, deltas, threshold) -> CrossingReport:
    t_c = crossing.u
    x, xd, xdd = (np.asarray(trajectory(t_c, k), dtype=float) for k in range(3))
    q = mechanism.inverse_kinematics(x)
    t_s, _ = null_direction(mechanism, x, q)
    residual = condition_residual(mechanism, x, xd, xdd, q, t_s)
    s, condition = None, None
    if isinstance(trajectory, PathTrajectory):
        s = float(trajectory.path_parameter(t_c))
        condition = path_condition(mechanism, trajectory.path, s, t_s)

    tangent = crossing.kind != "transversal"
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
    return CrossingReport(
        t=float(t_c),
        x=x,
        q=q,
        s=s,
        kind=crossing.kind,
        corank=crossing.corank,
        t_s=t_s,
        residual=residual,
        condition=condition,
        singular_coefficient=k_total,
        bounded=bounded,
        torque_before=limits.get("before"),
        torque_after=limits.get("after"),
    )


def _breaks(trajectory) -> np.ndarray:
    """Times where a piecewise time law changes piece (none for a smooth trajectory)."""
    law = getattr(trajectory, "law", trajectory)
    return np.asarray(getattr(law, "breaks", ()), dtype=float)


def _refined_peak(mechanism, trajectory, t, tau, keep, candidates: int = 3) -> np.ndarray:
    """Peak |τ_i| refined between grid points around the largest local maxima.

    The grid value is a lower bound; a bounded scalar maximisation on the two grid
    intervals around each of the ``candidates`` largest local maxima (per drive, in
    the kept region) makes the reported peak the torque's actual maximum.
    """
    peak = np.zeros(mechanism.n)
    for i in range(mechanism.n):
        values = np.where(keep, np.abs(tau[:, i]), -np.inf)
        if not np.any(np.isfinite(values)):
            continue
        peak[i] = np.max(values[np.isfinite(values)])
        interior = np.arange(1, t.size - 1)
        local = interior[(values[interior] >= values[interior - 1]) & (values[interior] >= values[interior + 1])]
        local = local[np.isfinite(values[local])]
        for k in local[np.argsort(values[local])[::-1][:candidates]]:
            if not (keep[k - 1] and keep[k + 1]):
                continue

            def negative(v, i=i):
                return -abs(mechanism.inverse_dynamics_along(trajectory, np.array([v])).tau[0, i])

            result = minimize_scalar(negative, bounds=(t[k - 1], t[k + 1]), method="bounded",
                                     options={"xatol": 1e-12 * trajectory.duration})
            peak[i] = max(peak[i], -result.fun)
    return peak
