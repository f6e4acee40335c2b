"""What the optimal-control problems return: status, nodes, the plan, IPOPT's figures."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from ..errors import OptsingError
from ..trajectory import PiecewisePolynomialLaw, Trajectory

__all__ = ["OcpStatus", "OcpFailure", "BoundaryState", "REST", "OcpNodes", "OcpResult"]


class OcpStatus(str, Enum):
    """Outcome of a solve."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    FAILED = "failed"


class OcpFailure(OptsingError):
    """The optimal-control problem could not be solved (infeasible or a solver failure)."""


@dataclass(frozen=True)
class BoundaryState:
    """Path rate and acceleration at an end; ``None`` leaves it free.

    Attributes
    ----------
    sd : float or None
        ``ṡ``, 1/s.
    sdd : float or None
        ``s̈``, 1/s².
    """

    sd: float | None = 0.0
    sdd: float | None = 0.0


REST = BoundaryState(0.0, 0.0)


@dataclass(frozen=True)
class OcpNodes:
    """The solution at its K distinct nodes (a crossing node counted once).

    Attributes
    ----------
    t : ndarray
        s. Shape (K,).
    coordinate, rate, acceleration : ndarray
        The transcription's coordinates (``s`` on a fixed path, ``x`` in free-path mode)
        and their first two time derivatives. Shape (K, dim).
    jerk : ndarray
        Per interval. Shape (K − 1, dim).
    tau : ndarray
        Efforts at the nodes, the one-sided limit at crossing nodes. Shape (K, n).
    crossing_times : ndarray
        s. Shape (c,).
    crossing_poses : ndarray
        Platform poses there. Shape (c, m).
    """

    t: np.ndarray
    coordinate: np.ndarray
    rate: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    tau: np.ndarray
    crossing_times: np.ndarray
    crossing_poses: np.ndarray


@dataclass(frozen=True)
class OcpResult:
    """What a solve returns.

    Attributes
    ----------
    status : OcpStatus
    success : bool
    message : str
        One line; on failure it names the constraint groups violated most.
    ipopt_status : str
        IPOPT's return status.
    iterations : int
    build_time, solve_time : float
        Seconds spent building the NLP and in IPOPT.
    objective : float
    duration : float
        s.
    phase_durations : ndarray
        Shape (phases,).
    law : PiecewisePolynomialLaw or None
        The optimal ``s(t)`` on a fixed path (cubic pieces, exact between nodes); None in
        free-path mode.
    trajectory : Trajectory or None
        The optimal platform motion (None when the solve failed).
    nodes : OcpNodes
    grid : NodeGrid
        The node grid it was solved on.
    problem : PathOcp or FreePathOcp
    warm_start : dict
        Primal and dual values, for the ``warm_start`` of a solve on the same grid.
    """

    status: OcpStatus
    success: bool
    message: str
    ipopt_status: str
    iterations: int
    build_time: float
    solve_time: float
    objective: float
    duration: float
    phase_durations: np.ndarray
    law: PiecewisePolynomialLaw | None
    trajectory: Trajectory | None
    nodes: OcpNodes
    grid: Any
    problem: Any = field(repr=False)
    warm_start: dict[str, Any] = field(repr=False, default_factory=dict)
