"""Output folders and files: staged all-or-nothing writing, CSV and strict JSON, versions.

Files are written all-or-nothing: everything is computed first, then written into a
staging folder beside the output folder and moved into place, so that a failure leaves
no partial or misleading output (DESIGN.md §6).
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import re
import shutil
import tempfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

import casadi as ca
import numpy as np

from .errors import InputError
from .mechanism import Mechanism, MotionSamples

__all__ = ["versions", "motion_table", "check_output_folder", "staged_output", "replace_file",
           "write_csv", "write_json", "write_files", "RESULT_FILES"]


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


RESULT_FILES = ("summary.json", "result.json")


def check_output_folder(out_dir: str | os.PathLike, markers: Sequence[str] = RESULT_FILES,
                        what: str = "an optsing output") -> Path:
    """``out_dir`` must be new, empty, or an earlier optsing output (which is replaced):
    one that holds one of ``markers`` (files or folders).

    Raises
    ------
    InputError
        It is a file, or a folder of other things.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not any((out / f).exists() for f in markers):
        raise InputError(f"--out {out}: a folder of other files, not {what}; "
                         "choose a new or empty folder")
    return out


@contextlib.contextmanager
def staged_output(out_dir: str | os.PathLike, check: bool = True) -> Iterator[Path]:
    """Write files into a staging folder; on success it replaces ``out_dir`` whole.

    A re-run into the same folder leaves no file of the earlier run behind; a failure
    leaves ``out_dir`` as it was. With ``check`` (the default), ``out_dir`` must be new,
    empty or an earlier optsing output (:func:`check_output_folder`).
    """
    out = check_output_folder(out_dir) if check else Path(out_dir)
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


def replace_file(path: str | os.PathLike, write: Callable[[Path], None]) -> None:
    """Replace the file ``path`` atomically: ``write(staged)`` beside it, then a rename.

    A reader sees the old file or the new one, whole; a failure leaves the old one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    staged = path.with_name(f".{path.stem}.{os.getpid()}.staged{path.suffix}")
    try:
        write(staged)
        os.replace(staged, path)
    finally:
        staged.unlink(missing_ok=True)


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


def write_files(out_dir: str | os.PathLike, files: Mapping[str, Callable[[Path], None]]) -> None:
    """Write ``{file name: writer(path)}`` into ``out_dir``, all or nothing."""
    with staged_output(out_dir) as stage:
        for name, write in files.items():
            write(stage / name)
