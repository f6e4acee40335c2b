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

from .mechanism import Mechanism, MotionSamples
from .trajectory import Trajectory

__all__ = ["InverseDynamicsReport", "inverse_dynamics", "versions", "motion_table"]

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
