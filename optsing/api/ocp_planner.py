"""The optimal-control problems (:class:`~optsing.ocp.PathOcp`, :class:`~optsing.ocp.FreePathOcp`)
as a planner of the certify-and-refine loop (:func:`~optsing.api.refine.certify_and_refine`):
rounds of node grids and limits, local refinement where the certificate finds an overshoot,
and, for a robust problem, where its worst case over the uncertainty box does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..limits import DriveLimits
from ..mechanism import Mechanism
from ..ocp import NodeGrid, OcpResult
from ..robust import torque_overshoots_over_box
from ..trajectory import Trajectory
from ..verify import CertificationSettings, Certificate, certify
from .refine import Change, RefinementPolicy, RefineMode, backed_off

__all__ = ["OcpSettings", "OcpPlanner", "SWITCH_SLACK", "SWITCH_GAIN"]


#: An interval whose torques stay this far (relative) below every limit is a switch.
SWITCH_SLACK = 5e-3
#: Switches are refined while a round shortens the plan by more than this (relative).
SWITCH_GAIN = 1e-4


@dataclass(frozen=True)
class OcpSettings:
    """One round of an optimal-control plan: the node grid, the planned limits, the guess,
    and the duration (s) of the plan whose switches were refined for this round, if any."""

    grid: NodeGrid | None
    limits: DriveLimits
    guess: Trajectory
    switched_from: float | None = None


class OcpPlanner:
    """An optimal-control problem in the certify-and-refine loop.

    Local refinement on the intervals (of the plan's node grid) where the certificate
    found a limit exceeded: interior bounds there (for the limits the problem bounds
    inside marked intervals), or the intervals halved (``RefineMode.NODES``, and for
    the other limits) while the node budget lasts; past it the limit alone is backed off.
    ``first`` is the problem with the user's limits (built before, so that its input
    errors come first); ``build`` makes one for backed-off limits, once per set of them.
    """

    def __init__(self, mechanism: Mechanism, first: Any, build: Callable[[DriveLimits], Any],
                 settings: CertificationSettings, policy: RefinementPolicy, name: str) -> None:
        self.mechanism, self.build, self.limits = mechanism, build, first.limits
        self.settings, self.policy, self.name = settings, policy, name
        self._problems: dict[str, Any] = {repr(first.limits.to_dict()): first}
        #: The last certificate checked over its box, and the times found (``accepts`` and
        #: ``refine`` ask of the same certificate in a round: computed once).
        self._over_box_of: tuple[Certificate, np.ndarray] | None = None

    def problem(self, planned: DriveLimits):
        key = repr(planned.to_dict())
        if key not in self._problems:  # a new problem only when a limit is backed off
            self._problems[key] = self.build(planned)
        return self._problems[key]

    def plan(self, settings: OcpSettings) -> OcpResult:
        return self.problem(settings.limits).solve(settings.guess, grid=settings.grid)

    def certify(self, result: OcpResult) -> Certificate:
        return certify(self.mechanism, result.trajectory, self.limits, self.settings, name=self.name)

    def _over_box(self, problem, certificate: Certificate) -> np.ndarray:
        """Where a robust problem's worst-case torques over its box exceed the limits
        (empty for another problem, or one that does not bound the vertices)."""
        robust = getattr(problem, "robust", None)
        if robust is None or not robust.vertex_torques:
            return np.zeros(0)
        if self._over_box_of is None or self._over_box_of[0] is not certificate:
            self._over_box_of = (certificate, torque_overshoots_over_box(
                self.mechanism, certificate, robust.uncertainty))
        return self._over_box_of[1]

    #: Why :meth:`accepts` refuses a plan.
    refusal = "its worst-case torques over the uncertainty box exceed a limit"

    def accepts(self, result: OcpResult, certificate: Certificate) -> bool:
        """A certified plan of a robust problem counts only within the limits over its box."""
        return not self._over_box(result.problem, certificate).size

    def refine(self, settings: OcpSettings, result: OcpResult, certificate: Certificate,
               last: bool = False) -> Change | None:
        grid, durations = result.grid, result.phase_durations
        problem = self.problem(settings.limits)
        budget = problem.nodes if self.policy.max_added_nodes is None else self.policy.max_added_nodes
        added = grid.intervals - problem.nodes
        split: set[tuple[int, int]] = set()
        bound: set[tuple[int, int]] = set()
        done, stuck = [], []
        for name, check in certificate.exceeded.items():
            cells = sorted(set(grid.locate(check.overshoot_times, durations)))
            inside = name in problem.interior_limits and self.policy.mode is RefineMode.INTERIOR
            # Intervals bounded inside already are bounded more densely (interior mode),
            # the others halved.
            to_bound = [c for c in cells if inside]
            to_split = [c for c in cells if c not in to_bound]
            fresh = set(to_split) - split
            span = f"t = {check.overshoot_times.min():.4g}…{check.overshoot_times.max():.4g} s"
            if last or not cells or added + len(fresh) > budget:
                stuck.append(name)
                continue
            bound.update(to_bound)
            split.update(fresh)
            added += len(fresh)
            done.append(f"{name} exceeded in {len(cells)} interval(s) ({span}): "
                        + ", ".join(part for part in (
                            f"bounded inside {len(to_bound)}" if to_bound else "",
                            f"halved {len(to_split)}" if to_split else "") if part))
        over_box = self._over_box(problem, certificate)
        if over_box.size and not last:  # the vertices are bounded at nodes: add nodes there
            cells = sorted(set(grid.locate(over_box, durations)))
            fresh = set(cells) - split
            if added + len(fresh) <= budget:
                split.update(fresh)
                added += len(fresh)
                done.append(f"a worst-case torque over the box exceeded in {len(cells)} "
                            f"interval(s) (t = {over_box.min():.4g}…{over_box.max():.4g} s): halved")
        switched = settings.switched_from
        if not certificate.exceeded and self.policy.mode is RefineMode.NODES and not last:
            switches = set(self._switches(problem, result, certificate, settings))
            if switches and added + len(switches) <= budget:
                split.update(switches)
                switched = result.duration
                done.append(f"no drive at its limit in {len(switches)} interval(s) (the "
                            "switches): halved")
        planned, tightened = backed_off(settings.limits, certificate, stuck)
        if not done and not tightened:
            return None

        def by_phase(cells):
            out: dict[int, set[int]] = {}
            for p, j in cells:
                out.setdefault(p, set()).add(j)
            return out

        new_grid = grid.refined(by_phase(split), by_phase(bound))
        guess = result.law if result.law is not None else result.trajectory
        return Change(OcpSettings(new_grid, planned, guess, switched),
                      "; ".join(done + list(tightened.values())),
                      new_grid.intervals - grid.intervals, tuple(tightened))

    @staticmethod
    def _switches(problem, result: OcpResult, certificate: Certificate, settings: OcpSettings
                  ) -> list[tuple[int, int]]:
        """In a time-optimal plan, the intervals where the certificate's torques leave every
        drive below its limit somewhere: where a bang-bang plan switches (and ramps up or
        down at rest ends), and where nodes pay. None once a round gains less than
        :data:`SWITCH_GAIN` of the duration."""
        objective = problem.objective
        if not (objective.time > 0 and objective.effort == 0 and certificate.torque_limit is not None):
            return []
        if settings.switched_from is not None and (
                settings.switched_from - result.duration < SWITCH_GAIN * result.duration):
            return []
        motion = certificate.motion
        use = np.max(np.abs(motion.tau) / certificate.torque_limit, axis=1)
        grid, durations = result.grid, result.phase_durations
        cells: dict[tuple[int, int], float] = {}
        for cell, value in zip(grid.locate(motion.t, durations), np.nan_to_num(use, nan=1.0)):
            cells[cell] = min(cells.get(cell, np.inf), value)
        return sorted(c for c, peak in cells.items() if peak < 1.0 - SWITCH_SLACK)
