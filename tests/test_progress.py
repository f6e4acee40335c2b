"""Progress: drawn on a terminal (or a chosen stream), silent otherwise, silenced by --quiet."""

from __future__ import annotations

import io
import re

from support import PAPER_LINE
from optsing import LinePath, paper_method_law, progress
from optsing.cli import main
from optsing.ocp import PathOcp


def _plan(robot):
    line = LinePath(*PAPER_LINE)
    return PathOcp(robot, line, torque_limit=0.3435, nodes=30).solve(
        paper_method_law(robot, line, 2.0, 1.0, 1.0).law)


def test_ipopt_iterations_are_reported_where_progress_is_shown(five_bar_rigid):
    stream = io.StringIO()
    with progress.to_stream(stream):
        result = _plan(five_bar_rigid)
    assert result.success and "IPOPT, 30 intervals" in stream.getvalue()


def test_quiet_wins_over_a_stream(five_bar_rigid):
    stream = io.StringIO()
    with progress.to_stream(stream), progress.quiet():
        assert not progress.shown()
        _plan(five_bar_rigid)
    assert stream.getvalue() == ""


def test_a_task_counts_its_steps_shown_or_not():
    with progress.quiet(), progress.task("count", total=3) as task:
        for _ in range(3):
            task.update(objective=1.5)
    assert task.steps == 3


def test_warm_starts_on_a_terminal_keep_every_callback(five_bar_rigid):
    """One IPOPT callback per solver (cold, warm): building the second must not free the
    first, which CasADi still calls."""
    import gc

    line = LinePath(*PAPER_LINE)
    guess = paper_method_law(five_bar_rigid, line, 2.0, 1.0, 1.0).law
    ocp = PathOcp(five_bar_rigid, line, torque_limit=0.3435, nodes=30)
    with progress.to_stream(io.StringIO()):
        first = ocp.solve(guess)
        warm = ocp.solve(warm_start=first)
        gc.collect()
        again = ocp.solve(guess)
    assert first.success and warm.success and again.success
    assert again.iterations == first.iterations


def test_the_cli_adds_nothing_to_stderr_off_a_terminal(tmp_path, capsys):
    assert main(["solve", "--quiet", "configs/five_bar_min_time.yaml", "--out", str(tmp_path / "c")]) == 0
    assert main(["--quiet", "solve", "configs/five_bar_min_time.yaml", "--out", str(tmp_path / "a")]) == 0
    assert main(["solve", "configs/five_bar_min_time.yaml", "--out", str(tmp_path / "b")]) == 0
    assert capsys.readouterr().err == ""


def _simulate_with_stderr_on(tmp_path, terminal: bool, *flags: str) -> str:
    """Run ``optsing simulate`` (one short 5R run) as a process whose stderr is a
    pseudo-terminal or a pipe; what it wrote there."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import subprocess
    import termios
    import time
    import sys

    import yaml

    config = yaml.safe_load(open("configs/five_bar_simulate.yaml"))
    config.update(animate=False, workspace=None, runs=[{**config["runs"][0], "duration": 0.3}])
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    command = [sys.executable, "-m", "optsing", *flags, "simulate", str(path), "--out",
               str(tmp_path / f"out{len(list(tmp_path.iterdir()))}")]
    if not terminal:
        return subprocess.run(command, capture_output=True, text=True, check=True).stderr
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a size
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=follower)
    os.close(follower)
    written, deadline = b"", time.monotonic() + 120
    while time.monotonic() < deadline:
        ready, _, _ = select.select([leader], [], [], 1.0)
        if not ready:
            if child.poll() is not None:
                break
            continue
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the child closed its end
            break
        if not chunk:
            break
        written += chunk
    assert child.wait(timeout=60) == 0
    os.close(leader)
    return written.decode(errors="replace")


def test_a_progress_line_is_drawn_on_a_terminal_and_nowhere_else(tmp_path):
    """On a pseudo-terminal the run draws tqdm's bar (``simulating … run``); on a pipe (a
    CI log) and with --quiet, nothing."""
    shown = _simulate_with_stderr_on(tmp_path, True)
    assert re.search(r"simulating:\s+\d+%\|.*\| \d+/1 \[", shown), shown
    # Off a terminal only warnings may appear (e.g. "no C compiler"), never a bar.
    for quiet in (_simulate_with_stderr_on(tmp_path, False),
                  _simulate_with_stderr_on(tmp_path, True, "--quiet")):
        assert "simulating" not in quiet and "\r" not in quiet.replace("\r\n", "\n"), quiet
        assert all(line.startswith("optsing: ") for line in quiet.splitlines()), quiet
