"""toppra's side of the re-timing: optsing's tabulated constraints as toppra's, and the call.

Imported by :func:`optsing.retime.retime` when it runs (toppra imports matplotlib's pyplot).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate
from toppra.interpolator import AbstractGeometricPath

from ..mechanism import Mechanism
from ..trajectory import GeometricPath
from . import RateBound, Tabulated

__all__ = ["ToppraPath", "parametrize", "stock_torque_constraint"]


class ToppraPath(AbstractGeometricPath):
    """optsing's path ``x(s)``, ``s ∈ [0, 1]``, as toppra sees it."""

    def __init__(self, path: GeometricPath) -> None:
        self._path = path

    def __call__(self, path_positions, order=0):
        return self._path(path_positions, order)

    @property
    def dof(self):
        return self._path.dof

    @property
    def path_interval(self):
        return np.array([0.0, 1.0])


class _TabulatedConstraint(toppra.constraint.LinearConstraint):
    """A canonical linear constraint ``a u + b x + c = v``, ``F v ≤ g`` on a fixed grid.

    The coefficients are computed by optsing for exactly the grid toppra is given;
    interpolation discretisation (each segment's ``u`` at both of its ends).
    """

    def __init__(self, grid, table: Tabulated):
        super().__init__()
        self._grid = np.asarray(grid)
        self._params = (table.a, table.b, table.c, table.F, table.g)
        self.discretization_type = DiscretizationType.Interpolation
        self.name = table.name

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        if not np.array_equal(np.asarray(gridpoints), self._grid):
            raise ValueError(f"{self.name}: tabulated for another grid")
        a, b, c, F, g = self._params
        # Each segment's u also at its far end: x_{i+1} = x_i + 2Δ_i u_i (toppra applies
        # the scheme inside each constraint, so a tabulated one converts itself).
        return canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, self._grid)


class _VelocityConstraint(toppra.constraint.LinearConstraint):
    """``x = ṡ² ≤ (v_i / |q'_i|)²`` on a fixed grid."""

    def __init__(self, grid, xbound, name="joint_velocity"):
        super().__init__()
        self._grid = np.asarray(grid)
        self._xbound = xbound
        self.name = name

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        if not np.array_equal(np.asarray(gridpoints), self._grid):
            raise ValueError(f"{self.name}: tabulated for another grid")
        return None, None, None, None, None, None, self._xbound


def stock_torque_constraint(mechanism: Mechanism, tau_max) -> toppra.constraint.JointTorqueConstraint:
    """toppra's own ``JointTorqueConstraint`` on the platform path, for comparison.

    Its coefficients come from inverse dynamics, ``τ(x, ẋ, ẍ)``, which divides by
    ``det A``: huge next to a crossing and undefined on it.
    """

    def inverse_dynamics(x, xd, xdd):
        q = mechanism.inverse_kinematics(x)
        return mechanism.torque(x, xd, xdd, q)

    tau_max = np.broadcast_to(np.asarray(tau_max, float), (mechanism.n,))
    return toppra.constraint.JointTorqueConstraint(
        inverse_dynamics, np.column_stack([-tau_max, tau_max]), np.zeros(mechanism.n),
        discretization_scheme=DiscretizationType.Interpolation,
    )




def parametrize(constraints: Sequence, path: GeometricPath, grid: np.ndarray
                ) -> tuple[np.ndarray | None, str | None]:
    """toppra's time-optimal ``ṡ`` at the grid points under the constraints (optsing's
    :class:`~optsing.retime.Tabulated` and :class:`~optsing.retime.RateBound`, or toppra's
    own), from rest to rest; and toppra's return code when it fails (else None)."""
    converted = [
        _TabulatedConstraint(grid, c) if isinstance(c, Tabulated)
        else _VelocityConstraint(grid, c.xbound, c.name) if isinstance(c, RateBound) else c
        for c in constraints
    ]
    algorithm = toppra.algorithm.TOPPRA(converted, ToppraPath(path), gridpoints=grid,
                                        solver_wrapper="seidel")
    _, sd, _ = algorithm.compute_parameterization(0.0, 0.0, return_data=False)
    code = algorithm.problem_data.return_code
    if sd is None or code != toppra.algorithm.ParameterizationReturnCode.Ok:
        return None, str(code)
    return np.asarray(sd, dtype=float), None
