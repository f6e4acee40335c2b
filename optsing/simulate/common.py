"""What every simulation engine shares: the controller, the perturbations, the case an
engine is asked to run, the result it returns — and the two halves every engine does the
same way: the drive references sampled from the plan (:func:`drive_reference`), and the
metrics of the simulated motion against it (:func:`finish`)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..errors import InputError, OptsingError
from ..mechanism import DescriptorMechanism, Mechanism
from ..trajectory import Trajectory

__all__ = ["Controller", "Perturbation", "SimulationResult", "SimulationFailure",
           "feedforward_torque", "SimulationCase", "Engine", "DriveReference", "drive_reference",
           "finish"]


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
    closure_gap : float or None
        An engine's own measure of how open its loop closures are (MuJoCo: the largest
        violation of its equality constraints, m); None where the closure is exact.
    configuration : ndarray or None
        All the joints at ``t`` for a plant read from MJCF (what its methods and its
        drawing take), shape (K, n + k); None otherwise (they take ``q``), as
        :class:`~optsing.mechanism.MotionSamples`.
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
    closure_gap: float | None = None
    configuration: np.ndarray | None = None

    @property
    def configurations(self) -> np.ndarray:
        """What the plant's methods take for ``q`` at each sample: ``configuration``, or
        else ``q``."""
        return self.q if self.configuration is None else self.configuration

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
            "closure_gap": self.closure_gap,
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
class DriveReference:
    """The plan sampled at the controller's periods, and what the drives are given.

    Attributes
    ----------
    t : ndarray
        Period boundaries, s. Shape (K,).
    x, q, qd, qdd : ndarray
        The plan (through the model) at ``t``. Shapes (K, m), (K, n).
    tau_planned : ndarray
        The planned torque held over each period (the plan's at its middle). Shape (K-1, n).
    feedforward : ndarray
        What is fed forward: ``tau_planned`` plus the seeded noise (zero if passive).
    kp, kd, limit : ndarray
        PD gains and saturation per drive (zeros, zeros, 1e12 for pure feed-forward; all
        zero for a passive run). Shape (n,).
    state : ndarray
        The plant's initial ``(x, q, ẋ, q̇)`` (with the initial pose error). Shape (2(m+n),).
    configurations : ndarray or None
        The plan's configurations at ``t`` where the model's methods take more than ``q``
        (all the joints of a descriptor mechanism); None otherwise.
    start_configuration : ndarray or None
        The plant's initial configuration and its rate, ``(z, ż)``, where its methods take
        more than ``q``; None otherwise. Shape (2(n+k),).
    """

    t: np.ndarray
    x: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau_planned: np.ndarray
    feedforward: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    limit: np.ndarray
    state: np.ndarray
    configurations: np.ndarray | None = None
    start_configuration: np.ndarray | None = None

    def torque(self, k, t, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The torque applied at time ``t`` in period ``k`` with the joints at ``(q, q̇)``:
        the feed-forward plus PD on the reference moving within the period, saturated.
        One instant (``k`` an int, shape (n,) out) or several (``k``, ``t`` of shape (N,),
        ``q``, ``q̇`` of shape (N, n); shape (N, n) out)."""
        elapsed = np.asarray(t - self.t[k], dtype=float)[..., None]
        q_ref = self.q[k] + self.qd[k] * elapsed + 0.5 * self.qdd[k] * elapsed**2
        qd_ref = self.qd[k] + self.qdd[k] * elapsed
        tau = self.feedforward[k] + self.kp * (q_ref - q) + self.kd * (qd_ref - qd)
        return np.clip(tau, -self.limit, self.limit)


def drive_reference(case: "SimulationCase") -> DriveReference:
    """The plan of ``case`` sampled at its controller's periods, and the plant's start."""
    plant, trajectory, model = case.plant, case.plan, case.model or case.plant
    controller, perturbation, passive = case.controller, case.perturbation, case.passive
    if plant.m != model.m or trajectory.dof != plant.m:
        raise InputError("the plant, the model and the trajectory must have the same coordinates")
    rng = np.random.default_rng(perturbation.seed)
    t0 = float(case.start_time)
    if not 0.0 <= t0 < trajectory.duration:
        raise InputError(f"start_time must lie in [0, {trajectory.duration}), got {case.start_time}")
    T = float(case.duration if case.duration is not None else trajectory.duration - t0)
    steps = max(1, int(round(T / controller.dt)))
    dt = T / steps
    t = t0 + np.linspace(0.0, T, steps + 1)
    t_plan = np.minimum(t, trajectory.duration)
    x_plan = np.atleast_2d(trajectory(t_plan))
    config_plan = model.joint_path(x_plan)
    xd_plan, xdd_plan = (np.atleast_2d(trajectory(t_plan, k)) for k in (1, 2))
    q_plan, qd_plan, qdd_plan = (model.actuated_joints(v) for v in (
        config_plan, model.joint_velocity(x_plan, xd_plan, config_plan),
        model.joint_acceleration(x_plan, xd_plan, xdd_plan, config_plan)))
    n = plant.n
    tau_plan = np.zeros((steps, n))
    if not passive:
        # The torque held over a period is the plan's at its middle (past the plan's end:
        # its final value).
        mid = np.minimum(t[:-1] + 0.5 * dt, trajectory.duration)
        tau_plan = feedforward_torque(model, trajectory, mid)
    x0 = np.asarray(trajectory(t0), dtype=float)
    if perturbation.initial_pose_error is not None:
        x0 = x0 + np.asarray(perturbation.initial_pose_error, dtype=float)
    planned = config_plan is not q_plan and model is plant  # (another model's joints are its own)
    config0 = plant.inverse_kinematics(x0, config_plan[0] if planned else None)
    xd0 = np.asarray(trajectory(t0, 1), dtype=float)
    config_d0 = plant.joint_velocity(x0, xd0, config0)
    q0, qd0 = plant.actuated_joints(config0), plant.actuated_joints(config_d0)
    limit = np.full(n, 1e12) if controller.torque_limit is None else np.broadcast_to(
        np.asarray(controller.torque_limit, float), (n,)).copy()
    kp, kd = (np.zeros(n), np.zeros(n)) if controller.kp is None else (
        np.broadcast_to(np.asarray(controller.kp, float), (n,)).copy(),
        np.broadcast_to(np.asarray(controller.kd, float), (n,)).copy())
    feedforward = tau_plan.copy()
    if perturbation.torque_noise and not passive:
        feedforward += rng.normal(0.0, perturbation.torque_noise, feedforward.shape)
    if passive:
        kp, kd, limit = np.zeros(n), np.zeros(n), np.zeros(n)
    return DriveReference(t, x_plan, q_plan, qd_plan, qdd_plan, tau_plan, feedforward, kp, kd,
                          limit, np.concatenate([x0, q0, xd0, qd0]),
                          None if config_plan is q_plan else config_plan,
                          None if config0 is q0 else np.concatenate([config0, config_d0]))


def finish(case: "SimulationCase", reference: DriveReference, states: np.ndarray,
           applied: np.ndarray, started: float, engine: str, configurations=None,
           **engine_fields) -> SimulationResult:
    """The result of a run: the states ``(x, q, ẋ, q̇)`` at ``reference.t`` (shape
    (K, 2(m+n))) against the plan — deviation, drift, energy (passive), final mode. A
    descriptor plant's run gives its ``configurations`` (K, n+k) too: the drift, the
    energy and the final mode are judged on them."""
    plant, model = case.plant, case.model or case.plant
    m, n = plant.m, plant.n
    x, q = states[:, :m], states[:, m : m + n]
    xd, qd = states[:, m + n : 2 * m + n], states[:, 2 * m + n :]
    deviation = np.linalg.norm((x - reference.x) * plant.coordinate_scale, axis=1)  # m
    joints = q if configurations is None else configurations
    drift = float(np.max(np.abs(np.atleast_2d(plant.closure(x, joints)))))
    energy_error = None
    if case.passive and configurations is None:
        E = np.atleast_1d(plant.energy(x, xd, q, qd))
        zd = np.hstack([xd, qd])
        kinetic = 0.5 * np.einsum("ni,nij,nj->n", zd, np.asarray(plant.mass_matrix(x, q)), zd)
        energy_error = float(np.max(np.abs(E - E[0])) / max(kinetic.max(), 1e-300))
    elif case.passive:  # all the joints' rates from the platform's, T = E − E(ż = 0)
        zd = np.atleast_2d(plant.joint_velocity(x, xd, configurations))
        E = np.atleast_1d(plant.energy(x, xd, configurations, zd))
        kinetic = E - np.atleast_1d(plant.energy(x, xd, configurations, np.zeros_like(zd)))
        energy_error = float(np.max(np.abs(E - E[0])) / max(kinetic.max(), 1e-300))
    planned = reference.q if reference.configurations is None else reference.configurations
    if model is plant or not (isinstance(plant, DescriptorMechanism)
                              or isinstance(model, DescriptorMechanism)):
        planned_sign = np.sign(model.det_A(reference.x[-1], planned[-1]))
    else:  # det A's sign is its form's: the planned end judged on the plant's own joints
        planned_sign = np.sign(plant.det_A(reference.x[-1], plant.joint_path(reference.x)[-1]))
    final_mode = bool(planned_sign == np.sign(plant.det_A(x[-1], joints[-1])))
    tolerance = case.tolerance
    success = None if tolerance is None else bool(final_mode and deviation.max() <= tolerance)
    return SimulationResult(
        t=reference.t, x=x, q=q, xd=xd, qd=qd, x_planned=reference.x, tau_applied=applied,
        tau_planned=reference.tau_planned, max_deviation=float(deviation.max()),
        final_deviation=float(deviation[-1]), drift=drift, energy_error=energy_error,
        final_mode_planned=final_mode, success=success, wall_time=time.perf_counter() - started,
        engine=engine, configuration=configurations, **engine_fields,
    )
