"""The commands that evaluate given motions: ``inverse-dynamics`` and ``analyze``."""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .. import plots
from ..errors import InputError, Type1SingularityError, UnreachablePoseError
from ..limits import DriveLimits
from ..mechanism import Mechanism, MotionSamples
from ..mechanism.uncertainty import UncertaintySet
from ..output import motion_table, write_csv, write_files, write_json
from ..robust import DEFAULT_CONTROLLER_PERIOD, robust_certificate
from ..singularity import WorkspaceMap
from ..trajectory import Trajectory
from ..verify import CertificationSettings, Certificate, Verdict, certify
from .common import (WorkspaceSpec, certification_settings, key_poses, map_workspace,
                     resolve_trajectories, result_header, sampled_paths, shown)

__all__ = ["InverseDynamicsReport", "inverse_dynamics", "AnalysisReport", "analyze"]

logger = logging.getLogger(__name__)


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

    def files(self) -> dict[str, Callable[[Path], None]]:
        """``summary.json`` and ``<name>.csv`` per trajectory, as writers."""
        files: dict[str, Callable[[Path], None]] = {
            f"{name}.csv": (lambda path, motion=motion:
                            write_csv(path, *motion_table(self.mechanism, motion)))
            for name, motion in self.motions.items()}
        files["summary.json"] = lambda path: write_json(path, self.summary)
        return files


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
    trajectories, _ = resolve_trajectories(mechanism, trajectories)
    motions: dict[str, MotionSamples] = {}
    entries = []
    for trajectory in trajectories:
        name = getattr(trajectory, "name", f"trajectory_{len(motions)}")
        t = np.linspace(0.0, trajectory.duration, samples)
        motion = mechanism.inverse_dynamics_along(trajectory, t)
        motions[name] = motion
        finite = np.all(np.isfinite(motion.tau), axis=1)
        entries.append({
            "name": name,
            "duration": trajectory.duration,
            "samples": samples,
            "csv": f"{name}.csv",
            "grid_peak_torque": np.abs(motion.tau[finite]).max(axis=0).tolist(),
            "samples_with_undefined_torque": int(np.count_nonzero(~finite)),
            "det_A_sign_changes": int(np.count_nonzero(np.diff(np.sign(motion.det_A)))),
        })
        logger.info("%s: %d samples over %.3f s", name, samples, trajectory.duration)
    summary = {**result_header("inverse-dynamics", mechanism, config),
               "note": "sampled inverse dynamics, not a certificate: peaks are on the grid only",
               "trajectories": entries}
    report = InverseDynamicsReport(mechanism, motions, summary)
    if out_dir is not None:
        write_files(out_dir, report.files())
    return report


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
    trajectories : list of Trajectory
        Every trajectory analysed (for the figures).
    """

    mechanism: Mechanism
    certificates: list[Certificate]
    workspace: WorkspaceMap | None
    summary: dict[str, Any]
    out_of_reach: dict[str, str]
    trajectories: tuple[Trajectory, ...] = ()

    def files(self) -> dict[str, Callable[[Path], None]]:
        """``summary.json``, ``<name>.csv`` per certified trajectory, ``torques.png`` and,
        with a workspace, ``workspace.png``, as writers (figures drawn when written)."""
        mech = self.mechanism
        files: dict[str, Callable[[Path], None]] = {
            f"{cert.name}.csv": (lambda path, cert=cert:
                                 write_csv(path, *motion_table(mech, cert.motion)))
            for cert in self.certificates}
        files["torques.png"] = lambda path: plots.save(
            plots.torque_figure(mech, self.certificates), path)
        if self.workspace is not None:
            files["workspace.png"] = lambda path: plots.save(plots.workspace_figure(
                mech, self.workspace, sampled_paths(self.trajectories),
                key_poses(shown(self.certificates))), path)
        files["summary.json"] = lambda path: write_json(path, self.summary)
        return files


def analyze(
    mechanism: Mechanism,
    trajectories: Sequence[Trajectory],
    limits: DriveLimits | None = None,
    settings: CertificationSettings | None = None,
    workspace: WorkspaceSpec | None = None,
    annotations: Mapping[str, Mapping[str, Any]] | None = None,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
    uncertainty: UncertaintySet | None = None,
    controller_period: float = DEFAULT_CONTROLLER_PERIOD,
    **limit_values: Any,
) -> AnalysisReport:
    """Certify each trajectory; map the loci; write the summary, CSVs and plots.

    Parameters
    ----------
    mechanism : Mechanism
    trajectories : sequence of Trajectory or PaperMethodRequest
        Each with a ``name`` (it names the CSV file).
    limits : DriveLimits, optional
        For the verdicts (or give them by name: ``torque_limit=…``, ``joint_range=…``).
        A law that leaves a joint range gets the verdict ``joint_range_exceeded``, with
        where in its entry's ``limits``.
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
    uncertainty : UncertaintySet, optional
        A box of model errors about ``mechanism``: each certified trajectory's worst case
        over it (:func:`optsing.robust.robust_certificate`) in its entry's
        ``"robustness"``.
    controller_period : float, optional
        ``δ`` of the robustness margin, s.
    **limit_values : Any
        The limits by name, instead of ``limits``.

    Returns
    -------
    AnalysisReport
        A trajectory that leaves the reachable set gets the verdict ``out_of_reach`` (its
        reason and coordinate range in the summary, no CSV); the others are certified.
        A law that ends short of its path's goal says so in its ``notes``.

    Raises
    ------
    InputError
        Every trajectory leaves the reachable set.
    """
    limits = DriveLimits.resolve(mechanism, limits=limits, **limit_values)
    trajectories, notes = resolve_trajectories(mechanism, trajectories)
    annotations = {name: {**notes.get(name, {}), **(annotations or {}).get(name, {})}
                   for name in {*notes, *(annotations or {})}}
    settings = certification_settings(settings)
    certificates, out_of_reach, entries = [], {}, []
    for traj in trajectories:
        try:
            cert = certify(mechanism, traj, limits, settings)
        except (UnreachablePoseError, Type1SingularityError) as exc:
            # A law that leaves the workspace is a finding, not a failed analysis.
            out_of_reach[traj.name] = str(exc)
            entry = _out_of_reach_entry(mechanism, traj, str(exc))
        else:
            certificates.append(cert)
            entry = cert.to_dict()
            entry["csv"] = f"{cert.name}.csv"
            if uncertainty is not None:
                entry["robustness"] = robust_certificate(mechanism, traj, cert, uncertainty,
                                                         controller_period).to_dict()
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
    summary = {**result_header("analyze", mechanism, config), "limits": limits.to_dict(),
               "trajectories": entries}
    report = AnalysisReport(mechanism, certificates, map_workspace(mechanism, workspace), summary,
                            out_of_reach, tuple(trajectories))
    if out_dir is not None:
        write_files(out_dir, report.files())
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
