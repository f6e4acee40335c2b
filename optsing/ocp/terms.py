"""Objective terms and bounds of the optimal-control problems: one contract each.

An objective term is a small object with one method, ``cost(phase) -> MX``, over the
values of one phase (:class:`PhaseValues`); :class:`Objective` is the weighted sum the
users write, and turns itself into terms. A bound turns one limit of
:class:`~optsing.limits.DriveLimits` into constraint rows over the values a problem
computes for that limit (its nodes, crossing nodes and interior points): a rate limit
``|v_i| ≤ l_i`` is :class:`RateBound`, a range ``lo_i ≤ v_i ≤ hi_i`` is
:class:`RangeBound`. A problem declares which values it computes for which limit; a new
limit is a row of :data:`BOUNDS` and those values.

Examples
--------
A new objective is one class with a ``cost``:

>>> import casadi as ca
>>> class Duration2:
...     weight = 1.0
...     def cost(self, phase):
...         return self.weight * phase.T**2
>>> Objective(time=1.0, extra=(Duration2(),)).terms()[-1].weight
1.0
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, Sequence

import casadi as ca
import numpy as np

from ..errors import InputError
from ..limits import DriveLimits

__all__ = ["PhaseValues", "Term", "TimeTerm", "EffortTerm", "JerkTerm", "Objective",
           "RateBound", "RangeBound", "BOUNDS", "bounds_for", "objective_and_time"]


@dataclass(frozen=True)
class PhaseValues:
    """What objective terms see of one phase.

    Attributes
    ----------
    T : casadi.MX
        Duration, s.
    H : casadi.MX
        Steps, s. Shape (1, N).
    J : casadi.MX
        Jerk per interval. Shape (dim, N).
    tau : casadi.MX
        Efforts at all N + 1 nodes of the phase (one-sided limits at crossing nodes).
        Shape (n, N + 1).
    """

    T: Any
    H: Any
    J: Any
    tau: Any


class Term(Protocol):
    """An objective term: a weight and a cost per phase (summed over the phases)."""

    weight: float

    def cost(self, phase: PhaseValues) -> Any:
        ...


@dataclass(frozen=True)
class TimeTerm:
    """``weight · T``."""

    weight: float

    def cost(self, phase: PhaseValues):
        return self.weight * phase.T


@dataclass(frozen=True)
class EffortTerm:
    """``weight · ∫ τᵀτ dt`` by the trapezoidal rule over the nodes."""

    weight: float

    def cost(self, phase: PhaseValues):
        squares = ca.sum1(phase.tau**2)
        return self.weight * ca.sum2(phase.H * (squares[:, :-1] + squares[:, 1:]) / 2)


@dataclass(frozen=True)
class JerkTerm:
    """``weight · ∫ |jerk|² dt`` (exact: the jerk is constant on each interval)."""

    weight: float

    def cost(self, phase: PhaseValues):
        return self.weight * ca.sum2(phase.H * ca.sum1(phase.J**2))


@dataclass(frozen=True)
class Objective:
    """A weighted sum of the objectives (each weight ≥ 0).

    Attributes
    ----------
    time : float
        Weight of the duration, 1/s.
    effort : float
        Weight of ``∫ τᵀτ dt`` (trapezoidal over the nodes), 1/(N²·m²·s) for torques in N·m.
    jerk : float
        Weight of ``∫ s⃛² dt`` (of ``∫ |x⃛|² dt`` in free-path mode).
    extra : tuple of Term
        Further terms of your own (objects with ``weight`` and ``cost(phase)``).
    """

    time: float = 0.0
    effort: float = 0.0
    jerk: float = 0.0
    extra: tuple[Any, ...] = ()

    def __post_init__(self) -> None:
        weights = (self.time, self.effort, self.jerk, *(t.weight for t in self.extra))
        if any(w < 0 or not np.isfinite(w) for w in weights) or not any(w > 0 for w in weights):
            raise InputError("objective weights must be non-negative, at least one positive")

    def terms(self, jerk_regularization: float = 0.0) -> list[Any]:
        """The terms, with a regularisation weight added to the jerk's (it keeps the jerk
        finite where the optimum is bang-bang)."""
        terms: list[Any] = [TimeTerm(self.time), EffortTerm(self.effort),
                            JerkTerm(self.jerk + jerk_regularization), *self.extra]
        return [t for t in terms if t.weight > 0]


@dataclass(frozen=True)
class RateBound:
    """``|v_i| ≤ l_i``, rows scaled by the limit: ``−1 ≤ v_i / l_i ≤ 1``."""

    limit: str

    def rows(self, values, limits: DriveLimits) -> tuple[Any, float, float]:
        bound = getattr(limits, self.limit)
        return values / ca.repmat(ca.DM(bound), values.shape[0] // bound.size, values.shape[1]), -1.0, 1.0


@dataclass(frozen=True)
class RangeBound:
    """``lo_i ≤ v_i ≤ hi_i``, rows scaled by the range: ``0 ≤ (v_i − lo_i)/(hi_i − lo_i) ≤ 1``.

    For ``passive_joint_range`` the values are the bounded passive joints, in the
    order of the limits' mapping."""

    limit: str

    def rows(self, values, limits: DriveLimits) -> tuple[Any, float, float]:
        ranges = getattr(limits, self.limit)
        ranges = np.array(list(ranges.values())) if isinstance(ranges, dict) else ranges
        lo, width = ranges[:, 0], ranges[:, 1] - ranges[:, 0]
        reps = values.shape[0] // lo.size
        return ((values - ca.repmat(ca.DM(lo), reps, values.shape[1]))
                / ca.repmat(ca.DM(width), reps, values.shape[1]), 0.0, 1.0)


#: Every limit the OCPs can impose, with its bound. (The deceleration limit is a
#: re-timing limit: which way |q̇_i| moves is not smooth in the decision variables.)
BOUNDS = {
    "torque_limit": RateBound("torque_limit"),
    "torque_rate_limit": RateBound("torque_rate_limit"),
    "joint_velocity_limit": RateBound("joint_velocity_limit"),
    "joint_acceleration_limit": RateBound("joint_acceleration_limit"),
    "joint_range": RangeBound("joint_range"),
    "passive_joint_range": RangeBound("passive_joint_range"),
}


def objective_and_time(objective: Objective | None, final_time: float | None
                       ) -> tuple[Objective, float | None]:
    """A problem's objective (minimum time by default) and fixed duration, s, checked."""
    objective = objective or Objective(time=1.0)
    final_time = None if final_time is None else float(final_time)
    if final_time is not None and final_time <= 0:
        raise InputError("final_time must be positive")
    if final_time is None and objective.time == 0.0:
        raise InputError("with a free final time the objective needs a positive time weight")
    return objective, final_time


def bounds_for(limits: DriveLimits, supported: Sequence[str], planner: str) -> dict[str, Any]:
    """The bounds of the limits given (a torque limit among them), refusing any that
    ``planner`` cannot impose."""
    if limits.torque_limit is None:
        raise InputError("torque_limit: the optimal-control problem needs one")
    for name in limits.given():
        if name not in supported:
            raise InputError(f"{name}: {planner} cannot impose it"
                             + (" (re-time with joint_deceleration_limit instead)"
                                if name == "joint_deceleration_limit" else ""))
    return {name: BOUNDS[name] for name in limits.given()}
