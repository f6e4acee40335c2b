"""The planning commands' shared report, and ``solve`` (along a path, or the free path).

Every plan goes through :func:`~optsing.api.refine.certify_and_refine`: the planner's
result is certified on a fine grid against the limits the user asked for, refined
locally where the certificate finds an overshoot between nodes, and returned only
certified (DESIGN.md §4).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .. import plots, progress
from ..errors import InfeasibleError, InputError
from ..feasibility import check_rest_ends
from ..limits import DriveLimits
from ..mechanism import Mechanism
from ..mechanism.uncertainty import UncertaintySet
from ..ocp import FreePathOcp, OcpResult, PathOcp
from ..output import motion_table, write_csv, write_files, write_json
from ..robust import DEFAULT_CONTROLLER_PERIOD, RobustCertificate, robust_certificate
from ..singularity import WorkspaceMap
from ..trajectory import BowedPath, GeometricPath, LinePath, PathTrajectory, Trajectory
from ..verify import CertificationSettings, Certificate
from .common import (PaperMethodRequest, WorkspaceSpec, certification_settings, key_poses,
                     map_workspace, result_header, sampled_paths)
from .ocp_planner import OcpPlanner, OcpSettings
from .refine import PlanStatus, RefinementPolicy, Refinement, certify_and_refine

__all__ = ["PlanReport", "PlanRequest", "solve", "solve_free_path"]


@dataclass(frozen=True)
class PlanReport:
    """A plan (optimal control or re-timing) with its certificate.

    Attributes
    ----------
    success : bool
        Solved and certified (``passable`` or ``no_crossing``).
    status : PlanStatus
    reason : str
        One line: why it failed, or what was done.
    result : OcpResult or RetimeResult or None
        The last plan.
    certificate : Certificate or None
        The certificate of the returned plan (None unless it succeeded).
    refinement : Refinement or None
        The rounds of the certify-and-refine loop.
    summary : dict
        What ``result.json`` holds (JSON-ready).
    mechanism : Mechanism
    workspace : WorkspaceMap or None
    extra_paths : tuple
        Paths drawn beside the plan's (name, points of shape (K, m)).
    """

    success: bool
    status: PlanStatus
    reason: str
    result: Any
    certificate: Certificate | None
    refinement: Refinement | None
    summary: dict[str, Any]
    mechanism: Mechanism = field(repr=False, default=None)
    workspace: WorkspaceMap | None = field(repr=False, default=None)
    extra_paths: tuple = field(repr=False, default=())
    robustness: RobustCertificate | None = None

    @property
    def backoffs(self) -> int:
        """Rounds in which a limit was backed off."""
        return 0 if self.refinement is None else self.refinement.backoffs

    def files(self) -> dict[str, Callable[[Path], None]]:
        """On success ``trajectory.csv``, ``torques.png``, ``profiles.png`` (on a path),
        ``nodes.png`` (an optimal-control plan: its nodes and refinement), ``robustness.png``
        (with an uncertainty box), ``workspace.png`` (with a workspace) and ``result.json``; on failure only ``result.json`` (status and
        reason, no trajectory)."""
        files: dict[str, Callable[[Path], None]] = {}
        mech, cert = self.mechanism, self.certificate
        if self.success:
            trajectory = self.result.trajectory
            files["trajectory.csv"] = lambda path: write_csv(path, *motion_table(mech, cert.motion))
            files["torques.png"] = lambda path: plots.save(plots.torque_figure(mech, [cert]), path)
            if hasattr(trajectory, "path_parameter"):
                files["profiles.png"] = lambda path: plots.save(
                    plots.profile_figure(mech, trajectory, cert), path)
            if isinstance(self.result, OcpResult) and cert.torque_limit is not None:
                files["nodes.png"] = lambda path: plots.save(plots.nodes_figure(
                    cert, self.result.nodes.t, _bounded_spans(self.result),
                    self.summary["refinement"]), path)
            if self.robustness is not None:
                files["robustness.png"] = lambda path: plots.save(plots.robustness_figure(
                    mech, cert, self.robustness), path)
            if self.workspace is not None:
                files["workspace.png"] = lambda path: plots.save(plots.workspace_figure(
                    mech, self.workspace, [*self.extra_paths, *sampled_paths([trajectory])],
                    key_poses(cert)), path)
        files["result.json"] = lambda path: write_json(path, self.summary)
        return files


def _bounded_spans(result: OcpResult) -> list[tuple[float, float]]:
    """Time spans of the intervals with interior bounds, s."""
    spans = []
    for p, times in enumerate(result.grid.node_times(result.phase_durations)):
        spans += [(times[j], times[j + 1]) for j, _ in result.grid.interior[p]]
    return spans


def plan_report(command: str, mechanism: Mechanism, refinement: Refinement, summary: dict,
                limits: DriveLimits, planned: DriveLimits | None, workspace: WorkspaceSpec | None,
                out_dir, config, extra_paths=(), uncertainty: UncertaintySet | None = None,
                controller_period: float = DEFAULT_CONTROLLER_PERIOD) -> PlanReport:
    """The shared tail of the planning commands: the summary (with the plan's worst case
    over ``uncertainty``, if given), and the files."""
    success = refinement.success
    certificate = refinement.certificate if success else None
    summary = {**result_header(command, mechanism, config), "status": refinement.status.value,
               "reason": refinement.reason, **summary, "limits": limits.to_dict(),
               "planned_limits": None if planned is None else planned.to_dict(),
               "refinement": [r.to_dict() for r in refinement.rounds],
               "backoffs": refinement.backoffs, "nodes_added": refinement.nodes_added}
    if success:
        result = refinement.result
        entry = certificate.to_dict()
        entry["breaks"] = list(result.trajectory.law.breaks)
        entry["coefficients"] = (np.asarray(result.trajectory.coefficients).tolist()
                                 if result.law is None else [list(r) for r in result.law.coefficients])
        entry["csv"] = "trajectory.csv"
        summary["certificate"] = entry
    robustness = None
    if success and uncertainty is not None:
        robustness = robust_certificate(mechanism, refinement.result.trajectory, certificate,
                                        uncertainty, controller_period)
        summary["robustness"] = robustness.to_dict()
    report = PlanReport(success, refinement.status, refinement.reason, refinement.result,
                        certificate, refinement, summary, mechanism,
                        map_workspace(mechanism, workspace) if success else None, tuple(extra_paths),
                        robustness)
    if out_dir is not None:
        write_files(out_dir, report.files())
    return report


def _inputs(mechanism, limits, limit_values, ocp_options, refinement, initial_guess):
    """The planning commands' inputs, validated: limits, OCP options, refinement policy,
    and the guess's time law (a law built on a path gives its ``s(t)``)."""
    if isinstance(initial_guess, PaperMethodRequest):
        initial_guess = initial_guess.resolve(mechanism)[0].law
    return (DriveLimits.resolve(mechanism, limits=limits, **limit_values), dict(ocp_options or {}),
            _policy(refinement), getattr(initial_guess, "law", initial_guess))


def _policy(refinement: RefinementPolicy | Mapping[str, Any] | None) -> RefinementPolicy:
    if refinement is None or isinstance(refinement, RefinementPolicy):
        return refinement or RefinementPolicy()
    return RefinementPolicy(**dict(refinement))


def solve(
    mechanism: Mechanism,
    path: GeometricPath,
    initial_guess: Trajectory | PaperMethodRequest,
    limits: DriveLimits | None = None,
    ocp_options: Mapping[str, Any] | None = None,
    settings: CertificationSettings | Mapping[str, Any] | None = None,
    workspace: WorkspaceSpec | None = None,
    refinement: RefinementPolicy | Mapping[str, Any] | None = None,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
    uncertainty: UncertaintySet | None = None,
    controller_period: float = DEFAULT_CONTROLLER_PERIOD,
    **limit_values: Any,
) -> PlanReport:
    """Plan the optimal time law along a path, certify it, refine it, write the results.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    initial_guess : Trajectory or PaperMethodRequest
        A time law ``s(t)``.
    limits : DriveLimits, optional
        Or the limits by name as keywords (``torque_limit=0.3435`` …); a torque limit is
        required. A joint range the path leaves is an input error.
    ocp_options : mapping, optional
        The other keyword arguments of :class:`~optsing.ocp.PathOcp`.
    settings : CertificationSettings or mapping, optional
    workspace : WorkspaceSpec, optional
        Map the loci for the plot of the path.
    refinement : RefinementPolicy or mapping, optional
        How the certify-and-refine loop refines (every round is in ``result.json``).
    out_dir : path, optional
        On success: ``result.json``, ``trajectory.csv``, ``torques.png``,
        ``profiles.png`` and, with a workspace, ``workspace.png``. On failure only
        ``result.json`` (status and reason, no trajectory).
    config : mapping, optional
        Recorded in ``result.json``.
    uncertainty : UncertaintySet, optional
        A box of model errors about ``mechanism``: the plan's worst case over it
        (:func:`optsing.robust.robust_certificate`) goes in ``result.json``'s
        ``"robustness"`` and in ``PlanReport.robustness``.
    controller_period : float, optional
        ``δ`` of the robustness margin, s.
    **limit_values : Any
        The limits by name, instead of ``limits``.

    Returns
    -------
    PlanReport
    """
    limits, options, policy, law = _inputs(mechanism, limits, limit_values, ocp_options,
                                           refinement, initial_guess)
    first = PathOcp(mechanism, path, limits, **options)
    cause = _rest_cause(mechanism, limits, path(0.0), path(1.0), options.get("start"),
                        options.get("end"))
    if cause is not None:
        return plan_report("solve", mechanism, cause, {}, limits, None, None, out_dir, config)
    planner = OcpPlanner(mechanism, first, lambda planned: PathOcp(mechanism, path, planned, **options),
                         certification_settings(settings), policy, "optimal")
    outcome = certify_and_refine(planner, OcpSettings(None, limits, law), policy.max_rounds)
    return plan_report("solve", mechanism, outcome, _ocp_summary(outcome, first),
                       limits, outcome.settings.limits, workspace, out_dir, config,
                       uncertainty=uncertainty, controller_period=controller_period)


def _rest_cause(mechanism, limits, start, goal, start_state=None, end_state=None
                ) -> Refinement | None:
    """Before any solve: a rest end must be holdable within the torque limit; if it is
    not, the infeasible outcome that says which drive needs what where."""
    ends = {}
    if start_state is None or (start_state.sd == 0 and start_state.sdd == 0):
        ends["start"] = np.asarray(start, float)
    if end_state is None or (end_state.sd == 0 and end_state.sdd == 0):
        ends["goal"] = np.asarray(goal, float)
    try:
        check_rest_ends(mechanism, ends, limits.torque_limit)
    except InfeasibleError as exc:
        return Refinement(None, None, None, [], PlanStatus.INFEASIBLE,
                          f"the problem is infeasible: {exc}")
    return None


def _ocp_summary(outcome: Refinement, problem) -> dict[str, Any]:
    result = outcome.result
    solved = outcome.certificate is not None and result is not None and result.success
    summary = {
        "ipopt_status": None if result is None else result.ipopt_status,
        "iterations": outcome.iterations,
        "build_time": outcome.build_time,
        "solve_time": outcome.solve_time,
        "last_solve": None if result is None else {
            "iterations": result.iterations, "build_time": result.build_time,
            "solve_time": result.solve_time},
        "objective": result.objective if solved else None,
        "duration": result.duration if solved else None,
        "phase_durations": result.phase_durations.tolist() if solved else None,
        "nodes": None if result is None else result.grid.intervals,
        "grid": None if result is None else result.grid.to_dict(),
    }
    if hasattr(problem, "condition_form"):
        summary["condition_form"] = problem.condition_form.value
    if problem is not None:
        summary["compilation"] = [record.to_dict() for record in problem.compilation]
    return summary


def solve_free_path(
    mechanism: Mechanism,
    start: Sequence[float],
    goal: Sequence[float],
    initial_guess: Trajectory | PaperMethodRequest,
    limits: DriveLimits | None = None,
    ocp_options: Mapping[str, Any] | None = None,
    bows: Sequence[float] = (0.0, 0.25, -0.25),
    settings: CertificationSettings | Mapping[str, Any] | None = None,
    workspace: WorkspaceSpec | None = None,
    refinement: RefinementPolicy | Mapping[str, Any] | None = None,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
    uncertainty: UncertaintySet | None = None,
    controller_period: float = DEFAULT_CONTROLLER_PERIOD,
    **limit_values: Any,
) -> PlanReport:
    """The best certified motion between two poses, the path chosen by the optimiser.

    Solves :class:`~optsing.ocp.FreePathOcp` from several initial paths — the straight
    line and paths bowed to both sides, each timed by the guess's law — certifies and
    refines each local optimum, reports them all and returns the best certified one.

    Parameters
    ----------
    mechanism : Mechanism
    start, goal : sequence of float
    initial_guess : Trajectory or PaperMethodRequest
        A time law ``s(t)`` (or a law built on the straight line) that times the guesses.
    limits : DriveLimits, optional
        Or by name as keywords; joint ranges are constraints here, and the certificate
        reports the margin to each.
    ocp_options : mapping, optional
        Keyword arguments of :class:`~optsing.ocp.FreePathOcp`.
    bows : sequence of float, optional
        Sideways excursions of the guesses, fractions of the line's length.
    settings : CertificationSettings or mapping, optional
    workspace : WorkspaceSpec, optional
        Map the loci: the result then says whether start and goal could be joined
        without crossing (same connected region of one sign of det A), and the plot
        shows the straight line and the optimal path over the loci.
    refinement : RefinementPolicy or mapping, optional
    out_dir : path, optional
    config : mapping, optional
    uncertainty : UncertaintySet, optional
        The best motion's worst case over this box, as in :func:`solve`.
    controller_period : float, optional
    **limit_values : Any
        The limits by name, instead of ``limits``.

    Returns
    -------
    PlanReport
    """
    limits, options, policy, law = _inputs(mechanism, limits, limit_values, ocp_options,
                                           refinement, initial_guess)
    cause = _rest_cause(mechanism, limits, start, goal)
    if cause is not None:
        return plan_report("solve", mechanism, cause, {"mode": "free_path"}, limits, None, None,
                           out_dir, config)
    first = FreePathOcp(mechanism, start, goal, limits, **options)  # bad input: before any bow
    planner = OcpPlanner(mechanism, first,
                         lambda planned: FreePathOcp(mechanism, start, goal, planned, **options),
                         certification_settings(settings), policy, "free_path")
    optima, best = [], None
    with progress.task("initial paths", total=len(bows), unit="path") as paths:
        for bow in bows:
            paths.update()
            outcome = _from_bow(planner, policy, start, goal, law, bow, optima)
            if outcome is not None and (best is None or (not outcome.accepted, outcome.result.objective)
                                        < (not best.accepted, best.result.objective)):
                best = outcome  # a plan the planner accepts first, then the lowest objective
    if best is None:
        failed = [o for o in optima if o["status"] != "skipped"]
        status, reason = PlanStatus.FAILED, "no initial path led to a certified motion"
        if failed and all(o["status"] == PlanStatus.INFEASIBLE.value for o in failed):
            status, reason = PlanStatus.INFEASIBLE, "the problem is infeasible from every initial path"
        best = Refinement(None, None, None, [], status, reason)
    summary = {
        "mode": "free_path",
        **_ocp_summary(best, first),
        "local_optima": optima,
        "distinct_optima": _distinct_optima([o for o in optima if o["status"] == PlanStatus.SOLVED.value],
                                            float(np.linalg.norm(np.subtract(goal, start)))),
        "joinable_without_crossing": (None if workspace is None else
                                      _joinable_without_crossing(mechanism, workspace, start, goal)),
    }
    line = np.atleast_2d(LinePath(tuple(start), tuple(goal))(np.linspace(0.0, 1.0, 100)))
    planned = None if best.settings is None else best.settings.limits
    return plan_report("solve", mechanism, best, summary, limits, planned, workspace, out_dir,
                       config, extra_paths=[("straight line", line)], uncertainty=uncertainty,
                       controller_period=controller_period)


def _from_bow(planner: OcpPlanner, policy: RefinementPolicy, start, goal, law, bow: float,
              optima: list[dict]) -> Refinement | None:
    """Plan from the line (``bow = 0``) or a bowed path timed by ``law``; its entry is
    appended to ``optima``. Returns the outcome if it is certified."""
    path = LinePath(tuple(start), tuple(goal)) if bow == 0 else BowedPath(tuple(start), tuple(goal), bow)
    try:
        outcome = certify_and_refine(planner, OcpSettings(None, planner.limits, PathTrajectory(
            path, law, f"bow {bow:+g}")), policy.max_rounds)
    except InputError as exc:  # e.g. the guess crosses the locus a wrong number of times
        optima.append({"bow": bow, "status": "skipped", "reason": str(exc)})
        return None
    result, ok = outcome.result, outcome.success
    optima.append({"bow": bow, "status": outcome.status.value, "ipopt_status": result.ipopt_status,
                   "iterations": outcome.iterations, "duration": result.duration if ok else None,
                   "objective": result.objective if ok else None,
                   "rounds": len(outcome.rounds), "backoffs": outcome.backoffs,
                   "nodes_added": outcome.nodes_added,
                   "verdict": None if outcome.certificate is None else outcome.certificate.verdict.value,
                   "crossing_poses": result.nodes.crossing_poses.tolist() if ok else None})
    return outcome if ok else None


def _distinct_optima(optima: list[dict], scale: float) -> int:
    """Local optima that cross the locus elsewhere (by more than 1 % of ``scale``, the
    line's length) or take more than 1 % longer than each other."""
    kept: list[dict] = []
    for o in sorted(optima, key=lambda o: o["duration"]):
        poses = np.asarray(o["crossing_poses"] or np.zeros((0, 1)))
        same = any(
            np.asarray(k["crossing_poses"] or np.zeros((0, 1))).shape == poses.shape
            and np.all(np.abs(np.asarray(k["crossing_poses"] or np.zeros((0, 1))) - poses) <= 0.01 * scale)
            and o["duration"] <= k["duration"] * 1.01
            for k in kept
        )
        if not same:
            kept.append(o)
    return len(kept)


def _joinable_without_crossing(mechanism, workspace, start, goal) -> bool | None:
    """Whether start and goal lie in one connected region of one sign of det A."""
    from scipy import ndimage

    ws = map_workspace(mechanism, workspace)
    i, j = ws.axes

    def cell(x):
        return (int(np.argmin(np.abs(ws.v - x[j]))), int(np.argmin(np.abs(ws.u - x[i]))))

    sign = np.sign(np.nan_to_num(ws.det_A)) * ws.reachable
    a, b = cell(start), cell(goal)
    if sign[a] == 0 or sign[a] != sign[b]:
        return False
    labels, _ = ndimage.label(sign == sign[a])
    return bool(labels[a] == labels[b])


@dataclass(frozen=True)
class PlanRequest:
    """A plan to be made when it is used (``kind: planned`` in a simulate config): the
    arguments of :func:`solve` (or :func:`solve_free_path`) and which of the two.

    Attributes
    ----------
    arguments : dict
        The keyword arguments of the planner's call (no ``out_dir``).
    name : str
    free_path : bool
        Plan the path too (:func:`solve_free_path`).
    """

    arguments: dict
    name: str = "planned"
    free_path: bool = False

    def resolve(self, mechanism: Mechanism) -> tuple[Trajectory, dict[str, Any]]:
        """Plan and certify; the certified trajectory and what the plan was.

        Raises
        ------
        InfeasibleError
            The plan failed (infeasible, the solver, the certificate): named.
        """
        report = (solve_free_path if self.free_path else solve)(**{**self.arguments,
                                                                    "mechanism": mechanism})
        if not report.success:
            raise InfeasibleError(f"{self.name}: the plan failed: {report.reason}")
        trajectory = report.result.trajectory
        if dataclasses.is_dataclass(trajectory) and hasattr(trajectory, "name"):
            trajectory = dataclasses.replace(trajectory, name=self.name)
        return trajectory, {"planned": {"duration": report.summary["duration"],
                                        "reason": report.reason}}
