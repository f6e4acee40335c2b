"""Shared by the benchmark scripts: best-of-N timing and the line that names the run."""

from __future__ import annotations

import platform
import time


def best(fn, repeat: int = 1):
    """``(seconds, value)`` of the fastest of ``repeat`` calls of ``fn()``."""
    out = None
    for _ in range(repeat):
        start = time.perf_counter()
        value = fn()
        elapsed = time.perf_counter() - start
        if out is None or elapsed < out[0]:
            out = (elapsed, value)
    return out


def run_header() -> str:
    """Machine, Python and date, printed first by every benchmark."""
    return f"{platform.machine()}, {platform.python_version()}, {time.strftime('%Y-%m-%d')}"
