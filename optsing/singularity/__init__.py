"""Singularity analysis: the Type-2 locus, its uncontrollable direction, and the condition.

At a Type-2 pose ``A`` is singular; the direction ``t_s`` with ``A t_s = 0`` is the
platform's uncontrollable motion, taken here from a numeric SVD (the right singular
vector of the smallest singular value), oriented to unit length with its largest
component positive. ``Aᵀ λ = W_p`` has a solution there only if

.. math::  t_s^T W_p(x, \\dot x, \\ddot x, q, \\dot q, \\ddot q) = 0

(paper eq. 11). Along a path ``x(s)`` the platform wrench is exactly affine in ``s̈``
and ``ṡ²``, ``W_p = a_p s̈ + b_p ṡ² + c_p``, so the condition at a crossing ``s*`` is
``α s̈ + β ṡ² + γ = 0`` with ``(α, β, γ) = t_sᵀ (a_p, b_p, c_p)``.

Where ``x`` holds orientation parameters the analysis uses the twist Jacobian
``A_t = A E⁻¹`` (:meth:`Mechanism.twist_jacobian`) for detection and ``σ_min``; the
condition is the same scalar either way (``t_sᵀ W_p`` with ``t_s`` in parameter
rates equals the twist direction ``E t_s`` against the wrench ``E⁻ᵀ W_p``).

- :mod:`~optsing.singularity.locus` — ``det A_t``, ``t_s``, the crossings of a motion,
  the workspace map;
- :mod:`~optsing.singularity.condition` — the condition along a path and at a pose, and
  :class:`PathModel`, the symbolic model along a path.
"""

from __future__ import annotations

from .condition import (PathCondition, PathModel, PathSample, PointCondition,
                        condition_residual, path_condition, path_sample,
                        path_wrench_coefficients, point_condition)
from .locus import (TANGENCY_TOLERANCE, CrossingKind, DetectedCrossing, WorkspaceMap,
                    find_crossings, null_direction, type2_measures, workspace_map)

__all__ = [
    "PathModel",
    "CrossingKind",
    "DetectedCrossing",
    "PathCondition",
    "PathSample",
    "WorkspaceMap",
    "null_direction",
    "condition_residual",
    "path_sample",
    "path_wrench_coefficients",
    "path_condition",
    "PointCondition",
    "point_condition",
    "type2_measures",
    "find_crossings",
    "workspace_map",
]
