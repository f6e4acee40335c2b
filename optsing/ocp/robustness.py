"""Robust crossings in the path OCP: a margin over a box of model errors at each crossing,
and torque headroom at the box's vertices (the robust certificate's terms, as
constraints; :mod:`optsing.robust` for the math). The free-path OCP can do more: make
each crossing's sensitivities vanish (``s_j = t_sᵀ ∂W_p/∂θ d_j = 0``, with the crossing
pose, velocity and acceleration free).

On a path, at a crossing node, the condition's residual for the error ``e`` is
``r(e) = r_c + Σ_j s_j e_j`` with ``s_j = α_j s̈ + β_j ṡ² + γ_j``, where ``α_j, β_j,
γ_j = t_sᵀ (∂a_p, ∂b_p, ∂c_p)/∂θ · d_j`` (the path's wrench coefficients' forward
derivative in ``θ`` at ``s*``). With ``Ȧ = A'(s*) ṡ`` the singular coefficient is
``k_i = G_i (|Σ_j s_j m_j| + Σ_j |s_j| h_j) / ṡ`` over the box (``m``, ``h`` its centre
and half-widths about the planner's model, where ``r_c = 0``), ``G_i = |(Bᵀu)_i| /
|uᵀA'v|``, and a margin ``ρ*`` asks, on every drive and with ``σ_j ≥ |s_j|``,
``μ ≥ |Σ_j s_j m_j|``,

.. math::  \\rho^* G_i \\big(\\mu + \\textstyle\\sum_j \\sigma_j h_j\\big) \\le \\dot s\\,
           (\\tau_{max,i} \\mp \\tau_{c,i})\\,\\delta .
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from ..errors import InputError
from ..mechanism.uncertainty import UncertaintySet
from ..singularity import PathModel

__all__ = ["RobustCrossings", "crossing_sensitivity_data", "MAX_PLAN_VERTICES"]

#: Most vertices whose torques a plan bounds at its nodes (each is a copy of the torque rows).
MAX_PLAN_VERTICES = 16


@dataclass(frozen=True, eq=False)
class RobustCrossings:
    """What a robust path plan asks over a box of model errors.

    Attributes
    ----------
    uncertainty : UncertaintySet
        The box, about the planner's model.
    margin : float
        ``ρ*``: over ``ρ*``·box, the torque every crossing demands exceeds the limits
        only within one controller period of it (1: the whole box).
    controller_period : float
        ``δ``, s.
    vertex_torques : bool
        Also bound the torque at the nodes for every vertex of the box (on a path not at
        the two nodes beside a crossing, where it grows like ``k/|t − t_c|``).
    insensitive : bool
        Make every sensitivity vanish at each crossing, ``s_j = 0``, instead of keeping a
        margin: the condition then holds for every model of the box. Only the free-path
        OCP can (on a path the crossing rate is the one free number).
    """

    uncertainty: UncertaintySet
    margin: float = 1.0
    controller_period: float = 1e-3
    vertex_torques: bool = True
    insensitive: bool = False

    def __post_init__(self) -> None:
        if not (np.isfinite(self.margin) and self.margin > 0):
            raise InputError(f"robust margin must be positive, got {self.margin}")
        if not (np.isfinite(self.controller_period) and self.controller_period > 0):
            raise InputError(f"controller_period must be positive, got {self.controller_period}")
        k = len(self.uncertainty.parameters)
        if self.vertex_torques and 2 ** k > MAX_PLAN_VERTICES:
            raise InputError(f"vertex_torques: {k} uncertain parameters have {2 ** k} vertices, a "
                             f"plan bounds the torques of at most {MAX_PLAN_VERTICES} (group the "
                             "parameters, or vertex_torques: false)")


def crossing_sensitivity_data(mechanism, model: PathModel, uncertainty: UncertaintySet,
                              crossings: Sequence[float], data: Sequence[dict[str, np.ndarray]]
                              ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per crossing: ``(C, G)``, ``C`` of shape (k, 3) the rows ``(α_j, β_j, γ_j)`` and ``G``
    (shape (n,)) the growth per unit residual times ``ṡ`` (module doc).

    ``data`` holds, per crossing, the path's ``t_s`` (right null vector), ``u`` (left),
    ``dA`` (``A'(s*)``) and ``B`` at ``s*``: the crossing data the OCP already has.
    """
    if not crossings:
        return []
    uncertainty.check_model(mechanism)
    s, theta = model.s, model.theta
    a_p, b_p, c_p = model.coefficients(s, theta)[:3]
    dtheta = ca.SX.sym("dtheta", theta.numel())
    rates = ca.Function("coefficients_along_theta", [s, theta, dtheta], [
        ca.horzcat(*(ca.jtimes(c, theta, dtheta) for c in (a_p, b_p, c_p)))])
    out = []
    for s_star, at in zip(crossings, data):
        v, left = at["t_s"], at["u"]
        C = np.array([v @ np.asarray(rates(s_star, model.theta_values, direction), dtype=float)
                      for direction in uncertainty.directions])
        rate = abs(float(left @ at["dA"] @ v))
        if rate == 0.0:
            raise InputError(f"the path touches the locus at s = {s_star:.6g} without crossing "
                             "it (uᵀA'v = 0): no robust margin there")
        out.append((C, np.abs(at["B"].T @ left) / rate))
    return out
