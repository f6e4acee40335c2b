"""``retime``: toppra along a path, through its crossings, certified and refined."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..feasibility import check_path_ranges, check_slow_motion
from ..limits import RATE_LIMITS, DriveLimits
from ..mechanism import Mechanism
from ..retime import RetimeFailure, RetimeResult, retime as retime_path
from ..singularity import PathModel
from ..trajectory import GeometricPath
from ..verify import CertificationSettings, Certificate, certify
from .common import WorkspaceSpec, certification_settings
from .plan import PlanReport, _policy, plan_report
from .refine import Change, PlanFailure, PlanStatus, RefinementPolicy, backed_off, certify_and_refine

__all__ = ["retime"]


@dataclass(frozen=True)
class RetimeSettings:
    """One round of a re-timing: the grid in ``s`` (intervals, or the points), the planned
    limits, and how many grid points the rounds before added."""

    grid: Any
    limits: DriveLimits
    added: int = 0


class RetimePlanner:
    """toppra in the certify-and-refine loop: grid points added inside the segments where
    the certificate finds a limit exceeded (toppra bounds only its grid points), except
    next to a crossing, where the grid is the condition's; there, and past the budget,
    that limit alone is backed off."""

    def __init__(self, mechanism: Mechanism, path: GeometricPath, limits: DriveLimits,
                 settings: CertificationSettings, policy: RefinementPolicy, budget: int,
                 compile: bool = False) -> None:
        self.mechanism, self.path, self.limits = mechanism, path, limits
        self.settings, self.policy, self.budget = settings, policy, budget
        self.model = PathModel(mechanism, path, compile=compile)  # once for every round

    def plan(self, settings: RetimeSettings) -> RetimeResult | PlanFailure:
        try:
            return retime_path(self.mechanism, self.path, settings.limits, settings.grid,
                               model=self.model)
        except RetimeFailure as exc:
            slow = (None if settings.limits.torque_limit is None else
                    check_slow_motion(self.mechanism, self.path, settings.limits.torque_limit))
            why = f"; {slow.message}" if slow is not None and slow.exceeded else ""
            return PlanFailure(PlanStatus.INFEASIBLE, f"{exc}{why}")

    def certify(self, result: RetimeResult) -> Certificate:
        return certify(self.mechanism, result.trajectory, self.limits, self.settings,
                       name="retimed")

    def _split_point(self, s: np.ndarray, k: int, limit: str) -> float:
        """Where segment ``k`` is split: for an acceleration or deceleration limit, at a
        zero of some ``q'_i`` inside it (there ``|q̇_i|`` turns from shrinking to growing,
        and the bound from ``d_i`` to ``a_i``: toppra sees the sign only at grid points);
        else, and without one, at its middle."""
        if limit in ("joint_acceleration_limit", "joint_deceleration_limit"):
            dq = self.model.evaluate(s[k:k + 2])["dq"]
            from scipy.optimize import brentq  # 0.4 s to import: when needed

            for i in np.flatnonzero(np.sign(dq[0]) * np.sign(dq[1]) < 0):
                return float(brentq(lambda v: self.model.evaluate([v])["dq"][0, i], s[k], s[k + 1]))
        return 0.5 * (s[k] + s[k + 1])

    def refine(self, settings: RetimeSettings, result: RetimeResult, certificate: Certificate,
               last: bool = False) -> Change | None:
        s, crossings = result.grid, result.coefficients.crossing_index
        new_points: set[float] = set()
        done, stuck = [], []
        for name, check in certificate.exceeded.items():
            where = np.asarray(result.trajectory.path_parameter(check.overshoot_times))
            segments = sorted({int(np.clip(np.searchsorted(s, v) - 1, 0, s.size - 2))
                               for v in np.atleast_1d(where)})
            near = [k for k in segments if any(k in (c - 1, c) for c in crossings)]
            if (last or not segments or near or name not in RATE_LIMITS
                    or settings.added + len(new_points) + len(segments) > self.budget):
                stuck.append(name)
                continue
            new_points |= {self._split_point(s, k, name) for k in segments}
            done.append(f"{name} exceeded in {len(segments)} segment(s) (s = "
                        f"{s[segments[0]]:.4g}…{s[segments[-1] + 1]:.4g}): split")
        planned_limits, tightened = backed_off(settings.limits, certificate, stuck)
        if not done and not tightened:
            return None
        grid = np.delete(s, crossings)  # the crossings are inserted again
        grid = np.unique(np.concatenate([grid, sorted(new_points)]))
        return Change(RetimeSettings(grid, planned_limits, settings.added + len(new_points)),
                      "; ".join(done + list(tightened.values())), len(new_points), tuple(tightened))


def retime(
    mechanism: Mechanism,
    path: GeometricPath,
    limits: DriveLimits | None = None,
    grid: int = 400,
    settings: CertificationSettings | Mapping[str, Any] | None = None,
    workspace: WorkspaceSpec | None = None,
    refinement: RefinementPolicy | Mapping[str, Any] | None = None,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
    compile: bool = False,
    **limit_values: Any,
) -> PlanReport:
    """Re-time a path to the drives' limits with toppra (through its crossings), certified.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
        Any path: the paper's line, or the path of an optimal-control result.
    limits : DriveLimits, optional
        Or the limits by name as keywords (see :func:`optsing.retime.retime`); a joint
        range the path leaves is an input error.
    grid : int, optional
        Uniform intervals in ``s`` (the crossings are added as grid points).
    settings : CertificationSettings or mapping, optional
    workspace : WorkspaceSpec, optional
    refinement : RefinementPolicy or mapping, optional
        Rounds of local refinement (grid points added where a limit is exceeded between
        grid points) and back-offs of a limit alone where that cannot help.
    out_dir : path, optional
        The same files as :func:`solve`.
    config : mapping, optional
    compile : bool, optional
        Evaluate the path's coefficients through compiled C (:class:`PathModel`; the
        cache folder of :mod:`optsing.compiled`).
    **limit_values : Any
        The limits by name, instead of ``limits``.

    Returns
    -------
    PlanReport
    """
    limits = DriveLimits.resolve(mechanism, limits=limits, **limit_values)
    check_path_ranges(mechanism, path, limits)
    policy = _policy(refinement)
    budget = grid if policy.max_added_nodes is None else policy.max_added_nodes
    planner = RetimePlanner(mechanism, path, limits, certification_settings(settings), policy,
                            budget, compile)
    outcome = certify_and_refine(planner, RetimeSettings(grid, limits), policy.max_rounds)
    last, solved = outcome.result, outcome.certificate is not None
    summary = {
        "coefficient_time": last.coefficient_time if solved else 0.0,
        "solve_time": outcome.solve_time,
        "duration": last.duration if solved else None,
        "grid_points": int(last.grid.size) if solved else None,
        "condition_correction": last.condition_correction if solved else None,
        "compilation": [record.to_dict() for record in planner.model.compilation],
    }
    return plan_report("retime", mechanism, outcome, summary, limits,
                       outcome.settings.limits, workspace, out_dir, config)
