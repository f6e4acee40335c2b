"""Optimal control along a fixed path, through its Type-2 crossings (CasADi + IPOPT).

The platform follows a geometric path ``x(s)``; the time law ``s(t)`` is optimised.
States ``(s, ṡ, s̈)``, control the jerk ``s⃛``, piecewise constant, each interval
integrated exactly (:mod:`optsing.ocp.transcription`), so the planned ``s(t)`` between
nodes is known exactly and is what the certificate evaluates.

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
nodes). It is bounded at ``interior_points`` points inside every interval too if asked,
and at points inside the intervals that the node grid marks (the certify-and-refine
loop marks those where the certificate found an overshoot). Joint velocity and
acceleration limits hold at every node, the crossings included, and at points inside
the intervals; a torque-rate limit holds on the exact ``τ̇`` at both ends of every
interval (with that interval's jerk) except at a crossing. Joint ranges are a property
of the path: a path that leaves one is refused before anything is built.

Symbolic construction happens once per mechanism and path in a process: one SX Function
per node kind (:mod:`~optsing.ocp.path_nodes`), mapped over the nodes inside an MX NLP
(DESIGN.md §4b).
"""

from __future__ import annotations

from enum import Enum
from typing import Any, Sequence

import casadi as ca
import numpy as np

from ..compiled import CompileRecord, compiled
from ..errors import InputError
from ..feasibility import check_path_ranges
from ..limits import DriveLimits
from ..mechanism import Mechanism
from ..singularity import CrossingKind, find_crossings
from ..trajectory import GeometricPath, PathTrajectory, PiecewisePolynomialLaw, Trajectory
from .robustness import RobustCrossings, crossing_sensitivity_data
from .guess import multipliers_at, phase_samples
from .result import REST, BoundaryState, OcpResult
from .terms import Objective, bounds_for, objective_and_time
from .path_nodes import CROSSING_DATA, PathNodes, crossing_data, path_nodes
from .transcription import NodeGrid, Transcription, interior_states

__all__ = ["ConditionForm", "PathOcp", "solve_path_ocp"]
#: The limits a fixed-path OCP bounds (joint ranges are checks of the path).
SUPPORTED = ("torque_limit", "torque_rate_limit", "joint_velocity_limit",
             "joint_acceleration_limit", "joint_range", "passive_joint_range")


class ConditionForm(str, Enum):
    """How the torque is formed at the nodes off the locus."""

    POINT = "point"  #: τ = W_b + Bᵀ A⁻ᵀ W_p; the explicit residual at the crossing
    LAMBDA = "lambda"  #: λ decision variables with Aᵀλ = W_p; the residual at the crossing


class PathOcp:
    """Time-optimal / minimum-effort / smoothest time law along a path through Type-2 crossings.

    Parameters
    ----------
    mechanism : Mechanism
        Needs a closed-form inverse kinematics (``q(s)`` is differentiated symbolically).
    path : GeometricPath
        With a ``symbolic(s)`` method giving ``x(s)`` as a CasADi expression.
    limits : DriveLimits, optional
        Or the limits by name as keywords (``torque_limit=0.3435`` …, see
        :mod:`optsing.limits`); a torque limit is required. A joint range that the path
        leaves is an input error.
    objective : Objective, optional
        Default: minimum time.
    final_time : float, optional
        Fixed total duration, s; free if omitted.
    nodes : int, optional
        Total number of intervals over all phases (of the first, uniform grid).
    condition_form : ConditionForm, optional
    start, end : BoundaryState, optional
        Rest by default (``ṡ = s̈ = 0``).
    type1_margin : float, optional
        Minimum :meth:`Mechanism.type1_measure` along the path; checked before solving.
    interior_points : int, optional
        Points inside every interval where the torque limit is imposed too.
    jerk_regularization : float, optional
        Weight of ``∫ s⃛² dt`` added to every objective to keep the jerk finite where
        the optimum is bang-bang (minimum time).
    ipopt_options : dict, optional
        Extra IPOPT options (``{"max_iter": 500}``).
    compile : bool, optional
        Compile the node torque (and its derivatives) to C, kept in the disk cache of
        :mod:`optsing.compiled` (what was done: :attr:`compilation`). The first compile
        of a model takes seconds (a large robot's, minutes); later runs load it.
    robust : RobustCrossings, optional
        Plan for a box of model errors (:mod:`optsing.ocp.robustness`): every crossing
        keeps the asked margin over it, and the nodes' torques stay within the limits at
        the box's vertices. Needs a torque limit; the guess and the certificate are the
        planner's model's (the box centre, unless the box says otherwise).
    **limit_values : Any
        The limits by name, instead of ``limits``.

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

    #: The limits that the node grid's marked intervals bound inside (the others have
    #: interior points in every interval already, or none to add).
    interior_limits = frozenset({"torque_limit"})

    def __init__(
        self,
        mechanism: Mechanism,
        path: GeometricPath,
        limits: DriveLimits | None = None,
        objective: Objective | None = None,
        final_time: float | None = None,
        nodes: int = 100,
        condition_form: ConditionForm | str = ConditionForm.POINT,
        start: BoundaryState = REST,
        end: BoundaryState = REST,
        type1_margin: float = 0.0,
        interior_points: int = 0,
        jerk_regularization: float = 1e-7,
        ipopt_options: dict[str, Any] | None = None,
        compile: bool = False,
        robust: RobustCrossings | None = None,
        **limit_values: Any,
    ) -> None:
        if not hasattr(path, "symbolic"):
            raise InputError("the path needs a symbolic(s) method (a CasADi expression of s)")
        self.mechanism, self.path = mechanism, path
        self.limits = DriveLimits.resolve(mechanism, limits=limits, **limit_values)
        self.bounds = bounds_for(self.limits, SUPPORTED, "optimal control along a path")
        self.objective, self.final_time = objective_and_time(objective, final_time)
        self.nodes = int(nodes)
        self.condition_form = ConditionForm(condition_form)
        self.start, self.end = start, end
        self.interior_points = int(interior_points)
        #: Points inside each interval where joint velocity/acceleration limits apply.
        self.kinematic_points = max(3, self.interior_points)
        self.jerk_regularization = float(jerk_regularization)
        self.ipopt_options = dict(ipopt_options or {})
        self.compile = bool(compile)
        self.robust = robust
        if robust is not None and self.limits.torque_limit is None:
            raise InputError("a robust plan needs a torque limit (its margin is measured against it)")
        if robust is not None and robust.insensitive:
            raise InputError("on a fixed path the crossing rate is the one free number: the "
                             "sensitivities vanish only in the free-path OCP (ask a margin here)")
        #: What :mod:`optsing.compiled` did with the node functions (empty if not asked).
        self.compilation: list[CompileRecord] = []

        grid = np.linspace(0.0, 1.0, 401)
        xs = np.atleast_2d(path(grid))
        qs = mechanism.joint_path(xs)  # (refuses a path through the Type-1 locus)
        if type1_margin > 0:  # (the measure is never negative: a margin of 0 always holds)
            measure = mechanism.type1_measure(xs, qs)
            k = int(np.argmin(measure))
            if measure[k] < type1_margin:
                raise InputError(
                    f"the path comes within Type-1 measure {measure[k]:.3g} of a Type-1 "
                    f"singularity at s = {grid[k]:.4g}, below the margin {type1_margin:g}")
        check_path_ranges(mechanism, path, self.limits)
        nodes = path_nodes(mechanism, path, compiled_form=self.compile,
                           torque_rate="torque_rate_limit" in self.bounds)
        # A_t along the path from the path model: Brent's steps need no inverse kinematics
        # with its checks (the 5R's search 1.65 -> 0.57 ms).
        crossings = find_crossings(mechanism, path, grid, twist_jacobian=nodes.path_model.twist_jacobian)
        for c in crossings:
            if c.kind is not CrossingKind.TRANSVERSAL or c.corank != 1:
                raise InputError(
                    f"the path meets the Type-2 locus at s = {c.u:.6g} as a {c.kind.value} with corank "
                    f"{c.corank}: one condition is not enough there"
                )
        self.crossings = [c.u for c in crossings]
        self.phases = len(self.crossings) + 1
        if self.nodes < 4 * self.phases:
            raise InputError(f"nodes must be at least {4 * self.phases} for {self.phases} phase(s)")
        #: θ at the box's vertices, for robust torque headroom (none unless robust).
        self._vertex_thetas: list[ca.DM] = []
        self._model = self._symbolic_model(nodes)
        self._built: dict[NodeGrid, Transcription] = {}

    # ------------------------------------------------------------------ symbolic model

    def _symbolic_model(self, nodes: PathNodes) -> dict[str, ca.Function]:
        """The node Functions (:mod:`~optsing.ocp.path_nodes`: made once per mechanism,
        path and form in a process), this problem's compiled forms of them, and the data
        of its crossings. What varies between problems on one path — the inertial
        parameters ``theta``, the crossings' data — is an input, not a constant, so a
        compiled Function serves other masses too (:mod:`optsing.compiled`)."""
        mech = self.mechanism
        path_model = nodes.path_model
        #: The inertial parameters' values, passed to every node Function.
        self._theta = ca.DM(path_model.theta_values)
        #: Rows of A (the platform's m; a descriptor mechanism's k passive joints).
        self._rows = nodes.rows
        model = dict(nodes.functions)  # this problem's: its compiled forms go in here
        model["point_nodes"], model["lambda_nodes"] = model["point"], model["lambda"]
        if self.compile:  # the node torque of the form in use, at every node and iteration
            key = "lambda" if self.condition_form is ConditionForm.LAMBDA else "point"
            model[f"{key}_nodes"], record = compiled(model[key])
            self.compilation.append(record)
        #: Per crossing, the crossing Function's data (see :func:`~optsing.ocp.path_nodes.crossing_function`).
        self._crossing_data = crossing_data(nodes, self.crossings)
        if self.robust is not None:
            box = self.robust.uncertainty
            named = [{name: np.asarray(value, float).squeeze(axis=1) if name in ("t_s", "u")
                      else np.asarray(value, float) for name, value in zip(CROSSING_DATA, d)}
                     for d in self._crossing_data]
            self._robust_data = crossing_sensitivity_data(mech, path_model, box, self.crossings, named)
            self._vertex_thetas = [ca.DM(box.theta(e)) for e in box.vertices() if np.any(e)] if (
                self.robust.vertex_torques) else []  # (a corner at the model is the model)
        return model

    def _lambda_nodes(self) -> ca.Function:
        """τ in the λ-form and its residual, at nodes or at points inside the marked
        intervals; compiled (when asked) the first time an interval is marked."""
        model = self._model
        if self.compile and model["lambda_nodes"] is model["lambda"]:
            model["lambda_nodes"], record = compiled(model["lambda"])
            self.compilation.append(record)
        return model["lambda_nodes"]

    # ------------------------------------------------------------------ transcription

    def _transcription(self, grid: NodeGrid) -> Transcription:
        """The NLP on one node grid, built once (building leaves the problem as it was)."""
        if grid in self._built:
            return self._built[grid]
        model, n, P, theta = self._model, self.mechanism.n, self.phases, self._theta
        lam_form = self.condition_form is ConditionForm.LAMBDA
        m = self._rows
        extra = [(f"lam{p}", m, N + 1) for p, N in enumerate(grid.split)] if lam_form else []
        extra += [(f"lam_inside{p}", m, sum(points for _, points in marked))
                  for p, marked in enumerate(grid.interior) if marked]
        if self.robust is not None:  # σ_j ≥ |s_j| and μ ≥ |Σ s_j m_j| at each crossing
            extra += [(f"robust{p}", len(self.robust.uncertainty.parameters) + 1, 1)
                      for p in range(P - 1)]
        nlp = Transcription("path_ocp", 1, grid, extra)
        edges = [0.0, *self.crossings, 1.0]
        terms = self.objective.terms(self.jerk_regularization)
        tau_crossing = None
        for p, phase in enumerate(nlp.phases):
            S, Sd, Sdd, J, H, N = phase.X, phase.Xd, phase.Xdd, phase.J, phase.H, phase.N
            nlp.bound(f"x{p}", edges[p], edges[p + 1])  # s within the phase
            nlp.bound(f"xd{p}", 0.0, np.inf)  # ṡ ≥ 0
            starts = (S[:, :-1], Sd[:, :-1], Sdd[:, :-1], J, H)
            idx = nlp.off_locus(p)
            if lam_form:
                lam = nlp.get(f"lam{p}")[:, idx]
                tau, residual = model["lambda_nodes"].map(idx.stop - idx.start)(
                    S[:, idx], Sd[:, idx], Sdd[:, idx], lam, theta)
                nlp.constrain(residual, 0, 0, f"lambda{p}")
            else:
                tau = model["point_nodes"].map(idx.stop - idx.start)(
                    S[:, idx], Sd[:, idx], Sdd[:, idx], theta)
            values: dict[str, list[Any]] = {"torque_limit": [tau]}
            if self.robust is not None and self._vertex_thetas:
                # Not beside a crossing node: there τ grows like k/|t − t_c| (the margin's).
                near = slice(idx.start + (p > 0), idx.stop - (p < P - 1))
                count = near.stop - near.start
                values["torque_limit"] += [model["point_nodes"].map(count)(
                    S[:, near], Sd[:, near], Sdd[:, near], vertex) for vertex in self._vertex_thetas]
            if self.interior_points:
                inside = interior_states(*starts, self.interior_points)
                for vertex in [theta, *self._vertex_thetas]:  # (no vertices unless robust)
                    values["torque_limit"].append(
                        model["point_nodes"].map(N * self.interior_points)(*inside, vertex))
            column = 0
            for points, marked in grid.marked(p):
                K = points * len(marked)
                lam = nlp.get(f"lam_inside{p}")[:, column:column + K]
                column += K
                inside = interior_states(*(v[:, marked] for v in starts), points)
                inner, residual = self._lambda_nodes().map(K)(*inside, lam, theta)
                nlp.constrain(residual, 0, 0, f"lambda_inside{p}")
                values["torque_limit"].append(inner)
            kinematic = ("joint_velocity_limit", "joint_acceleration_limit")
            if any(k in self.bounds for k in kinematic):
                # Every node, the crossings included (joint rates need only B), and inside.
                at_nodes = model["node_kinematics"].map(N + 1)(S, Sd, Sdd)
                inner = model["node_kinematics"].map(N * self.kinematic_points)(
                    *interior_states(*starts, self.kinematic_points))
                for offset, key in enumerate(kinematic):
                    values[key] = [block[offset * n:(offset + 1) * n, :] for block in (at_nodes, inner)]
            if "torque_rate_limit" in self.bounds:
                rate = model["interval_rate"].map(N)(*starts, theta)
                begin, finish = rate[:, 0::2], rate[:, 1::2]
                values["torque_rate_limit"] = [begin[:, 1:] if p > 0 else begin,
                                               finish[:, :-1] if p < P - 1 else finish]
            tau_nodes = [tau]
            if p > 0:
                tau_nodes.insert(0, tau_crossing)
            if p < P - 1:  # the crossing node that ends this phase
                residual, tau_crossing = model["crossing"](
                    Sd[:, N], Sdd[:, N], J[:, N - 1], *self._crossing_data[p])
                # The phase ends on the locus: an equality (IPOPT relaxes bounds slightly).
                nlp.constrain(S[:, N], self.crossings[p], self.crossings[p], f"on_locus{p}")
                nlp.constrain(residual, 0, 0, f"condition{p}")
                if self.robust is not None:
                    self._robust_rows(nlp, p, Sd[:, N], Sdd[:, N], tau_crossing)
                values["torque_limit"].append(tau_crossing)
                tau_nodes.append(tau_crossing)
                nlp.stitch(p)
            for key, rows in values.items():
                if key in self.bounds:
                    for k, row in enumerate(rows):
                        nlp.constrain(*self.bounds[key].rows(row, self.limits), f"{key}{p}.{k}")
            nlp.account(phase, terms, tau_nodes, p == 0)
        nlp.fix_ends((0.0, self.start.sd, self.start.sdd), (1.0, self.end.sd, self.end.sdd))
        nlp.close(self.final_time, self.ipopt_options)
        self._built[grid] = nlp
        return nlp

    def _robust_rows(self, nlp: Transcription, p: int, sd, sdd, tau_crossing) -> None:
        """The margin ρ* at crossing ``p`` (module :mod:`optsing.ocp.robustness`)."""
        C, G = self._robust_data[p]
        robust = self.robust
        box = robust.uncertainty
        sensitivity = ca.DM(C[:, 0]) * sdd + ca.DM(C[:, 1]) * sd ** 2 + ca.DM(C[:, 2])
        slack = nlp.get(f"robust{p}")
        sigma, mu = slack[:-1], slack[-1]
        nlp.bound(f"robust{p}", 0.0, np.inf)
        offset = ca.dot(ca.DM(box.offsets), sensitivity)
        nlp.constrain(ca.vertcat(sensitivity - sigma, -sensitivity - sigma, offset - mu, -offset - mu),
                      -np.inf, 0.0, f"robust_abs{p}")
        spread = robust.margin * (mu + ca.dot(ca.DM(box.half_widths), sigma))
        limit = ca.DM(self.limits.torque_limit)
        for sign in (1.0, -1.0):
            nlp.constrain(ca.DM(G) * spread - sd * (limit - sign * tau_crossing)
                          * robust.controller_period, -np.inf, 0.0, f"robust_margin{p}")

    # ------------------------------------------------------------------ solve

    def solve(
        self,
        initial_guess: Trajectory | None = None,
        warm_start: OcpResult | None = None,
        grid: NodeGrid | None = None,
    ) -> OcpResult:
        """Solve the problem.

        Parameters
        ----------
        initial_guess : Trajectory, optional
            A time law ``s(t)`` (one degree of freedom, from 0 to 1), e.g. the paper's
            method or a rest-to-rest quintic; sampled at the nodes.
        warm_start : OcpResult, optional
            A previous result: its primal and dual values start the solver (same node
            grid), or its law is the initial guess (another grid).
        grid : NodeGrid, optional
            The node grid; by default the warm start's, else ``nodes`` uniform intervals
            split between the phases as the guess spends its time.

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
        breaks = [0.0, *self._crossing_times(initial_guess), initial_guess.duration]
        if grid is None:
            grid = (warm_start.grid if warm_start is not None and warm_start.problem is self
                    else NodeGrid.proportional(self.nodes, np.diff(breaks)))
        nlp = self._transcription(grid)
        w0 = self._guess_vector(nlp, initial_guess, breaks)
        # Primal and dual values fit only the same NLP: this problem, this grid.
        same = warm_start is not None and warm_start.problem is self and warm_start.grid == grid
        warm = warm_start.warm_start if same else None
        return self._result(nlp, nlp.solve(w0, warm))

    def _crossing_times(self, law: Trajectory) -> list[float]:
        t = np.linspace(0.0, law.duration, 2001)
        s = law(t)[:, 0]
        if abs(s[0]) > 1e-6 or abs(s[-1] - 1.0) > 1e-3:
            raise InputError("the initial guess must go from s = 0 to s = 1")
        from scipy.optimize import brentq  # 0.4 s to import: when needed

        times = []
        for s_star in self.crossings:  # the first time the guess reaches each crossing
            k = int(np.argmax(s >= s_star))
            if k == 0:
                raise InputError(f"the initial guess never reaches the crossing s = {s_star:.6g}")
            times.append(brentq(lambda v: law(v)[0] - s_star, t[k - 1], t[k]))
        return times

    def _guess_vector(self, nlp: Transcription, law, breaks) -> np.ndarray:
        w0 = np.zeros(nlp.layout.size)
        edges = [0.0, *self.crossings, 1.0]
        for p, f in enumerate(nlp.grid.fractions):
            t = breaks[p] + (breaks[p + 1] - breaks[p]) * np.concatenate([[0.0], np.cumsum(f)])
            on_locus = (p > 0, p < len(self.crossings))
            s, sd, sdd = phase_samples(law, t, edges[p], edges[p + 1], on_locus=on_locus)
            nlp.guess(w0, p, t, s, sd, sdd)
            if self.condition_form is ConditionForm.LAMBDA:
                nlp.layout.put(w0, f"lam{p}", self._multipliers(s, sd, sdd).T)
            if nlp.grid.interior[p]:
                inside = nlp.grid.interior_times(p, breaks[p], breaks[p + 1] - breaks[p])
                nlp.layout.put(w0, f"lam_inside{p}", self._multipliers(
                    *phase_samples(law, t, edges[p], edges[p + 1], inside, on_locus)).T)
        return w0

    def _multipliers(self, s, sd, sdd) -> np.ndarray:
        """λ at path states ``(s, ṡ, s̈)`` (shape (K,) each). Shape (K, m)."""
        d1, d2 = (np.atleast_2d(self.path(s, k)).reshape(s.size, -1) for k in (1, 2))
        return multipliers_at(self.mechanism, np.atleast_2d(self.path(s)).reshape(s.size, -1),
                              d1 * sd[:, None], d2 * sd[:, None] ** 2 + d1 * sdd[:, None])

    def _result(self, nlp: Transcription, outcome) -> OcpResult:
        def motion(breaks, coefficients):
            law = PiecewisePolynomialLaw(breaks, tuple(map(tuple, coefficients[:, :, 0])), "optimal")
            return law, PathTrajectory(self.path, law, "optimal")

        poses = np.atleast_2d(self.path(np.asarray(self.crossings))).reshape(
            len(self.crossings), self.mechanism.m)
        return nlp.result(outcome, self, motion, poses)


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
    return PathOcp(mechanism, path, torque_limit=torque_limit, **options).solve(initial_guess)
