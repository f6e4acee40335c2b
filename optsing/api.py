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
from .mechanism import Mechanism, MotionSamples
from .singularity import WorkspaceMap, workspace_map
from .trajectory import Trajectory
from .verify import CertificationSettings, Certificate, certify

__all__ = [
    "InverseDynamicsReport",
    "inverse_dynamics",
    "AnalysisReport",
    "WorkspaceSpec",
    "analyze",
    "versions",
    "motion_table",
]

logger = logging.getLogger(__name__)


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
    workspace : WorkspaceMap or None
    summary : dict
        What ``summary.json`` holds (JSON-ready).
    """

    mechanism: Mechanism
    certificates: list[Certificate]
    workspace: WorkspaceMap | None
    summary: dict[str, Any]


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
    trajectories : sequence of Trajectory
        Each with a ``name``.
    torque_limit : float or sequence of float, optional
        ``τ_max,i`` for the verdicts.
    settings : CertificationSettings, optional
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
    """
    annotations = annotations or {}
    certificates = [certify(mechanism, traj, torque_limit, settings) for traj in trajectories]
    entries = []
    for traj, cert in zip(trajectories, certificates):
        entry = cert.to_dict()
        law = getattr(traj, "law", None)
        if law is not None and hasattr(law, "coefficients"):
            entry["coefficients"] = list(law.coefficients)
        entry.update(annotations.get(cert.name, {}))
        entry["csv"] = f"{cert.name}.csv"
        entries.append(entry)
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
    report = AnalysisReport(mechanism, certificates, ws, summary)
    if out_dir is not None:
        figures = {"torques.png": plots.torque_figure(mechanism, certificates)}
        if ws is not None:
            figures["workspace.png"] = plots.workspace_figure(
                mechanism, ws, _sampled_paths(trajectories), _key_poses(certificates[0])
            )
        with staged_output(out_dir) as stage:
            for cert in certificates:
                write_csv(stage / f"{cert.name}.csv", *motion_table(mechanism, cert.motion))
            for filename, figure in figures.items():
                plots.save(figure, stage / filename)
            write_json(stage / "summary.json", summary)
    return report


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


def _key_poses(certificate: Certificate) -> list[tuple[str, np.ndarray, np.ndarray]]:
    motion = certificate.motion
    poses = [("start", motion.x[0], motion.q[0])]
    poses += [(f"crossing t={c.t:.3g} s", c.x, c.q) for c in certificate.crossings]
    poses.append(("end", motion.x[-1], motion.q[-1]))
    return poses


# --------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------


@contextlib.contextmanager
def staged_output(out_dir: str | os.PathLike) -> Iterator[Path]:
    """Write files into a staging folder; move them into ``out_dir`` only on success."""
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-", dir=out.parent))
    try:
        yield stage
        out.mkdir(exist_ok=True)
        for item in sorted(stage.iterdir()):
            os.replace(item, out / item.name)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_csv(path: Path, names: Sequence[str], values: np.ndarray) -> None:
    """A CSV with a header row and full double precision."""
    np.savetxt(path, values, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def write_json(path: Path, data: Any) -> None:
    path.write_text(json.dumps(data, indent=2, default=_json_default) + "\n", encoding="utf-8")


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")
