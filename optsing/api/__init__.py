"""The orchestration layer: what the CLI and a user call.

Each command is one function over the objects of the modules below it, and returns one
report type with its ``summary`` (what the result file holds) and its ``files()`` (what
``out_dir`` receives, written all-or-nothing by :func:`optsing.output.write_files`):

- :mod:`~optsing.api.evaluate` — ``inverse_dynamics``, ``analyze``;
- :mod:`~optsing.api.plan` — ``solve`` (along a path, or the free path);
- :mod:`~optsing.api.retiming` — ``retime``;
- :mod:`~optsing.api.simulation` — ``simulate``;
- :mod:`~optsing.api.refine` — the one certify-and-refine loop every plan goes through;
- :mod:`~optsing.api.ocp_planner` — the optimal-control problems as a planner of that loop;
- :mod:`~optsing.api.common` — what they share.
"""

from __future__ import annotations

from ..output import check_output_folder, motion_table, staged_output, versions, write_csv, write_json
from .common import PaperMethodRequest, WorkspaceSpec
from .evaluate import AnalysisReport, InverseDynamicsReport, analyze, inverse_dynamics
from .plan import PlanReport, PlanRequest, solve, solve_free_path
from .refine import (Change, PlanFailure, PlanStatus, RefineMode, Refinement, RefinementPolicy, Round,
                     certify_and_refine)
from .retiming import retime
from .simulation import SimulationReport, SimulationRun, simulate


__all__ = [
    "PaperMethodRequest", "WorkspaceSpec", "InverseDynamicsReport", "inverse_dynamics",
    "AnalysisReport", "analyze", "PlanReport", "PlanRequest", "solve", "solve_free_path", "retime",
    "SimulationRun", "SimulationReport", "simulate", "RefineMode", "RefinementPolicy",
    "Refinement", "Round", "PlanStatus", "Change", "PlanFailure", "certify_and_refine", "versions",
    "motion_table", "check_output_folder", "staged_output", "write_csv", "write_json",
]
