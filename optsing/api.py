"""The orchestration layer: what the CLI and a user call.

Each function here is one job — evaluate, (later) plan, certify, write — over the
objects of the modules below it. Files are written all-or-nothing: everything is
computed first, then written into a staging folder beside the output folder and
moved into place, so that a failure leaves no partial or misleading output.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import platform
import re
import shutil
import tempfile
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import casadi as ca
import numpy as np

from . import plots
from .errors import InputError, Type1SingularityError, UnreachablePoseError
from .laws import paper_method_law
from .mechanism import Mechanism, MotionSamples
from .ocp import FreePathOcp, OcpResult, OcpStatus, PathOcp
from .retime import RetimeFailure, RetimeResult, retime as retime_path
from .simulate import Controller, Perturbation, SimulationFailure, SimulationResult
from .simulate import simulate as simulate_plant
from .singularity import WorkspaceMap, workspace_map
from .trajectory import BowedPath, GeometricPath, LinePath, PathTrajectory, Trajectory
from .verify import CertificationSettings, Certificate, Verdict, certify

__all__ = [
    "PaperMethodRequest",
    "InverseDynamicsReport",
    "inverse_dynamics",
    "AnalysisReport",
    "WorkspaceSpec",
    "analyze",
    "PlanReport",
    "solve",
    "retime",
    "solve_free_path",
    "SimulationRun",
    "SimulationReport",
    "simulate",
    "versions",
    "motion_table",
]

logger = logging.getLogger(__name__)


_SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def _file_stem(name: str) -> str:
    """A trajectory name as a file name: letters, digits, ``_ . -``; no paths."""
    if not _SAFE_NAME.match(name):
        raise InputError(
            f"trajectory name {name!r}: use letters, digits, '_', '.', '-' (it names a file)"
        )
    return name


@dataclass(frozen=True)
class PaperMethodRequest:
    """A law to be built by the paper's method (eqs. 29–37) on a path, when it is used.

    Attributes
    ----------
    path : GeometricPath
    duration : float
        s.
    crossing_time : float
        s.
    crossing_rate : float
        ``ṡ`` at the crossing, 1/s.
    name : str
    pieces : {1, 2}
        One degree-8 polynomial, or two degree-6 pieces (:func:`paper_method_law`).
    crossing_jerk : float
        ``s⃛`` at the crossing, 1/s³ (two pieces only).
    """

    path: GeometricPath
    duration: float
    crossing_time: float
    crossing_rate: float
    name: str = "paper_method"
    pieces: int = 1
    crossing_jerk: float = 0.0

    def resolve(self, mechanism: Mechanism) -> tuple[PathTrajectory, dict[str, Any]]:
        try:
            built = paper_method_law(mechanism, self.path, self.duration, self.crossing_time,
                                     self.crossing_rate, self.name, pieces=self.pieces,
                                     crossing_jerk=self.crossing_jerk)
        except InputError as exc:
            raise InputError(f"{self.name}: {exc}") from None
        notes = {
            "method": {
                "crossing_time": built.crossing_time,
                "crossing_rate": built.crossing_rate,
                "crossing_acceleration": built.crossing_acceleration,
                "crossing_s": built.condition.s,
                "condition": built.condition.as_dict(),
            }
        }
        return PathTrajectory(self.path, built.law, self.name), notes


def _resolve(mechanism: Mechanism, items) -> tuple[list[Trajectory], dict[str, dict[str, Any]]]:
    """Trajectories from trajectories or :class:`PaperMethodRequest` s, with their notes."""
    trajectories, notes = [], {}
    for item in items:
        if isinstance(item, PaperMethodRequest):
            item, note = item.resolve(mechanism)
            notes[item.name] = note
        trajectories.append(item)
    names = [getattr(t, "name", "") for t in trajectories]
    for name in names:
        _file_stem(name)
    if len(set(names)) != len(names):
        raise InputError(f"trajectory names must be unique: {names}")
    return trajectories, notes


def _settings(settings) -> CertificationSettings:
    if settings is None or isinstance(settings, CertificationSettings):
        return settings or CertificationSettings()
    return CertificationSettings(**dict(settings))


def versions() -> dict[str, str]:
    """Versions of optsing and of the numerical software it runs on."""

    def installed(name: str) -> str:
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"

    ipopt = re.search(r"BUILD_IPOPT_VERSION=([^\s)]+)", ca.CasadiMeta.feature_list() or "")
    return {
        "optsing": installed("optsing"),
        "casadi": ca.CasadiMeta.version(),
        "ipopt": ipopt.group(1) if ipopt else "unknown",
        "toppra": installed("toppra"),
        "numpy": np.__version__,
        "python": platform.python_version(),
    }


def motion_table(mechanism: Mechanism, motion: MotionSamples) -> tuple[list[str], np.ndarray]:
    """Columns of a motion's CSV: t, platform coordinates, joints, torques, det A.

    Returns
    -------
    names : list of str
    values : ndarray
        Shape (N, 2 + m + 2n).
    """
    names = (
        ["t"]
        + list(mechanism.platform_coordinates)
        + list(mechanism.joint_coordinates)
        + [f"tau_{joint}" for joint in mechanism.joint_coordinates]
        + ["det_A"]
    )
    values = np.column_stack([motion.t, motion.x, motion.q, motion.tau, motion.det_A])
    return names, values


@dataclass(frozen=True)
class InverseDynamicsReport:
    """Inverse dynamics of time laws on a path.

    Attributes
    ----------
    mechanism : Mechanism
    motions : dict of str to MotionSamples
        One sampled motion per trajectory, by name.
    summary : dict
        What ``summary.json`` holds (JSON-ready).
    """

    mechanism: Mechanism
    motions: dict[str, MotionSamples]
    summary: dict[str, Any]


def inverse_dynamics(
    mechanism: Mechanism,
    trajectories: Sequence[Trajectory],
    samples: int = 401,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
) -> InverseDynamicsReport:
    """Joint motion and input efforts of trajectories, sampled uniformly in time.

    This evaluates, it does not certify: near a Type-2 crossing the sampled torques
    say nothing about whether they are bounded (``optsing analyze`` does).

    Parameters
    ----------
    mechanism : Mechanism
    trajectories : sequence of Trajectory
        Each with a ``name`` attribute (used for its CSV file).
    samples : int, optional
        Number of uniform time samples per trajectory, end points included.
    out_dir : path, optional
        If given, write ``summary.json`` and ``<name>.csv`` per trajectory there.
    config : mapping, optional
        The config the job came from, recorded in ``summary.json``.

    Returns
    -------
    InverseDynamicsReport

    Raises
    ------
    UnreachablePoseError, Type1SingularityError
        A pose of a trajectory is out of reach, or the path meets a Type-1
        singularity; nothing is written.
    """
    trajectories, _ = _resolve(mechanism, trajectories)
    motions: dict[str, MotionSamples] = {}
    entries = []
    for trajectory in trajectories:
        name = getattr(trajectory, "name", f"trajectory_{len(motions)}")
        t = np.linspace(0.0, trajectory.duration, samples)
        motion = mechanism.inverse_dynamics_along(trajectory, t)
        motions[name] = motion
        finite = np.all(np.isfinite(motion.tau), axis=1)
        entries.append(
            {
                "name": name,
                "duration": trajectory.duration,
                "samples": samples,
                "csv": f"{name}.csv",
                "grid_peak_torque": np.abs(motion.tau[finite]).max(axis=0).tolist(),
                "samples_with_undefined_torque": int(np.count_nonzero(~finite)),
                "det_A_sign_changes": int(np.count_nonzero(np.diff(np.sign(motion.det_A)))),
            }
        )
        logger.info("%s: %d samples over %.3f s", name, samples, trajectory.duration)
    summary = {
        "command": "inverse-dynamics",
        "mechanism": {"name": mechanism.name, "parameters": mechanism.parameters},
        "note": "sampled inverse dynamics, not a certificate: peaks are on the grid only",
        "trajectories": entries,
        "versions": versions(),
        "config": dict(config or {}),
    }
    report = InverseDynamicsReport(mechanism, motions, summary)
    if out_dir is not None:
        with staged_output(out_dir) as stage:
            for name, motion in motions.items():
                write_csv(stage / f"{name}.csv", *motion_table(mechanism, motion))
            write_json(stage / "summary.json", summary)
    return report


@dataclass(frozen=True)
class WorkspaceSpec:
    """Where to map the loci: ranges of two platform coordinates (see :func:`workspace_map`)."""

    bounds: tuple[tuple[float, float], tuple[float, float]]
    resolution: int = 250
    axes: tuple[int, int] = (0, 1)
    fixed: tuple[float, ...] | None = None


@dataclass(frozen=True)
class AnalysisReport:
    """Certificates of trajectories on one mechanism, and its workspace map.

    Attributes
    ----------
    mechanism : Mechanism
    certificates : list of Certificate
        Of the trajectories the robot can follow.
    workspace : WorkspaceMap or None
    summary : dict
        What ``summary.json`` holds (JSON-ready).
    out_of_reach : dict of str to str
        The trajectories that leave the reachable set (verdict ``out_of_reach``), by
        name, with the reason.
    """

    mechanism: Mechanism
    certificates: list[Certificate]
    workspace: WorkspaceMap | None
    summary: dict[str, Any]
    out_of_reach: dict[str, str]


def analyze(
    mechanism: Mechanism,
    trajectories: Sequence[Trajectory],
    torque_limit: Sequence[float] | float | None = None,
    settings: CertificationSettings | None = None,
    workspace: WorkspaceSpec | None = None,
    annotations: Mapping[str, Mapping[str, Any]] | None = None,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
) -> AnalysisReport:
    """Certify each trajectory; map the loci; write the summary, CSVs and plots.

    Parameters
    ----------
    mechanism : Mechanism
    trajectories : sequence of Trajectory or PaperMethodRequest
        Each with a ``name`` (it names the CSV file).
    torque_limit : float or sequence of float, optional
        ``τ_max,i`` for the verdicts.
    settings : CertificationSettings or mapping, optional
        The certificate's tolerances (a mapping: the keyword arguments).
    workspace : WorkspaceSpec, optional
        If given, the loci are mapped and drawn with the paths.
    annotations : mapping, optional
        Extra JSON entries per trajectory name (e.g. how a law was built).
    out_dir : path, optional
        If given, write ``summary.json``, ``<name>.csv`` per trajectory (the
        certification grid: t, platform coordinates, joints, torques, det A),
        ``torques.png`` and, with a workspace, ``workspace.png``.
    config : mapping, optional
        Recorded in ``summary.json``.

    Returns
    -------
    AnalysisReport
        A trajectory that leaves the reachable set gets the verdict ``out_of_reach`` (its
        reason and coordinate range in the summary, no CSV); the others are certified.

    Raises
    ------
    InputError
        Every trajectory leaves the reachable set.
    """
    trajectories, notes = _resolve(mechanism, trajectories)
    annotations = {name: {**notes.get(name, {}), **(annotations or {}).get(name, {})}
                   for name in {*notes, *(annotations or {})}}
    settings = _settings(settings)
    certificates, out_of_reach, entries = [], {}, []
    for traj in trajectories:
        try:
            cert = certify(mechanism, traj, torque_limit, settings)
        except (UnreachablePoseError, Type1SingularityError) as exc:
            # A law that leaves the workspace is a finding, not a failed analysis.
            out_of_reach[traj.name] = str(exc)
            entry = _out_of_reach_entry(mechanism, traj, str(exc))
        else:
            certificates.append(cert)
            entry = cert.to_dict()
            entry["csv"] = f"{cert.name}.csv"
        law = getattr(traj, "law", None)
        if law is not None and hasattr(law, "coefficients"):
            entry["coefficients"] = [list(c) if isinstance(c, tuple) else c
                                     for c in law.coefficients]
            if hasattr(law, "breaks"):
                entry["breaks"] = list(law.breaks)
        entry.update(annotations.get(traj.name, {}))
        entries.append(entry)
    if not certificates:
        raise InputError(f"no trajectory stays in reach: {next(iter(out_of_reach.values()))}")
    ws = None
    if workspace is not None:
        ws = workspace_map(mechanism, workspace.bounds, workspace.resolution, workspace.axes,
                           workspace.fixed)
    summary = {
        "command": "analyze",
        "mechanism": {"name": mechanism.name, "parameters": mechanism.parameters},
        "trajectories": entries,
        "versions": versions(),
        "config": dict(config or {}),
    }
    report = AnalysisReport(mechanism, certificates, ws, summary, out_of_reach)
    if out_dir is not None:
        figures = {"torques.png": plots.torque_figure(mechanism, certificates)}
        if ws is not None:
            figures["workspace.png"] = plots.workspace_figure(
                mechanism, ws, _sampled_paths(trajectories), _key_poses(_shown(certificates))
            )
        with staged_output(out_dir) as stage:
            for cert in certificates:
                write_csv(stage / f"{cert.name}.csv", *motion_table(mechanism, cert.motion))
            for filename, figure in figures.items():
                plots.save(figure, stage / filename)
            write_json(stage / "summary.json", summary)
    return report


def _out_of_reach_entry(mechanism: Mechanism, trajectory: Trajectory, reason: str) -> dict:
    """The summary entry of a trajectory the robot cannot follow: why, and how far it goes."""
    x = np.atleast_2d(trajectory(np.linspace(0.0, trajectory.duration, 2001)))
    return {
        "name": trajectory.name,
        "duration": float(trajectory.duration),
        "verdict": Verdict.OUT_OF_REACH.value,
        "reason": reason,
        "coordinate_range": {name: [float(x[:, j].min()), float(x[:, j].max())]
                             for j, name in enumerate(mechanism.platform_coordinates)},
    }


def _sampled_paths(trajectories: Sequence[Trajectory]) -> list[tuple[str, np.ndarray]]:
    """One drawn path per distinct geometric path (laws on the same path share it)."""
    drawn, seen = [], []
    for traj in trajectories:
        path = getattr(traj, "path", None)
        if path is not None:
            if any(path == other for other in seen):
                continue
            seen.append(path)
            drawn.append(("path", np.atleast_2d(path(np.linspace(0.0, 1.0, 200)))))
        else:
            t = np.linspace(0.0, traj.duration, 400)
            drawn.append((getattr(traj, "name", "trajectory"), np.atleast_2d(traj(t))))
    return drawn


def _shown(certificates: Sequence[Certificate]) -> Certificate:
    """The trajectory whose key poses are drawn: the first passable one, else the first."""
    return next((c for c in certificates if c.verdict is Verdict.PASSABLE), certificates[0])


def _key_poses(certificate: Certificate) -> list[tuple[str, np.ndarray, np.ndarray]]:
    motion = certificate.motion
    poses = [("start", motion.x[0], motion.q[0])]
    poses += [(f"crossing t={c.t:.3g} s", c.x, c.q) for c in certificate.crossings]
    poses.append(("end", motion.x[-1], motion.q[-1]))
    return poses


@dataclass(frozen=True)
class PlanReport:
    """A plan (optimal control or re-timing) with its certificate.

    Attributes
    ----------
    success : bool
        Solved and certified (``passable`` or ``no_crossing``).
    status : str
        ``"solved"``, ``"infeasible"``, ``"failed"`` (the solver) or ``"rejected"`` (the
        certificate).
    reason : str
        One line: why it failed, or what was done.
    result : OcpResult or RetimeResult
        The last solve.
    certificate : Certificate or None
        The certificate of the returned plan (None if there is none).
    backoffs : int
        Re-solves with a tightened limit after the certificate found an overshoot.
    summary : dict
        What ``result.json`` holds (JSON-ready).
    """

    success: bool
    status: str
    reason: str
    result: OcpResult | RetimeResult
    certificate: Certificate | None
    backoffs: int
    summary: dict[str, Any]


def solve(
    mechanism: Mechanism,
    path: GeometricPath,
    torque_limit: Sequence[float] | float,
    initial_guess: Trajectory,
    ocp_options: Mapping[str, Any] | None = None,
    settings: CertificationSettings | None = None,
    workspace: WorkspaceSpec | None = None,
    max_backoffs: int = 4,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
) -> PlanReport:
    """Plan the optimal time law along a path, certify it, and write the results.

    The plan is certified on a fine grid against the given torque limit. If the
    certificate finds the limit exceeded between nodes (DESIGN.md §3, second trap),
    the problem is solved again, warm-started, with the limit tightened by the
    overshoot, up to ``max_backoffs`` times; a plan is only returned certified.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    torque_limit : float or sequence of float
        ``τ_max,i``.
    initial_guess : Trajectory or PaperMethodRequest
        A time law ``s(t)``.
    ocp_options : mapping, optional
        Keyword arguments of :class:`~optsing.ocp.PathOcp`.
    settings : CertificationSettings or mapping, optional
    workspace : WorkspaceSpec, optional
        Map the loci for the plot of the path.
    max_backoffs : int, optional
        Re-solves allowed with limits tightened by the certificate's overshoot (all
        totals in the summary — iterations, build and solve times — add them up).
    out_dir : path, optional
        On success: ``result.json``, ``trajectory.csv``, ``torques.png``,
        ``profiles.png`` and, with a workspace, ``workspace.png``. On failure only
        ``result.json`` (status and reason, no trajectory).
    config : mapping, optional
        Recorded in ``result.json``.

    Returns
    -------
    PlanReport
    """
    options = dict(ocp_options or {})
    settings = _settings(settings)
    if isinstance(initial_guess, PaperMethodRequest):
        initial_guess = initial_guess.resolve(mechanism)[0].law
    limit = np.broadcast_to(np.asarray(torque_limit, dtype=float), (mechanism.n,)).copy()
    drive_limits = {key: options.get(f"{key}_limit") for key in
                    ("joint_velocity", "joint_acceleration", "torque_rate")}
    problem = PathOcp(mechanism, path, limit, **options)
    result = problem.solve(initial_guess)
    iterations, solve_time, build_time = result.iterations, result.solve_time, result.build_time
    certificate, backoffs, planned_limit = None, 0, limit
    while result.success:
        certificate = certify(mechanism, result.trajectory, limit, settings, name="optimal",
                              **{f"{k}_limit": v for k, v in drive_limits.items()})
        if certificate.verdict is not Verdict.LIMITS_EXCEEDED or backoffs >= max_backoffs:
            break
        # Tighten each limit that the plan overshoots between nodes, by the overshoot.
        overshoot = np.maximum(certificate.peak_torque / limit, 1.0)
        planned_limit = planned_limit / overshoot * (1.0 - 1e-4)
        for key, value in certificate.drive_limits.items():
            ratio = np.maximum(certificate.drive_peaks[key] / value, 1.0)
            options[f"{key}_limit"] = np.asarray(options[f"{key}_limit"], float) / ratio * (1.0 - 1e-4)
        logger.info("backing off the limits (torque by %s)", overshoot)
        backoffs += 1
        problem = PathOcp(mechanism, path, planned_limit, **options)
        result = problem.solve(result.law)
        iterations += result.iterations
        solve_time += result.solve_time
        build_time += result.build_time

    if not result.success:
        status, reason, certificate = result.status.value, result.message, None
    else:
        status, reason = _judge(certificate, backoffs)
    summary = {
        "command": "solve",
        "status": status,
        "reason": reason,
        "ipopt_status": result.ipopt_status,
        "iterations": iterations,
        "build_time": build_time,
        "solve_time": solve_time,
        "last_solve": {"iterations": result.iterations, "build_time": result.build_time,
                       "solve_time": result.solve_time},
        "objective": result.objective if result.success else None,
        "duration": result.duration if result.success else None,
        "phase_durations": result.phase_durations.tolist() if result.success else None,
        "nodes": problem.nodes,
        "condition_form": problem.condition_form.value,
        "torque_limit": limit.tolist(),
        "planned_torque_limit": planned_limit.tolist(),
        "backoffs": backoffs,
    }
    return _report_plan(mechanism, result, certificate, status, reason, backoffs, summary,
                        workspace, out_dir, config)


def solve_free_path(
    mechanism: Mechanism,
    start: Sequence[float],
    goal: Sequence[float],
    torque_limit: Sequence[float] | float,
    initial_guess: Trajectory | PaperMethodRequest,
    ocp_options: Mapping[str, Any] | None = None,
    bows: Sequence[float] = (0.0, 0.25, -0.25),
    settings: CertificationSettings | Mapping[str, Any] | None = None,
    workspace: WorkspaceSpec | None = None,
    max_backoffs: int = 4,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
) -> PlanReport:
    """The best certified motion between two poses, the path chosen by the optimiser.

    Solves :class:`~optsing.ocp.FreePathOcp` from several initial paths — the straight
    line and paths bowed to both sides, each timed by the guess's law — certifies each
    local optimum (backing the limits off if it overshoots between nodes), reports them
    all and returns the best certified one.

    Parameters
    ----------
    mechanism : Mechanism
    start, goal : sequence of float
    torque_limit : float or sequence of float
    initial_guess : Trajectory or PaperMethodRequest
        A time law ``s(t)`` (or a law built on the straight line) that times the guesses.
    ocp_options : mapping, optional
        Keyword arguments of :class:`~optsing.ocp.FreePathOcp`.
    bows : sequence of float, optional
        Sideways excursions of the guesses, fractions of the line's length.
    settings : CertificationSettings or mapping, optional
    workspace : WorkspaceSpec, optional
        Map the loci: the result then says whether start and goal could be joined
        without crossing (same connected region of one sign of det A), and the plot
        shows the straight line and the optimal path over the loci.
    max_backoffs : int, optional
    out_dir : path, optional
    config : mapping, optional

    Returns
    -------
    PlanReport
    """
    options = dict(ocp_options or {})
    settings = _settings(settings)
    if isinstance(initial_guess, PaperMethodRequest):
        initial_guess = initial_guess.resolve(mechanism)[0].law
    law = getattr(initial_guess, "law", initial_guess)
    limit = mechanism.per_drive(torque_limit, "torque_limit")
    optima, best = [], None
    for bow in bows:
        path = LinePath(tuple(start), tuple(goal)) if bow == 0 else BowedPath(tuple(start), tuple(goal), bow)
        guess = PathTrajectory(path, law, f"bow {bow:+g}")
        planned = limit
        try:
            problem = FreePathOcp(mechanism, start, goal, planned, **options)
            result = problem.solve(guess)
        except InputError as exc:  # e.g. the guess crosses the locus a wrong number of times
            optima.append({"bow": bow, "status": "skipped", "reason": str(exc)})
            continue
        certificate, backoffs = None, 0
        while result.success:
            certificate = certify(mechanism, result.trajectory, limit, settings, name="free_path")
            if certificate.verdict is not Verdict.LIMITS_EXCEEDED or backoffs >= max_backoffs:
                break
            planned = planned / np.maximum(certificate.peak_torque / limit, 1.0) * (1 - 1e-4)
            backoffs += 1
            result = FreePathOcp(mechanism, start, goal, planned, **options).solve(result.trajectory)
        entry = {"bow": bow, "status": result.status.value, "ipopt_status": result.ipopt_status,
                 "iterations": result.iterations, "duration": result.duration if result.success else None,
                 "objective": result.objective if result.success else None, "backoffs": backoffs,
                 "verdict": certificate.verdict.value if result.success else None,
                 "crossing_poses": result.nodes["crossing_poses"].tolist() if result.success else None}
        optima.append(entry)
        if result.success and certificate.passable and (best is None or result.objective < best[0].objective):
            best = (result, certificate, backoffs)
    distinct = _distinct_optima([o for o in optima if o.get("verdict") in ("passable", "no_crossing")],
                                float(np.linalg.norm(np.subtract(goal, start))))
    joinable = None
    if workspace is not None:
        joinable = _joinable_without_crossing(mechanism, workspace, start, goal)
    if best is None:
        failed = [o for o in optima if o["status"] != "skipped"]
        result = None
        status, reason = "failed", "no initial path led to a certified motion"
        if failed and all(o["status"] == "infeasible" for o in failed):
            status, reason = "infeasible", "the problem is infeasible from every initial path"
        certificate, backoffs = None, 0
    else:
        result, certificate, backoffs = best
        status, reason = _judge(certificate, backoffs)
    summary = {
        "command": "solve",
        "mode": "free_path",
        "status": status,
        "reason": reason,
        "duration": result.duration if certificate is not None else None,
        "objective": result.objective if certificate is not None else None,
        "ipopt_status": result.ipopt_status if result is not None else None,
        "iterations": result.iterations if result is not None else None,
        "build_time": result.build_time if result is not None else None,
        "solve_time": result.solve_time if result is not None else None,
        "local_optima": optima,
        "distinct_optima": distinct,
        "joinable_without_crossing": joinable,
        "torque_limit": limit.tolist(),
        "backoffs": backoffs,
    }
    line = np.atleast_2d(LinePath(tuple(start), tuple(goal))(np.linspace(0.0, 1.0, 100)))
    return _report_plan(mechanism, result, certificate, status, reason, backoffs, summary,
                        workspace, out_dir, config, extra_paths=[("straight line", line)])


def _distinct_optima(optima: list[dict], scale: float) -> int:
    """Local optima that cross the locus elsewhere (by more than 1 % of ``scale``, the
    line's length) or take more than 1 % longer than each other. Back-offs with other
    limits make the same optimum's duration vary by a few 1e-3."""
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

    ws = workspace_map(mechanism, workspace.bounds, workspace.resolution, workspace.axes,
                       workspace.fixed)
    i, j = ws.axes

    def cell(x):
        return (int(np.argmin(np.abs(ws.v - x[j]))), int(np.argmin(np.abs(ws.u - x[i]))))

    sign = np.sign(np.nan_to_num(ws.det_A)) * ws.reachable
    a, b = cell(start), cell(goal)
    if sign[a] == 0 or sign[a] != sign[b]:
        return False
    labels, _ = ndimage.label(sign == sign[a])
    return bool(labels[a] == labels[b])


def retime(
    mechanism: Mechanism,
    path: GeometricPath,
    torque_limit: Sequence[float] | float | None = None,
    velocity_limit: Sequence[float] | float | None = None,
    acceleration_limit: Sequence[float] | float | None = None,
    deceleration_limit: Sequence[float] | float | None = None,
    grid: int = 400,
    settings: CertificationSettings | Mapping[str, Any] | None = None,
    workspace: WorkspaceSpec | None = None,
    max_backoffs: int = 4,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
) -> PlanReport:
    """Re-time a path to the drives' limits with toppra (through its crossings), certified.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
        Any path: the paper's line, or the path of an optimal-control result.
    torque_limit, velocity_limit, acceleration_limit, deceleration_limit : float or sequence, optional
        Drive limits (see :func:`optsing.retime.retime`).
    grid : int, optional
        Uniform intervals in ``s`` (the crossings are added as grid points).
    settings : CertificationSettings or mapping, optional
    workspace : WorkspaceSpec, optional
    max_backoffs : int, optional
        Re-runs with the limits tightened by the certificate's overshoot between grid points.
    out_dir : path, optional
        The same files as :func:`solve`.
    config : mapping, optional

    Returns
    -------
    PlanReport
    """
    settings = _settings(settings)
    limits = {"torque": torque_limit, "velocity": velocity_limit,
              "acceleration": acceleration_limit, "deceleration": deceleration_limit}
    planned = dict(limits)
    backoffs, certificate, result, coefficient_time, solve_time = 0, None, None, 0.0, 0.0
    try:
        while True:
            result = retime_path(
                mechanism, path, planned["torque"], planned["velocity"], planned["acceleration"],
                planned["deceleration"], grid,
            )
            coefficient_time += result.coefficient_time
            solve_time += result.solve_time
            certificate = certify(
                mechanism, result.trajectory, torque_limit, settings, name="retimed",
                joint_velocity_limit=velocity_limit,
                joint_acceleration_limit=acceleration_limit,
                joint_deceleration_limit=deceleration_limit,
            )
            if certificate.verdict is not Verdict.LIMITS_EXCEEDED or backoffs >= max_backoffs:
                break
            backoffs += 1
            if torque_limit is not None:
                over = np.maximum(certificate.peak_torque / np.asarray(torque_limit, float), 1.0)
                planned["torque"] = np.asarray(planned["torque"], float) / over * (1 - 1e-4)
            if velocity_limit is not None:
                over = np.maximum(certificate.drive_peaks["joint_velocity"]
                                  / np.asarray(velocity_limit, float), 1.0)
                planned["velocity"] = np.asarray(planned["velocity"], float) / over * (1 - 1e-4)
        status, reason = _judge(certificate, backoffs)
    except RetimeFailure as exc:
        status, reason, certificate = "infeasible", str(exc), None
    solved = certificate is not None
    summary = {
        "command": "retime",
        "status": status,
        "reason": reason,
        "coefficient_time": coefficient_time,
        "solve_time": solve_time,
        "duration": result.duration if solved else None,
        "grid_points": int(result.grid.size) if solved else None,
        "condition_correction": result.condition_correction if solved else None,
        "limits": {k: None if v is None else np.broadcast_to(np.asarray(v, float),
                                                              (mechanism.n,)).tolist()
                   for k, v in limits.items()},
        "backoffs": backoffs,
    }
    return _report_plan(mechanism, result, certificate, status, reason, backoffs, summary,
                        workspace, out_dir, config)


def _judge(certificate: Certificate, backoffs: int) -> tuple[str, str]:
    if not certificate.passable:
        return "rejected", (f"the certificate rejects the plan: {certificate.verdict.value} "
                            f"(peak |tau| {np.round(certificate.peak_torque, 6).tolist()})")
    return "solved", (f"solved and certified {certificate.verdict.value}"
                      + (f" after {backoffs} back-off(s)" if backoffs else ""))


def _report_plan(mechanism, result, certificate, status, reason, backoffs, summary, workspace,
                 out_dir, config, extra_paths=()) -> PlanReport:
    """The shared tail of solve and retime: the summary, and the files on success."""
    success = status == "solved"
    summary = {**summary, "mechanism": {"name": mechanism.name, "parameters": mechanism.parameters},
               "versions": versions(), "config": dict(config or {})}
    if success:
        entry = certificate.to_dict()
        entry["breaks"] = list(result.trajectory.law.breaks)
        if result.law is not None:
            entry["coefficients"] = [list(row) for row in result.law.coefficients]
        else:
            entry["coefficients"] = np.asarray(result.trajectory.coefficients).tolist()
        entry["csv"] = "trajectory.csv"
        summary["certificate"] = entry
    report = PlanReport(success, status, reason, result, certificate if success else None,
                        backoffs, summary)
    if out_dir is not None:
        figures = {}
        if success:
            figures["torques.png"] = plots.torque_figure(mechanism, [certificate])
            if hasattr(result.trajectory, "path_parameter"):
                figures["profiles.png"] = plots.profile_figure(mechanism, result.trajectory,
                                                               certificate)
            if workspace is not None:
                ws = workspace_map(mechanism, workspace.bounds, workspace.resolution,
                                   workspace.axes, workspace.fixed)
                figures["workspace.png"] = plots.workspace_figure(
                    mechanism, ws, [*extra_paths, *_sampled_paths([result.trajectory])],
                    _key_poses(certificate)
                )
        with staged_output(out_dir) as stage:
            if success:
                write_csv(stage / "trajectory.csv", *motion_table(mechanism, certificate.motion))
                for filename, figure in figures.items():
                    plots.save(figure, stage / filename)
            write_json(stage / "result.json", summary)
    return report


@dataclass(frozen=True)
class SimulationRun:
    """One simulated scenario.

    Attributes
    ----------
    name : str
        Names its CSV file.
    plan : Trajectory or PaperMethodRequest
    plant : Mechanism or None
        The simulated mechanism (perturbed parameters); the model by default.
    controller : Controller
    perturbation : Perturbation
    passive : bool
    duration : float or None
    start_time : float
    """

    name: str
    plan: Any
    plant: Mechanism | None = None
    controller: Controller = Controller()
    perturbation: Perturbation = Perturbation()
    passive: bool = False
    duration: float | None = None
    start_time: float = 0.0


@dataclass(frozen=True)
class SimulationReport:
    """Simulated runs and their metrics.

    Attributes
    ----------
    results : dict of str to SimulationResult
    summary : dict
        What ``result.json`` holds.
    """

    results: dict[str, SimulationResult]
    summary: dict[str, Any]


def simulate(
    mechanism: Mechanism,
    runs: Sequence[SimulationRun],
    tolerance: float = 1e-3,
    workspace: WorkspaceSpec | None = None,
    animate: bool = True,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
) -> SimulationReport:
    """Simulate planned motions on the mechanism (the paper's ADAMS runs and prototype).

    Parameters
    ----------
    mechanism : Mechanism
        The model the plans were made with.
    runs : sequence of SimulationRun
    tolerance : float, optional
        Success: the platform ends in the planned assembly mode and never deviates from
        the plan by more than this (m).
    workspace : WorkspaceSpec, optional
        Map the loci for the plots.
    animate : bool, optional
        Write a GIF of each run.
    out_dir : path, optional
        ``result.json`` (metrics, verdicts, versions, config), ``<run>.csv``,
        ``simulation.png``, and ``<run>.gif``.
    config : mapping, optional

    Returns
    -------
    SimulationReport
    """
    results, entries = {}, []
    for run in runs:
        _file_stem(run.name)
        plan = run.plan.resolve(mechanism)[0] if isinstance(run.plan, PaperMethodRequest) else run.plan
        try:
            result = simulate_plant(
                run.plant or mechanism, plan, model=mechanism, controller=run.controller,
                perturbation=run.perturbation, passive=run.passive, duration=run.duration,
                tolerance=None if run.passive else tolerance, start_time=run.start_time,
            )
        except SimulationFailure as exc:
            raise SimulationFailure(f"{run.name}: {exc}") from None
        results[run.name] = result
        entries.append({"name": run.name, "plan": getattr(plan, "name", ""),
                        "passive": run.passive, "csv": f"{run.name}.csv", **result.metrics()})
    summary = {
        "command": "simulate",
        "tolerance": tolerance,
        "runs": entries,
        "mechanism": {"name": mechanism.name, "parameters": mechanism.parameters},
        "versions": versions(),
        "config": dict(config or {}),
    }
    report = SimulationReport(results, summary)
    if out_dir is not None:
        ws = None
        if workspace is not None:
            ws = workspace_map(mechanism, workspace.bounds, workspace.resolution, workspace.axes,
                               workspace.fixed)
        figure = plots.simulation_figure(mechanism, list(results.items()), ws)
        with staged_output(out_dir) as stage:
            for name, result in results.items():
                names = (["t"] + list(mechanism.platform_coordinates)
                         + list(mechanism.joint_coordinates)
                         + [f"{c}_planned" for c in mechanism.platform_coordinates]
                         + [f"tau_{j}" for j in mechanism.joint_coordinates])
                tau = np.vstack([result.tau_applied, result.tau_applied[-1:]])
                write_csv(stage / f"{name}.csv", names,
                          np.column_stack([result.t, result.x, result.q, result.x_planned, tau]))
                if animate:
                    plots.save_animation(mechanism, result, stage / f"{name}.gif", workspace=ws)
            plots.save(figure, stage / "simulation.png")
            write_json(stage / "result.json", summary)
    return report


# --------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------


_RESULT_FILES = ("summary.json", "result.json")


def check_output_folder(out_dir: str | os.PathLike) -> Path:
    """``out_dir`` must be new, empty, or an earlier optsing output (which is replaced).

    Raises
    ------
    InputError
        It is a file, or a folder of other things.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not any((out / f).is_file() for f in _RESULT_FILES):
        raise InputError(f"--out {out}: a folder of other files, not an optsing output; "
                         "choose a new or empty folder")
    return out


@contextlib.contextmanager
def staged_output(out_dir: str | os.PathLike) -> Iterator[Path]:
    """Write files into a staging folder; on success it replaces ``out_dir`` whole.

    A re-run into the same folder leaves no file of the earlier run behind; a failure
    leaves ``out_dir`` as it was.
    """
    out = check_output_folder(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-", dir=out.parent))
    old = None
    try:
        yield stage
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old / "previous")
        os.replace(stage, out)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def write_csv(path: Path, names: Sequence[str], values: np.ndarray) -> None:
    """A CSV with a header row and full double precision."""
    np.savetxt(path, values, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def write_json(path: Path, data: Any) -> None:
    """Strict JSON: non-finite numbers are written as null, never as Infinity or NaN."""
    text = json.dumps(_finite(data), indent=2, default=_json_default, allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")


def _finite(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, np.ndarray):
        return _finite(value.tolist())
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")
