"""What the commands share: laws built when used, trajectory names, the workspace, the
figures' key poses, and the mechanism's entry in every result file."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import InputError
from ..laws import paper_method_law
from ..mechanism import Mechanism
from ..output import versions
from ..singularity import WorkspaceMap, workspace_map
from ..trajectory import GeometricPath, PathTrajectory, Trajectory
from ..verify import CertificationSettings, Certificate, Verdict

__all__ = ["PaperMethodRequest", "WorkspaceSpec", "resolve_trajectories", "certification_settings",
           "file_stem", "sampled_paths", "key_poses", "shown", "result_header", "mechanism_record",
           "map_workspace"]


_SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def file_stem(name: str) -> str:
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


def resolve_trajectories(mechanism: Mechanism, items) -> tuple[list[Trajectory], dict[str, dict[str, Any]]]:
    """Trajectories from trajectories or :class:`PaperMethodRequest` s, with their notes."""
    trajectories, notes = [], {}
    for item in items:
        if isinstance(item, PaperMethodRequest):
            item, note = item.resolve(mechanism)
            notes[item.name] = note
        trajectories.append(item)
    names = [getattr(t, "name", "") for t in trajectories]
    for name in names:
        file_stem(name)
    if len(set(names)) != len(names):
        raise InputError(f"trajectory names must be unique: {names}")
    return trajectories, notes


def certification_settings(settings) -> CertificationSettings:
    if settings is None or isinstance(settings, CertificationSettings):
        return settings or CertificationSettings()
    return CertificationSettings(**dict(settings))


@dataclass(frozen=True)
class WorkspaceSpec:
    """Where to map the loci: ranges of two platform coordinates (see :func:`workspace_map`)."""

    bounds: tuple[tuple[float, float], tuple[float, float]]
    resolution: int = 250
    axes: tuple[int, int] = (0, 1)
    fixed: tuple[float, ...] | None = None


def sampled_paths(trajectories: Sequence[Trajectory]) -> list[tuple[str, np.ndarray]]:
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


def shown(certificates: Sequence[Certificate]) -> Certificate:
    """The trajectory whose key poses are drawn: the first passable one, else the first."""
    return next((c for c in certificates if c.verdict is Verdict.PASSABLE), certificates[0])


def key_poses(certificate: Certificate) -> list[tuple[str, np.ndarray, np.ndarray]]:
    motion = certificate.motion
    joints = motion.configurations  # what the mechanism draws from
    poses = [("start", motion.x[0], joints[0])]
    poses += [(f"crossing t={c.t:.3g} s", c.x, c.q if c.configuration is None else c.configuration)
              for c in certificate.crossings]
    poses.append(("end", motion.x[-1], joints[-1]))
    return poses




def map_workspace(mechanism: Mechanism, workspace: WorkspaceSpec | None) -> WorkspaceMap | None:
    """The loci over a workspace spec (None without one)."""
    if workspace is None:
        return None
    return workspace_map(mechanism, workspace.bounds, workspace.resolution, workspace.axes,
                         workspace.fixed)


def result_header(command: str, mechanism: Mechanism, config: Mapping[str, Any] | None
                  ) -> dict[str, Any]:
    """The entries every result file starts with: command, mechanism, versions, config."""
    return {"command": command, "mechanism": mechanism_record(mechanism),
            "kinematics": mechanism.kinematics, "versions": versions(),
            "config": dict(config or {})}


def mechanism_record(mechanism: Mechanism) -> dict[str, Any]:
    """The model as a result file records it: name, parameters, payload."""
    payload = mechanism.payload
    return {"name": mechanism.name, "parameters": mechanism.parameters,
            "payload": None if payload is None else {
                "mass": payload.mass, "com": list(payload.com),
                "inertia": np.asarray(payload.inertia, float).tolist()}}
