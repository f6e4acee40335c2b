"""Optimal control along a fixed path, through its Type-2 crossings (CasADi + IPOPT).

The platform follows a geometric path ``x(s)``; the time law ``s(t)`` is optimised.
States ``(s, ṡ, s̈)``, control the jerk ``s⃛``, piecewise constant: each interval is
integrated exactly (a cubic in time), which is what a collocation of the triple
integrator with cubic states gives, so the planned ``s(t)`` between nodes is known
exactly and is what the certificate evaluates.

The horizon is split into phases at the path's crossings ``s*_c`` (found by
:func:`~optsing.singularity.find_crossings`): the node between two phases lies on the
locus, ``s = s*_c``, and the phase durations are free (DESIGN.md §3). At that node:

- the condition ``t_sᵀ W_p = α s̈ + β ṡ² + γ = 0`` (point form, paper eq. 11);
- the jerk is continuous across it, so the torque's two one-sided limits agree;
- those limits are bounded by the torque limits (DESIGN.md §3, first trap). With the
  condition satisfied, ``Aᵀ λ = W_p`` fixes ``λ`` up to ``μ u`` (``u`` the left null
  vector of ``A``); differentiating it once in time along the motion fixes ``μ``:

  .. math::

      \\lambda = \\lambda_0 + \\mu u, \\quad \\lambda_0 = (A^T)^+ W_p, \\quad
      \\mu = \\frac{t_s^T \\dot W_p - t_s^T \\dot A^T \\lambda_0}{t_s^T \\dot A^T u},
      \\quad \\tau = W_b + B^T \\lambda,

  which is L'Hôpital's limit of ``τ = N / det A`` written without an adjugate.

Off the locus the torque is bounded at every node, either from ``τ = W_b + Bᵀ A⁻ᵀ W_p``
(``ConditionForm.POINT``) or with ``λ`` as decision variables, ``Aᵀλ = W_p`` and
``τ = W_b + Bᵀ λ`` (``ConditionForm.LAMBDA``, which does not divide by ``det A`` at the
nodes). Optionally it is bounded at ``interior_points`` points inside every interval
too, from the point formula in both forms (those points are never on the locus);
between nodes the certificate has the last word (DESIGN.md §3, second trap). Joint
velocity and acceleration limits hold at every node, the crossings included, and at
points inside the intervals; a torque-rate limit holds on the exact ``τ̇`` at both ends
of every interval (with that interval's jerk) except at a crossing.

Symbolic construction happens once per problem: one SX Function per node kind,
mapped over the nodes inside an MX NLP (DESIGN.md §4b).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Sequence

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from .errors import InputError, OptsingError
from .mechanism import Mechanism
from .singularity import PathModel, find_crossings
from .trajectory import (
    GeometricPath,
    PathTrajectory,
    PiecewisePolynomialLaw,
    PiecewisePolynomialTrajectory,
    Trajectory,
)

__all__ = [
    "ConditionForm",
    "Objective",
    "BoundaryState",
    "OcpStatus",
    "OcpResult",
    "PathOcp",
    "FreePathOcp",
    "solve_path_ocp",
    "OcpFailure",
]

logger = logging.getLogger(__name__)


class ConditionForm(str, Enum):
    """How the torque is formed at the nodes off the locus."""

    POINT = "point"  #: τ = W_b + Bᵀ A⁻ᵀ W_p; the explicit residual at the crossing
    LAMBDA = "lambda"  #: λ decision variables with Aᵀλ = W_p; the residual at the crossing


class OcpStatus(str, Enum):
    """Outcome of a solve."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    FAILED = "failed"


class OcpFailure(OptsingError):
    """The optimal-control problem could not be solved (infeasible or a solver failure)."""


@dataclass(frozen=True)
class Objective:
    """A weighted sum of the objectives (each weight ≥ 0).

    Attributes
    ----------
    time : float
        Weight of the duration, 1/s.
    effort : float
        Weight of ``∫ τᵀτ dt`` (trapezoidal over the nodes), 1/(N²·m²·s) for torques in N·m.
    jerk : float
        Weight of ``∫ s⃛² dt``.
    """

    time: float = 0.0
    effort: float = 0.0
    jerk: float = 0.0

    def __post_init__(self) -> None:
        weights = (self.time, self.effort, self.jerk)
        if any(w < 0 or not np.isfinite(w) for w in weights) or not any(w > 0 for w in weights):
            raise InputError("objective weights must be non-negative, at least one positive")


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
class OcpResult:
    """What a solve returns.

    Attributes
    ----------
    status : OcpStatus
    success : bool
    message : str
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
    law : PiecewisePolynomialLaw
        The optimal ``s(t)`` (cubic pieces), exact between nodes.
    trajectory : PathTrajectory
    nodes : dict of str to ndarray
        ``t, s, sd, sdd`` at the nodes (shape (nodes,)), ``jerk`` per interval, ``tau``
        (shape (nodes, n); the one-sided limit at crossing nodes).
    problem : PathOcp
    warm_start : dict
        Primal and dual values, for :meth:`PathOcp.solve`'s ``warm_start``.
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
    trajectory: PathTrajectory | None
    nodes: dict[str, np.ndarray]
    problem: "PathOcp" = field(repr=False)
    warm_start: dict[str, Any] = field(repr=False, default_factory=dict)


class _Layout:
    """Named blocks of the decision vector (no hand-computed strides)."""

    def __init__(self) -> None:
        self.blocks: dict[str, tuple[int, tuple[int, int]]] = {}
        self.size = 0

    def add(self, name: str, rows: int, cols: int = 1) -> None:
        self.blocks[name] = (self.size, (rows, cols))
        self.size += rows * cols

    def get(self, w, name: str):
        start, (rows, cols) = self.blocks[name]
        return ca.reshape(w[start : start + rows * cols], rows, cols)

    def put(self, vector: np.ndarray, name: str, value) -> None:
        start, (rows, cols) = self.blocks[name]
        vector[start : start + rows * cols] = np.asarray(value, float).reshape(rows, cols).ravel(order="F")

    def read(self, vector: np.ndarray, name: str) -> np.ndarray:
        start, (rows, cols) = self.blocks[name]
        return np.asarray(vector[start : start + rows * cols]).reshape(rows, cols, order="F")


class PathOcp:
    """Time-optimal / minimum-effort / smoothest time law along a path through Type-2 crossings.

    Parameters
    ----------
    mechanism : Mechanism
        Needs a closed-form inverse kinematics (``q(s)`` is differentiated symbolically).
    path : GeometricPath
        With a ``symbolic(s)`` method giving ``x(s)`` as a CasADi expression.
    torque_limit : float or sequence of float
        ``τ_max,i`` per drive, in the drives' units.
    objective : Objective, optional
        Default: minimum time.
    final_time : float, optional
        Fixed total duration, s; free if omitted.
    nodes : int, optional
        Total number of intervals over all phases.
    condition_form : ConditionForm, optional
    torque_rate_limit : float or sequence of float, optional
        ``|τ̇_i|`` bound, per drive unit per s (between consecutive nodes).
    joint_velocity_limit, joint_acceleration_limit : float or sequence of float, optional
        ``|q̇_i|`` and ``|q̈_i|`` bounds at the nodes.
    start, end : BoundaryState, optional
        Rest by default (``ṡ = s̈ = 0``).
    type1_margin : float, optional
        Minimum :meth:`Mechanism.type1_measure` along the path; checked before solving.
    interior_points : int, optional
        Points inside each interval where the torque limit is imposed too.
    jerk_regularization : float, optional
        Weight of ``∫ s⃛² dt`` added to every objective to keep the jerk finite where
        the optimum is bang-bang (minimum time).
    ipopt_options : dict, optional
        Extra IPOPT options (``{"max_iter": 500}``).

    Examples
    --------
    >>> from optsing import LinePath, rest_to_rest_quintic
    >>> from optsing_problems.five_bar import five_bar
    >>> ocp = PathOcp(five_bar(), LinePath((0.1, 0.345), (-0.1, 0.145)), torque_limit=0.3435,
    ...               nodes=40)
    >>> result = ocp.solve(rest_to_rest_quintic(2.0))
    >>> result.success, round(result.duration, 2) < 2.0
    (True, True)
    """

    def __init__(
        self,
        mechanism: Mechanism,
        path: GeometricPath,
        torque_limit: float | Sequence[float],
        objective: Objective | None = None,
        final_time: float | None = None,
        nodes: int = 100,
        condition_form: ConditionForm | str = ConditionForm.POINT,
        torque_rate_limit: float | Sequence[float] | None = None,
        joint_velocity_limit: float | Sequence[float] | None = None,
        joint_acceleration_limit: float | Sequence[float] | None = None,
        start: BoundaryState = REST,
        end: BoundaryState = REST,
        type1_margin: float = 0.0,
        interior_points: int = 0,
        jerk_regularization: float = 1e-7,
        ipopt_options: dict[str, Any] | None = None,
    ) -> None:
        if mechanism.functions.closed_form_ik is None:
            raise InputError(
                f"optimal control along a path needs a closed-form inverse kinematics; "
                f"{mechanism.name!r} declares none"
            )
        if not hasattr(path, "symbolic"):
            raise InputError("the path needs a symbolic(s) method (a CasADi expression of s)")
        self.mechanism = mechanism
        self.path = path
        self.objective = objective or Objective(time=1.0)
        self.final_time = None if final_time is None else float(final_time)
        if self.final_time is not None and self.final_time <= 0:
            raise InputError("final_time must be positive")
        if self.final_time is None and self.objective.time == 0.0:
            raise InputError("with a free final time the objective needs a positive time weight")
        self.nodes = int(nodes)
        self.condition_form = ConditionForm(condition_form)
        n = mechanism.n
        self.torque_limit = mechanism.per_drive(torque_limit, "torque_limit")
        self.torque_rate_limit = mechanism.per_drive(torque_rate_limit, "torque_rate_limit")
        self.joint_velocity_limit = mechanism.per_drive(joint_velocity_limit, "joint_velocity_limit")
        self.joint_acceleration_limit = mechanism.per_drive(
            joint_acceleration_limit, "joint_acceleration_limit"
        )
        self.start, self.end = start, end
        self.interior_points = int(interior_points)
        #: Points inside each interval where joint velocity/acceleration limits apply.
        self.kinematic_points = max(3, self.interior_points)
        self.jerk_regularization = float(jerk_regularization)
        self.ipopt_options = dict(ipopt_options or {})
        if n != mechanism.m:
            raise InputError("the mechanism must be non-redundant")

        grid = np.linspace(0.0, 1.0, 401)
        xs = np.atleast_2d(path(grid))
        qs = mechanism.joint_path(xs)
        measure = mechanism.type1_measure(xs, qs)
        if measure.min() < type1_margin:
            k = int(np.argmin(measure))
            raise InputError(
                f"the path comes within Type-1 measure {measure[k]:.3g} of a Type-1 singularity "
                f"at s = {grid[k]:.4g}, below the margin {type1_margin:g}"
            )
        crossings = find_crossings(mechanism, path, grid, joints=qs)
        for c in crossings:
            if c.kind != "transversal" or c.corank != 1:
                raise InputError(
                    f"the path meets the Type-2 locus at s = {c.u:.6g} as a {c.kind} with corank "
                    f"{c.corank}: one condition is not enough there"
                )
        self.crossings = [c.u for c in crossings]
        self.phases = len(self.crossings) + 1
        if self.nodes < 4 * self.phases:
            raise InputError(f"nodes must be at least {4 * self.phases} for {self.phases} phase(s)")
        self._model = self._symbolic_model()
        self._built: dict[tuple[int, ...], dict[str, Any]] = {}

    # ------------------------------------------------------------------ symbolic model

    def _symbolic_model(self) -> dict[str, ca.Function]:
        mech = self.mechanism
        path_model = PathModel(mech, self.path)
        s, sd, sdd = path_model.s, path_model.sd, path_model.sdd
        jerk = ca.SX.sym("jerk")
        lam = ca.SX.sym("lam", mech.m)
        qd, qdd = path_model.qd, path_model.qdd
        W_p, W_b, A, B = path_model.W_p, path_model.W_b, path_model.A, path_model.B
        tau_point = W_b + ca.mtimes(B.T, ca.solve(A.T, W_p))
        # One interval: exact integration over h, and the torque at interior points.
        h = ca.SX.sym("h")
        def advance(fraction):
            t = fraction * h
            return (s + t * sd + t**2 / 2 * sdd + t**3 / 6 * jerk,
                    sd + t * sdd + t**2 / 2 * jerk, sdd + t * jerk)
        node_point = ca.Function("tau_point", [s, sd, sdd], [tau_point])
        node_kinematics = ca.Function("kinematics", [s, sd, sdd], [ca.vertcat(qd, qdd)])
        tau_rate = ca.jtimes(tau_point, ca.vertcat(s, sd, sdd), ca.vertcat(sd, sdd, jerk))
        interior = [node_point(*advance(r / (self.interior_points + 1)))
                    for r in range(1, self.interior_points + 1)]
        kinematic = [node_kinematics(*advance(r / (self.kinematic_points + 1)))
                     for r in range(1, self.kinematic_points + 1)]
        model = {
            "interval": ca.Function(
                "interval", [s, sd, sdd, jerk, h],
                [ca.vertcat(*advance(1.0)), ca.cse(ca.vertcat(*interior)) if interior else ca.SX(0, 1)],
                ["s", "sd", "sdd", "jerk", "h"], ["next", "interior"],
            ),
            # τ̇ at both ends of an interval, with the interval's jerk.
            "interval_rate": ca.Function(
                "interval_rate", [s, sd, sdd, jerk, h],
                [ca.cse(ca.horzcat(
                    ca.Function("rate", [s, sd, sdd, jerk], [tau_rate])(s, sd, sdd, jerk),
                    ca.Function("rate", [s, sd, sdd, jerk], [tau_rate])(*advance(1.0), jerk),
                ))],
                ["s", "sd", "sdd", "jerk", "h"], ["rate"],
            ),
            "node_kinematics": node_kinematics,
            # Joint velocity and acceleration inside the intervals (cheap: no dynamics).
            "interval_kinematics": ca.Function(
                "interval_kinematics", [s, sd, sdd, jerk, h], [ca.cse(ca.vertcat(*kinematic))],
                ["s", "sd", "sdd", "jerk", "h"], ["kinematics"],
            ),
            "point": ca.Function(
                "node_point", [s, sd, sdd], [ca.cse(tau_point)], ["s", "sd", "sdd"], ["tau"],
            ),
            "lambda": ca.Function(
                "node_lambda", [s, sd, sdd, lam],
                [ca.cse(ca.mtimes(A.T, lam) - W_p), ca.cse(W_b + ca.mtimes(B.T, lam))],
                ["s", "sd", "sdd", "lam"], ["residual", "tau"],
            ),
        }
        # At each crossing s*: the condition and L'Hôpital's one-sided torque (module doc).
        for index, s_star in enumerate(self.crossings):
            x_star = np.asarray(self.path(s_star), dtype=float)
            q_star = mech.inverse_kinematics(x_star)
            U, S, Vt = np.linalg.svd(np.asarray(mech.A(x_star, q_star)))
            u, t_s = U[:, -1], Vt[-1]
            pinv_AT = U[:, :-1] @ np.diag(1.0 / S[:-1]) @ Vt[:-1, :]
            W_p_dot = ca.jtimes(W_p, ca.vertcat(s, sd, sdd), ca.vertcat(sd, sdd, jerk))
            A_dot = ca.jacobian(ca.vec(A), s) * sd
            A_dot = ca.reshape(A_dot, mech.m, mech.m)
            lam0 = ca.mtimes(ca.DM(pinv_AT), W_p)
            ts, uu = ca.DM(t_s), ca.DM(u)
            mu = (ca.dot(ts, W_p_dot) - ca.dot(ts, ca.mtimes(A_dot.T, lam0))) / ca.dot(
                ts, ca.mtimes(A_dot.T, uu)
            )
            tau_limit = W_b + ca.mtimes(B.T, lam0 + mu * uu)
            crossing = ca.Function(
                f"crossing{index}", [s, sd, sdd, jerk],
                [ca.dot(ts, W_p), ca.cse(tau_limit)], ["s", "sd", "sdd", "jerk"],
                ["residual", "tau"],
            )
            model[f"crossing{index}"] = crossing
        return model

    # ------------------------------------------------------------------ transcription

    def _build(self, split: tuple[int, ...]) -> dict[str, Any]:
        if split in self._built:
            return self._built[split]
        start_time = time.perf_counter()
        mech, model = self.mechanism, self._model
        n, P = mech.n, self.phases
        layout = _Layout()
        for p, N in enumerate(split):
            layout.add(f"s{p}", 1, N + 1)
            layout.add(f"sd{p}", 1, N + 1)
            layout.add(f"sdd{p}", 1, N + 1)
            layout.add(f"jerk{p}", 1, N)
            # One step per interval, chained equal: a banded Hessian (one shared T would
            # couple every interval and make IPOPT's second derivatives dense).
            layout.add(f"h{p}", 1, N)
            if self.condition_form is ConditionForm.LAMBDA:
                layout.add(f"lam{p}", mech.m, N + 1)
        w = ca.MX.sym("w", layout.size)
        lbw, ubw = np.full(layout.size, -np.inf), np.full(layout.size, np.inf)
        g, lbg, ubg, names = [], [], [], []

        def constrain(expr, lo, hi, name):
            expr = ca.vec(expr)
            g.append(expr)
            k = expr.numel()
            lbg.append(np.broadcast_to(lo, (k,)).astype(float))
            ubg.append(np.broadcast_to(hi, (k,)).astype(float))
            names.append((name, k))

        bounds = [0.0, *self.crossings, 1.0]
        torque_nodes: list[Any] = []  # τ at the nodes of the motion (n × nodes)
        objective = 0
        tau_max = self.torque_limit
        for p, N in enumerate(split):
            S, Sd, Sdd = (layout.get(w, f"{name}{p}") for name in ("s", "sd", "sdd"))
            J, H = layout.get(w, f"jerk{p}"), layout.get(w, f"h{p}")
            h, T = H[:, 0], N * H[:, 0]
            constrain(H[:, 1:] - H[:, :-1], 0, 0, f"equal_steps{p}")
            # Bounds: s within the phase, ṡ ≥ 0, durations positive.
            self._bound(layout, lbw, ubw, f"s{p}", bounds[p], bounds[p + 1])
            self._bound(layout, lbw, ubw, f"sd{p}", 0.0, np.inf)
            self._bound(layout, lbw, ubw, f"h{p}", 1e-3 / N, np.inf)
            # Each interval: exact integration of the triple integrator, and the torque
            # inside it from the exact cubic (DESIGN.md §3, second trap).
            nxt, inner = model["interval"].map(N)(S[:, :-1], Sd[:, :-1], Sdd[:, :-1], J, H)
            constrain(ca.vertcat(S[:, 1:], Sd[:, 1:], Sdd[:, 1:]) - nxt, 0, 0, f"dynamics{p}")
            if self.interior_points:
                constrain(inner / ca.repmat(tau_max, self.interior_points, 1), -1, 1,
                          f"torque_interior{p}")
            if self.joint_velocity_limit is not None or self.joint_acceleration_limit is not None:
                kin = model["interval_kinematics"].map(N)(S[:, :-1], Sd[:, :-1], Sdd[:, :-1], J, H)
                for r in range(self.kinematic_points):
                    block = kin[2 * n * r : 2 * n * (r + 1), :]
                    if self.joint_velocity_limit is not None:
                        constrain(block[:n, :] / self.joint_velocity_limit[:, None], -1, 1,
                                  f"joint_velocity_interior{p}")
                    if self.joint_acceleration_limit is not None:
                        constrain(block[n:, :] / self.joint_acceleration_limit[:, None], -1, 1,
                                  f"joint_acceleration_interior{p}")
            # Nodes off the locus: all but a phase end or start that is a crossing.
            first = 1 if p > 0 else 0
            last = N if p < P - 1 else N + 1
            idx = slice(first, last)
            K = last - first
            if self.condition_form is ConditionForm.POINT:
                tau = model["point"].map(K)(S[:, idx], Sd[:, idx], Sdd[:, idx])
            else:
                lam = layout.get(w, f"lam{p}")[:, idx]
                residual, tau = model["lambda"].map(K)(S[:, idx], Sd[:, idx], Sdd[:, idx], lam)
                constrain(residual, 0, 0, f"lambda{p}")
            constrain(tau / tau_max[:, None], -1, 1, f"torque{p}")
            if self.joint_velocity_limit is not None or self.joint_acceleration_limit is not None:
                # Every node, the crossings included (joint rates need only B).
                kin = model["node_kinematics"].map(N + 1)(S, Sd, Sdd)
                if self.joint_velocity_limit is not None:
                    constrain(kin[:n, :] / self.joint_velocity_limit[:, None], -1, 1,
                              f"joint_velocity{p}")
                if self.joint_acceleration_limit is not None:
                    constrain(kin[n:, :] / self.joint_acceleration_limit[:, None], -1, 1,
                              f"joint_acceleration{p}")
            # The crossing node that ends this phase.
            if p < P - 1:
                J_next = layout.get(w, f"jerk{p + 1}")
                residual, tau_c = model[f"crossing{p}"](S[:, N], Sd[:, N], Sdd[:, N], J[:, N - 1])
                # The phase ends on the locus: an equality (IPOPT relaxes bounds slightly).
                constrain(S[:, N], self.crossings[p], self.crossings[p], f"on_locus{p}")
                constrain(residual, 0, 0, f"condition{p}")
                constrain(tau_c / tau_max, -1, 1, f"crossing_torque{p}")
                constrain(J[:, N - 1] - J_next[:, 0], 0, 0, f"jerk_continuity{p}")
                # Continuity of the state into the next phase (its first node is s*).
                for name in ("s", "sd", "sdd"):
                    nxt = layout.get(w, f"{name}{p + 1}")
                    constrain(nxt[:, 0] - layout.get(w, f"{name}{p}")[:, N], 0, 0, f"continuity_{name}{p}")
                tau_full = ca.horzcat(tau, tau_c) if first == 0 else ca.horzcat(tau_prev_crossing, tau, tau_c)
            else:
                tau_full = tau if first == 0 else ca.horzcat(tau_prev_crossing, tau)
            if p < P - 1:
                tau_prev_crossing = tau_c
            if self.torque_rate_limit is not None:
                rate = model["interval_rate"].map(N)(S[:, :-1], Sd[:, :-1], Sdd[:, :-1], J, H)
                starts, ends = rate[:, 0::2], rate[:, 1::2]  # (n, N) each
                if p > 0:  # the first interval starts on the locus
                    starts = starts[:, 1:]
                if p < P - 1:  # the last interval ends on it
                    ends = ends[:, :-1]
                limit = self.torque_rate_limit[:, None]
                constrain(starts / limit, -1, 1, f"torque_rate_start{p}")
                constrain(ends / limit, -1, 1, f"torque_rate_end{p}")
            # One column per node of the motion: a phase after the first starts on the
            # crossing that ended the one before.
            torque_nodes.append(tau_full if p == 0 else tau_full[:, 1:])
            effort = ca.sum2(ca.sum1(tau_full**2) * ca.DM(_trapezoid_weights(N))) * h
            objective += self.objective.effort * effort
            objective += (self.objective.jerk + self.jerk_regularization) * ca.sum2(H * J**2)
            objective += self.objective.time * T
        # Ends of the motion.
        S0, Sd0, Sdd0 = (layout.get(w, f"{k}0") for k in ("s", "sd", "sdd"))
        Sf, Sdf, Sddf = (layout.get(w, f"{k}{P - 1}") for k in ("s", "sd", "sdd"))
        constrain(S0[:, 0], 0, 0, "start_s")
        constrain(Sf[:, -1], 1, 1, "end_s")
        for value, expr, name in (
            (self.start.sd, Sd0[:, 0], "start_sd"), (self.start.sdd, Sdd0[:, 0], "start_sdd"),
            (self.end.sd, Sdf[:, -1], "end_sd"), (self.end.sdd, Sddf[:, -1], "end_sdd"),
        ):
            if value is not None:
                constrain(expr, value, value, name)
        if self.final_time is not None:
            total = sum(N * layout.get(w, f"h{p}")[:, 0] for p, N in enumerate(split))
            constrain(total, self.final_time, self.final_time, "final_time")
        nlp = {"x": w, "f": objective, "g": ca.vertcat(*g)}
        options = _ipopt_options(self.ipopt_options)
        solver = ca.nlpsol("path_ocp", "ipopt", nlp, options)
        warm_options = dict(options)
        warm_options.update({
            "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-8,
            "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_mult_bound_push": 1e-9,
            "ipopt.warm_start_slack_bound_push": 1e-9, "ipopt.mu_strategy": "monotone",
        })
        torque_fn = ca.Function("node_torques", [w], [ca.horzcat(*torque_nodes)])
        built = {
            "layout": layout, "solver": solver, "lbw": lbw, "ubw": ubw,
            "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg), "names": names,
            "torques": torque_fn, "build_time": time.perf_counter() - start_time,
            "warm_solver": lambda: ca.nlpsol("path_ocp_warm", "ipopt", nlp, warm_options),
        }
        self._built[split] = built
        return built

    @staticmethod
    def _bound(layout, lbw, ubw, name, lo, hi):
        start, (rows, cols) = layout.blocks[name]
        lbw[start : start + rows * cols] = lo
        ubw[start : start + rows * cols] = hi

    # ------------------------------------------------------------------ solve

    def split_for(self, guess_phase_durations: Sequence[float]) -> tuple[int, ...]:
        """Intervals per phase, in proportion to a guess's phase durations (at least 4 each)."""
        d = np.asarray(guess_phase_durations, dtype=float)
        raw = np.maximum(4, np.round(self.nodes * d / d.sum())).astype(int)
        raw[np.argmax(raw)] += self.nodes - raw.sum()
        return tuple(int(v) for v in raw)

    def solve(
        self,
        initial_guess: Trajectory | None = None,
        warm_start: OcpResult | None = None,
    ) -> OcpResult:
        """Solve the problem.

        Parameters
        ----------
        initial_guess : Trajectory, optional
            A time law ``s(t)`` (one degree of freedom, from 0 to 1), e.g. the paper's
            method or a rest-to-rest quintic; sampled at the nodes.
        warm_start : OcpResult, optional
            A previous result: its primal and dual values start the solver (same node
            split), or its law is the initial guess (another split).

        Returns
        -------
        OcpResult
            Check ``success``; a failed solve carries IPOPT's status and no trajectory.
        """
        if warm_start is not None and warm_start.law is not None and initial_guess is None:
            initial_guess = warm_start.law
        if initial_guess is None:
            raise InputError("give an initial guess (a time law s(t)) or a warm start")
        if initial_guess.dof != 1:
            raise InputError("the initial guess must be a time law s(t), one degree of freedom")
        crossing_times = self._crossing_times(initial_guess)
        breaks = [0.0, *crossing_times, initial_guess.duration]
        split = (warm_start.warm_start["split"] if warm_start is not None and warm_start.warm_start
                 else self.split_for(np.diff(breaks)))
        built = self._build(split)
        layout = built["layout"]
        w0 = self._guess_vector(layout, split, initial_guess, breaks)
        args = {"x0": w0, "lbx": built["lbw"], "ubx": built["ubw"], "lbg": built["lbg"], "ubg": built["ubg"]}
        solver = built["solver"]
        if warm_start is not None and warm_start.warm_start.get("split") == split:
            args.update(x0=warm_start.warm_start["x"], lam_x0=warm_start.warm_start["lam_x"],
                        lam_g0=warm_start.warm_start["lam_g"])
            if callable(built["warm_solver"]):
                built["warm_solver"] = built["warm_solver"]()
            solver = built["warm_solver"]
        t0 = time.perf_counter()
        solution = solver(**args)
        solve_time = time.perf_counter() - t0
        stats = solver.stats()
        return self._result(built, split, solution, stats, solve_time)

    def _crossing_times(self, law: Trajectory) -> list[float]:
        t = np.linspace(0.0, law.duration, 2001)
        s = law(t)[:, 0]
        if abs(s[0]) > 1e-6 or abs(s[-1] - 1.0) > 1e-3:
            raise InputError("the initial guess must go from s = 0 to s = 1")
        times = []
        for s_star in self.crossings:  # the first time the guess reaches each crossing
            k = int(np.argmax(s >= s_star))
            if k == 0:
                raise InputError(f"the initial guess never reaches the crossing s = {s_star:.6g}")
            times.append(brentq(lambda v: law(v)[0] - s_star, t[k - 1], t[k]))
        return times

    def _guess_vector(self, layout, split, law, breaks) -> np.ndarray:
        w0 = np.zeros(layout.size)
        mech = self.mechanism
        for p, N in enumerate(split):
            t = np.linspace(breaks[p], breaks[p + 1], N + 1)
            s = np.clip(law(t, 0)[:, 0], [0.0, *self.crossings][p], [*self.crossings, 1.0][p])
            sd, sdd = law(t, 1)[:, 0], law(t, 2)[:, 0]
            layout.put(w0, f"s{p}", s)
            layout.put(w0, f"sd{p}", np.maximum(sd, 0.0))
            layout.put(w0, f"sdd{p}", sdd)
            layout.put(w0, f"jerk{p}", np.diff(sdd) / np.diff(t))
            layout.put(w0, f"h{p}", np.full(N, (breaks[p + 1] - breaks[p]) / N))
            if self.condition_form is ConditionForm.LAMBDA:
                xs = np.atleast_2d(self.path(s))
                dx = np.atleast_2d(self.path(s, 1))
                ddx = np.atleast_2d(self.path(s, 2))
                xd, xdd = dx * sd[:, None], ddx * sd[:, None] ** 2 + dx * sdd[:, None]
                qs = mech.joint_path(xs)
                qd = mech.joint_velocity(xs, xd, qs)
                qdd = mech.joint_acceleration(xs, xd, xdd, qs)
                W_p = mech.platform_wrench(xs, xd, xdd, qs, qd, qdd)
                A = mech.A(xs, qs)  # least squares: exact off the locus, defined on it
                lam = np.array([np.linalg.lstsq(A[k].T, W_p[k], rcond=None)[0] for k in range(s.size)])
                layout.put(w0, f"lam{p}", lam.T)
        return w0

    def _result(self, built, split, solution, stats, solve_time) -> OcpResult:
        layout, w = built["layout"], np.asarray(solution["x"]).ravel()
        status_text = stats.get("return_status", "unknown")
        # Only a converged solve counts ("Solved_To_Acceptable_Level" may leave the
        # constraints violated by 1e-2); only IPOPT's proof counts as infeasibility.
        if status_text == "Solve_Succeeded":
            status = OcpStatus.SOLVED
        elif status_text == "Infeasible_Problem_Detected":
            status = OcpStatus.INFEASIBLE
        else:
            status = OcpStatus.FAILED
        T = np.array([N * layout.read(w, f"h{p}")[0, 0] for p, N in enumerate(split)])
        times, s, sd, sdd, jerk, coefficients, breaks = [], [], [], [], [], [], [0.0]
        offset = 0.0
        for p, N in enumerate(split):
            S, Sd, Sdd = (layout.read(w, f"{k}{p}")[0] for k in ("s", "sd", "sdd"))
            J = layout.read(w, f"jerk{p}")[0]
            h = T[p] / N
            t = offset + h * np.arange(N + 1)
            keep = slice(0, N + 1) if p == 0 else slice(1, N + 1)
            times.append(t[keep]), s.append(S[keep]), sd.append(Sd[keep]), sdd.append(Sdd[keep])
            jerk.append(J)
            coefficients.extend(np.column_stack([S[:-1], Sd[:-1], Sdd[:-1] / 2, J / 6]))
            breaks.extend(t[1:])
            offset += T[p]
        nodes = {
            "t": np.concatenate(times), "s": np.concatenate(s), "sd": np.concatenate(sd),
            "sdd": np.concatenate(sdd), "jerk": np.concatenate(jerk),
            "tau": np.asarray(built["torques"](w)).T,
        }
        law = trajectory = None
        message = f"IPOPT: {status_text}"
        if status is OcpStatus.SOLVED:
            law = PiecewisePolynomialLaw(tuple(breaks), tuple(map(tuple, coefficients)), "optimal")
            trajectory = PathTrajectory(self.path, law, "optimal")
        elif status is OcpStatus.INFEASIBLE:
            message = f"the problem is infeasible (IPOPT: {status_text})"
        else:
            message = f"the solver failed (IPOPT: {status_text})"
        return OcpResult(
            status=status,
            success=status is OcpStatus.SOLVED,
            message=message,
            ipopt_status=status_text,
            iterations=int(stats.get("iter_count", -1)),
            build_time=built["build_time"],
            solve_time=solve_time,
            objective=float(solution["f"]),
            duration=float(T.sum()),
            phase_durations=T,
            law=law,
            trajectory=trajectory,
            nodes=nodes,
            problem=self,
            warm_start={
                "split": split, "x": w, "lam_x": np.asarray(solution["lam_x"]).ravel(),
                "lam_g": np.asarray(solution["lam_g"]).ravel(),
            },
        )


def _ipopt_options(extra: dict[str, Any]) -> dict[str, Any]:
    """IPOPT's options for both transcriptions, with the user's on top (``max_iter`` …)."""
    options = {
        "print_time": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.mu_strategy": "adaptive",
        "ipopt.tol": 1e-9,
        "ipopt.max_iter": 3000,
    }
    options.update({f"ipopt.{k}": v for k, v in extra.items()})
    return options


def _trapezoid_weights(N: int) -> np.ndarray:
    weights = np.ones(N + 1)
    weights[[0, -1]] = 0.5
    return weights.reshape(1, -1)


def solve_path_ocp(
    mechanism: Mechanism,
    path: GeometricPath,
    initial_guess: Trajectory,
    torque_limit: float | Sequence[float],
    **options: Any,
) -> OcpResult:
    """Build a :class:`PathOcp` and solve it: one call.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    initial_guess : Trajectory
        A time law ``s(t)``.
    torque_limit : float or sequence of float
    **options : Any
        The other keyword arguments of :class:`PathOcp` (unknown ones are errors).

    Returns
    -------
    OcpResult
    """
    return PathOcp(mechanism, path, torque_limit, **options).solve(initial_guess)


class FreePathOcp:
    """The best motion between two poses, the path and its crossing chosen by the optimiser.

    States ``(x, ẋ, ẍ)``, control the jerk ``x⃛`` (piecewise constant, integrated
    exactly). Phases split at the crossings; the sign of ``det A`` is constrained per
    phase (alternating), so that no crossing hides between nodes. At each phase
    boundary the pose is on the locus, chosen by the optimiser, with decision vectors
    ``t_s`` (``A t_s = 0``, ``‖t_s‖ = 1``) and ``λ_c``: ``Aᵀλ_c = W_p`` (which holds only
    if ``t_sᵀW_p = 0``, the condition) and ``t_sᵀ(Ȧᵀλ_c − Ẇ_p) = 0`` (its time
    derivative, which fixes ``λ_c`` along the left null vector), so that
    ``τ_c = W_b + Bᵀλ_c`` is the torque's limit there, bounded like every node's. The
    jerk is continuous across it. Every node stays on its inverse-kinematics branch
    and away from Type-1 (``det B`` keeps its sign, which also keeps it in reach).

    Parameters
    ----------
    mechanism : Mechanism
        With a closed-form inverse kinematics.
    start, goal : sequence of float
        Poses, shape (m,).
    torque_limit : float or sequence of float
    crossings : int, optional
        Number of crossings; by default the fewest that the signs of ``det A`` at
        start and goal allow (0 or 1).
    objective : Objective, optional
    final_time : float, optional
    nodes : int, optional
        Total intervals over all phases.
    joint_velocity_limit, joint_acceleration_limit : float or sequence, optional
    start_state, end_state : tuple of (ẋ, ẍ) arrays, optional
        Rest by default.
    fixed_line : bool, optional
        Keep every node on the straight line from start to goal (to compare with the
        path-constrained problem).
    jerk_regularization : float, optional
    ipopt_options : dict, optional
    """

    def __init__(self, mechanism: Mechanism, start, goal, torque_limit,
                 crossings: int | None = None, objective: Objective | None = None,
                 final_time: float | None = None, nodes: int = 100,
                 joint_velocity_limit=None, joint_acceleration_limit=None,
                 start_state=None, end_state=None, fixed_line: bool = False,
                 jerk_regularization: float = 1e-7, ipopt_options: dict | None = None) -> None:
        if mechanism.functions.closed_form_ik is None:
            raise InputError(f"free-path optimal control needs a closed-form inverse kinematics; "
                             f"{mechanism.name!r} declares none")
        m = mechanism.m
        self.mechanism = mechanism
        self.start = np.asarray(start, dtype=float).ravel()
        self.goal = np.asarray(goal, dtype=float).ravel()
        if self.start.size != m or self.goal.size != m:
            raise InputError(f"start and goal need {m} coordinates")
        q0, qf = mechanism.inverse_kinematics(self.start), mechanism.inverse_kinematics(self.goal)
        self.sign_start = float(np.sign(mechanism.det_A(self.start, q0)))
        sign_goal = float(np.sign(mechanism.det_A(self.goal, qf)))
        self.sign_B = float(np.sign(mechanism.det_B(self.start, q0)))
        if self.sign_start == 0 or sign_goal == 0:
            raise InputError("start and goal must not lie on the Type-2 locus")
        fewest = 0 if self.sign_start == sign_goal else 1
        self.crossings = fewest if crossings is None else int(crossings)
        if self.crossings < 0 or (self.crossings - fewest) % 2:
            raise InputError(f"with these signs of det A the number of crossings must be "
                             f"{fewest} plus an even number, got {self.crossings}")
        self.phases = self.crossings + 1
        self.objective = objective or Objective(time=1.0)
        self.final_time = None if final_time is None else float(final_time)
        if self.final_time is None and self.objective.time == 0.0:
            raise InputError("with a free final time the objective needs a positive time weight")
        self.nodes = int(nodes)
        if self.nodes < 4 * self.phases:
            raise InputError(f"nodes must be at least {4 * self.phases}")
        self.torque_limit = mechanism.per_drive(torque_limit, "torque_limit")
        self.joint_velocity_limit = mechanism.per_drive(joint_velocity_limit, "joint_velocity_limit")
        self.joint_acceleration_limit = mechanism.per_drive(joint_acceleration_limit,
                                                            "joint_acceleration_limit")
        zero = np.zeros(m)
        self.start_state = tuple(np.asarray(v, float) for v in (start_state or (zero, zero)))
        self.end_state = tuple(np.asarray(v, float) for v in (end_state or (zero, zero)))
        self.fixed_line = bool(fixed_line)
        self.jerk_regularization = float(jerk_regularization)
        self.ipopt_options = dict(ipopt_options or {})
        self.det_B_scale = abs(float(mechanism.det_B(self.start, q0)))
        self._model = self._symbolic_model()
        self._built: dict[tuple[int, ...], dict[str, Any]] = {}

    def _symbolic_model(self) -> dict[str, ca.Function]:
        mech, F = self.mechanism, self.mechanism.functions
        m, n = mech.m, mech.n
        x, xd, xdd, jerk = (ca.SX.sym(k, m) for k in ("x", "xd", "xdd", "jerk"))
        h = ca.SX.sym("h")
        ts, lam = ca.SX.sym("ts", m), ca.SX.sym("lam", m)
        q = F.closed_form_ik(x)
        dq = ca.jacobian(q, x)
        qd = ca.mtimes(dq, xd)
        qdd = ca.jtimes(qd, x, xd) + ca.mtimes(dq, xdd)
        W_p = F.platform_wrench(x, xd, xdd, q, qd, qdd)
        W_b = F.joint_wrench(x, xd, xdd, q, qd, qdd)
        A, B = F.A(x, q), F.B(x, q)
        tau = W_b + ca.mtimes(B.T, ca.solve(A.T, W_p))
        state, direction = ca.vertcat(x, xd, xdd), ca.vertcat(xd, xdd, jerk)
        W_p_dot = ca.jtimes(W_p, state, direction)
        A_dot = ca.reshape(ca.jtimes(ca.vec(A), x, xd), m, m)
        closure = F.closure(x, q)
        common = ca.vertcat(ca.det(A), ca.det(B), closure, qd, qdd)
        advance = ca.vertcat(x + h * xd + h**2 / 2 * xdd + h**3 / 6 * jerk,
                             xd + h * xdd + h**2 / 2 * jerk, xdd + h * jerk)
        return {
            "node": ca.Function("free_node", [x, xd, xdd], [ca.cse(ca.vertcat(tau, common))]),
            "interval": ca.Function("free_interval", [x, xd, xdd, jerk, h], [advance]),
            "crossing": ca.Function(
                "free_crossing", [x, xd, xdd, jerk, ts, lam],
                [ca.cse(ca.vertcat(
                    ca.mtimes(A, ts), ca.dot(ts, ts) - 1.0,
                    ca.mtimes(A.T, lam) - W_p,
                    ca.dot(ts, ca.mtimes(A_dot.T, lam) - W_p_dot),
                    W_b + ca.mtimes(B.T, lam), ca.det(B), closure, qd, qdd,
                ))],
            ),
        }

    def _build(self, split: tuple[int, ...]) -> dict[str, Any]:
        if split in self._built:
            return self._built[split]
        t0 = time.perf_counter()
        mech, model = self.mechanism, self._model
        m, n, P = mech.m, mech.n, self.phases
        layout = _Layout()
        for p, N in enumerate(split):
            for name in ("x", "xd", "xdd"):
                layout.add(f"{name}{p}", m, N + 1)
            layout.add(f"jerk{p}", m, N)
            layout.add(f"h{p}", 1, N)
            if p < P - 1:
                layout.add(f"ts{p}", m, 1)
                layout.add(f"lam{p}", m, 1)
        w = ca.MX.sym("w", layout.size)
        lbw, ubw = np.full(layout.size, -np.inf), np.full(layout.size, np.inf)
        g, lbg, ubg = [], [], []

        def constrain(expr, lo, hi):
            expr = ca.vec(expr)
            g.append(expr)
            lbg.append(np.broadcast_to(lo, (expr.numel(),)).astype(float))
            ubg.append(np.broadcast_to(hi, (expr.numel(),)).astype(float))

        tau_max = self.torque_limit
        if self.fixed_line:
            direction = (self.goal - self.start) / np.linalg.norm(self.goal - self.start)
            normal = np.linalg.svd(direction[None, :])[2][1:]  # (m-1, m), orthonormal
        objective = 0
        for p, N in enumerate(split):
            X, Xd, Xdd = (layout.get(w, f"{k}{p}") for k in ("x", "xd", "xdd"))
            J, H = layout.get(w, f"jerk{p}"), layout.get(w, f"h{p}")
            start, _ = layout.blocks[f"h{p}"]
            lbw[start : start + N] = 1e-3 / N
            constrain(H[:, 1:] - H[:, :-1], 0, 0)
            nxt = model["interval"].map(N)(X[:, :-1], Xd[:, :-1], Xdd[:, :-1], J, H)
            constrain(ca.vertcat(X[:, 1:], Xd[:, 1:], Xdd[:, 1:]) - nxt, 0, 0)
            first = 1 if p > 0 else 0
            last = N if p < P - 1 else N + 1
            out = model["node"].map(last - first)(X[:, first:last], Xd[:, first:last],
                                                  Xdd[:, first:last])
            tau, det_A, det_B = out[:n, :], out[n, :], out[n + 1, :]
            qd, qdd = out[n + 2 + m : 2 * n + 2 + m, :], out[2 * n + 2 + m :, :]
            constrain(tau / tau_max[:, None], -1, 1)
            phase_sign = self.sign_start * (-1) ** p
            constrain(phase_sign * det_A, 0, np.inf)
            # det B keeps its sign: away from Type-1, hence inside the working mode's
            # reachable set (its boundary is the Type-1 locus; the closed-form IK is exact
            # inside it, so no closure constraint is needed).
            constrain(self.sign_B * det_B / self.det_B_scale, 1e-3, np.inf)
            if self.joint_velocity_limit is not None:
                constrain(qd / self.joint_velocity_limit[:, None], -1, 1)
            if self.joint_acceleration_limit is not None:
                constrain(qdd / self.joint_acceleration_limit[:, None], -1, 1)
            if self.fixed_line:
                constrain(ca.mtimes(ca.DM(normal), X - ca.repmat(ca.DM(self.start), 1, N + 1)), 0, 0)
            tau_full = tau
            if p < P - 1:
                ts, lam = layout.get(w, f"ts{p}"), layout.get(w, f"lam{p}")
                c = model["crossing"](X[:, N], Xd[:, N], Xdd[:, N], J[:, N - 1], ts, lam)
                constrain(c[: 2 * m + 2], 0, 0)  # A t_s, ‖t_s‖, Aᵀλ − W_p, d/dt projection
                tau_c = c[2 * m + 2 : 2 * m + 2 + n]
                constrain(tau_c / tau_max, -1, 1)
                constrain(self.sign_B * c[2 * m + 2 + n] / self.det_B_scale, 1e-3, np.inf)
                J_next = layout.get(w, f"jerk{p + 1}")
                constrain(J[:, N - 1] - J_next[:, 0], 0, 0)
                for name in ("x", "xd", "xdd"):
                    constrain(layout.get(w, f"{name}{p + 1}")[:, 0] - layout.get(w, f"{name}{p}")[:, N], 0, 0)
                tau_full = ca.horzcat(tau, tau_c)
            if p > 0:
                tau_full = ca.horzcat(self._previous_crossing_tau, tau_full)
            if p < P - 1:
                self._previous_crossing_tau = tau_c
            objective += self.objective.effort * ca.sum2(
                ca.sum1(tau_full**2) * ca.DM(_trapezoid_weights(N))) * H[:, 0]
            objective += (self.objective.jerk + self.jerk_regularization) * ca.sum1(ca.sum2(
                ca.repmat(H, m, 1) * J**2))
            objective += self.objective.time * N * H[:, 0]
        X0, Xd0, Xdd0 = (layout.get(w, f"{k}0")[:, 0] for k in ("x", "xd", "xdd"))
        Xf, Xdf, Xddf = (layout.get(w, f"{k}{P - 1}")[:, -1] for k in ("x", "xd", "xdd"))
        constrain(X0 - self.start, 0, 0)
        constrain(Xf - self.goal, 0, 0)
        constrain(Xd0 - self.start_state[0], 0, 0)
        constrain(Xdd0 - self.start_state[1], 0, 0)
        constrain(Xdf - self.end_state[0], 0, 0)
        constrain(Xddf - self.end_state[1], 0, 0)
        if self.final_time is not None:
            total = sum(N * layout.get(w, f"h{p}")[:, 0] for p, N in enumerate(split))
            constrain(total, self.final_time, self.final_time)
        options = _ipopt_options(self.ipopt_options)
        solver = ca.nlpsol("free_path_ocp", "ipopt", {"x": w, "f": objective, "g": ca.vertcat(*g)},
                           options)
        built = {"layout": layout, "solver": solver, "lbw": lbw, "ubw": ubw,
                 "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg),
                 "build_time": time.perf_counter() - t0}
        self._built[split] = built
        return built

    def solve(self, guess: Trajectory) -> OcpResult:
        """Solve from an initial guess: any platform trajectory from start to goal whose
        crossings of the locus match the problem's number (e.g. a path with a quintic).

        Returns
        -------
        OcpResult
            ``law`` is None; ``trajectory`` the optimal motion (cubic pieces).
        """
        mech, m = self.mechanism, self.mechanism.m
        grid = np.linspace(0.0, guess.duration, 801)
        found = [c for c in find_crossings(mech, guess, grid) if c.kind == "transversal"]
        if len(found) != self.crossings:
            raise InputError(f"the initial guess crosses the locus {len(found)} time(s), the "
                             f"problem asks {self.crossings}")
        breaks = [0.0, *[c.u for c in found], guess.duration]
        d = np.diff(breaks)
        raw = np.maximum(4, np.round(self.nodes * d / d.sum())).astype(int)
        raw[np.argmax(raw)] += self.nodes - raw.sum()
        split = tuple(int(v) for v in raw)
        built = self._build(split)
        layout = built["layout"]
        w0 = np.zeros(layout.size)
        for p, N in enumerate(split):
            t = np.linspace(breaks[p], breaks[p + 1], N + 1)
            X, Xd, Xdd = (np.atleast_2d(guess(t, k)) for k in range(3))
            layout.put(w0, f"x{p}", X.T)
            layout.put(w0, f"xd{p}", Xd.T)
            layout.put(w0, f"xdd{p}", Xdd.T)
            layout.put(w0, f"jerk{p}", (np.diff(Xdd, axis=0) / np.diff(t)[:, None]).T)
            layout.put(w0, f"h{p}", np.full(N, (breaks[p + 1] - breaks[p]) / N))
            if p < self.phases - 1:
                xc, xdc, xddc = (np.asarray(guess(breaks[p + 1], k), float) for k in range(3))
                qc = mech.inverse_kinematics(xc)
                U, S, Vt = np.linalg.svd(np.asarray(mech.A(xc, qc)))
                layout.put(w0, f"ts{p}", Vt[-1])
                qdc = mech.joint_velocity(xc, xdc, qc)
                qddc = mech.joint_acceleration(xc, xdc, xddc, qc)
                W_p = mech.platform_wrench(xc, xdc, xddc, qc, qdc, qddc)
                layout.put(w0, f"lam{p}", np.linalg.lstsq(np.asarray(mech.A(xc, qc)).T, W_p, rcond=None)[0])
        t0 = time.perf_counter()
        solution = built["solver"](x0=w0, lbx=built["lbw"], ubx=built["ubw"], lbg=built["lbg"],
                                   ubg=built["ubg"])
        solve_time = time.perf_counter() - t0
        stats = built["solver"].stats()
        text = stats.get("return_status", "unknown")
        status = (OcpStatus.SOLVED if text == "Solve_Succeeded" else
                  OcpStatus.INFEASIBLE if text == "Infeasible_Problem_Detected" else OcpStatus.FAILED)
        w = np.asarray(solution["x"]).ravel()
        T = np.array([N * layout.read(w, f"h{p}")[0, 0] for p, N in enumerate(split)])
        pieces, cuts, offset = [], [0.0], 0.0
        for p, N in enumerate(split):
            X, Xd, Xdd = (layout.read(w, f"{k}{p}") for k in ("x", "xd", "xdd"))
            J = layout.read(w, f"jerk{p}")
            h = T[p] / N
            pieces.append(np.stack([X[:, :-1].T, Xd[:, :-1].T, Xdd[:, :-1].T / 2, J.T / 6], axis=1))
            cuts.extend(offset + h * np.arange(1, N + 1))
            offset += T[p]
        trajectory = None
        if status is OcpStatus.SOLVED:
            trajectory = PiecewisePolynomialTrajectory(tuple(cuts), np.concatenate(pieces),
                                                       "free_path")
        crossing_poses = [layout.read(w, f"x{p}")[:, -1] for p in range(self.phases - 1)]
        return OcpResult(
            status=status, success=status is OcpStatus.SOLVED,
            message={OcpStatus.SOLVED: f"IPOPT: {text}",
                     OcpStatus.INFEASIBLE: f"the problem is infeasible (IPOPT: {text})",
                     OcpStatus.FAILED: f"the solver failed (IPOPT: {text})"}[status],
            ipopt_status=text, iterations=int(stats.get("iter_count", -1)),
            build_time=built["build_time"], solve_time=solve_time,
            objective=float(solution["f"]), duration=float(T.sum()), phase_durations=T,
            law=None, trajectory=trajectory,
            nodes={"crossing_poses": np.array(crossing_poses).reshape(-1, m)},
            problem=self, warm_start={"split": split, "x": w},
        )
