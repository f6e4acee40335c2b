"""What a Dask worker runs: one case, as the ordinary command, in a scratch folder.

The worker shares no filesystem with the client: the case's config and shipped files come
in the task, and the command's output folder goes back in the result, as bytes. The
command runs in a child process, so that a case over its wall-time limit can be stopped
and a crash of the solver takes only its case with it.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

__all__ = ["CASE_FILE", "STATUS_BY_EXIT", "run_case"]

#: The config a case runs, in its scratch folder.
CASE_FILE = "case.yaml"
#: A case's status from the command's exit code (cli.py); anything else is ``crashed``.
STATUS_BY_EXIT = {0: "ok", 1: "failed", 2: "rejected"}

#: The child process: it dies with the worker (Linux's PR_SET_PDEATHSIG; argv[1] is the
#: worker's pid, checked in case the worker died first), then runs the command line.
_CHILD = """\
import os, signal, sys
try:
    import ctypes
    ctypes.CDLL(None).prctl(1, signal.SIGKILL)
except (OSError, AttributeError):
    pass
if os.getppid() != int(sys.argv[1]):
    sys.exit(137)
from optsing.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _reason(status: str, stderr: str, exit_code: int | None, time_limit: float | None) -> str:
    """Why a case ended as it did, in one line ("" for ``ok``)."""
    lines = [line for line in stderr.splitlines() if line.strip()]
    said = next((line for line in reversed(lines) if line.startswith("optsing:")), "")
    if status == "ok":
        return ""
    if status == "timeout":
        return f"stopped at the case time limit of {time_limit:g} s"
    if status == "cancelled":
        return "cancelled by the client"
    if status == "crashed":
        signame = (f" ({signal.Signals(-exit_code).name})" if exit_code is not None and exit_code < 0
                   and -exit_code in signal.Signals._value2member_map_ else "")
        last = said or (lines[-1] if lines else "no message")
        return f"exit code {exit_code}{signame}: {last}"
    return said.removeprefix("optsing:").strip().removeprefix("error:").removeprefix("failed:").strip()


def _cancelled() -> bool:
    """Whether Dask no longer wants the task this thread runs (its client cancelled it)."""
    try:
        from distributed import get_worker
        from distributed.worker import thread_state

        worker, key = get_worker(), thread_state.key
    except (ImportError, ValueError, AttributeError):  # not in a Dask task
        return False
    task = worker.state.tasks.get(key)
    return task is None or task.state in ("cancelled", "released", "forgotten")


#: How often a running case looks at its time limit and for a cancellation, s.
_POLL = 0.25


def run_case(command: str, config: dict[str, Any], files: dict[str, bytes],
             time_limit: float | None = None) -> dict[str, Any]:
    """Run ``optsing <command>`` on ``config`` in a scratch folder; return what it did.

    The command is stopped (with what it started) at ``time_limit`` s, or when the
    client cancels the task.

    Returns
    -------
    dict
        ``status`` (``ok``, ``failed``, ``rejected``, ``timeout``, ``crashed``,
        ``cancelled``), ``reason``, ``exit_code``, ``stdout``, ``stderr``, ``files`` (the
        output folder: relative name → bytes), ``wall_time`` (s) and ``host``.
    """
    with tempfile.TemporaryDirectory(prefix="optsing-case-") as scratch:
        folder = Path(scratch)
        (folder / CASE_FILE).write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
        for name, content in files.items():
            (folder / name).write_bytes(content)
        argv = [sys.executable, "-c", _CHILD, str(os.getpid()), "-q", command, CASE_FILE,
                "--out", "out"]
        env = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               **os.environ}
        start = time.perf_counter()
        child = subprocess.Popen(argv, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True, env=env, start_new_session=True)
        status = None
        while True:
            try:
                stdout, stderr = child.communicate(timeout=_POLL)
                break
            except subprocess.TimeoutExpired:
                if time_limit is not None and time.perf_counter() - start > time_limit:
                    status = "timeout"
                elif _cancelled():
                    status = "cancelled"
                else:
                    continue
                os.killpg(child.pid, signal.SIGKILL)  # the command and anything it started
        status = status or STATUS_BY_EXIT.get(child.returncode, "crashed")
        wall_time = time.perf_counter() - start
        out = folder / "out"
        produced = {path.relative_to(out).as_posix(): path.read_bytes()
                    for path in sorted(out.rglob("*")) if path.is_file()} if out.is_dir() else {}
    return {"status": status, "reason": _reason(status, stderr, child.returncode, time_limit),
            "exit_code": child.returncode, "stdout": stdout, "stderr": stderr[-4000:],
            "files": produced, "wall_time": wall_time, "host": socket.gethostname()}
