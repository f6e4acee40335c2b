"""Robust crossings in the path OCP: a margin over a box of model errors at each crossing,
and torque headroom at the box's vertices (the robust certificate's terms, as
constraints; :mod:`optsing.robust` for the math). The free-path OCP can do more: make
each crossing's sensitivities vanish (``s_j = t_sᵀ ∂W_p/∂θ d_j = 0``, with the crossing
pose, velocity and acceleration free).

On a path, at a crossing node, the condition's residual for the error ``e`` is
``r(e) = r_c + Σ_j s_j e_j`` with ``s_j = α_j s̈ + β_j ṡ² + γ_j``, where ``α_j, β_j,
γ_j = t_sᵀ (∂a_p, ∂b_p, ∂c_p)/∂θ · d_j`` (the path's wrench coefficients' forward
derivative in ``θ`` at ``s*``). With ``Ȧ = A'(s*) ṡ`` the singular coefficient is
``k_i = G_i Σ_j |s_j| h_j / ṡ``, ``G_i = |(Bᵀu)_i| / |uᵀA'v|``, and a margin ``ρ*``
asks, on every drive and with ``σ_j ≥ |s_j|``,

.. math::  \\rho^* G_i \\textstyle\\sum_j \\sigma_j h_j \\le \\dot s\\,(\\tau_{max,i} \\mp
           \\tau_{c,i})\\,\\delta .
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from ..errors import InputError
from ..mechanism.uncertainty import UncertaintySet
from ..singularity import PathModel

__all__ = ["RobustCrossings", "crossing_sensitivity_data"]


@dataclass(frozen=True)
class RobustCrossings:
    """What a robust path plan asks over a box of model errors.

    Attributes
    ----------
    uncertainty : UncertaintySet
        The box, about the planner's model.
    margin : float
        ``ρ*``: every crossing's worst case over ``ρ*``·box stays within the torque
        limits at the controller's sample nearest the crossing (1: the whole box).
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


def crossing_sensitivity_data(mechanism, model: PathModel, uncertainty: UncertaintySet,
                              crossings: Sequence[float], t_s: Sequence[np.ndarray],
                              u: Sequence[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per crossing: ``(C, G)``, ``C`` of shape (k, 3) the rows ``(α_j, β_j, γ_j)`` and ``G``
    (shape (n,)) the growth per unit residual times ``ṡ`` (module doc)."""
    if not crossings:
        return []
    names = tuple(mechanism.inertial_parameters)
    if names != uncertainty.names or not np.allclose(model.theta_values, uncertainty.centre,
                                                     rtol=1e-12, atol=0.0):
        raise InputError("the uncertainty set is not centred on the planner's model")
    s, theta = model.s, model.theta
    a_p, b_p, c_p, _, _, _, A_vec, B_vec = model.coefficients(s, theta)[:8]
    m, n = a_p.numel(), B_vec.numel() // a_p.numel()
    dtheta = ca.SX.sym("dtheta", theta.numel())
    rates = ca.Function("coefficients_along_theta", [s, theta, dtheta],
                        [ca.horzcat(*(ca.jtimes(c, theta, dtheta) for c in (a_p, b_p, c_p))),
                         ca.reshape(ca.jacobian(A_vec, s), m, m), ca.reshape(B_vec, m, n)])
    data = []
    for s_star, v, left in zip(crossings, t_s, u):
        C = []
        for direction in uncertainty.directions:
            abc, dA, B = (np.asarray(x, dtype=float) for x in rates(s_star, model.theta_values,
                                                                    direction))
            C.append(v @ abc)
        rate = abs(float(left @ dA @ v))
        if rate == 0.0:
            raise InputError(f"the path touches the locus at s = {s_star:.6g} without crossing "
                             "it (uᵀA'v = 0): no robust margin there")
        data.append((np.array(C), np.abs(B.T @ left) / rate))
    return data
