"""The direct transcription that both optimal-control problems share.

A motion is split into phases at its Type-2 crossings (DESIGN.md §3). Each phase has
``N_p`` intervals; the states are a coordinate vector (``s`` on a fixed path, ``x`` in
free-path mode), its rate and acceleration at the nodes, and the control is the jerk,
piecewise constant, so that each interval is integrated exactly (a cubic in time).

Steps are decision variables, one per interval, tied to fixed fractions of their
phase's duration (``h_j / f_j`` equal along a phase: a banded Hessian, where one shared
duration would couple every interval). The fractions come from a :class:`NodeGrid`:
uniform at first, and refined locally between rounds of the certify-and-refine loop,
which can also ask for interior bounds on single intervals.

:class:`Transcription` owns the decision layout (named blocks, no hand-computed
strides), the constraint set with a name per block of rows, the phases and their
continuity across a crossing node, the ends of the motion, IPOPT and the mapping of its
return status. The problems (``path``, ``free_path``) add what is their own: their
model's Functions at the nodes, the crossing conditions, the bounds and objectives
(:mod:`optsing.ocp.terms`).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import casadi as ca
import numpy as np

from .. import progress
from .ipopt import WARM_OPTIONS, Iterations, ipopt_options
from .result import OcpNodes, OcpResult, OcpStatus
from .terms import PhaseValues

__all__ = ["Layout", "NodeGrid", "Phase", "SolverOutcome", "Transcription", "advance",
           "inside_interval", "interior_states", "node_function"]

#: Smallest step, as a fraction of its interval's share of the phase (keeps h > 0).
MIN_STEP = 1e-3


class Layout:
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

    def span(self, name: str) -> slice:
        start, (rows, cols) = self.blocks[name]
        return slice(start, start + rows * cols)

    def put(self, vector: np.ndarray, name: str, value) -> None:
        start, (rows, cols) = self.blocks[name]
        vector[self.span(name)] = np.asarray(value, float).reshape(rows, cols).ravel(order="F")

    def read(self, vector: np.ndarray, name: str) -> np.ndarray:
        start, (rows, cols) = self.blocks[name]
        return np.asarray(vector[self.span(name)]).reshape(rows, cols, order="F")


#: Interior points of an interval marked once; each further mark doubles the spacing's
#: density (3, 7, 15 …: the earlier points stay among them).
FIRST_MARK_POINTS = 3


@dataclass(frozen=True)
class NodeGrid:
    """Where the nodes are: per phase, each interval's fraction of the phase's duration,
    and the intervals whose interior is bounded too, with how many points.

    Attributes
    ----------
    fractions : tuple of tuple of float
        Per phase, the intervals' shares of its duration (each row sums to 1).
    interior : tuple of tuple of (int, int)
        Per phase, ``(interval, points)`` of the intervals with bounds at ``points``
        equally spaced interior points (sorted by interval).
    """

    fractions: tuple[tuple[float, ...], ...]
    interior: tuple[tuple[tuple[int, int], ...], ...] = ()

    def __post_init__(self) -> None:
        if not self.interior:
            object.__setattr__(self, "interior", tuple(() for _ in self.fractions))

    @classmethod
    def uniform(cls, split: Sequence[int]) -> "NodeGrid":
        """Equal intervals: ``split[p]`` of them in phase ``p``."""
        return cls(tuple(tuple([1.0 / N] * N) for N in split))

    @classmethod
    def proportional(cls, nodes: int, durations: Sequence[float]) -> "NodeGrid":
        """``nodes`` equal-length intervals shared by phases of these durations (at least
        4 each)."""
        d = np.asarray(durations, dtype=float)
        raw = np.maximum(4, np.round(nodes * d / d.sum())).astype(int)
        raw[np.argmax(raw)] += nodes - raw.sum()
        return cls.uniform([int(v) for v in raw])

    @property
    def split(self) -> tuple[int, ...]:
        """Intervals per phase."""
        return tuple(len(f) for f in self.fractions)

    @property
    def intervals(self) -> int:
        return sum(self.split)

    def node_times(self, durations: Sequence[float]) -> list[np.ndarray]:
        """Per phase, its node times (absolute, s). Shape (N_p + 1,) each."""
        times, offset = [], 0.0
        for f, T in zip(self.fractions, durations):
            times.append(offset + T * np.concatenate([[0.0], np.cumsum(f)]))
            offset += T
        return times

    def locate(self, times, durations: Sequence[float]) -> list[tuple[int, int]]:
        """The (phase, interval) that holds each time (a time on a crossing node belongs
        to the phase it ends). ``times`` of shape (K,), s."""
        node_times = self.node_times(durations)
        t = np.atleast_1d(np.asarray(times, dtype=float))
        ends = np.array([nodes[-1] for nodes in node_times])
        phases = np.minimum(np.searchsorted(ends, t, side="left"), ends.size - 1)
        intervals = np.empty(t.size, dtype=int)
        for p in np.unique(phases):
            here = phases == p
            nodes = node_times[p]
            intervals[here] = np.clip(np.searchsorted(nodes, t[here], side="right") - 1, 0,
                                      nodes.size - 2)
        return [(int(p), int(j)) for p, j in zip(phases, intervals)]

    def marked(self, p: int) -> list[tuple[int, list[int]]]:
        """Phase ``p``'s marked intervals grouped by their number of interior points:
        ``[(points, [interval, …]), …]``, in the order the decision blocks follow."""
        groups: dict[int, list[int]] = {}
        for j, points in self.interior[p]:
            groups.setdefault(points, []).append(j)
        return sorted(groups.items())

    def interior_times(self, p: int, start: float, duration: float) -> np.ndarray:
        """Times of the interior points of phase ``p``'s marked intervals (the phase starts
        at ``start`` and lasts ``duration``), in the order of :meth:`marked`."""
        edges = start + duration * np.concatenate([[0.0], np.cumsum(self.fractions[p])])
        times = [edges[j] + np.arange(1, points + 1) / (points + 1) * (edges[j + 1] - edges[j])
                 for points, group in self.marked(p) for j in group]
        return np.concatenate(times or [np.zeros(0)])

    def refined(self, split: dict[int, set[int]] | None = None,
                bound: dict[int, set[int]] | None = None) -> "NodeGrid":
        """A grid with the given intervals halved (their halves keep their marks) and the
        given ones bounded inside (more densely if they were already)."""
        split, bound = split or {}, bound or {}
        fractions, interior = [], []
        for p, (f, inner) in enumerate(zip(self.fractions, self.interior)):
            points = dict(inner)
            for j in bound.get(p, set()):
                points[j] = 2 * points[j] + 1 if j in points else FIRST_MARK_POINTS
            new_f, new_inner = [], []
            for j, share in enumerate(f):
                parts = 2 if j in split.get(p, set()) else 1
                for _ in range(parts):
                    if j in points:
                        new_inner.append((len(new_f), points[j]))
                    new_f.append(share / parts)
            fractions.append(tuple(new_f))
            interior.append(tuple(new_inner))
        return NodeGrid(tuple(fractions), tuple(interior))

    def to_dict(self) -> dict[str, Any]:
        return {"intervals": list(self.split),
                "interior_bounded": [len(i) for i in self.interior],
                "interior_points": [sum(points for _, points in i) for i in self.interior],
                "smallest_fraction": min(min(f) for f in self.fractions)}


@dataclass(frozen=True)
class Phase:
    """The decision blocks of one phase, as CasADi MX.

    Attributes
    ----------
    X, Xd, Xdd : casadi.MX
        Coordinates, rates and accelerations at the nodes. Shape (dim, N + 1).
    J : casadi.MX
        Jerk per interval. Shape (dim, N).
    H : casadi.MX
        Step per interval, s. Shape (1, N).
    T : casadi.MX
        The phase's duration, s.
    fractions : ndarray
        Shape (N,).
    """

    X: Any
    Xd: Any
    Xdd: Any
    J: Any
    H: Any
    T: Any
    fractions: np.ndarray

    @property
    def N(self) -> int:
        return self.fractions.size


@dataclass(frozen=True)
class SolverOutcome:
    """What IPOPT returned, read into named fields.

    Attributes
    ----------
    status : OcpStatus
    ipopt_status : str
    message : str
        One line; on failure it names the constraint groups that were violated most.
    w, lam_x, lam_g : ndarray
        Primal solution and multipliers.
    objective : float
    iterations : int
    solve_time : float
        s.
    """

    status: OcpStatus
    ipopt_status: str
    message: str
    w: np.ndarray = field(repr=False)
    lam_x: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)
    objective: float
    iterations: int
    solve_time: float


def advance(x, xd, xdd, jerk, t):
    """The triple integrator's state after ``t`` with constant jerk (exact)."""
    return (x + t * xd + t**2 / 2 * xdd + t**3 / 6 * jerk, xd + t * xdd + t**2 / 2 * jerk,
            xdd + t * jerk)


def _cubic_step(dim: int) -> ca.Function:
    """One interval of the triple integrator, integrated exactly over ``h``."""
    x, xd, xdd, jerk = (ca.SX.sym(k, dim) for k in ("x", "xd", "xdd", "jerk"))
    h = ca.SX.sym("h")
    return ca.Function("cubic_step", [x, xd, xdd, jerk, h], [ca.vertcat(*advance(x, xd, xdd, jerk, h))],
                       ["x", "xd", "xdd", "jerk", "h"], ["next"])


def node_function(name: str, inputs, outputs, parameters: int = 0) -> ca.Function:
    """A node Function whose last ``parameters`` inputs are data (inertial parameters,
    a crossing's null vectors), not decision variables: CasADi is told they are not
    differentiated, so their Jacobian blocks are neither built nor compiled (PAMINSA's
    86 inertial parameters would otherwise make its node derivatives 2.5x slower)."""
    return ca.Function(name, inputs, outputs,
                       {"is_diff_in": [True] * (len(inputs) - parameters) + [False] * parameters})


def interior_states(x, xd, xdd, jerk, h, points: int):
    """The states at ``points`` equally spaced points inside each of K intervals (exact:
    the interval's cubic), for a node Function mapped over them.

    ``x, xd, xdd`` (dim, K) at the intervals' starts, ``jerk`` (dim, K), ``h`` (1, K).
    Returns ``(x, xd, xdd)`` at the points, each (dim, points · K), interval by interval
    (the points of interval 0, then those of interval 1 …). One node Function, compiled or
    not, serves every density and every interval this way.
    """
    K = x.shape[1]
    h = ca.repmat(h, x.shape[0], 1)
    at = [advance(x, xd, xdd, jerk, r / (points + 1) * h) for r in range(1, points + 1)]
    order = [r * K + j for j in range(K) for r in range(points)]  # interval-major columns
    return tuple(ca.horzcat(*[state[k] for state in at])[:, order] for k in range(3))


def inside_interval(node: ca.Function, points: int, shared: int = 0) -> ca.Function:
    """``node(x, xd, xdd, *extra, *parameters)`` at ``points`` equally spaced points inside
    an interval.

    Returns a Function of ``(x, xd, xdd, jerk, h, *extra, *parameters)``: each extra input
    with one column per point, the last ``shared`` inputs (parameters: inertial,
    crossing data) the same at every point; each output is the node's, one column per
    point side by side (so that, mapped over K intervals, it has ``points · K`` columns).
    """
    dim = node.size1_in(0)
    kind = ca.SX if node.is_a("SXFunction") else ca.MX  # (MX: an implicit function inside)
    x, xd, xdd, jerk = (kind.sym(k, dim) for k in ("x", "xd", "xdd", "jerk"))
    h = kind.sym("h")
    last = node.n_in() - shared
    extra = [kind.sym(f"extra{i}", node.size1_in(i), points) for i in range(3, last)]
    fixed = [kind.sym(node.name_in(i), node.sparsity_in(i)) for i in range(last, node.n_in())]
    outs = [node(*advance(x, xd, xdd, jerk, r / (points + 1) * h), *(e[:, r - 1] for e in extra),
                 *fixed) for r in range(1, points + 1)]
    outs = [out if isinstance(out, (list, tuple)) else [out] for out in outs]
    return node_function(f"{node.name()}_inside{points}", [x, xd, xdd, jerk, h, *extra, *fixed],
                         [ca.horzcat(*[out[k] for out in outs]) if points else
                          kind(node.size1_out(k), 0) for k in range(node.n_out())], shared)


class Transcription:
    """Decision layout, constraints and IPOPT for one node grid of one problem.

    Parameters
    ----------
    name : str
        Names the NLP.
    dim : int
        Size of the coordinate vector.
    grid : NodeGrid
    extra : sequence of (str, int, int), optional
        Further decision blocks ``(name, rows, cols)`` (crossing directions, λ …).
    """

    def __init__(self, name: str, dim: int, grid: NodeGrid,
                 extra: Sequence[tuple[str, int, int]] = ()) -> None:
        self._started = time.perf_counter()
        self.name, self.dim, self.grid = name, dim, grid
        layout = self.layout = Layout()
        for p, N in enumerate(grid.split):
            for block in ("x", "xd", "xdd"):
                layout.add(f"{block}{p}", dim, N + 1)
            layout.add(f"jerk{p}", dim, N)
            layout.add(f"h{p}", 1, N)
        for block, rows, cols in extra:
            layout.add(block, rows, cols)
        self.w = ca.MX.sym("w", layout.size)
        self.lbw, self.ubw = np.full(layout.size, -np.inf), np.full(layout.size, np.inf)
        self._g: list[Any] = []
        self._lbg: list[np.ndarray] = []
        self._ubg: list[np.ndarray] = []
        self.names: list[tuple[str, int]] = []
        step = _cubic_step(dim)
        self.phases: list[Phase] = []
        for p, fractions in enumerate(grid.fractions):
            f = np.asarray(fractions)
            X, Xd, Xdd = (self.get(f"{k}{p}") for k in ("x", "xd", "xdd"))
            J, H = self.get(f"jerk{p}"), self.get(f"h{p}")
            self.lbw[layout.span(f"h{p}")] = MIN_STEP * f
            if f.size > 1:  # h_j / f_j equal along the phase (rows h_{j+1} − h_j if uniform)
                self.constrain(H[:, 1:] - H[:, :-1] * ca.DM(f[1:] / f[:-1]).T, 0, 0, f"steps{p}")
            nxt = step.map(f.size)(X[:, :-1], Xd[:, :-1], Xdd[:, :-1], J, H)
            self.constrain(ca.vertcat(X[:, 1:], Xd[:, 1:], Xdd[:, 1:]) - nxt, 0, 0, f"dynamics{p}")
            self.phases.append(Phase(X, Xd, Xdd, J, H, H[:, 0] / f[0], f))
        self._solvers: dict[tuple[bool, bool], Any] = {}
        #: One per solver that reports its iterations: CasADi needs each kept alive.
        self._callbacks: dict[tuple[bool, bool], Iterations] = {}
        self._outputs: dict[str, Any] = {}
        self._objective: Any = 0
        self._torque_nodes: list[Any] = []
        self._options: dict[str, Any] = {}
        self.build_time = 0.0  #: s, from here to close()

    # ------------------------------------------------------------------ building

    def get(self, block: str):
        return self.layout.get(self.w, block)

    def constrain(self, expr, lo, hi, name: str) -> None:
        """``lo ≤ expr ≤ hi`` (broadcast), a block of rows named ``name``."""
        expr = ca.vec(expr)
        k = expr.numel()
        if k == 0:
            return
        self._g.append(expr)
        self._lbg.append(np.broadcast_to(lo, (k,)).astype(float))
        self._ubg.append(np.broadcast_to(hi, (k,)).astype(float))
        self.names.append((name, k))

    def bound(self, block: str, lo, hi) -> None:
        """Bounds on a decision block."""
        span = self.layout.span(block)
        self.lbw[span], self.ubw[span] = lo, hi

    def off_locus(self, p: int) -> slice:
        """The nodes of phase ``p`` that are not crossing nodes (a phase ends and the next
        starts on the locus)."""
        first = 1 if p > 0 else 0
        last = self.phases[p].N if p < len(self.phases) - 1 else self.phases[p].N + 1
        return slice(first, last)

    def stitch(self, p: int) -> None:
        """Phase ``p + 1`` starts where ``p`` ends, with the same jerk on both sides of the
        crossing node (so the torque's one-sided limits agree)."""
        a, b = self.phases[p], self.phases[p + 1]
        for name, left, right in (("x", a.X, b.X), ("xd", a.Xd, b.Xd), ("xdd", a.Xdd, b.Xdd)):
            self.constrain(right[:, 0] - left[:, -1], 0, 0, f"continuity_{name}{p}")
        self.constrain(a.J[:, -1] - b.J[:, 0], 0, 0, f"jerk_continuity{p}")

    def fix_ends(self, start: Sequence[Any], end: Sequence[Any]) -> None:
        """Values of (coordinate, rate, acceleration) at the start and the end; ``None``
        leaves one free."""
        first, last = self.phases[0], self.phases[-1]
        for where, values, phase, k in (("start", start, first, 0), ("end", end, last, -1)):
            for name, value, block in zip(("x", "xd", "xdd"), values,
                                          (phase.X, phase.Xd, phase.Xdd)):
                if value is not None:
                    self.constrain(block[:, k], value, value, f"{where}_{name}")

    def expose(self, name: str, expr) -> None:
        """Name an expression of the decision vector, to be read from a solution."""
        self._outputs[name] = ca.Function(name, [self.w], [expr])

    def output(self, name: str, w: np.ndarray) -> np.ndarray:
        return np.asarray(self._outputs[name](w))

    @property
    def duration(self):
        return sum(phase.T for phase in self.phases)

    # ------------------------------------------------------------------ solving

    def account(self, phase: Phase, terms: Sequence[Any], tau_nodes: Sequence[Any], first: bool) -> None:
        """Add a phase's objective terms, and its efforts at its nodes (``tau_nodes``, one
        block per run of nodes, the crossing nodes' one-sided limits included) to the
        motion's; a phase after the first starts on the crossing node that ended the one
        before, counted once."""
        self._objective += sum(term.cost(PhaseValues(phase.T, phase.H, phase.J, ca.horzcat(*tau_nodes)))
                               for term in terms)
        self._torque_nodes.extend(tau_nodes if first else tau_nodes[1:])

    def close(self, final_time: float | None, options: dict[str, Any]) -> None:
        """The last rows (a fixed duration) and IPOPT's options: the NLP is complete."""
        if final_time is not None:
            self.constrain(self.duration, final_time, final_time, "final_time")
        self.expose("tau", ca.horzcat(*self._torque_nodes))
        self._options = ipopt_options(options)
        self.build_time = time.perf_counter() - self._started

    def _solver(self, warm: bool):
        """IPOPT on this NLP, made once (and once more with warm-start options, and with
        the iteration callback where progress is shown); the time it takes counts as
        building."""
        key = (warm, progress.shown())
        if key not in self._solvers:
            started = time.perf_counter()
            g = ca.vertcat(*self._g)
            nlp = {"x": self.w, "f": self._objective, "g": g}
            options = {**self._options, **(WARM_OPTIONS if warm else {})}
            if key[1]:
                self._callbacks[key] = Iterations(f"{self.name}_iterations{len(self._callbacks)}",
                                                   self.w.numel(), g.numel())
                options["iteration_callback"] = self._callbacks[key]
            self._solvers[key] = ca.nlpsol(f"{self.name}{'_warm' if warm else ''}", "ipopt",
                                           nlp, options)
            self.build_time += time.perf_counter() - started
        return self._solvers[key]

    def solve(self, w0: np.ndarray, warm: dict[str, np.ndarray] | None = None) -> SolverOutcome:
        """Run IPOPT from ``w0`` (or from a warm start's primal and dual values)."""
        solver = self._solver(warm is not None)
        callback = self._callbacks.get((warm is not None, progress.shown()))
        started = time.perf_counter()
        args = {"x0": w0, "lbx": self.lbw, "ubx": self.ubw,
                "lbg": np.concatenate(self._lbg), "ubg": np.concatenate(self._ubg)}
        if warm is not None:
            args.update(x0=warm["x"], lam_x0=warm["lam_x"], lam_g0=warm["lam_g"])
        with progress.task(f"IPOPT, {self.grid.intervals} intervals", unit="it") as task:
            if callback is not None:
                callback.task = task
            solution = solver(**args)
            if callback is not None:
                callback.task = None
        solve_time = time.perf_counter() - started
        stats = solver.stats()
        text = stats.get("return_status", "unknown")
        w = np.asarray(solution["x"]).ravel()
        # Only a converged solve counts ("Solved_To_Acceptable_Level" may leave the
        # constraints violated by 1e-2); only IPOPT's proof counts as infeasibility.
        if text == "Solve_Succeeded":
            status, message = OcpStatus.SOLVED, f"IPOPT: {text}"
        elif text == "Infeasible_Problem_Detected":
            status = OcpStatus.INFEASIBLE
            message = f"the problem is infeasible (IPOPT: {text}){self._violated(solution)}"
        else:
            status = OcpStatus.FAILED
            message = f"the solver failed (IPOPT: {text}){self._violated(solution)}"
        return SolverOutcome(status, text, message, w, np.asarray(solution["lam_x"]).ravel(),
                             np.asarray(solution["lam_g"]).ravel(), float(solution["f"]),
                             int(stats.get("iter_count", -1)), solve_time)

    def _violated(self, solution) -> str:
        """The inequality groups (limits, signs of det A and det B …) at or beyond their
        bounds at IPOPT's last iterate, worst first: what made the problem infeasible.
        Rows are scaled by their limits, so the excesses compare."""
        g = np.asarray(solution["g"]).ravel()
        lo, hi = np.concatenate(self._lbg), np.concatenate(self._ubg)
        groups: dict[str, list[float]] = {}
        start = 0
        for name, k in self.names:
            rows = slice(start, start + k)
            start += k
            inequality = lo[rows] < hi[rows]
            if not inequality.any():
                continue
            excess = np.maximum(lo[rows] - g[rows], g[rows] - hi[rows])[inequality]
            active = int(np.count_nonzero(excess > -1e-6))
            if active:
                group = groups.setdefault(re.sub(r"[\d.]+$", "", name), [0, -np.inf])
                group[0] += active
                group[1] = max(group[1], float(excess.max()))
        if not groups:
            return ""
        top = sorted(groups.items(), key=lambda kv: (-kv[1][1], -kv[1][0]))[:3]
        return "; at or over their bounds: " + ", ".join(
            f"{name} ({count} rows, by up to {max(excess, 0.0):.3g})" for name, (count, excess) in top)

    # ------------------------------------------------------------------ reading

    def phase_durations(self, w: np.ndarray) -> np.ndarray:
        return np.array([self.layout.read(w, f"h{p}")[0, 0] / ph.fractions[0]
                         for p, ph in enumerate(self.phases)])

    def pieces(self, w: np.ndarray) -> tuple[tuple[float, ...], np.ndarray, dict[str, np.ndarray]]:
        """The exact cubic pieces of the solution.

        Returns
        -------
        breaks : tuple of float
            Shape (intervals + 1,).
        coefficients : ndarray
            ``c0 + c1 τ + c2 τ² + c3 τ³`` per interval and coordinate. Shape
            (intervals, 4, dim).
        nodes : dict
            ``t`` (K,) and ``coordinate, rate, acceleration`` (K, dim), ``jerk``
            (K − 1, dim) at the K distinct nodes of the motion.
        """
        read = self.layout.read
        T = self.phase_durations(w)
        times = self.grid.node_times(T)
        pieces, t, values = [], [], {"coordinate": [], "rate": [], "acceleration": [], "jerk": []}
        for p in range(len(self.phases)):
            X, Xd, Xdd, J = (read(w, f"{k}{p}") for k in ("x", "xd", "xdd", "jerk"))
            pieces.append(np.stack([X[:, :-1].T, Xd[:, :-1].T, Xdd[:, :-1].T / 2, J.T / 6], axis=1))
            keep = slice(0, None) if p == 0 else slice(1, None)
            t.append(times[p][keep])
            for key, block in (("coordinate", X), ("rate", Xd), ("acceleration", Xdd)):
                values[key].append(block.T[keep])
            values["jerk"].append(J.T)
        breaks = tuple(np.concatenate(t))
        nodes = {"t": np.asarray(breaks), **{k: np.concatenate(v) for k, v in values.items()}}
        return breaks, np.concatenate(pieces), nodes

    def result(self, outcome: SolverOutcome, problem, motion, crossing_poses) -> OcpResult:
        """The problem's result from IPOPT's outcome; ``motion(breaks, coefficients)``
        gives its ``(law, trajectory)`` from the cubic pieces, called only if it converged
        (else both are None)."""
        breaks, coefficients, nodes = self.pieces(outcome.w)
        law = trajectory = None
        if outcome.status is OcpStatus.SOLVED:
            law, trajectory = motion(breaks, coefficients)
        T = self.phase_durations(outcome.w)
        return OcpResult(
            status=outcome.status, success=outcome.status is OcpStatus.SOLVED,
            message=outcome.message, ipopt_status=outcome.ipopt_status,
            iterations=outcome.iterations, build_time=self.build_time,
            solve_time=outcome.solve_time, objective=outcome.objective, duration=float(T.sum()),
            phase_durations=T, law=law, trajectory=trajectory,
            nodes=OcpNodes(tau=self.output("tau", outcome.w).T, crossing_times=np.cumsum(T)[:-1],
                           crossing_poses=crossing_poses, **nodes),
            grid=self.grid, problem=problem,
            warm_start={"x": outcome.w, "lam_x": outcome.lam_x, "lam_g": outcome.lam_g},
        )

    def guess(self, w0: np.ndarray, p: int, t: np.ndarray, X, Xd, Xdd) -> None:
        """Put a guess sampled at phase ``p``'s node times ``t`` (values of shape
        (N + 1, dim)) into ``w0``; the jerk by differences, the steps from the times."""
        put = self.layout.put
        X, Xd, Xdd = (np.asarray(v, float).reshape(t.size, self.dim) for v in (X, Xd, Xdd))
        put(w0, f"x{p}", X.T)
        put(w0, f"xd{p}", Xd.T)
        put(w0, f"xdd{p}", Xdd.T)
        put(w0, f"jerk{p}", (np.diff(Xdd, axis=0) / np.diff(t)[:, None]).T)
        put(w0, f"h{p}", np.diff(t))
