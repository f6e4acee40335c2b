"""Free-path optimal control: the best motion between two poses, through the locus.

States ``(x, ẋ, ẍ)``, control the jerk ``x⃛`` (piecewise constant, integrated exactly:
:mod:`optsing.ocp.transcription`). Phases split at the crossings; the sign of ``det A``
is constrained per phase (alternating), so that no crossing hides between nodes. At
each phase boundary the pose is on the locus, chosen by the optimiser, with decision
vectors ``t_s`` (``A t_s = 0``, ``‖t_s‖ = 1``) and ``λ_c``: ``Aᵀλ_c = W_p`` (which holds
only if ``t_sᵀW_p = 0``, the condition) and ``t_sᵀ(Ȧᵀλ_c − Ẇ_p) = 0`` (its time
derivative, which fixes ``λ_c`` along the left null vector), so that ``τ_c = W_b +
Bᵀλ_c`` is the torque's limit there, bounded like every node's. The jerk is continuous
across it. Every node stays on its inverse-kinematics branch and away from Type-1
(``det B`` keeps its sign, which also keeps it in reach). Joint ranges, actuated and
passive, are constraints at the nodes; every bound also holds at interior points of the
intervals that the node grid marks.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ..compiled import CompileRecord, compiled
from ..errors import InputError
from ..limits import DriveLimits
from ..mechanism import Mechanism
from ..singularity import CrossingKind, find_crossings
from ..trajectory import PiecewisePolynomialTrajectory, Trajectory
from .guess import multipliers
from .result import OcpResult
from .robustness import RobustCrossings
from .terms import Objective, bounds_for, objective_and_time
from .transcription import NodeGrid, Transcription, inside_interval, node_function

__all__ = ["FreePathOcp"]

#: The limits a free-path OCP bounds.
SUPPORTED = ("torque_limit", "joint_velocity_limit", "joint_acceleration_limit", "joint_range",
             "passive_joint_range")


class FreePathOcp:
    """The best motion between two poses, the path and its crossing chosen by the optimiser.

    Parameters
    ----------
    mechanism : Mechanism or DescriptorMechanism
        Without a closed-form inverse kinematics the joints of every node are decision
        variables held on the loops, and the node functions solve them by Newton's
        method from there (:attr:`Mechanism.kinematics`); not with ``robust``.
    start, goal : sequence of float
        Poses, shape (m,).
    limits : DriveLimits, optional
        Or the limits by name as keywords (``torque_limit=…``, ``joint_range=…``); a
        torque limit is required.
    crossings : int, optional
        Number of crossings; by default the fewest that the signs of ``det A`` at
        start and goal allow (0 or 1).
    objective : Objective, optional
    final_time : float, optional
    nodes : int, optional
        Total intervals over all phases (of the first, uniform grid).
    start_state, end_state : tuple of (ẋ, ẍ) arrays, optional
        Rest by default.
    fixed_line : bool, optional
        Keep every node on the straight line from start to goal (to compare with the
        path-constrained problem).
    jerk_regularization : float, optional
    ipopt_options : dict, optional
    compile : bool, optional
        Compile the node function (efforts, signs, joint values) to C, kept in the disk
        cache of :mod:`optsing.compiled` (what was done: :attr:`compilation`).
    robust : RobustCrossings, optional
        With ``insensitive=True``: at each crossing the condition's sensitivities to the
        box's parameters vanish (it holds for every model of the box), and with
        ``vertex_torques`` every node's torques stay within the limits at the box's
        vertices (:mod:`optsing.ocp.robustness`).
    **limit_values : Any
        The limits by name, instead of ``limits``.
    """

    @property
    def interior_limits(self) -> frozenset[str]:
        """The limits that the node grid's marked intervals bound inside: all of them."""
        return frozenset(self.bounds)

    def __init__(self, mechanism: Mechanism, start, goal, limits: DriveLimits | None = None,
                 crossings: int | None = None, objective: Objective | None = None,
                 final_time: float | None = None, nodes: int = 100,
                 start_state=None, end_state=None, fixed_line: bool = False,
                 jerk_regularization: float = 1e-7, ipopt_options: dict | None = None,
                 compile: bool = False, robust: RobustCrossings | None = None,
                 **limit_values: Any) -> None:
        m = mechanism.m
        self.mechanism = mechanism
        #: Without a closed form, the joints at each node are decision variables held on
        #: the loops (``closure(x, z) = 0``) and, in the node Functions, Newton's method
        #: on the loops started from them: an implicit function of ``x``, exact whatever
        #: the variables' values (their derivatives do not enter).
        self.implicit = mechanism.functions.closed_form_ik is None
        if self.implicit and robust is not None:
            raise InputError("a robust free path needs a closed-form inverse kinematics; "
                             f"{mechanism.name!r} declares none")
        self.start = np.asarray(start, dtype=float).ravel()
        self.goal = np.asarray(goal, dtype=float).ravel()
        if self.start.size != m or self.goal.size != m:
            raise InputError(f"start and goal need {m} coordinates")
        self.limits = DriveLimits.resolve(mechanism, limits=limits, **limit_values)
        self.bounds = bounds_for(self.limits, SUPPORTED, "free-path optimal control")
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
        self.objective, self.final_time = objective_and_time(objective, final_time)
        self.nodes = int(nodes)
        if self.nodes < 4 * self.phases:
            raise InputError(f"nodes must be at least {4 * self.phases}")
        zero = np.zeros(m)
        self.start_state = tuple(np.asarray(v, float) for v in (start_state or (zero, zero)))
        self.end_state = tuple(np.asarray(v, float) for v in (end_state or (zero, zero)))
        self.fixed_line = bool(fixed_line)
        self.jerk_regularization = float(jerk_regularization)
        self.ipopt_options = dict(ipopt_options or {})
        self.compile = bool(compile)
        if robust is not None and not robust.insensitive:
            raise InputError("a robust free path makes the crossings' sensitivities vanish "
                             "(insensitive); a margin is the path OCP's")
        if robust is not None:
            robust.uncertainty.check_model(mechanism)
            if self.limits.torque_limit is None:
                raise InputError("a robust plan needs a torque limit (its vertices' torques are "
                                 "bounded by it)")
        self.robust = robust
        #: θ at the box's vertices, whose torques are bounded at every node (robust only).
        self._vertex_thetas = ([ca.DM(robust.uncertainty.theta(e)) for e in robust.uncertainty.vertices()
                                if np.any(e)] if robust is not None and robust.vertex_torques else [])
        #: What :mod:`optsing.compiled` did with the node function (empty if not asked).
        self.compilation: list[CompileRecord] = []
        self.det_B_scale = abs(float(mechanism.det_B(self.start, q0)))
        #: Sizes of the joints' configuration (q, or a descriptor's z) and of A's rows.
        self._joints, self._a_rows = np.size(q0), np.atleast_2d(mechanism.A(self.start, q0)).shape[0]
        self._model = self._symbolic_model()
        self._model["node_compiled"] = self._model["node"]
        if self.compile:  # evaluated at every node and iteration
            self._model["node_compiled"], record = compiled(self._model["node"])
            self.compilation.append(record)
        self._built: dict[NodeGrid, Transcription] = {}

    def _symbolic_model(self) -> dict[str, ca.Function]:
        mech, F = self.mechanism, self.mechanism.functions
        m, rows = mech.m, self._a_rows
        kind = ca.MX if self.implicit else ca.SX
        x, xd, xdd, jerk = (kind.sym(k, m) for k in ("x", "xd", "xdd", "jerk"))
        ts, lam = kind.sym("ts", rows), kind.sym("lam", rows)
        # The node's joints: a Newton start (data, not differentiated) where implicit.
        start = [kind.sym("joints", self._joints)] if self.implicit else []
        config = mech.newton(start[0], x) if self.implicit else F.closed_form_ik(x)
        dconfig = ca.jacobian(config, x)
        config_d = ca.mtimes(dconfig, xd)
        config_dd = ca.jtimes(config_d, x, xd) + ca.mtimes(dconfig, xdd)
        q, qd, qdd = (mech.actuated_joints(v) for v in (config, config_d, config_dd))
        theta = kind.sym("theta", len(mech.inertial_parameters))
        #: The inertial parameters' values, an input of every node Function (a compiled
        #: one then serves other masses too).
        self._theta = ca.DM(list(mech.inertial_parameters.values()))
        # (a sub-assembly's copies as calls where the node functions are compiled)
        wrench = F.inertial_wrench_calls if self.compile else F.inertial_wrench
        W_p, W_b = wrench(x, xd, xdd, config, config_d, config_dd, theta)
        A, B = F.A(x, config), F.B(x, config)
        tau = W_b + ca.mtimes(B.T, ca.solve(A.T, W_p))
        W_p_dot = ca.jtimes(W_p, ca.vertcat(x, xd, xdd), ca.vertcat(xd, xdd, jerk))
        A_dot = ca.reshape(ca.jtimes(ca.vec(A), x, xd), rows, rows)
        passive = self._passive(x, config)
        # Rows of a node: τ, det A, det B (Type-1), q̇, q̈, q, the bounded passive joints.
        common = ca.vertcat(F.det_B(x, config), qd, qdd, q, passive)
        data = 1 + len(start)  # (the Newton start and θ are data)
        node = node_function("free_node", [x, xd, xdd, *start, theta],
                             [ca.cse(ca.vertcat(tau, ca.det(A), common))], data)
        model = {}
        if self.robust is not None:  # t_sᵀ ∂W_p/∂θ · d_j at a crossing, a forward derivative each
            directions = kind.sym("directions", theta.numel(), len(self.robust.uncertainty.parameters))
            model["sensitivity"] = node_function(
                "free_sensitivity", [x, xd, xdd, ts, theta, directions],
                [ca.mtimes(ca.jtimes(W_p, theta, directions).T, ts)], 2)
        return {
            **model,
            "node": node,
            # Inside a marked interval the same rows, with τ in the λ-form (Aᵀλ = W_p,
            # τ = W_b + Bᵀλ): a marked interval may touch the locus, where A⁻ᵀ blows up.
            # (Its Newton start is one column per interior point: shared=1 keeps θ only.)
            "lambda": node_function("free_lambda", [x, xd, xdd, lam, *start, theta], [
                ca.vertcat(W_b + ca.mtimes(B.T, lam), ca.det(A), common),
                ca.mtimes(A.T, lam) - W_p], data),
            "crossing": node_function(
                "free_crossing", [x, xd, xdd, jerk, ts, lam, *start, theta],
                [ca.cse(ca.vertcat(
                    ca.mtimes(A, ts), ca.dot(ts, ts) - 1.0,
                    ca.mtimes(A.T, lam) - W_p,
                    ca.dot(ts, ca.mtimes(A_dot.T, lam) - W_p_dot),
                    W_b + ca.mtimes(B.T, lam), 0.0, common,
                ))], data,
            ),
        }

    def _inside(self, points: int) -> ca.Function:
        """A node's rows (τ in the λ-form) and the residual at ``points`` points inside an
        interval, composed symbolically. (Mapping the λ-form node over the interior
        states in the NLP instead, as the path OCP does, is the same NLP to rounding, but
        the third round of ``configs/five_bar_free_path.yaml``'s refinement then stalls
        at IPOPT's acceptable level after 2538 iterations, where this converges in 122.)"""
        key = f"inside{points}"
        if key not in self._model:  # one Function per density, made when first asked for
            self._model[key] = inside_interval(self._model["lambda"], points, shared=1)
        return self._model[key]

    def _passive(self, x, q):
        names = tuple(self.limits.passive_joint_range)
        if not names:
            return type(x)(0, 1)
        values = self.mechanism.functions.passive_joints(x, q)
        return ca.vertcat(*[values[self.mechanism.passive_joint_names.index(j)] for j in names])

    def _rows(self, out) -> dict[str, Any]:
        """Named rows of a node block (see ``_symbolic_model``)."""
        n, p = self.mechanism.n, len(self.limits.passive_joint_range)
        offsets, rows = {}, 0
        for name, size in (("torque_limit", n), ("det_A", 1), ("det_B", 1),
                           ("joint_velocity_limit", n), ("joint_acceleration_limit", n),
                           ("joint_range", n), ("passive_joint_range", p)):
            offsets[name] = out[rows:rows + size, :]
            rows += size
        return offsets

    def _transcription(self, grid: NodeGrid) -> Transcription:
        """The NLP on one node grid, built once (building leaves the problem as it was)."""
        if grid in self._built:
            return self._built[grid]
        m, P, model, rows = self.mechanism.m, self.phases, self._model, self._a_rows
        extra = [(f"{k}{p}", rows, 1) for p in range(P - 1) for k in ("ts", "lam")]
        extra += [(f"lam_inside{p}", rows, sum(points for _, points in marked))
                  for p, marked in enumerate(grid.interior) if marked]
        if self.implicit:  # the joints at every node, held on the loops
            extra += [(f"joints{p}", self._joints, N + 1) for p, N in enumerate(grid.split)]
        nlp = Transcription("free_path_ocp", m, grid, extra)
        if self.fixed_line:
            direction = (self.goal - self.start) / np.linalg.norm(self.goal - self.start)
            normal = np.linalg.svd(direction[None, :])[2][1:]  # (m-1, m), orthonormal
        terms = self.objective.terms(self.jerk_regularization)
        tau_crossing = None
        for p, phase in enumerate(nlp.phases):
            X, Xd, Xdd, J, N = phase.X, phase.Xd, phase.Xdd, phase.J, phase.N
            idx = nlp.off_locus(p)
            Z = nlp.get(f"joints{p}") if self.implicit else None

            def start(columns, repeat=1):  # the Newton starts of those nodes (none if explicit)
                if Z is None:
                    return []
                return [ca.horzcat(*[Z[:, j] for j in columns for _ in range(repeat)])]

            if Z is not None:  # (a later phase's first node is the last one's: its joints too)
                first = 0 if p == 0 else 1
                nlp.constrain(self.mechanism.functions.closure.map(N + 1 - first)(
                    X[:, first:], Z[:, first:]), 0, 0, f"loops{p}")
                if p < P - 1:
                    nlp.constrain(nlp.get(f"joints{p + 1}")[:, 0] - Z[:, N], 0, 0, f"joints_stitch{p}")
            span = range(idx.start, idx.stop)
            # (rows, whether det A's sign is bounded there): the nodes off the locus, the
            # marked intervals' interior points, the crossing node ending the phase.
            blocks = [(model["node_compiled"].map(idx.stop - idx.start)(
                X[:, idx], Xd[:, idx], Xdd[:, idx], *start(span), self._theta), True)]
            for vertex in self._vertex_thetas:  # bounded: the crossings are insensitive
                at_vertex = model["node_compiled"].map(idx.stop - idx.start)(
                    X[:, idx], Xd[:, idx], Xdd[:, idx], *start(span), vertex)
                nlp.constrain(*self.bounds["torque_limit"].rows(
                    self._rows(at_vertex)["torque_limit"], self.limits), f"vertex_torque{p}")
            column = 0
            for points, marked in grid.marked(p):
                lam = nlp.get(f"lam_inside{p}")[:, column:column + points * len(marked)]
                column += points * len(marked)
                inner, residual = self._inside(points).map(len(marked))(
                    X[:, marked], Xd[:, marked], Xdd[:, marked], J[:, marked], phase.H[:, marked], lam,
                    *start(marked, points), self._theta)
                nlp.constrain(residual, 0, 0, f"lambda_inside{p}")
                blocks.append((inner, True))
            tau_nodes = [self._rows(blocks[0][0])["torque_limit"]]
            if p > 0:
                tau_nodes.insert(0, tau_crossing)
            if p < P - 1:
                ts, lam = nlp.get(f"ts{p}"), nlp.get(f"lam{p}")
                c = model["crossing"](X[:, N], Xd[:, N], Xdd[:, N], J[:, N - 1], ts, lam,
                                      *start([N]), self._theta)
                nlp.constrain(c[: 2 * rows + 2], 0, 0, f"crossing{p}")  # A t_s, ‖t_s‖, Aᵀλ − W_p, d/dt
                if self.robust is not None:
                    nlp.constrain(model["sensitivity"](
                        X[:, N], Xd[:, N], Xdd[:, N], ts, self._theta,
                        ca.DM(self.robust.uncertainty.directions.T)), 0, 0, f"insensitive{p}")
                blocks.append((c[2 * rows + 2:], False))
                tau_crossing = self._rows(blocks[-1][0])["torque_limit"]
                tau_nodes.append(tau_crossing)
                nlp.stitch(p)
            phase_sign = self.sign_start * (-1) ** p
            for k, (block, off_locus) in enumerate(blocks):
                rows = self._rows(block)
                if off_locus:
                    nlp.constrain(phase_sign * rows["det_A"], 0, np.inf, f"det_A_sign{p}.{k}")
                # det B keeps its sign: away from Type-1, hence inside the working mode's
                # reachable set (its boundary is the Type-1 locus; the closed-form IK is
                # exact inside it, so no closure constraint is needed).
                nlp.constrain(self.sign_B * rows["det_B"] / self.det_B_scale, 1e-3, np.inf,
                              f"det_B_sign{p}.{k}")
                for key, bound in self.bounds.items():
                    nlp.constrain(*bound.rows(rows[key], self.limits), f"{key}{p}.{k}")
            if self.fixed_line:
                nlp.constrain(ca.mtimes(ca.DM(normal), X - ca.repmat(ca.DM(self.start), 1, N + 1)),
                              0, 0, f"on_line{p}")
            nlp.account(phase, terms, tau_nodes, p == 0)
        nlp.fix_ends((self.start, *self.start_state), (self.goal, *self.end_state))
        nlp.close(self.final_time, self.ipopt_options)
        self._built[grid] = nlp
        return nlp

    def solve(self, guess: Trajectory, grid: NodeGrid | None = None) -> OcpResult:
        """Solve from an initial guess: any platform trajectory from start to goal whose
        crossings of the locus match the problem's number (e.g. a path with a quintic).

        Parameters
        ----------
        guess : Trajectory
        grid : NodeGrid, optional
            The node grid (its phases must match the guess's crossings); by default
            ``nodes`` uniform intervals split as the guess spends its time.

        Returns
        -------
        OcpResult
            ``law`` is None; ``trajectory`` the optimal motion (cubic pieces).
        """
        mech = self.mechanism
        samples = np.linspace(0.0, guess.duration, 801)
        found = [c for c in find_crossings(mech, guess, samples) if c.kind is CrossingKind.TRANSVERSAL]
        if len(found) != self.crossings:
            raise InputError(f"the initial guess crosses the locus {len(found)} time(s), the "
                             f"problem asks {self.crossings}")
        breaks = [0.0, *[c.u for c in found], guess.duration]
        grid = grid or NodeGrid.proportional(self.nodes, np.diff(breaks))
        nlp = self._transcription(grid)
        w0 = np.zeros(nlp.layout.size)
        for p, f in enumerate(grid.fractions):
            t = breaks[p] + (breaks[p + 1] - breaks[p]) * np.concatenate([[0.0], np.cumsum(f)])
            nlp.guess(w0, p, t, *(np.atleast_2d(guess(t, k)) for k in range(3)))
            if self.implicit:
                nlp.layout.put(w0, f"joints{p}", mech.joint_path(
                    np.atleast_2d(guess(t)).reshape(t.size, -1), what="initial guess").T)
            if grid.interior[p]:
                inside = grid.interior_times(p, breaks[p], breaks[p + 1] - breaks[p])
                nlp.layout.put(w0, f"lam_inside{p}", multipliers(mech, guess, inside).T)
            if p < self.phases - 1:
                xc = np.asarray(guess(breaks[p + 1]), float)
                A = np.asarray(mech.A(xc, mech.inverse_kinematics(xc)))
                nlp.layout.put(w0, f"ts{p}", np.linalg.svd(A)[2][-1])
                nlp.layout.put(w0, f"lam{p}", multipliers(mech, guess, [breaks[p + 1]])[0])
        outcome = nlp.solve(w0)
        poses = [nlp.layout.read(outcome.w, f"x{p}")[:, -1] for p in range(self.phases - 1)]
        return nlp.result(
            outcome, self,
            lambda breaks, coefficients: (None, PiecewisePolynomialTrajectory(
                breaks, coefficients, "free_path")),
            np.array(poses).reshape(-1, self.mechanism.m))
