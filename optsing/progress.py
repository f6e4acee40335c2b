"""Progress of long work: one facility, shown on standard error when it is a terminal.

A step that can take more than a couple of seconds — IPOPT's iterations, the rounds of
the certify-and-refine loop, the initial paths of a free-path plan, simulated runs,
animation frames — reports through :func:`task`. It draws a tqdm bar on standard error
when that is a terminal and does nothing otherwise (a pipe, a log file, CI), so that
scripted output stays exactly what the commands print. :func:`quiet` silences it
(``optsing --quiet``); :func:`to_stream` shows it on a stream of your choice.

Examples
--------
>>> with task("demo", total=3) as bar:   # silent here: doctest output is not a terminal
...     for _ in range(3):
...         bar.update(objective=1.0)
"""

from __future__ import annotations

import contextlib
import sys
from contextvars import ContextVar
from typing import IO, Any, Iterator

__all__ = ["task", "quiet", "to_stream", "shown", "Task"]

_QUIET: ContextVar[bool] = ContextVar("optsing_progress_quiet", default=False)
_STREAM: ContextVar[IO[str] | None] = ContextVar("optsing_progress_stream", default=None)


def shown() -> bool:
    """Whether progress is drawn here and now (not quiet; a terminal, or a stream set)."""
    if _QUIET.get():
        return False
    if _STREAM.get() is not None:
        return True
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


@contextlib.contextmanager
def quiet(enabled: bool = True) -> Iterator[None]:
    """Within the block, no progress is drawn (if ``enabled``)."""
    token = _QUIET.set(bool(enabled) or _QUIET.get())
    try:
        yield
    finally:
        _QUIET.reset(token)


@contextlib.contextmanager
def to_stream(stream: IO[str]) -> Iterator[None]:
    """Within the block, progress is drawn on ``stream``, terminal or not."""
    token = _STREAM.set(stream)
    try:
        yield
    finally:
        _STREAM.reset(token)


class Task:
    """One unit of long work as it goes (a bar, or nothing where none is shown)."""

    def __init__(self, bar: Any | None) -> None:
        self._bar = bar
        self.steps = 0  #: done so far

    def update(self, steps: int = 1, **status: Any) -> None:
        """``steps`` more done; ``status`` (e.g. ``objective=…``) shown beside the bar."""
        self.steps += steps
        if self._bar is None:
            return
        if status:
            self._bar.set_postfix({k: (f"{v:.6g}" if isinstance(v, float) else v)
                                   for k, v in status.items()}, refresh=False)
        self._bar.update(steps)


@contextlib.contextmanager
def task(description: str, total: int | None = None, unit: str = "step") -> Iterator[Task]:
    """Report a unit of long work.

    Parameters
    ----------
    description : str
        What is being done (``"IPOPT"``, ``"refinement"`` …).
    total : int, optional
        Steps expected, if known.
    unit : str, optional
        What a step is (``"it"``, ``"round"``, ``"frame"`` …).

    Yields
    ------
    Task
    """
    if not shown():
        yield Task(None)
        return
    from tqdm import tqdm  # imported only where a bar is drawn

    bar = tqdm(total=total, desc=description, unit=unit, file=_STREAM.get() or sys.stderr,
               leave=False, dynamic_ncols=True, mininterval=0.2)
    try:
        yield Task(bar)
    finally:
        bar.close()
