"""``simulate``: planned motions on the mechanism (the paper's ADAMS runs and prototype)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .. import plots, progress
from ..mechanism import Mechanism
from ..output import write_csv, write_files, write_json
from ..errors import InputError
from ..simulate import (ENGINES, Controller, DescriptorEngine, Engine, Perturbation, SimulationCase,
                        SimulationFailure, SimulationResult)
from ..singularity import WorkspaceMap
from .common import PaperMethodRequest, WorkspaceSpec, file_stem, map_workspace, result_header
from .plan import PlanRequest

__all__ = ["SimulationRun", "SimulationReport", "simulate"]


@dataclass(frozen=True)
class SimulationRun:
    """One simulated scenario.

    Attributes
    ----------
    name : str
        Names its CSV file.
    plan : Trajectory, PaperMethodRequest or PlanRequest
        The plan; a request is resolved (planned) when the run starts.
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
    mechanism: Mechanism | None = field(repr=False, default=None)
    workspace: WorkspaceMap | None = field(repr=False, default=None)
    animate: bool = True

    def files(self) -> dict[str, Callable[[Path], None]]:
        """``<run>.csv`` (and ``<run>.gif``) per run, ``simulation.png``, ``result.json``."""
        mech, files = self.mechanism, {}
        names = (["t"] + list(mech.platform_coordinates) + list(mech.joint_coordinates)
                 + [f"{c}_planned" for c in mech.platform_coordinates]
                 + [f"tau_{j}" for j in mech.joint_coordinates])
        for name, result in self.results.items():
            tau = np.vstack([result.tau_applied, result.tau_applied[-1:]])
            table = np.column_stack([result.t, result.x, result.q, result.x_planned, tau])
            files[f"{name}.csv"] = lambda path, table=table: write_csv(path, names, table)
            if self.animate:
                files[f"{name}.gif"] = lambda path, result=result: plots.save_animation(
                    mech, result, path, workspace=self.workspace)
        files["simulation.png"] = lambda path: plots.save(
            plots.simulation_figure(mech, list(self.results.items()), self.workspace), path)
        files["result.json"] = lambda path: write_json(path, self.summary)
        return files


def simulate(
    mechanism: Mechanism,
    runs: Sequence[SimulationRun],
    tolerance: float = 1e-3,
    workspace: WorkspaceSpec | None = None,
    animate: bool = True,
    out_dir: str | os.PathLike | None = None,
    config: Mapping[str, Any] | None = None,
    engine: Engine | str = DescriptorEngine.name,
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
    engine : Engine or str, optional
        The simulation engine, or its name in :data:`optsing.simulate.ENGINES`.

    Returns
    -------
    SimulationReport
    """
    if isinstance(engine, str):
        if engine not in ENGINES:
            raise InputError(f"engine: unknown {engine!r}; known: {', '.join(sorted(ENGINES))}")
        engine = ENGINES[engine]()
    results, entries = {}, []
    with progress.task("simulating", total=len(runs), unit="run") as task:
        for run in runs:
            task.update()
            _simulate_run(engine, mechanism, run, tolerance, results, entries)
    summary = {**result_header("simulate", mechanism, config), "engine": engine.name,
               "tolerance": tolerance, "runs": entries}
    report = SimulationReport(results, summary, mechanism,
                              map_workspace(mechanism, workspace) if out_dir is not None else None,
                              animate)
    if out_dir is not None:
        write_files(out_dir, report.files())
    return report


def _simulate_run(engine: Engine, mechanism: Mechanism, run: SimulationRun, tolerance: float,
                  results: dict, entries: list) -> None:
    """One scenario: its result into ``results`` and its metrics into ``entries``."""
    file_stem(run.name)
    plan, notes = run.plan, {}
    if isinstance(run.plan, (PaperMethodRequest, PlanRequest)):
        plan, notes = run.plan.resolve(mechanism)
    try:
        result = engine.run(SimulationCase(
            plan, run.plant or mechanism, model=mechanism, controller=run.controller,
            perturbation=run.perturbation, passive=run.passive, duration=run.duration,
            tolerance=None if run.passive else tolerance, start_time=run.start_time,
        ))
    except SimulationFailure as exc:
        raise SimulationFailure(f"{run.name}: {exc}") from None
    results[run.name] = result
    entries.append({"name": run.name, "plan": getattr(plan, "name", ""), "plan_notes": notes,
                    "passive": run.passive, "csv": f"{run.name}.csv", **result.metrics()})
