"""Optimal control through Type-2 crossings: the planners of direct collocation.

- :mod:`~optsing.ocp.transcription` — decision layout, constraint set, phases and their
  continuity across crossing nodes, node grids, IPOPT and its status;
- :mod:`~optsing.ocp.terms` — objective terms and bounds, one contract each;
- :mod:`~optsing.ocp.path` — the time law along a fixed path (:class:`PathOcp`);
- :mod:`~optsing.ocp.free_path` — the path itself (:class:`FreePathOcp`);
- :mod:`~optsing.ocp.result` — what a solve returns (:class:`OcpResult`).
"""

from __future__ import annotations

from .free_path import FreePathOcp
from .path import ConditionForm, PathOcp, check_path_ranges, solve_path_ocp
from .robustness import RobustCrossings
from .result import REST, BoundaryState, OcpFailure, OcpNodes, OcpResult, OcpStatus
from .terms import EffortTerm, JerkTerm, Objective, PhaseValues, RangeBound, RateBound, TimeTerm
from .transcription import NodeGrid

__all__ = [
    "ConditionForm", "Objective", "BoundaryState", "REST", "OcpStatus", "OcpResult", "OcpNodes",
    "OcpFailure", "PathOcp", "FreePathOcp", "solve_path_ocp", "check_path_ranges", "NodeGrid",
    "PhaseValues", "TimeTerm", "EffortTerm", "JerkTerm", "RateBound", "RangeBound", "RobustCrossings",
]
