"""Forward simulation through Type-2 singularities: the check the paper made with ADAMS.

The mechanism is integrated in its descriptor coordinates ``z = (x, q)`` with the
closure as a constraint (DESIGN.md §5) — a mechanism read from MJCF in all its joints
``z`` (the file's order), with its loops ``φ(z)`` as the constraint (``G = ∂φ/∂z``), the
torques on the actuated rows; here ``a = b``:

.. math::

    \\begin{bmatrix} M & -G^T \\\\ G & 0 \\end{bmatrix}
    \\begin{bmatrix} \\ddot z \\\\ \\lambda \\end{bmatrix} =
    \\begin{bmatrix} [0;\\ \\tau] - h \\\\ -c - 2a\\, G\\dot z - b^2 f \\end{bmatrix},

``G = [A, −B]`` keeps full row rank at Type-2 poses (while ``det B ≠ 0``), so the
integration runs straight through the locus. The last rows are Baumgarte's stabilised
constraint acceleration (``f`` the closure, ``c`` its bias); the drift ``max |f|`` is
reported. This index-1 system is solved for ``(z̈, λ)`` at every evaluation (the KKT
matrix stays regular on the locus) and integrated by CasADi's CVODES, the drive
references held over each controller period. CVODES restarts at every period (the torque
jumps there): its Adams method with functional iteration restarts cheaply, 4–10 times
faster than BDF with Newton's method on the shipped robots; BDF is the fallback, for a
stiff plant. Most of a run is then spent evaluating the right-hand side, which is one SX
Function (the KKT system solved symbolically) with the plant's inertial parameters as an
input, compiled to C and cached: a PAMINSA run of 2.3 s takes 1.6–2.3 s (12–22 s
interpreted, about 2 minutes with BDF).

Controllers: the planned torques fed forward, optionally plus joint-space PD, saturated
at the drives' limits. Perturbations, seeded and reproducible: a plant with other
parameters than the model the plan was made with, torque noise, an initial pose error.
Near a crossing, joint feedback cannot act along ``t_s`` (``q̇ = 0`` for that motion):
there the feed-forward does the work.
"""

from __future__ import annotations

import logging
import time
import weakref
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np

from ..compiled import compiled
from ..mechanism import DescriptorMechanism, Mechanism
from ..trajectory import Trajectory
from .common import (Controller, Perturbation, SimulationCase, SimulationFailure, SimulationResult,
                     drive_reference, finish)

__all__ = ["simulate", "DescriptorEngine"]

logger = logging.getLogger(__name__)


class _Plant:
    """The closed loop, integrated over the whole controller grid in one call.

    The references ``(τ_ff + noise, q_ref, q̇_ref)`` are piecewise constant over the
    controller periods (CasADi's integrator controls ``u``); the PD law and the
    saturation act on the plant's state inside the DAE. The right-hand side is one SX
    Function of the state, the controls and the parameters — the gains, the saturation and
    the plant's inertial parameters θ (so that a plant with other masses is the same
    Function) — compiled to C and cached when ``compile`` (CVODES spends most of a run in
    it), interpreted otherwise.
    """

    def __init__(self, mechanism: Mechanism, baumgarte: float, compile: bool = True):
        m, n = mechanism.m, mechanism.n
        F = mechanism.functions
        S = ca.SX
        if isinstance(mechanism, DescriptorMechanism):  # every joint a coordinate
            self._descriptor(mechanism, baumgarte, compile)
            return
        z, zd, zdd = S.sym("z", m + n), S.sym("zd", m + n), S.sym("zdd", m + n)
        # Per period: τ_ff + noise, and the reference's q, q̇, q̈ and time at its start.
        u = S.sym("u", 4 * n + 1)
        theta = S.sym("theta", len(mechanism.inertial_parameters))
        p = S.sym("p", 3 * n)  # kp, kd, τ_max
        t = S.sym("t")
        x, q, xd, qd = z[:m], z[m:], zd[:m], zd[m:]
        tau = _drive_law(u, p, t, q, qd, n)
        # W = M z̈ + h, linear in z̈ and in θ: M and h with θ as an input (M from the
        # Lagrangian: through a sub-assembly's Function calls, ∂W/∂z̈ would be a derivative
        # call per column and copy, PAMINSA's simulation 4.5x slower).
        M = F.inertial_mass_matrix(x, q, theta)
        wrench = F.inertial_wrench_calls if compile else F.inertial_wrench  # (calls: compiled)
        h = ca.vertcat(*wrench(x, xd, S.zeros(m), q, qd, S.zeros(n), theta))
        G = F.constraint_jacobian(x, q)
        f = F.closure(x, q)
        c = F.closure_bias(x, xd, q, qd)
        # The index-1 system solved for (z̈, λ): a KKT matrix that stays regular on the
        # Type-2 locus (G keeps full rank there).
        self._finish(mechanism, M, G, h, c, f, ca.vertcat(S.zeros(m), tau), z, zd, t, p, theta,
                     u, baumgarte, compile)

    def _descriptor(self, mechanism: DescriptorMechanism, baumgarte: float, compile: bool):
        """The same DAE for a mechanism in descriptor form: ``z`` all its joints, the
        constraint its loops ``φ(z)``, the torques on the actuated rows."""
        F, S = mechanism.functions, ca.SX
        n, k, N = mechanism.n, mechanism.k, mechanism.n + mechanism.k
        act, pas = mechanism.actuated_index.tolist(), mechanism.passive_index.tolist()
        z, zd, zdd = S.sym("z", N), S.sym("zd", N), S.sym("zdd", N)
        u, p, t = S.sym("u", 4 * n + 1), S.sym("p", 3 * n), S.sym("t")
        theta = S.sym("theta", len(mechanism.inertial_parameters))
        tau = _drive_law(u, p, t, z[act], zd[act], n)
        none = S.zeros(mechanism.m)  # (the platform coordinates are outputs here)
        W_p, W_b = F.inertial_wrench(none, none, none, z, zd, zdd, theta)
        W, force = S.zeros(N), S.zeros(N)
        W[pas], W[act], force[act] = W_p, W_b, tau
        M = ca.jacobian(W, zdd)
        G = F.G(none, z)
        self._finish(mechanism, M, G, ca.substitute(W, zdd, S.zeros(N)),
                     ca.jtimes(ca.mtimes(G, zd), z, zd), F.closure(none, z)[:k], force, z, zd, t,
                     p, theta, u, baumgarte, compile)

    def _finish(self, mechanism, M, G, h, c, f, force, z, zd, t, p, theta, u, baumgarte, compile):
        """The index-1 system ``(z̈, λ)`` with Baumgarte's terms, as the integrator's DAE."""
        S, rows, a = ca.SX, G.size1(), baumgarte
        # The index-1 system solved for (z̈, λ): a KKT matrix that stays regular on the
        # Type-2 locus (G keeps full rank there).
        kkt = ca.blockcat([[M, -G.T], [G, S.zeros(rows, rows)]])
        rhs = ca.vertcat(force - h, -c - 2 * a * ca.mtimes(G, zd) - a**2 * f)
        ode = ca.vertcat(zd, ca.solve(kkt, rhs)[: z.numel()])
        none = S(0, 1)
        dae = ca.Function("plant_ode", [t, ca.vertcat(z, zd), none, ca.vertcat(p, theta), u],
                          [ode] + [none] * (len(ca.dyn_out()) - 1), ca.dyn_in(), ca.dyn_out())
        self.compilation = None
        if compile:  # an integrator asks for a Jacobian at set-up; Adams never uses it
            dae, self.compilation = compiled(dae, derivatives=False, finite_differences=True)
        self.dae = dae
        self.theta = np.array(list(mechanism.inertial_parameters.values()), dtype=float)

    def states(self, mechanism, out: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """The integrated states as ``(x, q, ẋ, q̇)`` rows, and a descriptor plant's
        configurations (None otherwise)."""
        if not isinstance(mechanism, DescriptorMechanism):
            return out, None
        N, act = mechanism.n + mechanism.k, mechanism.actuated_index
        z, zd = out[:, :N], out[:, N:]
        x = np.atleast_2d(mechanism.platform(z))
        J = np.asarray(mechanism.functions.J.map(len(z))(x.T, z.T), float)  # (N, N·K) blocks
        xd = np.einsum("kij,kj->ki", J.reshape(N, len(z), N).transpose(1, 0, 2), zd)[:, mechanism.k:]
        return np.hstack([x, z[:, act], xd, zd[:, act]]), z

    @classmethod
    def of(cls, mechanism: Mechanism, baumgarte: float, compile: bool) -> "_Plant":
        """The plant of ``mechanism``, built once (its runs differ in grid, tolerance and
        method, which only the integrator depends on)."""
        built = _PLANTS.setdefault(mechanism, {})
        if (baumgarte, compile) not in built:
            built[baumgarte, compile] = cls(mechanism, baumgarte, compile)
        return built[baumgarte, compile]

    def integrator(self, grid: np.ndarray, tolerance: float, method: str) -> ca.Function:
        """CVODES over the controller grid with the given method and tolerance."""
        options = {"abstol": tolerance, "reltol": tolerance, "max_num_steps": 200000,
                   "disable_internal_warnings": True}
        if method == "adams":  # cheap restarts at every controller period (module doc)
            options.update(linear_multistep_method="adams", nonlinear_solver_iteration="functional")
        return ca.integrator("plant", "cvodes", self.dae, float(grid[0]), list(grid[1:]), options)


#: Each mechanism's plant (a mechanism is immutable: its Functions are fixed at derivation).
_PLANTS: "weakref.WeakKeyDictionary[Mechanism, dict]" = weakref.WeakKeyDictionary()


def _drive_law(u, p, t, q, qd, n: int):
    """The torque the drives apply: feed-forward plus PD on the reference moving within
    the period (2nd order from its start, so that the PD acts on the tracking error, not
    on the time since the last sample), saturated."""
    kp, kd, limit = p[:n], p[n : 2 * n], p[2 * n :]
    elapsed = t - u[4 * n]
    q_ref = u[n : 2 * n] + u[2 * n : 3 * n] * elapsed + 0.5 * u[3 * n : 4 * n] * elapsed**2
    qd_ref = u[2 * n : 3 * n] + u[3 * n : 4 * n] * elapsed
    tau = u[:n] + kp * (q_ref - q) + kd * (qd_ref - qd)
    return ca.fmin(limit, ca.fmax(-limit, tau))


def simulate(
    plant: Mechanism,
    trajectory: Trajectory,
    model: Mechanism | None = None,
    controller: Controller | None = None,
    perturbation: Perturbation | None = None,
    passive: bool = False,
    duration: float | None = None,
    tolerance: float | None = None,
    baumgarte: float = 20.0,
    integrator_tolerance: float = 1e-13,
    start_time: float = 0.0,
    compile: bool = True,
) -> SimulationResult:
    """Simulate a plant following a planned trajectory (or moving freely).

    Parameters
    ----------
    plant : Mechanism
        The mechanism simulated (perhaps with other parameters than the model).
    trajectory : Trajectory
        The plan: the initial state and, through the model, the feed-forward torques.
    model : Mechanism, optional
        The mechanism the plan and the controller believe in; the plant by default.
    controller : Controller, optional
        Feed-forward only, no saturation, 1 ms period by default.
    perturbation : Perturbation, optional
    passive : bool, optional
        Apply no torque at all (energy is then conserved): the plan gives only the
        initial state.
    duration : float, optional
        Simulated time, s; the plan's duration by default.
    tolerance : float, optional
        Largest deviation for success (m, angles scaled as in ``max_deviation``); success
        is then also reported.
    baumgarte : float, optional
        Baumgarte's constants ``a = b``, 1/s.
    integrator_tolerance : float, optional
        CVODES's absolute and relative tolerances. The feed-forward runs through the locus
        amplify integration error: on the 5R's paper's-method run the deviation is 0.040 µm
        converged, 0.042 µm at 1e-13 (Adams), 0.23 µm at 1e-12, 2.0 µm at 1e-10.
    start_time : float, optional
        Start from the plan's state at this time (e.g. a passive run already moving).
    compile : bool, optional
        Compile the right-hand side to C, cached on disk with the inertial parameters as
        an input (a plant with other masses hits the cache): runs 1.2–1.7× faster on the
        5R, 8–9× on PAMINSA; the first compile takes 0.2 s on the 5R, about 12 s on
        PAMINSA. Interpreted if False, with no C compiler or no writable cache folder.

    Returns
    -------
    SimulationResult
    """
    case = SimulationCase(trajectory, plant, model=model, controller=controller or Controller(),
                          perturbation=perturbation or Perturbation(), passive=passive,
                          start_time=start_time, duration=duration, tolerance=tolerance)
    return DescriptorEngine(integrator_tolerance, baumgarte, compile).run(case)


def _run(case: SimulationCase, baumgarte: float, integrator_tolerance: float,
         compile: bool) -> SimulationResult:
    """:meth:`DescriptorEngine.run`: the case's drive references, CVODES, the metrics."""
    start = time.perf_counter()
    plant = case.plant
    reference = drive_reference(case)
    t = reference.t
    steps = len(t) - 1
    controls = np.hstack([reference.feedforward, reference.q[:-1], reference.qd[:-1],
                          reference.qdd[:-1], t[:-1, None]]).T  # (4n + 1, steps)
    parameters = np.concatenate([reference.kp, reference.kd, reference.limit])
    # A descriptor plant's state: all its joints and their rates.
    state = reference.state if reference.start_configuration is None else reference.start_configuration
    # The torque jumps at period boundaries; should CVODES fail there (or the Adams
    # method on a stiff plant), retry with BDF, then looser (what was used is reported).
    # (BDF's rungs as before Adams became the default: down to 1e-6 whatever is asked.)
    attempts = [("adams", integrator_tolerance), ("bdf", max(integrator_tolerance, 1e-10)),
                ("bdf", max(100 * integrator_tolerance, 1e-8)),
                ("bdf", max(1e4 * integrator_tolerance, 1e-6))]
    dae = _Plant.of(plant, baumgarte, compile)
    for method, used_tolerance in attempts:
        try:
            out = dae.integrator(t, used_tolerance, method)(
                x0=state, p=np.concatenate([parameters, dae.theta]), u=controls)
            break
        except RuntimeError as exc:
            failure = str(exc).splitlines()[-1][:160]
            logger.info("CVODES (%s) failed at tolerance %g: %s", method, used_tolerance, failure)
    else:
        raise SimulationFailure(
            f"the integrator failed down to tolerance {used_tolerance:g} (a torque jump it "
            f"cannot step over, or a Type-1 singularity of the plant): {failure}"
        )
    states, configurations = dae.states(plant, np.vstack([state, np.asarray(out["xf"], dtype=float).T]))
    m, n = plant.m, plant.n  # state rows: x, q, ẋ, q̇; the torque at each period's start
    applied = reference.torque(np.arange(steps), t[:-1], states[:-1, m:m + n],
                               states[:-1, 2 * m + n:])
    result = finish(case, reference, states, applied, start, DescriptorEngine.name,
                    configurations=configurations, integrator_tolerance=used_tolerance,
                    integrator_method=method)
    logger.info("simulated %.3g s in %d steps: max deviation %.3g", t[-1] - t[0], steps,
                result.max_deviation)
    return result


@dataclass(frozen=True)
class DescriptorEngine:
    """The built-in engine: the descriptor form integrated by CVODES (module doc).

    Attributes
    ----------
    integrator_tolerance : float
        CVODES's tolerances (see :func:`simulate`).
    baumgarte : float
        Baumgarte's constants, 1/s.
    compile : bool
        The right-hand side compiled to C and cached (see :func:`simulate`).
    """

    integrator_tolerance: float = 1e-13
    baumgarte: float = 20.0
    compile: bool = True
    name: ClassVar[str] = "descriptor"

    def run(self, case: SimulationCase) -> SimulationResult:
        return _run(case, self.baumgarte, self.integrator_tolerance, self.compile)


