"""The worst case of a certified plan over a box of model errors, and its margin.

A plan is certified for one model (:func:`optsing.verify.certify`); the robot has
other masses. Over an :class:`~optsing.mechanism.uncertainty.UncertaintySet`, with the
motion fixed, the wrenches are linear in the errors ``e`` and so, at each crossing, is
the condition's residual (DESIGN.md §2):

.. math::  r(e) = t_s^T W_p(\\theta_p + \\textstyle\\sum_j e_j d_j)
           = r_c + \\sum_j s_j e_j, \\qquad
           s_j = t_s^T \\frac{\\partial W_p}{\\partial \\theta} d_j ,

``s_j`` from CasADi's forward derivative of the wrench in the symbolic ``θ``. Its worst
case over the box ``e_j ∈ [l_j, u_j]`` is ``|r_c + Σ_j s_j m_j| + Σ_j |s_j| h_j`` (a
linear function's, reached at a vertex; the vertices are evaluated too, as a check; ``m``
and ``h`` the box's centre and half-widths, ``m = 0`` when the planner's model is its
centre). Where ``r ≠ 0`` the torque grows
like ``k_i/|t − t_c|`` with (first-order perturbation of ``A``'s smallest singular
value ``σ``, left and right singular vectors ``u``, ``v``)

.. math::  k_i = \\frac{|(B^T u)_i|}{|u^T \\dot A v|}\\,|v^T W_p| ,

and the demanded ``|τ_i| ≤ |τ_c,i| + k_i/|t − t_c|`` (``τ_c`` the plan's torque at the
crossing) exceeds ``τ_max,i`` only within ``±δ`` of the crossing — at most one controller
period ``δ`` on each side — while ``k_i ≤ (τ_max,i − |τ_c,i|)\\,δ``. The plan's *margin*
is the largest ``ρ`` for which the worst case over ``ρ``·box (the box scaled about the
planner's model) satisfies that on every drive: ``ρ ≥ 1`` survives the whole box. Away
from the crossings the torque is linear in ``e`` too: its worst case on the certificate's
grid is checked against the limits.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from weakref import WeakKeyDictionary

import casadi as ca
import numpy as np

from .errors import InputError
from .mechanism import Mechanism
from .mechanism.derive import evaluate
from .mechanism.uncertainty import MAX_VERTICES, UncertaintySet
from .trajectory import Trajectory
from .verify import CertificationSettings, Certificate

__all__ = ["CrossingRobustness", "RobustCertificate", "robust_certificate", "worst_case_torques",
           "torque_overshoots_over_box", "DEFAULT_CONTROLLER_PERIOD"]

#: The controller period ``δ`` of the margin when none is given, s.
DEFAULT_CONTROLLER_PERIOD = 1e-3


@dataclass(frozen=True)
class CrossingRobustness:
    """One crossing over the box.

    Attributes
    ----------
    t : float
        Crossing time, s.
    residual : float
        ``r_c = t_sᵀ W_p`` on the planner's model.
    sensitivity : dict of str to float
        ``s_j = ∂r/∂e_j`` per parameter (the residual's unit per the parameter's unit).
    worst_residual : float
        ``|r_c + Σ_j s_j m_j| + Σ_j |s_j| h_j`` (``m`` the box centre's offset from the
        planner's model, ``h`` the half-widths).
    vertex_residual : float or None
        ``max |r|`` over the box's vertices, evaluated (None past
        :data:`~optsing.mechanism.uncertainty.MAX_VERTICES`).
    growth : ndarray
        ``|(Bᵀu)_i| / |uᵀ Ȧ v|``: the singular coefficient ``k_i`` per unit of
        ``|vᵀ W_p|``, s. Shape (n,).
    worst_singular_coefficient : ndarray
        ``k_i`` at the worst case over the box, N·m·s (or N·s). Shape (n,).
    allowance : ndarray or None
        ``(τ_max,i − |τ_c,i|)·δ`` (None without a torque limit). Shape (n,).
    margin : float or None
        The largest ``ρ`` with ``k_i(ρ·box) ≤ allowance_i`` on every drive; 0 when the
        planner's model already fails; None without a torque limit or when ``r`` does not
        depend on the box (``inf`` in effect).
    """

    t: float
    residual: float
    sensitivity: dict[str, float]
    worst_residual: float
    vertex_residual: float | None
    growth: np.ndarray
    worst_singular_coefficient: np.ndarray
    allowance: np.ndarray | None
    margin: float | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "t": self.t, "residual": self.residual, "sensitivity": dict(self.sensitivity),
            "worst_residual": self.worst_residual, "vertex_residual": self.vertex_residual,
            "growth": self.growth.tolist(),
            "worst_singular_coefficient": self.worst_singular_coefficient.tolist(),
            "allowance": None if self.allowance is None else self.allowance.tolist(),
            "margin": self.margin,
        }


@dataclass(frozen=True)
class RobustCertificate:
    """A certified plan's worst case over a box of model errors.

    Attributes
    ----------
    uncertainty : UncertaintySet
    controller_period : float
        ``δ``, s.
    crossings : list of CrossingRobustness
    margin : float or None
        The smallest crossing margin (None: no crossing depends on the box, or no
        torque limit).
    worst_peak_torque : ndarray
        ``max_t |τ_i + Σ_j ∂τ_i/∂e_j m_j| + Σ_j |∂τ_i/∂e_j| h_j`` on the certificate's
        grid, outside the crossings' windows. Shape (n,).
    worst_peak_ratio : ndarray or None
        ``worst_peak_torque / τ_max`` (None without a torque limit). Shape (n,).
    window : float
        Half-width of the windows around the crossings left out of the peak, s.
    limit_tolerance : float
        The certificate's relative tolerance on limits, which :attr:`robust` uses too.
    times, torques, worst_torques : ndarray
        The grid outside the windows, s (shape (K,)), and ``|τ_i|`` on the planner's model
        and its worst case there (shape (K, n)): what the figure draws.
    """

    uncertainty: UncertaintySet
    controller_period: float
    crossings: list[CrossingRobustness]
    margin: float | None
    worst_peak_torque: np.ndarray
    worst_peak_ratio: np.ndarray | None
    window: float
    limit_tolerance: float = CertificationSettings.limit_tolerance
    times: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    torques: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    worst_torques: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))

    @property
    def robust(self) -> bool:
        """Whether the whole box passes: margin ≥ 1 and the worst-case torques within the
        limits, both to the certificate's limit tolerance (the margin is proportional to the
        torque headroom at the crossing). False without a torque limit: nothing to judge by."""
        if self.worst_peak_ratio is None:
            return False
        margin_ok = self.margin is None or self.margin >= 1.0 - self.limit_tolerance
        return margin_ok and bool(np.all(self.worst_peak_ratio <= 1.0 + self.limit_tolerance))

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.uncertainty.to_dict(),
            "controller_period": self.controller_period,
            "margin": self.margin,
            "robust": self.robust,
            "worst_peak_torque": self.worst_peak_torque.tolist(),
            "worst_peak_ratio": (None if self.worst_peak_ratio is None
                                 else self.worst_peak_ratio.tolist()),
            "window": self.window,
            "crossings": [c.to_dict() for c in self.crossings],
        }


class _Derivatives:
    """Per mechanism, once: the wrench's forward derivative along directions of ``θ``
    (``k`` of them at a time) and ``Ȧ``."""

    _of: "WeakKeyDictionary[Mechanism, _Derivatives]" = WeakKeyDictionary()

    def __init__(self, mechanism: Mechanism) -> None:
        F, m, n = mechanism.functions, mechanism.m, mechanism.n
        x, xd, xdd = (ca.SX.sym(s, m) for s in ("x", "xd", "xdd"))
        q, qd, qdd = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
        theta = ca.SX.sym("theta", len(mechanism.inertial_parameters))
        dtheta = ca.SX.sym("dtheta", theta.numel())
        W = ca.vertcat(*F.inertial_wrench(x, xd, xdd, q, qd, qdd, theta))
        self.wrench_rate = ca.Function(
            "wrench_along_theta", [x, xd, xdd, q, qd, qdd, theta, dtheta],
            [ca.jtimes(W, theta, dtheta)],
            ["x", "xd", "xdd", "q", "qd", "qdd", "theta", "dtheta"], ["dW"])
        A = F.A(x, q)
        self.A_rate = ca.Function("A_rate", [x, xd, q, qd],
                                  [ca.jtimes(A, ca.vertcat(x, q), ca.vertcat(xd, qd))],
                                  ["x", "xd", "q", "qd"], ["A_dot"])

    @classmethod
    def of(cls, mechanism: Mechanism) -> "_Derivatives":
        if mechanism not in cls._of:
            cls._of[mechanism] = cls(mechanism)
        return cls._of[mechanism]


def _wrench_sensitivities(mechanism: Mechanism, derivatives: _Derivatives,
                          uncertainty: UncertaintySet, x, xd, xdd, q, qd, qdd) -> np.ndarray:
    """``∂W/∂e_j`` at poses (N rows): shape (k, N, m + n)."""
    rows = []
    for direction in uncertainty.directions:
        rows.append(np.atleast_2d(evaluate(derivatives.wrench_rate, x, xd, xdd, q, qd, qdd,
                                           uncertainty.model, direction)))
    return np.array(rows)


def robust_certificate(
    mechanism: Mechanism,
    trajectory: Trajectory,
    certificate: Certificate,
    uncertainty: UncertaintySet,
    controller_period: float = DEFAULT_CONTROLLER_PERIOD,
) -> RobustCertificate:
    """The worst case of ``certificate``'s plan over ``uncertainty`` (see the module).

    Parameters
    ----------
    mechanism : Mechanism
        The planner's model: its inertial parameters must be
        ``uncertainty.model``.
    trajectory : Trajectory
        The certified motion.
    certificate : Certificate
        Its certificate on ``mechanism``.
    uncertainty : UncertaintySet
    controller_period : float, optional
        ``δ`` of the margin, s.

    Returns
    -------
    RobustCertificate
    """
    uncertainty.check_model(mechanism)
    if not (np.isfinite(controller_period) and controller_period > 0):
        raise InputError(f"controller_period must be positive, got {controller_period}")
    derivatives = _Derivatives.of(mechanism)
    limit = certificate.torque_limit
    crossings = [_crossing(mechanism, derivatives, trajectory, report, uncertainty, limit,
                           controller_period) for report in certificate.crossings]
    margins = [c.margin for c in crossings if c.margin is not None]
    margin = min(margins) if margins else None

    times, torques, worst = worst_case_torques(mechanism, certificate, uncertainty)
    worst_peak = np.nanmax(worst, axis=0) if worst.size else np.zeros(mechanism.n)
    window = _window(certificate)
    return RobustCertificate(uncertainty, float(controller_period), crossings, margin,
                             worst_peak, None if limit is None else worst_peak / limit, window,
                             certificate.settings.limit_tolerance, times, torques, worst)


def _window(certificate: Certificate) -> float:
    """Half-width of the windows around the crossings left out of the torques, s."""
    return certificate.settings.window * certificate.duration


def worst_case_torques(mechanism: Mechanism, certificate: Certificate,
                       uncertainty: UncertaintySet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``|τ_i + Σ_j ∂τ_i/∂e_j m_j| + Σ_j |∂τ_i/∂e_j| h_j`` on the grid, outside the crossings'
    windows (there ``τ`` grows like ``k/|t − t_c|``: the margin's business).

    ``τ = W_b + Bᵀ A⁻ᵀ W_p`` is linear in the errors ``e`` like the wrenches.

    Returns
    -------
    t : ndarray
        The grid times kept, s. Shape (K,).
    torques, worst : ndarray
        ``|τ_i|`` on the planner's model, and its worst case. Shape (K, n).
    """
    motion = certificate.motion
    window = _window(certificate)
    keep = np.ones(motion.t.size, dtype=bool)
    for report in certificate.crossings:
        keep &= np.abs(motion.t - report.t) >= window
    x, xd, xdd, q, qd, qdd = (getattr(motion, k)[keep] for k in ("x", "xd", "xdd", "q", "qd", "qdd"))
    m = mechanism.m
    dW = _wrench_sensitivities(mechanism, _Derivatives.of(mechanism), uncertainty,
                               x, xd, xdd, q, qd, qdd)
    A = np.asarray(mechanism.A(x, q)).reshape(-1, m, m)
    B = np.asarray(mechanism.B(x, q)).reshape(-1, m, mechanism.n)
    with np.errstate(all="ignore"):
        lam = np.linalg.solve(np.transpose(A, (0, 2, 1)), np.transpose(dW[:, :, :m], (1, 2, 0)))
        dtau = dW[:, :, m:] + np.transpose(np.einsum("nji,njk->nik", B, lam), (2, 0, 1))
        torques = np.abs(motion.tau[keep])
        worst = uncertainty.worst(motion.tau[keep], dtau)
    return motion.t[keep], torques, worst


def torque_overshoots_over_box(mechanism: Mechanism, certificate: Certificate,
                               uncertainty: UncertaintySet) -> np.ndarray:
    """Grid times where a worst-case torque over the box exceeds its limit by more than
    the tolerance (empty without a torque limit). What a robust plan refines."""
    if certificate.torque_limit is None:
        return np.zeros(0)
    t, _, worst = worst_case_torques(mechanism, certificate, uncertainty)
    over = np.any(worst > certificate.torque_limit * (1.0 + certificate.settings.limit_tolerance),
                  axis=1)
    return t[over]


def _crossing(mechanism, derivatives, trajectory, report, uncertainty, limit, period
              ) -> CrossingRobustness:
    x, q, t_s = report.x, report.q, report.t_s
    xd, xdd = (np.asarray(trajectory(report.t, k), dtype=float).ravel() for k in (1, 2))
    qd = mechanism.joint_velocity(x, xd, q)
    qdd = mechanism.joint_acceleration(x, xd, xdd, q)
    m = mechanism.m
    W = np.concatenate([np.asarray(w, dtype=float).ravel() for w in
                        mechanism.functions.inertial_wrench(x, xd, xdd, q, qd, qdd, uncertainty.model)])
    residual = float(t_s @ W[:m])
    dW = _wrench_sensitivities(mechanism, derivatives, uncertainty, x, xd, xdd, q, qd, qdd)[:, 0]
    sensitivity = dW[:, :m] @ t_s
    worst_residual = float(uncertainty.worst(residual, sensitivity))
    vertex_residual = None
    if 2 ** len(uncertainty.parameters) <= MAX_VERTICES:  # evaluated: W_p at each corner's θ, no derivative
        thetas = uncertainty.theta(uncertainty.vertices())
        W_p = np.atleast_2d(evaluate(mechanism.functions.inertial_wrench, x, xd, xdd, q, qd,
                                     qdd, thetas))
        vertex_residual = float(np.max(np.abs(W_p @ t_s)))

    U, _, Vt = np.linalg.svd(np.asarray(mechanism.A(x, q)).reshape(m, m))
    u, v = U[:, -1], Vt[-1]
    A_dot = np.asarray(evaluate(derivatives.A_rate, x, xd, q, qd, kind="matrix")).reshape(m, m)
    B = np.asarray(mechanism.B(x, q)).reshape(m, mechanism.n)
    rate = abs(float(u @ A_dot @ v))
    growth = np.abs(B.T @ u) / rate if rate > 0 else np.full(mechanism.n, np.inf)
    scale = abs(float(v @ t_s))  # t_s ∥ v: |vᵀ W_p| = |t_sᵀ W_p| / |v·t_s|
    worst_k = growth * worst_residual / scale

    allowance = margin = None
    if limit is not None:
        if report.torque_before is None or report.torque_after is None:
            at_crossing = np.full(mechanism.n, np.inf)
        else:
            at_crossing = np.maximum(np.abs(report.torque_before), np.abs(report.torque_after))
        allowance = (limit - at_crossing) * period
        # Over ρ·box the worst residual is max(r_c + ρ(a + b), −r_c + ρ(b − a)), a = Σ s_j m_j,
        # b = Σ |s_j| h_j: the largest ρ keeps both pieces within c_i = allowance_i·|v·t_s|/G_i.
        a = float(sensitivity @ uncertainty.offsets)
        b = float(np.abs(sensitivity) @ uncertainty.half_widths)
        if a + b > 0 or b - a > 0:
            with np.errstate(divide="ignore", invalid="ignore"):
                c = np.where(growth > 0, allowance * scale / growth, np.inf)
                rho = np.minimum(np.where(a + b > 0, (c - residual) / (a + b), np.inf),
                                 np.where(b - a > 0, (c + residual) / (b - a), np.inf))
            finite = np.all(np.isfinite(allowance)) and np.all(abs(residual) <= c)
            margin = max(0.0, float(np.min(rho))) if finite else 0.0
    names = [p.name for p in uncertainty.parameters]
    return CrossingRobustness(float(report.t), residual, dict(zip(names, map(float, sensitivity))),
                              worst_residual, vertex_residual, growth, worst_k, allowance, margin)
