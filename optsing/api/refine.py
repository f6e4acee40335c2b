"""One certify-and-refine loop for every planner (DESIGN.md §3, second trap; §4).

A planner bounds its limits only at its nodes (collocation) or grid points (toppra);
between them the certificate has the last word. The loop takes "plan with these
settings" and "what to change where the certificate found an overshoot", and returns
the certified plan or the reason it failed, with every round reported: what overshot,
where, what was changed, nodes added.

Where a limit is overshot between nodes the planner first refines locally — interior
bounds or more nodes on the offending intervals only — and backs that limit alone off
(by its overshoot) only where it cannot refine any more. A global back-off costs
optimality everywhere for an overshoot at one torque switch.
"""

from __future__ import annotations


import logging
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any, Generic, Protocol, TypeVar

import numpy as np

from .. import progress
from ..errors import InputError
from ..limits import RATE_LIMITS, DriveLimits
from ..verify import Certificate

__all__ = ["PlanStatus", "RefineMode", "RefinementPolicy", "PlanFailure", "Change", "Round", "Refinement", "Planner", "certify_and_refine", "backed_off"]

logger = logging.getLogger(__name__)

Settings = TypeVar("Settings")

#: Relative margin a backed-off limit keeps below the overshoot it corrects.
BACKOFF_MARGIN = 1e-4


class PlanStatus(str, Enum):
    """How a plan ended (``result.json``'s ``status``)."""

    SOLVED = "solved"  #: planned and certified (passable or no crossing)
    INFEASIBLE = "infeasible"  #: the planner proved that no plan exists, or a check did
    FAILED = "failed"  #: the planner failed (IPOPT did not converge …)
    REJECTED = "rejected"  #: planned, but the certificate rejects it


class RefineMode(str, Enum):
    """How an overshoot between nodes is refined first."""

    INTERIOR = "interior"  #: bound the offending intervals inside (the node count stays)
    #: halve the offending intervals, and in a time-optimal plan the intervals where the
    #: certificate finds no drive at its limit (the switches), while the budget lasts
    NODES = "nodes"


@dataclass(frozen=True)
class RefinementPolicy:
    """How the certify-and-refine loop refines.

    Attributes
    ----------
    mode : RefineMode
    max_rounds : int
        Changes allowed after the first plan.
    max_added_nodes : int or None
        Nodes (grid points) the loop may add in all; None: as many as the first plan had.
    """

    mode: RefineMode = RefineMode.INTERIOR
    max_rounds: int = 4
    max_added_nodes: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "mode", RefineMode(self.mode))
        if self.max_rounds < 0 or (self.max_added_nodes is not None and self.max_added_nodes < 0):
            raise ValueError("refinement: max_rounds and max_added_nodes must be non-negative")


@dataclass(frozen=True)
class PlanFailure:
    """A planner that made no plan: its status (``"infeasible"``, ``"failed"``) and why."""

    status: PlanStatus
    message: str
    success: bool = False
    trajectory: None = None


@dataclass(frozen=True)
class Change:
    """What a planner changes for the next round.

    Attributes
    ----------
    settings : Any
        The planner's settings for the next round.
    description : str
        One line: what was changed, where.
    nodes_added : int
        Nodes (or grid points) added by this change.
    backed_off : tuple of str
        The limits tightened by this change (only where refining could not help).
    """

    settings: Any
    description: str
    nodes_added: int = 0
    backed_off: tuple[str, ...] = ()


@dataclass(frozen=True)
class Round:
    """One plan and its certificate.

    Attributes
    ----------
    index : int
    status : str
        The planner's status (``"solved"``, ``"infeasible"``, ``"failed"``).
    duration : float or None
        s.
    verdict : str or None
        The certificate's.
    overshoots : dict
        Per exceeded limit: ``peak`` and ``limit`` per component, and ``where``, the
        time span of the overshoot, s.
    change : str or None
        What was changed after this round (None after the last).
    nodes_added : int
    iterations : int
    build_time, solve_time : float
        s.
    """

    index: int
    status: str
    duration: float | None
    verdict: str | None
    overshoots: dict[str, dict[str, Any]]
    change: str | None = None
    nodes_added: int = 0
    iterations: int = 0
    build_time: float = 0.0
    solve_time: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"round": self.index, "status": self.status, "duration": self.duration,
                "verdict": self.verdict, "overshoots": self.overshoots, "change": self.change,
                "nodes_added": self.nodes_added, "iterations": self.iterations,
                "build_time": self.build_time, "solve_time": self.solve_time}


@dataclass(frozen=True)
class Refinement(Generic[Settings]):
    """What the loop ends with.

    Attributes
    ----------
    result : Any
        The last plan (a planner's result), or None if none was made.
    certificate : Certificate or None
        Its certificate (None if the planner failed).
    settings : Any
        The settings of the last plan.
    rounds : list of Round
    status : PlanStatus
    reason : str
        One line.
    accepted : bool
        Whether the planner accepts the plan (``Planner.accepts``: a robust plan within
        the limits over its box); a certified plan it does not accept is returned only
        when no round made one it does.
    """

    result: Any
    certificate: Certificate | None
    settings: Any
    rounds: list[Round] = field(default_factory=list)
    status: PlanStatus = PlanStatus.FAILED
    reason: str = ""
    accepted: bool = True

    @property
    def success(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def backoffs(self) -> int:
        return sum(1 for r in self.rounds if r.change and "backed off" in r.change)

    @property
    def nodes_added(self) -> int:
        return sum(r.nodes_added for r in self.rounds)

    @property
    def iterations(self) -> int:
        return sum(r.iterations for r in self.rounds)

    @property
    def build_time(self) -> float:
        return sum(r.build_time for r in self.rounds)

    @property
    def solve_time(self) -> float:
        return sum(r.solve_time for r in self.rounds)


class Planner(Protocol[Settings]):
    """What the loop needs of a planner."""

    def plan(self, settings: Settings) -> Any:
        """A plan: an object with ``success``, ``status``, ``message``, ``trajectory``,
        ``duration`` (and optionally ``iterations``, ``solve_time``)."""

    def certify(self, result: Any) -> Certificate:
        """The certificate of a plan, against the limits the user asked for."""

    def refine(self, settings: Settings, result: Any, certificate: Certificate,
               last: bool = False) -> Change | None:
        """Settings that fix the certificate's overshoots (or, for a certified plan, that
        improve it where the certificate shows it pays), or None to stop. With ``last``,
        no round follows the change's: back the exceeded limits off rather than refine.

        A planner may also define ``accepts(result, certificate) -> bool``: whether a
        certified plan meets what else it was asked (a robust plan's limits over its box);
        a plan it does not accept never replaces one it does."""


def certify_and_refine(planner: Planner[Settings], settings: Settings,
                       max_rounds: int = 4) -> Refinement[Settings]:
    """Plan, certify, and refine where the certificate asks, up to ``max_rounds`` times.

    The last change allowed is told so (``last=True``): a planner then backs off what it
    would refine, so that the rounds end in a certified plan where one exists. A later
    round that fails (the solver, or a guess the refined problem refuses), ends
    uncertified, or is certified but worse (a higher objective) never replaces a certified
    plan of an earlier round: the best certified one is returned, with every round
    reported.

    Parameters
    ----------
    planner : Planner
    settings : Any
        The first round's settings.
    max_rounds : int, optional
        Changes allowed after the first plan.

    Returns
    -------
    Refinement
    """
    with progress.task("plan, certify, refine", total=max_rounds + 1, unit="round") as task:
        return _rounds(planner, settings, max_rounds, task)


def _rounds(planner, settings, max_rounds: int, task: progress.Task) -> Refinement:
    rounds: list[Round] = []
    best: tuple[int, Refinement] | None = None  # the latest certified plan and its round
    fallback: tuple[int, Refinement] | None = None  # the same, of the plans not accepted
    accepts = getattr(planner, "accepts", lambda *_: True)
    while True:
        task.update()
        try:
            result = planner.plan(settings)
        except InputError as exc:
            if not rounds:  # the first round's input is the user's: bad input
                raise
            result = PlanFailure(PlanStatus.FAILED, f"a refined problem was refused: {exc}")
        status = PlanStatus(getattr(result.status, "value", result.status))
        stats = {key: getattr(result, key, 0) for key in ("iterations", "build_time", "solve_time")}
        if not result.success:
            rounds.append(Round(len(rounds), status.value, None, None, {}, **stats))
            return _ended(best, rounds) or _ended(fallback, rounds) or Refinement(
                result, None, settings, rounds, status, result.message)
        certificate = planner.certify(result)
        passable = certificate.passable
        accepted = passable and accepts(result, certificate)
        overshoots = {name: {"peak": check.peak.tolist(), "limit": check.limit.tolist(),
                             "where": [float(check.overshoot_times.min()),
                                       float(check.overshoot_times.max())]
                             if check.overshoot_times.size else None}
                      for name, check in certificate.exceeded.items()}
        this = Round(len(rounds), status.value, float(result.duration), certificate.verdict.value,
                     overshoots, **stats)
        # A planner may refine a certified plan too (more nodes where they pay), not one
        # with an unbounded crossing: no refinement of the nodes makes that bounded.
        change = None
        bounded = all(c.bounded for c in certificate.crossings)
        if bounded and len(rounds) < max_rounds:
            change = planner.refine(settings, result, certificate,
                                    last=len(rounds) == max_rounds - 1)
        if change is None:
            rounds.append(this)
            status, reason = _judge(certificate, rounds)
            if passable and not accepted:
                reason += f"; not accepted: {getattr(planner, 'refusal', 'the planner refuses it')}"
            outcome = Refinement(result, certificate, settings, rounds, status, reason, accepted)
            kept = best if accepted else fallback
            if outcome.success and (accepted or best is None) and (
                    kept is None or not _better(kept[1].result, result)):
                return outcome
            return _ended(best, rounds) or _ended(fallback, rounds) or outcome
        if passable:
            kept = best if accepted else fallback
            if kept is None or not _better(kept[1].result, result):
                status, reason = _judge(certificate, rounds + [this])
                if not accepted:
                    reason += f"; not accepted: {getattr(planner, 'refusal', 'the planner refuses it')}"
                entry = (this.index, Refinement(result, certificate, settings, [], status, reason,
                                                accepted))
                best, fallback = (entry, fallback) if accepted else (best, entry)
        logger.info("round %d: %s", this.index, change.description)
        rounds.append(Round(**{**this.__dict__, "change": change.description,
                               "nodes_added": change.nodes_added}))
        settings = change.settings


def _better(one: Any, other: Any) -> bool:
    """Whether plan ``one`` is better than ``other``: a lower objective (or duration)."""
    key = "objective" if hasattr(one, "objective") and hasattr(other, "objective") else "duration"
    return getattr(one, key) < getattr(other, key)


def _ended(best: tuple[int, Refinement] | None, rounds: list[Round]) -> Refinement | None:
    """The latest certified plan, with every round (the later, worse ones included)."""
    if best is None:
        return None
    index, kept = best
    return replace(kept, rounds=rounds, reason=f"{kept.reason} (round {index}; the "
                                                           "rounds after it did not improve it)")


def _judge(certificate: Certificate, rounds: list[Round]) -> tuple[PlanStatus, str]:
    if not certificate.passable:
        exceeded = ", ".join(certificate.exceeded) or "a crossing is unbounded"
        return PlanStatus.REJECTED, (f"the certificate rejects the plan: {certificate.verdict.value} "
                            f"({exceeded}; peak |tau| {np.round(certificate.peak_torque, 6).tolist()})")
    changed = [r for r in rounds if r.change]
    added = sum(r.nodes_added for r in rounds)
    return PlanStatus.SOLVED, (f"solved and certified {certificate.verdict.value}"
                      + (f" after {len(changed)} refinement round(s)" if changed else "")
                      + (f", {added} node(s) added" if added else ""))


def backed_off(planned: DriveLimits, certificate: Certificate, names
               ) -> tuple[DriveLimits, dict[str, str]]:
    """The planned limits with each of ``names`` (rate limits the certificate finds
    exceeded) tightened by its overshoot; and what was tightened, by name."""
    tightened = {}
    for name in names:
        check = certificate.checks.get(name)
        if name not in RATE_LIMITS or check is None or not check.exceeded:
            continue
        ratio = np.maximum(check.peak / check.limit, 1.0)
        planned = planned.with_limit(name, getattr(planned, name) / ratio * (1.0 - BACKOFF_MARGIN))
        tightened[name] = f"{name} backed off by {float(ratio.max()):.6g}"
    return planned, tightened
