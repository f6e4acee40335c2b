"""MuJoCo as a second, independent engine: the plan replayed on the mechanism's MJCF.

The plant's :class:`~optsing.mechanism.MjcfDescription` is compiled by MuJoCo; its state is
put at the plan's start (the actuated joints at optsing's ``q``, the platform at ``x``, every
loop closed: Gauss–Newton on MuJoCo's own equality residuals), and the same drive
references as the built-in engine (:func:`~optsing.simulate.common.drive_reference`) are
applied through the MJCF's motors, the PD law recomputed at every MuJoCo step. The loops
are closed by soft equality constraints: how open they get is reported as the
``closure_gap``. Nothing of optsing's dynamics is used here: only the geometry's mapping
(the platform's readings, the actuated joints) and, for the verdict, the plant's det A.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from ..errors import InputError
from ..mechanism import Mechanism, MjcfDescription
from .common import SimulationCase, SimulationFailure, SimulationResult, drive_reference, finish

__all__ = ["MujocoEngine", "MjcfModel"]

logger = logging.getLogger(__name__)
# MuJoCo's warnings (an unstable step, …) go to the log, not to stdout and MUJOCO_LOG.TXT in
# the working folder; an unstable run is detected from data.warning and fails in one line.
mujoco.set_mju_user_warning(lambda message: logger.info("MuJoCo: %s", message.strip()))

#: The start state is solved to this closure and platform residual (m, rad).
START_TOLERANCE = 1e-11
#: MuJoCo's warnings that it reset an unstable simulation.
_UNSTABLE = [int(mujoco.mjtWarning.mjWARN_BADQACC), int(mujoco.mjtWarning.mjWARN_BADQPOS),
             int(mujoco.mjtWarning.mjWARN_BADQVEL)]


class MjcfModel:
    """A compiled MJCF description and its mapping onto a mechanism's coordinates.

    Raises
    ------
    InputError
        One line naming what is wrong: the XML, a missing actuator, site or body, an
        actuator not on a hinge or slide joint, the counts, a moving body without mass
        or inertia.
    """

    def __init__(self, description: MjcfDescription, mechanism: Mechanism) -> None:
        try:
            self.model = (mujoco.MjModel.from_xml_string(description.xml) if description.path is None
                          else mujoco.MjModel.from_xml_path(description.path))
        except ValueError as exc:
            raise InputError(f"mjcf of {mechanism.name!r}: {str(exc).splitlines()[0]}") from None
        model = self.model
        if len(description.actuators) != mechanism.n:
            raise InputError(f"mjcf.actuators: {len(description.actuators)} given, "
                             f"{mechanism.name!r} has {mechanism.n} actuated joints")
        if len(description.platform) != mechanism.m:
            raise InputError(f"mjcf.platform: {len(description.platform)} readings given, "
                             f"{mechanism.name!r} has {mechanism.m} platform coordinates")
        if model.nu != mechanism.n:
            raise InputError(f"mjcf: {model.nu} actuators in the MJCF, {mechanism.name!r} has "
                             f"{mechanism.n} actuated joints (one motor each, nothing else)")
        self.actuators, joints = [], []
        for name in description.actuators:
            index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if index < 0:
                raise InputError(f"mjcf.actuators: no actuator {name!r} in the MJCF")
            joint = int(model.actuator_trnid[index, 0])
            if (int(model.actuator_trntype[index]) != int(mujoco.mjtTrn.mjTRN_JOINT)
                    or int(model.jnt_type[joint]) not in (int(mujoco.mjtJoint.mjJNT_HINGE),
                                                          int(mujoco.mjtJoint.mjJNT_SLIDE))):
                raise InputError(f"mjcf.actuators: {name!r} does not drive a hinge or slide joint")
            motor = (int(model.actuator_gaintype[index]) == int(mujoco.mjtGain.mjGAIN_FIXED)
                     and int(model.actuator_biastype[index]) == int(mujoco.mjtBias.mjBIAS_NONE)
                     and model.actuator_gainprm[index, 0] * model.actuator_gear[index, 0] == 1.0
                     and not model.actuator_ctrllimited[index]
                     and not model.actuator_forcelimited[index])
            if not motor:
                raise InputError(f"mjcf.actuators: {name!r} must be a plain motor (gain and gear 1, "
                                 "no bias, no ctrl or force range: the torque is optsing's)")
            self.actuators.append(index)
            joints.append(joint)
        if len(set(joints)) != len(joints):
            raise InputError("mjcf.actuators: two actuators drive the same joint")
        if not np.all(model.eq_active0):
            raise InputError("mjcf: an equality constraint is inactive (every loop closure must act)")
        if np.any(model.dof_damping) or np.any(model.dof_armature) or np.any(model.dof_frictionloss):
            raise InputError("mjcf: joint damping, armature or friction loss is not in optsing's model")
        if np.any(model.jnt_limited):
            raise InputError("mjcf: joint limits are not in optsing's model (check ranges with "
                             "its joint limits instead)")
        if model.ngeom and not model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CONTACT):
            raise InputError("mjcf: contacts must be disabled (<flag contact=\"disable\"/>)")
        self.qpos_of_joints = np.array([model.jnt_qposadr[j] for j in joints])
        self.dof_of_joints = np.array([model.jnt_dofadr[j] for j in joints])
        self.free_dofs = np.setdiff1d(np.arange(model.nv), self.dof_of_joints)
        self.readings = []
        for k, reading in enumerate(description.platform):
            kind = mujoco.mjtObj.mjOBJ_SITE if reading.kind == "position" else mujoco.mjtObj.mjOBJ_BODY
            index = mujoco.mj_name2id(model, kind, reading.name)
            if index < 0:
                what = "site" if reading.kind == "position" else "body"
                raise InputError(f"mjcf.platform.{k}: no {what} {reading.name!r} in the MJCF")
            self.readings.append((reading.kind, index, reading.axis))
        #: Which platform coordinates are angles (compared and unwrapped modulo 2π).
        self.angular = np.array([kind != "position" for kind, _, _ in self.readings])
        for body in range(1, model.nbody):  # MuJoCo lumps a massless body with no joint
            if model.body_dofnum[body] and (model.body_mass[body] <= 0
                                            or np.any(model.body_inertia[body] <= 0)):
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)
                raise InputError(f"mjcf: body {name!r} moves with zero mass or inertia")
        self.passive_names = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j): j
                              for j in range(model.njnt)}

    # --- reading the state -------------------------------------------------------------

    def platform(self, data) -> np.ndarray:
        """optsing's platform coordinates of MuJoCo's state (positions computed)."""
        values = []
        for kind, index, axis in self.readings:
            if kind == "position":
                values.append(data.site_xpos[index, axis])
            elif kind == "angle":
                R = data.xmat[index].reshape(3, 3)
                i, j = [(1, 2), (2, 0), (0, 1)][axis]
                values.append(np.arctan2(R[j, i], R[i, i]))
            else:
                values.append(_roll_pitch_yaw(data.xmat[index].reshape(3, 3))[axis])
        return np.array(values)

    def _rate_map(self, data, kind: str, index: int) -> np.ndarray:
        """The matrix from a body's angular velocity (world) to its readings' rates."""
        if kind != "rpy":
            return np.eye(3)
        _, pitch, yaw = _roll_pitch_yaw(data.xmat[index].reshape(3, 3))
        cb, sb, cg, sg = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
        # ω = E (roll˙, pitch˙, yaw˙), E's columns R_z R_y e_x, R_z e_y, e_z.
        E = np.array([[cg * cb, -sg, 0.0], [sg * cb, cg, 0.0], [-sb, 0.0, 1.0]])
        return np.linalg.inv(E)

    def platform_rate(self, data) -> np.ndarray:
        """The rates of the platform coordinates (velocities computed)."""
        rates, velocity = [], np.zeros(6)
        for kind, index, axis in self.readings:
            obj = mujoco.mjtObj.mjOBJ_SITE if kind == "position" else mujoco.mjtObj.mjOBJ_BODY
            mujoco.mj_objectVelocity(self.model, data, obj, index, velocity, 0)
            rates.append(velocity[3 + axis] if kind == "position"
                         else (self._rate_map(data, kind, index) @ velocity[:3])[axis])
        return np.array(rates)

    def closure_residual(self, data) -> np.ndarray:
        """The equality constraints' violations (positions computed)."""
        rows = data.efc_type[:data.nefc] == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        return np.array(data.efc_pos[:data.nefc][rows])

    # --- the start state -----------------------------------------------------------------

    def _residual(self, data, qpos: np.ndarray, x: np.ndarray) -> np.ndarray:
        angles = self.angular
        data.qpos[:] = qpos
        mujoco.mj_fwdPosition(self.model, data)
        platform = self.platform(data)
        platform[angles] = x[angles] + _wrapped(platform[angles] - x[angles])
        return np.concatenate([self.closure_residual(data), platform - x])

    def _jacobian(self, data, qpos: np.ndarray) -> np.ndarray:
        """∂(closure, platform)/∂(velocity coordinates) at ``qpos``: MuJoCo's constraint
        Jacobian and its site and body Jacobians."""
        model = self.model
        data.qpos[:] = qpos
        mujoco.mj_fwdPosition(model, data)
        rows = data.efc_type[:data.nefc] == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        if mujoco.mj_isSparse(model):
            efc_J = np.zeros((data.nefc, model.nv))
            mujoco.mju_sparse2dense(efc_J, data.efc_J, data.efc_J_rownnz, data.efc_J_rowadr,
                                    data.efc_J_colind)
        else:
            efc_J = data.efc_J[:data.nefc * model.nv].reshape(data.nefc, model.nv)
        platform = []
        translation, rotation = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        for kind, index, axis in self.readings:
            if kind == "position":
                mujoco.mj_jacSite(model, data, translation, None, index)
                platform.append(translation[axis].copy())
            else:
                mujoco.mj_jacBody(model, data, None, rotation, index)
                platform.append((self._rate_map(data, kind, index) @ rotation)[axis])
        return np.vstack([efc_J[rows], *platform])

    def start(self, data, mechanism: Mechanism, state: np.ndarray, configuration=None) -> float:
        """Put ``data`` at optsing's state ``(x, q, ẋ, q̇)``; return the closure gap.

        The actuated joints take ``q``; a mechanism read from this MJCF starts at its
        ``configuration`` (all its joints; by default solved at ``x``), another one's joints
        named as its passive joints at their values; the other coordinates are solved so
        that every loop closes with the platform at ``x`` (Gauss–Newton), and the
        velocities likewise.
        """
        m, n = mechanism.m, mechanism.n
        x, q, xd, qd = state[:m], state[m:m + n], state[m + n:2 * m + n], state[2 * m + n:]
        qpos = self.model.qpos0.copy()
        if mechanism.tree is not None:  # read from this MJCF: every joint known at x
            qpos = mechanism.tree.qpos(mechanism.inverse_kinematics(x) if configuration is None
                                       else configuration)
        elif mechanism.passive_joint_names:
            passive = np.ravel(mechanism.passive_joint_values(x, q))
            for name, value in zip(mechanism.passive_joint_names, passive):
                joint = self.passive_names.get(name)
                if joint is not None:
                    qpos[self.model.jnt_qposadr[joint]] = value
        qpos[self.qpos_of_joints] = q
        free = self.free_dofs
        for _ in range(50):
            residual = self._residual(data, qpos, x)
            if np.max(np.abs(residual), initial=0.0) < START_TOLERANCE:
                break
            J = self._jacobian(data, qpos)
            step = np.zeros(self.model.nv)
            if not np.all(np.isfinite(J)) or not np.all(np.isfinite(residual)):
                break  # reported below
            step[free] = np.linalg.lstsq(J[:, free], -residual, rcond=None)[0]
            mujoco.mj_integratePos(self.model, qpos, step, 1.0)
        residual = self._residual(data, qpos, x)
        gap = float(np.max(np.abs(residual), initial=0.0))
        if not gap <= 1e3 * START_TOLERANCE:  # NaN too
            raise InputError(f"mjcf: the loops do not close at the start pose with the platform "
                             f"at the plan's (residual {gap:.3g}): the MJCF's geometry is not "
                             f"that of {mechanism.name!r}")
        J = self._jacobian(data, qpos)
        known = np.zeros(self.model.nv)
        known[self.dof_of_joints] = qd
        target = np.concatenate([np.zeros(len(residual) - m), xd]) - J @ known
        qvel = known.copy()
        qvel[free] = np.linalg.lstsq(J[:, free], target, rcond=None)[0]
        data.qpos[:] = qpos
        data.qvel[:] = qvel
        mujoco.mj_forward(self.model, data)
        return gap


def _roll_pitch_yaw(R: np.ndarray) -> np.ndarray:
    """``(roll, pitch, yaw)`` of ``R = R_z(yaw) R_y(pitch) R_x(roll)``."""
    return np.array([np.arctan2(R[2, 1], R[2, 2]), -np.arcsin(np.clip(R[2, 0], -1.0, 1.0)),
                     np.arctan2(R[1, 0], R[0, 0])])


def _wrapped(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class MujocoEngine:
    """MuJoCo on the plant's MJCF (:attr:`Mechanism.mjcf`), with its RK4 integrator.

    Attributes
    ----------
    timestep : float
        MuJoCo's step, s, at most (a divisor of the controller period is used).
    """

    timestep: float = 1e-4
    name: ClassVar[str] = "mujoco"

    def run(self, case: SimulationCase) -> SimulationResult:
        started = time.perf_counter()
        plant = case.plant
        if plant.mjcf is None:
            if plant.mjcf_missing is None:
                raise InputError(f"engine mujoco: {plant.name!r} has no MJCF description")
            raise InputError(f"engine mujoco: {plant.name!r} cannot be replayed: {plant.mjcf_missing}")
        load = plant.payload
        if load is not None and (load.mass != 0 or np.any(np.asarray(load.inertia, float) != 0)):
            # The MJCF is the declared robot's, without it.
            raise InputError(f"engine mujoco: {plant.name!r} carries a payload its MJCF does not "
                             "describe (engine: descriptor simulates it)")
        mjcf = MjcfModel(plant.mjcf, plant)
        reference = drive_reference(case)
        model, data = mjcf.model, mujoco.MjData(mjcf.model)
        t = reference.t
        period = float(t[1] - t[0])
        substeps = max(1, int(np.ceil(period / self.timestep - 1e-9)))
        model.opt.timestep = period / substeps
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        data.time = float(t[0])
        start = reference.start_configuration
        gap = mjcf.start(data, plant, reference.state,
                         None if start is None else start[:start.size // 2])
        m = plant.m
        angles = mjcf.angular
        states = [reference.state]
        tree = plant.tree  # a plant read from MJCF: its configurations from qpos
        configurations = None if tree is None else [tree.coordinates(data.qpos)]
        applied = np.zeros((len(t) - 1, plant.n))
        for k in range(len(t) - 1):
            for sub in range(substeps):
                q, qd = data.qpos[mjcf.qpos_of_joints], data.qvel[mjcf.dof_of_joints]
                tau = reference.torque(k, data.time, q, qd)
                if sub == 0:
                    applied[k] = tau
                data.ctrl[mjcf.actuators] = tau
                mujoco.mj_step(model, data)
            if any(data.warning[w].number for w in _UNSTABLE):
                raise SimulationFailure(f"MuJoCo's integration became unstable at t = "
                                        f"{data.time:.6g} s (it reset the state): a torque it "
                                        "cannot follow, or a Type-1 singularity of the plant")
            mujoco.mj_forward(model, data)  # positions and velocities of the new state
            x = mjcf.platform(data)
            x[angles] = states[-1][:m][angles] + _wrapped(x[angles] - states[-1][:m][angles])
            states.append(np.concatenate([x, data.qpos[mjcf.qpos_of_joints], mjcf.platform_rate(data),
                                          data.qvel[mjcf.dof_of_joints]]))
            gap = max(gap, float(np.max(np.abs(mjcf.closure_residual(data)), initial=0.0)))
            if configurations is not None:
                configurations.append(tree.coordinates(data.qpos))
        return finish(case, reference, np.array(states), applied, started, self.name,
                      configurations=None if tree is None else np.array(configurations),
                      integrator_tolerance=float("nan"),
                      integrator_method=f"MuJoCo {mujoco.__version__} RK4, {model.opt.timestep:g} s",
                      closure_gap=gap)
