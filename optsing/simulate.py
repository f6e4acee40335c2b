"""Forward simulation through Type-2 singularities: the check the paper made with ADAMS.

The mechanism is integrated in its descriptor coordinates ``z = (x, q)`` with the
closure as a constraint (DESIGN.md §5):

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
faster than BDF with Newton's method on the shipped robots (a PAMINSA run of 2.3 s: 11 s
against about 2 minutes); BDF is the fallback, for a stiff plant.

Controllers: the planned torques fed forward, optionally plus joint-space PD, saturated
at the drives' limits. Perturbations, seeded and reproducible: a plant with other
parameters than the model the plan was made with, torque noise, an initial pose error.
Near a crossing, joint feedback cannot act along ``t_s`` (``q̇ = 0`` for that motion):
there the feed-forward does the work.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Callable, ClassVar, Protocol, Sequence

import casadi as ca
import numpy as np

from .errors import InputError, OptsingError
from .mechanism import Mechanism
from .trajectory import Trajectory

__all__ = ["Controller", "Perturbation", "SimulationResult", "SimulationFailure", "simulate",
           "feedforward_torque", "SimulationCase", "Engine", "DescriptorEngine", "ENGINES"]

logger = logging.getLogger(__name__)


class SimulationFailure(OptsingError):
    """The integrator failed (e.g. the plant reached a Type-1 singularity)."""


@dataclass(frozen=True)
class Controller:
    """Feed-forward of the planned torques, plus joint PD if gains are given.

    Attributes
    ----------
    kp, kd : sequence of float or None
        Joint-space proportional (N·m/rad) and derivative (N·m·s/rad) gains; None for
        pure feed-forward.
    torque_limit : sequence of float or None
        Saturation ``|τ_i| ≤ τ_max,i`` of the applied torque.
    dt : float
        Controller period, s: the torque is held over each period.
    """

    kp: tuple[float, ...] | None = None
    kd: tuple[float, ...] | None = None
    torque_limit: tuple[float, ...] | None = None
    dt: float = 1e-3

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise InputError("the controller period dt must be positive")
        if (self.kp is None) != (self.kd is None):
            raise InputError("give both PD gains kp and kd, or neither")


@dataclass(frozen=True)
class Perturbation:
    """Seeded perturbations of a run.

    Attributes
    ----------
    torque_noise : float
        Standard deviation of white noise added to each applied torque (per controller
        period), in the drives' units.
    initial_pose_error : sequence of float or None
        Offset of the initial platform pose, shape (m,); the joints follow by IK.
    seed : int
    """

    torque_noise: float = 0.0
    initial_pose_error: tuple[float, ...] | None = None
    seed: int = 0


@dataclass(frozen=True)
class SimulationResult:
    """A simulated motion and its metrics.

    Attributes
    ----------
    t : ndarray
        Shape (K,).
    x, q : ndarray
        Simulated platform pose and joints. Shapes (K, m), (K, n).
    xd, qd : ndarray
        Their rates.
    x_planned : ndarray
        The plan at the same times. Shape (K, m).
    tau_applied, tau_planned : ndarray
        Torque applied at the start of each period (after PD, saturation and noise; with
        PD it varies within the period) and the planned feed-forward. Shape (K-1, n).
    max_deviation, final_deviation : float
        Deviation from the plan: the norm of ``x − x_plan`` with angles scaled by the
        mechanism's characteristic length (:attr:`Mechanism.coordinate_scale`), so m.
    drift : float
        Largest closure residual ``max |f(x, q)|``.
    energy_error : float or None
        For a passive run (no torque), the largest change of the mechanical energy
        relative to the largest kinetic energy of the run (a potential's offset is
        arbitrary).
    final_mode_planned : bool
        Whether the platform ends on the planned side of the Type-2 locus (sign of det A).
    success : bool or None
        Ends in the planned mode and deviates less than the tolerance (None: no tolerance).
    integrator_tolerance : float
        The CVODES tolerance used.
    integrator_method : str
        CVODES's method used: ``"adams"`` (the default) or ``"bdf"`` (its fallback).
    wall_time : float
        Seconds spent.
    engine : str
        The engine that simulated it (:data:`ENGINES`).
    """

    t: np.ndarray
    x: np.ndarray
    q: np.ndarray
    xd: np.ndarray
    qd: np.ndarray
    x_planned: np.ndarray
    tau_applied: np.ndarray
    tau_planned: np.ndarray
    max_deviation: float
    final_deviation: float
    drift: float
    energy_error: float | None
    final_mode_planned: bool
    success: bool | None
    integrator_tolerance: float = 0.0
    integrator_method: str = ""
    wall_time: float = field(default=0.0)
    engine: str = ""

    def metrics(self) -> dict:
        return {
            "max_deviation": self.max_deviation,
            "final_deviation": self.final_deviation,
            "constraint_drift": self.drift,
            "energy_error": self.energy_error,
            "final_assembly_mode": "planned" if self.final_mode_planned else "other",
            "success": self.success,
            "integrator_tolerance": self.integrator_tolerance,
            "integrator_method": self.integrator_method,
            "wall_time": self.wall_time,
            "engine": self.engine,
        }


def feedforward_torque(model: Mechanism, trajectory: Trajectory, t: np.ndarray) -> np.ndarray:
    """The planned torques at times ``t`` from the model's inverse dynamics.

    Where a time falls (numerically) on the Type-2 locus the inverse dynamics is
    undefined; the value there is interpolated from the finite neighbours (the plan is
    meant to be bounded there; an unbounded plan saturates anyway).
    """
    motion = model.inverse_dynamics_along(trajectory, t)
    tau = motion.tau.copy()
    bad = ~np.all(np.isfinite(tau), axis=1)
    if bad.any() and (~bad).any():
        for i in range(tau.shape[1]):
            tau[bad, i] = np.interp(t[bad], t[~bad], tau[~bad, i])
    return tau


class _Plant:
    """The closed loop, integrated over the whole controller grid in one call.

    The references ``(τ_ff + noise, q_ref, q̇_ref)`` are piecewise constant over the
    controller periods (CasADi's integrator controls ``u``); the PD law and the
    saturation act on the plant's state inside the DAE.
    """

    def __init__(self, mechanism: Mechanism, grid: np.ndarray, baumgarte: float, tolerance: float,
                 method: str = "adams"):
        m, n = mechanism.m, mechanism.n
        F = mechanism.functions
        z, zd = ca.MX.sym("z", m + n), ca.MX.sym("zd", m + n)
        # Per period: τ_ff + noise, and the reference's q, q̇, q̈ and time at its start.
        u = ca.MX.sym("u", 4 * n + 1)
        p = ca.MX.sym("p", 3 * n)  # kp, kd, τ_max
        t = ca.MX.sym("t")
        x, q, xd, qd = z[:m], z[m:], zd[:m], zd[m:]
        kp, kd, limit = p[:n], p[n : 2 * n], p[2 * n :]
        # The reference moves within the period (2nd order from its start), so that the
        # PD acts on the tracking error, not on the time since the last sample.
        elapsed = t - u[4 * n]
        q_ref = u[n : 2 * n] + u[2 * n : 3 * n] * elapsed + 0.5 * u[3 * n : 4 * n] * elapsed**2
        qd_ref = u[2 * n : 3 * n] + u[3 * n : 4 * n] * elapsed
        tau = u[:n] + kp * (q_ref - q) + kd * (qd_ref - qd)
        tau = ca.fmin(limit, ca.fmax(-limit, tau))
        M = F.mass_matrix(x, q)
        h = F.dynamic_bias(x, xd, q, qd)
        G = F.constraint_jacobian(x, q)
        f = F.closure(x, q)
        c = F.closure_bias(x, xd, q, qd)
        a = b = baumgarte
        # The index-1 system solved for (z̈, λ): a KKT matrix that stays regular on the
        # Type-2 locus (G keeps full rank there).
        kkt = ca.blockcat([[M, -G.T], [G, ca.MX.zeros(m, m)]])
        rhs = ca.vertcat(ca.vertcat(ca.MX.zeros(m), tau) - h,
                         -c - 2 * a * ca.mtimes(G, zd) - b**2 * f)
        zdd = ca.solve(kkt, rhs)[: m + n]
        ode = {"t": t, "x": ca.vertcat(z, zd), "p": p, "u": u, "ode": ca.vertcat(zd, zdd)}
        options = {"abstol": tolerance, "reltol": tolerance, "max_num_steps": 200000,
                   "disable_internal_warnings": True}
        if method == "adams":  # cheap restarts at every controller period (module doc)
            options.update(linear_multistep_method="adams", nonlinear_solver_iteration="functional")
        self.run = ca.integrator("plant", "cvodes", ode, float(grid[0]), list(grid[1:]), options)
        self.torque = ca.Function("applied", [t, ca.vertcat(z, zd), u, p], [tau])
        self.m, self.n = m, n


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
        converged, 0.041 µm at 1e-13 (Adams), 0.23 µm at 1e-12, 2.0 µm at 1e-10.
    start_time : float, optional
        Start from the plan's state at this time (e.g. a passive run already moving).

    Returns
    -------
    SimulationResult
    """
    start = time.perf_counter()
    model = model or plant
    controller = controller or Controller()
    perturbation = perturbation or Perturbation()
    if plant.m != model.m or trajectory.dof != plant.m:
        raise InputError("the plant, the model and the trajectory must have the same coordinates")
    rng = np.random.default_rng(perturbation.seed)
    t0 = float(start_time)
    if not 0.0 <= t0 < trajectory.duration:
        raise InputError(f"start_time must lie in [0, {trajectory.duration}), got {start_time}")
    T = float(duration if duration is not None else trajectory.duration - t0)
    steps = max(1, int(round(T / controller.dt)))
    dt = T / steps
    t = t0 + np.linspace(0.0, T, steps + 1)
    t_plan = np.minimum(t, trajectory.duration)
    x_plan = np.atleast_2d(trajectory(t_plan))
    q_plan = model.joint_path(x_plan)
    xd_plan, xdd_plan = (np.atleast_2d(trajectory(t_plan, k)) for k in (1, 2))
    qd_plan = model.joint_velocity(x_plan, xd_plan, q_plan)
    qdd_plan = model.joint_acceleration(x_plan, xd_plan, xdd_plan, q_plan)
    tau_plan = np.zeros((steps, plant.n))
    if not passive:
        # The torque held over a period is the plan's at its middle (past the plan's end:
        # its final value).
        mid = np.minimum(t[:-1] + 0.5 * dt, trajectory.duration)
        tau_plan = feedforward_torque(model, trajectory, mid)

    x0 = np.asarray(trajectory(t0), dtype=float)
    if perturbation.initial_pose_error is not None:
        x0 = x0 + np.asarray(perturbation.initial_pose_error, dtype=float)
    q0 = plant.inverse_kinematics(x0)
    xd0 = np.asarray(trajectory(t0, 1), dtype=float)
    qd0 = plant.joint_velocity(x0, xd0, q0)
    state = np.concatenate([x0, q0, xd0, qd0])

    m, n = plant.m, plant.n
    big = 1e12  # "no saturation"
    limit = np.full(n, big) if controller.torque_limit is None else np.broadcast_to(
        np.asarray(controller.torque_limit, float), (n,))
    gains = (np.zeros(n), np.zeros(n)) if controller.kp is None else (
        np.broadcast_to(np.asarray(controller.kp, float), (n,)),
        np.broadcast_to(np.asarray(controller.kd, float), (n,)))
    feedforward = tau_plan.copy()
    if perturbation.torque_noise and not passive:
        feedforward += rng.normal(0.0, perturbation.torque_noise, feedforward.shape)
    if passive:
        gains, limit = (np.zeros(n), np.zeros(n)), np.zeros(n)
    controls = np.hstack([feedforward, q_plan[:-1], qd_plan[:-1], qdd_plan[:-1],
                          t[:-1, None]]).T  # (4n + 1, steps)
    parameters = np.concatenate([*gains, limit])
    # The torque jumps at period boundaries; should CVODES fail there (or the Adams
    # method on a stiff plant), retry with BDF, then looser (what was used is reported).
    # (BDF's rungs as before Adams became the default: down to 1e-6 whatever is asked.)
    attempts = [("adams", integrator_tolerance), ("bdf", max(integrator_tolerance, 1e-10)),
                ("bdf", max(100 * integrator_tolerance, 1e-8)),
                ("bdf", max(1e4 * integrator_tolerance, 1e-6))]
    for method, used_tolerance in attempts:
        dae = _Plant(plant, t, baumgarte, used_tolerance, method)
        try:
            out = dae.run(x0=state, p=parameters, u=controls)
            break
        except RuntimeError as exc:
            failure = str(exc).splitlines()[-1][:160]
            logger.info("CVODES (%s) failed at tolerance %g: %s", method, used_tolerance, failure)
    else:
        raise SimulationFailure(
            f"the integrator failed down to tolerance {used_tolerance:g} (a torque jump it "
            f"cannot step over, or a Type-1 singularity of the plant): {failure}"
        )
    states = np.vstack([state, np.asarray(out["xf"], dtype=float).T])
    applied = np.asarray(dae.torque.map(steps)(t[:-1].reshape(1, -1), states[:-1].T, controls,
                                               parameters), dtype=float).T

    x, q = states[:, :m], states[:, m : m + n]
    xd, qd = states[:, m + n : 2 * m + n], states[:, 2 * m + n :]
    deviation = np.linalg.norm((x - x_plan) * plant.coordinate_scale, axis=1)  # m, not m + rad
    drift = float(np.max(np.abs(np.atleast_2d(plant.closure(x, q)))))
    energy_error = None
    if passive:
        E = np.atleast_1d(plant.energy(x, xd, q, qd))
        zd = np.hstack([xd, qd])
        kinetic = 0.5 * np.einsum("ni,nij,nj->n", zd, np.asarray(plant.mass_matrix(x, q)), zd)
        energy_error = float(np.max(np.abs(E - E[0])) / max(kinetic.max(), 1e-300))
    planned_sign = np.sign(model.det_A(x_plan[-1], q_plan[-1]))
    final_sign = np.sign(plant.det_A(x[-1], q[-1]))
    final_mode = bool(planned_sign == final_sign)
    success = None
    if tolerance is not None:
        success = bool(final_mode and deviation.max() <= tolerance)
    logger.info("simulated %.3g s in %d steps: max deviation %.3g", T, steps, deviation.max())
    return SimulationResult(
        t=t, x=x, q=q, xd=xd, qd=qd, x_planned=x_plan, tau_applied=applied,
        tau_planned=tau_plan, max_deviation=float(deviation.max()),
        final_deviation=float(deviation[-1]), drift=drift, energy_error=energy_error,
        final_mode_planned=final_mode, success=success,
        integrator_tolerance=used_tolerance, integrator_method=method,
        wall_time=time.perf_counter() - start, engine=DescriptorEngine.name,
    )


@dataclass(frozen=True)
class SimulationCase:
    """What one run asks of a simulation engine.

    Attributes
    ----------
    plan : Trajectory
        The planned platform motion (its initial state; the feed-forward through the model).
    plant : Mechanism
        The true mechanism, simulated (perhaps with other parameters than the model).
    model : Mechanism or None
        The mechanism the plan and the controller believe in; the plant if None.
    controller : Controller
    perturbation : Perturbation
    passive : bool
        No torque at all: the plan gives only the initial state.
    start_time : float
        Start from the plan's state at this time, s.
    duration : float or None
        Simulated time, s; the rest of the plan if None.
    tolerance : float or None
        Largest deviation for success, m; no verdict if None.
    """

    plan: Trajectory
    plant: Mechanism
    model: Mechanism | None = None
    controller: Controller = Controller()
    perturbation: Perturbation = Perturbation()
    passive: bool = False
    start_time: float = 0.0
    duration: float | None = None
    tolerance: float | None = None


class Engine(Protocol):
    """A forward-simulation engine: a case in, a :class:`SimulationResult` out (its states
    at the controller's periods, the torques applied, deviation, final assembly mode,
    drift and the tolerance used). The built-in :class:`DescriptorEngine` is one; an
    engine of another physics library implements the same call."""

    name: str

    def run(self, case: SimulationCase) -> SimulationResult: ...


@dataclass(frozen=True)
class DescriptorEngine:
    """The built-in engine: the descriptor form integrated by CVODES (module doc).

    Attributes
    ----------
    integrator_tolerance : float
        CVODES's tolerances (see :func:`simulate`).
    baumgarte : float
        Baumgarte's constants, 1/s.
    """

    integrator_tolerance: float = 1e-13
    baumgarte: float = 20.0
    name: ClassVar[str] = "descriptor"

    def run(self, case: SimulationCase) -> SimulationResult:
        return simulate(case.plant, case.plan, model=case.model, controller=case.controller,
                        perturbation=case.perturbation, passive=case.passive,
                        duration=case.duration, tolerance=case.tolerance,
                        baumgarte=self.baumgarte, integrator_tolerance=self.integrator_tolerance,
                        start_time=case.start_time)


#: The engines by name (``engine:`` in a simulate config).
ENGINES: dict[str, Callable[[], Engine]] = {DescriptorEngine.name: DescriptorEngine}
