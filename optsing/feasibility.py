"""Cheap necessary conditions, checked before a planner runs.

An optimal-control solve that cannot succeed takes seconds to end in "IPOPT:
Infeasible_Problem_Detected"; these checks take milliseconds and name the cause:

- :func:`check_rest_ends` — a rest end (``ẋ = ẍ = 0``) is held by the static torque
  alone. If a drive cannot supply it, no time law starts or ends there at rest: the
  check raises :class:`~optsing.errors.InfeasibleError`, naming the end, the drive,
  the pose, the torque needed and the limit.
- :func:`check_slow_motion` — along a fixed path ``x(s)``, the quasi-static torque
  (the limit of ``τ`` as the motion is slowed down) at every sample away from the
  Type-2 crossings. Over a limit there, a *slow* motion cannot follow the path, but a
  fast one may still (inertia can carry the platform through a region of high gravity
  torque): the check returns a :class:`SlowMotionReport` for the caller to log or warn
  with, and never raises for it.

Along a path, ``τ = a(s) s̈ + b(s) ṡ² + c(s)`` exactly (DESIGN.md §3). Slowing a
motion down by a factor ``k`` (``s(t) → s(t / k)``) scales ``s̈`` and ``ṡ²`` by
``1 / k²``, so as ``k → ∞`` the torque tends to ``c(s)``, the torque that holds
``x(s)`` at rest (:func:`static_torque`): the gravity and potential part.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from .errors import InfeasibleError, InputError
from .limits import DriveLimits
from .mechanism import Mechanism
from .singularity import find_crossings
from .trajectory import GeometricPath

__all__ = ["SlowMotionReport", "static_torque", "check_rest_ends", "check_slow_motion",
           "path_range_violation", "check_path_ranges"]

logger = logging.getLogger(__name__)


def static_torque(mechanism: Mechanism, x) -> np.ndarray:
    """The input efforts that hold the platform at pose ``x`` at rest.

    ``τ(x, ẋ = 0, ẍ = 0, q)`` with ``q`` from the mechanism's inverse kinematics
    (its working mode): the gravity and potential part of the inverse dynamics.

    Parameters
    ----------
    mechanism : Mechanism
    x : array_like
        Platform pose, in the platform coordinates' units (m, rad). Shape (m,).

    Returns
    -------
    ndarray
        Efforts in the drives' units (N·m for revolute, N for prismatic drives).
        Shape (n,). Zero without gravity or potential; inf or NaN exactly on the
        Type-2 locus, where ``A`` is singular.

    Raises
    ------
    UnreachablePoseError
        ``x`` has no inverse-kinematics solution in the working mode.
    Type1SingularityError
        ``x`` is at a Type-1 singularity.

    Examples
    --------
    The paper's 5R in a vertical plane (gravity 9.81 m/s² along −y):

    >>> from optsing_problems.five_bar import five_bar
    >>> robot = five_bar(gravity=9.81)
    >>> static_torque(robot, [0.0, 0.3]).round(3)
    array([-8.923,  8.923])
    """
    q = mechanism.inverse_kinematics(x)
    x = np.asarray(x, dtype=float).ravel()
    rest = np.zeros(mechanism.m)
    with np.errstate(all="ignore"):
        tau = mechanism.torque(x, rest, rest, q)
    return np.asarray(tau, dtype=float).reshape(mechanism.n)


def check_rest_ends(
    mechanism: Mechanism,
    poses: Mapping[str, Sequence[float]],
    torque_limit,
    *,
    units: str | Sequence[str] = "N·m",
) -> None:
    """Refuse rest ends that the drives cannot hold: a necessary condition.

    At a rest end (``ẋ = ẍ = 0``, the paper's boundary conditions) the torque is
    exactly :func:`static_torque`, whatever the time law; if ``|τ_i|`` exceeds
    ``τ_max,i`` for some drive there, the problem has no solution.

    Parameters
    ----------
    mechanism : Mechanism
    poses : mapping of str to array_like
        The rest ends by name, e.g. ``{"start": x0, "goal": xf}``; each a pose of
        shape (m,).
    torque_limit : float or array_like
        ``τ_max``: one positive number for every drive, or one per drive, in the
        drives' units. Shape () or (n,).
    units : str or sequence of str, optional
        The drives' units, for the message: one for all drives or one per drive.

    Raises
    ------
    InfeasibleError
        Some end needs more than a limit. One line naming, for every such end and
        drive, the end, the pose, the torque needed, the drive and its limit, e.g.
        ``holding the goal (-0.06, 0.14) at rest needs 38.9 N·m on q1, over its
        limit 6 N·m, ...``.
    InputError
        ``torque_limit`` is not positive, or has the wrong length.
    UnreachablePoseError
        A pose is out of reach.

    Notes
    -----
    A pose exactly on the Type-2 locus is skipped (with a logged warning): its
    static torque is undefined there, and the pose can still be held if the gravity
    wrench happens to satisfy the passing condition.

    Examples
    --------
    The paper's 5R in a vertical plane holds both ends of its line with 8 N·m drives,
    but not with 5 N·m ones:

    >>> from optsing_problems.five_bar import five_bar, PAPER_PATH
    >>> robot = five_bar(gravity=9.81)
    >>> start, goal = PAPER_PATH
    >>> check_rest_ends(robot, {"start": start, "goal": goal}, 8.0)
    >>> check_rest_ends(robot, {"start": start, "goal": goal}, 5.0)
    Traceback (most recent call last):
    ...
    optsing.errors.InfeasibleError: holding the start (0.1, 0.345) at rest needs 6.25 N·m on q2, over its limit 5 N·m; holding the goal (-0.1, 0.145) at rest needs 7.05 N·m on q2, over its limit 5 N·m
    """
    limit = _torque_limit(mechanism, torque_limit)
    unit = _units(mechanism, units)
    failures = []
    for end, pose in poses.items():
        tau = static_torque(mechanism, pose)
        if not np.all(np.isfinite(tau)):
            logger.warning("the %s %s is on the Type-2 locus: its static torque is undefined, "
                           "not checked", end, _fmt_pose(pose))
            continue
        over = [
            f"{abs(tau[i]):.3g} {unit[i]} on {mechanism.joint_coordinates[i]}, "
            f"over its limit {limit[i]:.4g} {unit[i]}"
            for i in range(mechanism.n) if abs(tau[i]) > limit[i]
        ]
        if over:
            failures.append(f"holding the {end} {_fmt_pose(pose)} at rest needs " + ", and ".join(over))
    if failures:
        raise InfeasibleError("; ".join(failures))


@dataclass(frozen=True)
class SlowMotionReport:
    """The worst quasi-static torque along a path, relative to the drives' limits.

    Attributes
    ----------
    drive : str
        The drive where ``|τ_i| / τ_max,i`` is largest (a name of
        ``mechanism.joint_coordinates``).
    s : float
        Path parameter there, in [0, 1].
    pose : tuple of float
        ``x(s)``, in the platform coordinates' units. Length m.
    torque : float
        The quasi-static torque on that drive there (signed), in the drive's unit.
    limit : float
        That drive's limit ``τ_max,i``.
    unit : str
        That drive's unit, for the message.
    crossings : tuple of float
        Path parameters ``s*`` of the Type-2 crossings (and tangencies) found.
    window : float
        Half-width in ``s`` of the neighbourhood of each crossing left unchecked.
    """

    drive: str
    s: float
    pose: tuple[float, ...]
    torque: float
    limit: float
    unit: str = "N·m"
    crossings: tuple[float, ...] = ()
    window: float = 0.0

    @property
    def exceeded(self) -> bool:
        """True when a slow motion cannot follow the path (``|torque| > limit``)."""
        return abs(self.torque) > self.limit

    @property
    def excluded(self) -> tuple[tuple[float, float], ...]:
        """The intervals of ``s`` that were not checked, ``(s* − window, s* + window)``."""
        return tuple((max(0.0, c - self.window), min(1.0, c + self.window)) for c in self.crossings)

    @property
    def crossing_distance(self) -> float:
        """``|s − s*|`` to the nearest crossing (inf without one): small means that the
        value is dominated by the crossing's ``1 / |s − s*|`` growth, not by gravity."""
        return min((abs(self.s - c) for c in self.crossings), default=math.inf)

    @property
    def message(self) -> str:
        """One line for a log or a warning."""
        where = f"at s = {self.s:.4g}, {_fmt_pose(self.pose)}"
        if self.crossings:
            nearest = min(self.crossings, key=lambda c: abs(self.s - c))
            where += f", {self.crossing_distance:.3g} from the Type-2 crossing at s = {nearest:.4g},"
            skipped = f"; |s - s*| < {self.window:.3g} around each crossing s* not checked"
        else:
            skipped = ""
        if self.exceeded:
            return (
                f"a slow motion cannot follow the path: {where} the quasi-static torque on "
                f"{self.drive} is {abs(self.torque):.3g} {self.unit}, over its limit "
                f"{self.limit:.4g} {self.unit} (a necessary condition for quasi-static motions "
                f"only: a faster time law may still pass using inertia{skipped})"
            )
        return (
            f"the quasi-static torque stays within the limits along the path: at most "
            f"{abs(self.torque):.3g} {self.unit} on {self.drive} ({abs(self.torque) / self.limit:.0%} "
            f"of its limit {self.limit:.4g} {self.unit}) {where.rstrip(',')}{skipped}"
        )

    def __str__(self) -> str:
        return self.message


def check_slow_motion(
    mechanism: Mechanism,
    path: GeometricPath,
    torque_limit,
    samples: int = 201,
    *,
    crossing_window: float = 0.02,
    units: str | Sequence[str] = "N·m",
) -> SlowMotionReport:
    """The quasi-static torque along a fixed path against the drives' limits (a warning).

    Samples ``s`` uniformly on [0, 1] and evaluates the quasi-static torque
    ``c(s) = τ(x(s), 0, 0, q(s))`` (:func:`static_torque`), the limit of the
    torque along the path as the motion is slowed down, at every sample outside a
    neighbourhood ``|s − s*| < crossing_window`` of each Type-2 crossing ``s*``
    (found by :func:`~optsing.singularity.find_crossings` on the same samples).
    It reports the sample and drive with the largest ``|c_i(s)| / τ_max,i``.

    This check never raises for the limits: ``report.exceeded`` means that a slow
    motion cannot follow the path, not that no motion can — a time law may use
    inertia (``s̈`` and ``ṡ²`` terms) to cross a region where gravity alone needs more
    than the drives have. Only where the motion is at rest (rest ends,
    :func:`check_rest_ends`) is the static torque a necessary condition.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
        ``path(s)`` for ``s`` of shape (K,) returns poses of shape (K, m).
    torque_limit : float or array_like
        ``τ_max``: one positive number for every drive or one per drive, in the
        drives' units. Shape () or (n,).
    samples : int, optional
        Number of samples of ``s``, at least 3.
    crossing_window : float, optional
        Half-width, in ``s``, of the neighbourhood of each Type-2 crossing (or
        tangency) that is not checked, in [0, 0.5).
    units : str or sequence of str, optional
        The drives' units, for the message: one for all drives or one per drive.

    Returns
    -------
    SlowMotionReport
        The worst sample; ``exceeded`` says whether it is over the limit, ``message``
        is one line for a log or a warning.

    Raises
    ------
    InputError
        Bad ``torque_limit``, ``samples`` or ``crossing_window``, a path that leaves
        the reachable set or crosses a Type-1 singularity, or windows that leave no
        sample to check.

    Notes
    -----
    Near a Type-2 crossing the quasi-static torque ``c(s) = N(s) / det A(s)`` grows
    like ``1 / |s − s*|`` unless gravity alone happens to satisfy the passing
    condition ``t_sᵀ W_p = 0`` there: a slow motion cannot cross the locus, and a
    motion that crosses it does so with the condition, met by its ``s̈`` and ``ṡ²``,
    not by gravity. That neighbourhood says nothing about the drives and is left
    out. Just outside it the value may still be dominated by the singularity (on the
    paper's 5R in a vertical plane, 105 N·m at ``|s − s*| = 0.02`` against 6–7 N·m at
    the ends of its line): a report with a small ``crossing_distance`` says more about
    the crossing than about gravity. Samples where the torque is not finite are left
    out as well.

    Examples
    --------
    The paper's 5R in a vertical plane with 8 N·m drives, which hold both ends of the
    paper's line at rest: a slow motion still cannot follow the line, which crosses
    the Type-2 locus at s = 0.5003, and the worst point outside the window is next to
    the crossing (the ``1 / |s − s*|`` growth, not gravity alone):

    >>> from optsing import LinePath
    >>> from optsing_problems.five_bar import five_bar, PAPER_PATH
    >>> robot = five_bar(gravity=9.81)
    >>> report = check_slow_motion(robot, LinePath(*PAPER_PATH), 8.0)
    >>> report.exceeded, report.drive, report.s, round(report.torque, 1)
    (True, 'q1', 0.48, -105.4)
    >>> round(report.crossing_distance, 4)
    0.0203
    >>> print(report.message)
    a slow motion cannot follow the path: at s = 0.48, (0.004, 0.249), 0.0203 from the Type-2 crossing at s = 0.5003, the quasi-static torque on q1 is 105 N·m, over its limit 8 N·m (a necessary condition for quasi-static motions only: a faster time law may still pass using inertia; |s - s*| < 0.02 around each crossing s* not checked)

    A line near the start that does not reach the locus stays within the limits:

    >>> print(check_slow_motion(robot, LinePath((0.1, 0.345), (0.05, 0.345)), 8.0))
    the quasi-static torque stays within the limits along the path: at most 6.25 N·m on q2 (78% of its limit 8 N·m) at s = 0, (0.1, 0.345)
    """
    limit = _torque_limit(mechanism, torque_limit)
    unit = _units(mechanism, units)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 3:
        raise InputError(f"samples must be an integer of at least 3, got {samples!r}")
    window = float(crossing_window)
    if not 0.0 <= window < 0.5:
        raise InputError(f"crossing_window must lie in [0, 0.5), got {crossing_window!r}")
    s = np.linspace(0.0, 1.0, int(samples))
    xs = np.atleast_2d(np.asarray(path(s), dtype=float))
    qs = mechanism.joint_path(xs)
    crossings = tuple(c.u for c in find_crossings(mechanism, path, s, joints=qs))
    rest = np.zeros_like(xs)
    with np.errstate(all="ignore"):
        tau = np.asarray(mechanism.torque(xs, rest, rest, qs), dtype=float).reshape(s.size, mechanism.n)
    checked = np.all(np.isfinite(tau), axis=1)
    for crossing in crossings:
        checked &= np.abs(s - crossing) >= window
    if not checked.any():
        raise InputError("check_slow_motion: the crossing windows leave no sample of the path "
                         "to check; use a smaller crossing_window or more samples")
    ratio = np.where(checked[:, None], np.abs(tau) / limit, -np.inf)
    k, i = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    report = SlowMotionReport(
        drive=mechanism.joint_coordinates[i], s=float(s[k]), pose=tuple(float(v) for v in xs[k]),
        torque=float(tau[k, i]), limit=float(limit[i]), unit=unit[i], crossings=crossings, window=window,
    )
    logger.debug("slow-motion check: %s", report.message)
    return report


def path_range_violation(mechanism: Mechanism, path: GeometricPath, limits: DriveLimits,
                         samples: int = 2001, tolerance: float = 1e-3) -> dict[str, Any] | None:
    """Where a fixed path first leaves a joint range, or None if it stays inside them all.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    limits : DriveLimits
        Its ``joint_range`` and ``passive_joint_range`` are checked.
    samples : int, optional
        Uniform samples of ``s``.
    tolerance : float, optional
        A value is outside when beyond a bound by more than this fraction of the range's
        width (the certificate's default limit tolerance).

    Returns
    -------
    dict or None
        ``joint`` (its name), ``s``, ``pose`` (shape (m,)), ``value`` and ``range`` of
        the first sample outside.
    """
    if limits.joint_range is None and not limits.passive_joint_range:
        return None
    s = np.linspace(0.0, 1.0, samples)
    xs = np.atleast_2d(path(s))
    qs = mechanism.joint_path(xs)
    joints = mechanism.actuated_joints(qs)
    columns = [(name, joints[:, i], limits.joint_range[i])
               for i, name in enumerate(limits.drives) if limits.joint_range is not None]
    if limits.passive_joint_range:
        values = np.atleast_2d(mechanism.passive_joint_values(xs, qs))
        for name, bounds in limits.passive_joint_range.items():
            columns.append((name, values[:, mechanism.passive_joint_names.index(name)], bounds))
    for name, value, (lo, hi) in columns:
        slack = tolerance * (hi - lo)  # as the certificate judges a range
        outside = np.flatnonzero((value < lo - slack) | (value > hi + slack))
        if outside.size:
            k = outside[0]
            return {"joint": name, "s": float(s[k]), "pose": xs[k], "value": float(value[k]),
                    "range": [float(lo), float(hi)]}
    return None


def check_path_ranges(mechanism: Mechanism, path: GeometricPath, limits: DriveLimits) -> None:
    """Refuse a fixed path that leaves a joint range, naming the joint and the pose.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    limits : DriveLimits

    Raises
    ------
    InputError
        Like a Type-1 pose on the path: the path is not a motion of this robot.
    """
    outside = path_range_violation(mechanism, path, limits)
    if outside is not None:
        lo, hi = outside["range"]
        raise InputError(
            f"the path leaves the range of joint {outside['joint']} at s = {outside['s']:.4g}, "
            f"pose {_fmt_pose(outside['pose'])}: {outside['value']:.6g} outside [{lo:.6g}, {hi:.6g}]")


def _torque_limit(mechanism: Mechanism, value) -> np.ndarray:
    """``τ_max`` for every drive, shape (n,), validated as every limit is."""
    limit = DriveLimits.resolve(mechanism, torque_limit=value).torque_limit
    if limit is None:
        raise InputError("torque_limit: needed for this check")
    return limit


def _units(mechanism: Mechanism, units: str | Sequence[str]) -> tuple[str, ...]:
    if isinstance(units, str):
        return (units,) * mechanism.n
    units = tuple(str(u) for u in units)
    if len(units) != mechanism.n:
        raise InputError(f"units: {len(units)} for {mechanism.n} drives")
    return units


def _fmt_pose(x) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in np.ravel(np.asarray(x, dtype=float))) + ")"
