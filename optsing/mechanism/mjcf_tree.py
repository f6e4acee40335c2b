"""An MJCF file read through MuJoCo's own compiler, as CasADi expressions.

:func:`read_mjcf` compiles the document with ``mujoco.MjModel`` and writes its kinematic
tree again in CasADi, in the coordinates ``z`` of its joints: a hinge's angle and a
slide's displacement are MuJoCo's ``qpos`` (rotations and translations relative to
``qpos0``, as MuJoCo's own kinematics); a ball joint is three roll–pitch–yaw angles and
a free joint three positions and three angles (``R = R_z(yaw) R_y(pitch) R_x(roll)``),
charts of MuJoCo's quaternions. It gives each body's frame, each body with mass as a
:class:`~optsing.mechanism.bodies.RigidBody` (centre of mass and principal axes of the
MJCF's inertial frame), each site's frame, gravity, and the loop
closures: the model's active ``connect`` equalities, ``p_1 − p_2 = 0`` (rows that no
motion of the tree can change, such as the normal row of a planar loop, are left
out). MuJoCo is imported here, and only when a file is read (it is an optional
dependency).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import casadi as ca
import numpy as np

from ..errors import MechanismDeclarationError
from .bodies import RigidBody
from .descriptor import DescriptorMechanism

__all__ = ["MjcfTree", "read_mjcf", "mjcf_mechanism", "PLATFORM_READINGS", "rpy_rotation",
           "rpy_of_quaternion", "quaternion_of_rpy"]

#: The platform coordinates a mechanism read from MJCF may have: the platform site's (or
#: body's) position in the world, and its roll, pitch and yaw
#: (``R = R_z(yaw) R_y(pitch) R_x(roll)``; a planar platform's angle is its yaw).
PLATFORM_READINGS = ("x", "y", "z", "roll", "pitch", "yaw")

#: A closure row is kept when it raises the rank of the closure Jacobian by more than this
#: fraction of the Jacobian's largest singular value (at random configurations).
RANK_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class MjcfTree:
    """An MJCF model's tree as CasADi expressions of its joint coordinates ``z``.

    Attributes
    ----------
    name : str
        The MJCF model's name.
    z : casadi.SX
        The coordinates, shape (N, 1).
    names : tuple of str
        One per coordinate: the joint's name, with ``.x`` … ``.yaw`` for the coordinates
        of a free or ball joint.
    joint_of : tuple of str
        The joint each coordinate belongs to.
    reference : ndarray
        The coordinates at the document's first keyframe, else at MuJoCo's ``qpos0``.
        Shape (N,).
    frames : dict
        Body name → ``(position, rotation)`` in the world, expressions of ``z``.
    sites : dict
        Site name → ``(position, rotation)``.
    bodies : tuple of RigidBody
        The bodies with mass, named as in the MJCF.
    closure : casadi.SX
        The independent loop-closure rows, expressions of ``z``. Shape (k, 1).
    closure_labels : tuple of str
        What each row closes (``"connect C/C_of_DC: x"``).
    gravity : ndarray
        m/s², shape (3,).
    """

    name: str
    z: ca.SX
    names: tuple[str, ...]
    joint_of: tuple[str, ...]
    reference: np.ndarray
    frames: dict
    sites: dict
    bodies: tuple[RigidBody, ...]
    closure: ca.SX
    closure_labels: tuple[str, ...]
    gravity: np.ndarray

    skeleton_lines: tuple = ()
    #: Per joint: ``(kind, qpos address, first coordinate)``, kind one of hinge, slide,
    #: ball, free.
    joints: tuple = ()
    #: The size of MuJoCo's qpos.
    nq: int = 0
    #: ``(joint, actuator)`` of the actuators that drive a joint.
    motors: tuple = ()
    #: Site name → ``(its body's name, whether its frame is turned in the body)``.
    site_bodies: dict = field(default_factory=dict)

    def qpos(self, z) -> np.ndarray:
        """MuJoCo's ``qpos`` of coordinates ``z`` (the charts' angles as quaternions)."""
        z = np.asarray(z, float).ravel()
        qpos = np.zeros(self.nq)
        for kind, adr, k in self.joints:
            if kind == "free":
                qpos[adr:adr + 3] = z[k:k + 3]
                qpos[adr + 3:adr + 7] = quaternion_of_rpy(z[k + 3:k + 6])
            elif kind == "ball":
                qpos[adr:adr + 4] = quaternion_of_rpy(z[k:k + 3])
            else:
                qpos[adr] = z[k]
        return qpos

    def coordinates(self, qpos) -> np.ndarray:
        """The coordinates ``z`` of MuJoCo's ``qpos``, the inverse of :meth:`qpos`."""
        qpos = np.asarray(qpos, float).ravel()
        z = np.zeros(len(self.names))
        for kind, adr, k in self.joints:
            if kind == "free":
                z[k:k + 3], z[k + 3:k + 6] = qpos[adr:adr + 3], rpy_of_quaternion(qpos[adr + 3:adr + 7])
            elif kind == "ball":
                z[k:k + 3] = rpy_of_quaternion(qpos[adr:adr + 4])
            else:
                z[k] = qpos[adr]
        return z

    def skeleton(self) -> list[list[ca.SX]]:
        """Segments that draw the tree: each body's origin to its children's and to its
        sites; 2-D points when every one of them stays in the plane z = 0."""
        return [list(line) for line in self.skeleton_lines]


def rpy_rotation(angles) -> ca.SX:
    """``R_z(yaw) R_y(pitch) R_x(roll)`` of ``angles = (roll, pitch, yaw)``, shape (3, 3)."""
    a, b, c = angles[0], angles[1], angles[2]
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(a), -ca.sin(a)),
                    ca.horzcat(0, ca.sin(a), ca.cos(a)))
    Ry = ca.vertcat(ca.horzcat(ca.cos(b), 0, ca.sin(b)), ca.horzcat(0, 1, 0),
                    ca.horzcat(-ca.sin(b), 0, ca.cos(b)))
    Rz = ca.vertcat(ca.horzcat(ca.cos(c), -ca.sin(c), 0), ca.horzcat(ca.sin(c), ca.cos(c), 0),
                    ca.horzcat(0, 0, 1))
    return ca.mtimes([Rz, Ry, Rx])


def rpy_of_quaternion(quaternion) -> np.ndarray:
    """``(roll, pitch, yaw)`` of a unit quaternion ``(w, x, y, z)``, the inverse of
    :func:`rpy_rotation` (pitch in [−π/2, π/2])."""
    R = _quaternion_matrix(np.asarray(quaternion, float))
    return np.array([np.arctan2(R[2, 1], R[2, 2]),
                     np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])),
                     np.arctan2(R[1, 0], R[0, 0])])


def quaternion_of_rpy(angles) -> np.ndarray:
    """The unit quaternion ``(w, x, y, z)`` of ``R_z(yaw) R_y(pitch) R_x(roll)``."""
    (cr, cp, cy), (sr, sp, sy) = np.cos(np.asarray(angles, float) / 2), np.sin(np.asarray(angles, float) / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def _quaternion_matrix(quaternion: np.ndarray) -> np.ndarray:
    w, x, y, z = quaternion / np.linalg.norm(quaternion)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def _axis_angle(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    """Rodrigues' rotation about a unit ``axis`` by ``angle``."""
    K = ca.DM([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * ca.mtimes(K, K)


def _model(source: str | Path, where: str):
    try:
        import mujoco
    except ImportError:
        raise MechanismDeclarationError(
            f"{where}: reading an MJCF file needs MuJoCo (install optsing's 'mujoco' extra)"
        ) from None
    path = Path(source)
    if not path.is_file():
        raise MechanismDeclarationError(f"{where}: no MJCF file {str(path)!r}")
    try:
        return mujoco, mujoco.MjModel.from_xml_path(str(path))
    except ValueError as error:
        message = " ".join(str(error).split())
        raise MechanismDeclarationError(f"{where}: {path.name}: {message}") from None


def _name(mujoco, model, kind, index: int, fallback: str) -> str:
    return mujoco.mj_id2name(model, kind, index) or fallback


def read_mjcf(source: str | Path, where: str = "mjcf") -> MjcfTree:
    """Read an MJCF file as CasADi expressions of its joint coordinates.

    Parameters
    ----------
    source : str or Path
        The MJCF file (its includes and assets resolved by MuJoCo, relative to it).
    where : str, optional
        What the file is, for the messages (a config field).

    Returns
    -------
    MjcfTree

    Raises
    ------
    MechanismDeclarationError
        One line naming the element: a file MuJoCo refuses, two joints of one name, an
        equality other than ``connect``, a loop that can never close, a force the tree's
        model leaves out (a joint's spring, damping, armature or friction loss; a tendon's;
        gravity compensation; a fluid).
    """
    mujoco, model = _model(source, where)
    obj = mujoco.mjtObj
    kinds = {int(mujoco.mjtJoint.mjJNT_FREE): "free", int(mujoco.mjtJoint.mjJNT_BALL): "ball",
             int(mujoco.mjtJoint.mjJNT_SLIDE): "slide", int(mujoco.mjtJoint.mjJNT_HINGE): "hinge"}
    # Joint angles are MuJoCo's: rotations and translations from qpos0. The reference
    # configuration is the first keyframe's, else qpos0.
    qpos0 = np.array(model.qpos0, float)
    start = np.array(model.key_qpos[0] if model.nkey else model.qpos0, float)

    names, joint_of, reference, joint_table = [], [], [], []
    for j in range(model.njnt):
        joint = _name(mujoco, model, obj.mjOBJ_JOINT, j, f"joint{j}")
        kind, adr = kinds[int(model.jnt_type[j])], int(model.jnt_qposadr[j])
        if kind == "free":
            parts = ("x", "y", "z", "roll", "pitch", "yaw")
            values = [*start[adr:adr + 3], *rpy_of_quaternion(start[adr + 3:adr + 7])]
        elif kind == "ball":
            parts, values = ("roll", "pitch", "yaw"), list(rpy_of_quaternion(start[adr:adr + 4]))
        else:
            parts, values = ("",), [start[adr]]
        _plain(mujoco, model, j, joint, where)
        joint_table.append((kind, adr, len(names)))
        names += [f"{joint}.{part}" if part else joint for part in parts]
        joint_of += [joint] * len(parts)
        reference += [float(v) for v in values]
    if len(set(names)) != len(names):
        raise MechanismDeclarationError(f"{where}: two joints share a name")
    _no_other_forces(mujoco, model, where)
    z = ca.SX.sym("z", len(names))

    frames: dict[int, tuple[ca.SX, ca.SX]] = {0: (ca.SX.zeros(3), ca.SX.eye(3))}
    for b in range(1, model.nbody):
        P, R = frames[int(model.body_parentid[b])]
        first = int(model.body_jntadr[b])
        position = P + ca.mtimes(R, ca.DM(model.body_pos[b]))
        rotation = ca.mtimes(R, ca.DM(_quaternion_matrix(model.body_quat[b])))
        for j in range(first, first + int(model.body_jntnum[b])):  # (none: jntadr is -1)
            kind, adr, k = joint_table[j]
            if kind == "free":
                position, rotation = z[k:k + 3], rpy_rotation(z[k + 3:k + 6])
                continue
            anchor = position + ca.mtimes(rotation, ca.DM(model.jnt_pos[j]))
            axis = np.asarray(model.jnt_axis[j], float)
            if kind == "slide":
                position = position + ca.mtimes(rotation, ca.DM(axis)) * (z[k] - qpos0[adr])
                continue
            local = (rpy_rotation(z[k:k + 3]) if kind == "ball"
                     else _axis_angle(axis, z[k] - qpos0[adr]))
            rotation = ca.mtimes(rotation, local)
            position = anchor - ca.mtimes(rotation, ca.DM(model.jnt_pos[j]))
        frames[b] = (position, rotation)

    body_names = [_name(mujoco, model, obj.mjOBJ_BODY, b, f"body{b}") for b in range(model.nbody)]
    bodies = []
    for b in range(1, model.nbody):
        mass = float(model.body_mass[b])
        if mass <= 0:
            continue
        P, R = frames[b]
        bodies.append(RigidBody(
            mass, np.diag(np.asarray(model.body_inertia[b], float)),
            P + ca.mtimes(R, ca.DM(model.body_ipos[b])),
            ca.mtimes(R, ca.DM(_quaternion_matrix(model.body_iquat[b]))), body_names[b]))
    sites = {}
    for s in range(model.nsite):
        P, R = frames[int(model.site_bodyid[s])]
        sites[_name(mujoco, model, obj.mjOBJ_SITE, s, f"site{s}")] = (
            P + ca.mtimes(R, ca.DM(model.site_pos[s])),
            ca.mtimes(R, ca.DM(_quaternion_matrix(model.site_quat[s]))))

    lines = [[frames[int(model.body_parentid[b])][0], frames[b][0]] for b in range(1, model.nbody)
             if model.body_parentid[b] != 0]
    lines += [[frames[int(model.site_bodyid[s])][0], sites[name][0]]
              for s, name in enumerate(sites) if model.site_bodyid[s] != 0]
    heights = ca.Function("heights", [z], [ca.vertcat(*[p[2] for line in lines for p in line])])
    if lines and all(np.all(np.asarray(heights(np.random.default_rng(k).normal(size=len(names))))
                            == 0.0) for k in range(2)):
        lines = [[p[:2] for p in line] for line in lines]
    rows, labels = _closure_rows(mujoco, model, frames, sites, body_names, where)
    closure, labels = _independent(rows, labels, z, np.array(reference), where)
    return MjcfTree(
        name=model.names[:model.names.find(b"\0")].decode() if model.names else "mjcf",
        z=z, names=tuple(names), joint_of=tuple(joint_of), reference=np.array(reference),
        frames={body_names[b]: frames[b] for b in range(model.nbody)}, sites=sites,
        bodies=tuple(bodies), closure=closure, closure_labels=labels,
        gravity=np.array(model.opt.gravity, float),
        skeleton_lines=tuple(tuple(line) for line in lines), joints=tuple(joint_table),
        nq=int(model.nq), motors=tuple(
            (_name(mujoco, model, obj.mjOBJ_JOINT, int(model.actuator_trnid[a, 0]), ""),
             _name(mujoco, model, obj.mjOBJ_ACTUATOR, a, f"actuator{a}")) for a in range(model.nu)
            if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)),
        site_bodies={name: (body_names[int(model.site_bodyid[i])],
                            not np.allclose(model.site_quat[i], (1.0, 0.0, 0.0, 0.0)))
                     for i, name in enumerate(sites)})


def mjcf_mechanism(source: str | Path, platform: str, actuated: Sequence[str],
                   coordinates: Sequence[str], reference=None, where: str = "mechanism.mjcf",
                   name: str | None = None, characteristic_length: float = 1.0):
    """A :class:`~optsing.mechanism.descriptor.DescriptorMechanism` read from an MJCF file
    (:func:`read_mjcf`): its kinematic tree, bodies, gravity and loops.

    Parameters
    ----------
    source : str or Path
        The MJCF file.
    platform : str
        The site (or else body) whose pose the platform coordinates are.
    actuated : sequence of str
        The actuated hinge or slide joints, in the order of ``τ``.
    coordinates : sequence of str
        The platform coordinates, each one of :data:`PLATFORM_READINGS`.
    reference : mapping or array_like, optional
        The configuration of the working mode: coordinate name → value (the others at
        the MJCF's), or all of them; the MJCF's first keyframe, else ``qpos0``, by default.
    where : str, optional
        The config field, for the messages.
    name : str, optional
        The MJCF model's name by default.
    characteristic_length : float, optional
        See :class:`~optsing.Mechanism`.

    Raises
    ------
    MechanismDeclarationError
        One line naming the element or the field.
    """
    tree = read_mjcf(source, where)
    if platform in tree.sites:
        position, rotation = tree.sites[platform]
    elif platform in tree.frames:
        position, rotation = tree.frames[platform]
    else:
        raise MechanismDeclarationError(f"{where}: no site or body {platform!r} in the MJCF")
    for joint in actuated:
        if joint not in tree.names or tree.joint_of[tree.names.index(joint)] != joint:
            known = joint in tree.joint_of or joint in tree.names
            raise MechanismDeclarationError(
                f"{where}: no hinge or slide joint {joint!r} to actuate in the MJCF"
                + (" (a coordinate of a ball or free joint cannot be)" if known else ""))
    readings = {"x": position[0], "y": position[1], "z": position[2],
                "roll": ca.atan2(rotation[2, 1], rotation[2, 2]),
                "pitch": ca.atan2(-rotation[2, 0], ca.sqrt(rotation[0, 0]**2 + rotation[1, 0]**2)),
                "yaw": ca.atan2(rotation[1, 0], rotation[0, 0])}
    for c in coordinates:
        if c not in readings:
            raise MechanismDeclarationError(
                f"{where}: platform coordinate {c!r} is not one of {list(PLATFORM_READINGS)}")
    if len(set(coordinates)) != len(coordinates):
        raise MechanismDeclarationError(f"{where}: a platform coordinate is given twice")
    start = tree.reference.copy()
    if isinstance(reference, dict):
        for key, value in reference.items():
            if key not in tree.names:
                raise MechanismDeclarationError(f"{where}: reference names no joint {key!r}")
            start[tree.names.index(key)] = float(value)
    elif reference is not None:
        start = np.asarray(reference, float).ravel()
    mechanism = DescriptorMechanism(
        name or tree.name, tree.z, tree.names, actuated, tree.closure,
        ca.vertcat(*[readings[c] for c in coordinates]), coordinates, tree.bodies,
        tree.gravity, start, skeleton=tree.skeleton(),
        angular_coordinates=[c for c in coordinates if c in ("roll", "pitch", "yaw")],
        characteristic_length=characteristic_length, closure_labels=tree.closure_labels,
        parameters={"mjcf": str(Path(source).resolve()),
                    "mjcf_sha256": hashlib.sha256(Path(source).read_bytes()).hexdigest(),
                    "platform": platform,
                    "actuated": list(actuated), "coordinates": list(coordinates),
                    "reference": dict(zip(tree.names, (float(v) for v in start)))},
        where=where)
    mechanism.tree = tree  # (MuJoCo's qpos of a configuration: tree.qpos)
    mechanism.mjcf, mechanism.mjcf_missing = _description(Path(source), tree, platform, actuated,
                                                          coordinates)
    return mechanism


def _no_other_forces(mujoco, model, where: str) -> None:
    """Refuse the forces beyond the bodies and gravity that the file may carry: tendons'
    springs, dampers and friction, gravity compensation, a fluid (density, viscosity,
    wind)."""
    obj = mujoco.mjtObj
    for t in range(model.ntendon):
        for name in ("stiffness", "damping", "frictionloss"):
            value = np.max(np.abs(np.atleast_1d(getattr(model, f"tendon_{name}")[t])))
            if value:
                raise MechanismDeclarationError(
                    f"{where}: tendon {_name(mujoco, model, obj.mjOBJ_TENDON, t, str(t))!r} has "
                    f"{name} {float(value):g}, which optsing's model of the tree leaves out")
    for b in range(model.nbody):
        if model.body_gravcomp[b]:
            raise MechanismDeclarationError(
                f"{where}: body {_name(mujoco, model, obj.mjOBJ_BODY, b, str(b))!r} has gravcomp "
                f"{float(model.body_gravcomp[b]):g}, which optsing's model leaves out")
    for name in ("density", "viscosity", "wind"):
        if np.any(np.asarray(getattr(model.opt, name)) != 0):
            raise MechanismDeclarationError(
                f"{where}: option {name} is not zero: optsing's model has no fluid forces")


def _plain(mujoco, model, j: int, joint: str, where: str) -> None:
    """Refuse what the tree's dynamics would leave out: a joint's spring, damping,
    armature or friction loss."""
    dofs = range(int(model.jnt_dofadr[j]), int(model.jnt_dofadr[j]) + {0: 6, 1: 3}.get(
        int(model.jnt_type[j]), 1))
    extras = {"stiffness": model.jnt_stiffness[j],
              "damping": max(abs(model.dof_damping[d]) for d in dofs),
              "armature": max(abs(model.dof_armature[d]) for d in dofs),
              "frictionloss": max(abs(model.dof_frictionloss[d]) for d in dofs)}
    for name, value in extras.items():
        if value:
            raise MechanismDeclarationError(
                f"{where}: joint {joint!r} has {name} {float(value):g}, which optsing's model "
                "of the tree leaves out (remove it from the file)")


def _description(source: Path, tree: MjcfTree, platform: str, actuated, coordinates):
    """The file as the MuJoCo engine's :class:`MjcfDescription`: its motors on the actuated
    joints, the platform read at its site (angles: of the site's body, when the site's
    frame is the body's). None where the file does not allow a replay (no motor on a
    joint, a body as the platform, a site turned in its body)."""
    from .mjcf import MjcfDescription, PlatformReading

    motors = dict(tree.motors)
    if platform not in tree.sites:
        return None, f"its platform {platform!r} is a body: MuJoCo reads a site's position"
    missing = [joint for joint in actuated if joint not in motors]
    if missing:
        return None, f"no motor in the MJCF drives joint {missing[0]!r}"
    body, turned = tree.site_bodies[platform]
    angles = {"roll": 0, "pitch": 1, "yaw": 2}
    if turned and any(c in angles for c in coordinates):
        return None, f"its platform site {platform!r} is turned in its body {body!r}"
    readings = tuple(PlatformReading("rpy", body, angles[c]) if c in angles
                     else PlatformReading("position", platform, "xyz".index(c))
                     for c in coordinates)
    return MjcfDescription(source.read_text(), tuple(motors[j] for j in actuated), readings,
                           str(source.resolve())), None


def _closure_rows(mujoco, model, frames, sites, body_names, where):
    """The rows ``p_1 − p_2`` of every active ``connect`` equality, and their labels."""
    obj = mujoco.mjtObj
    rows, labels = [], []
    for e in range(model.neq):
        label = _name(mujoco, model, obj.mjOBJ_EQUALITY, e, f"equality {e}")
        if not model.eq_active0[e]:
            continue
        if int(model.eq_type[e]) != int(mujoco.mjtEq.mjEQ_CONNECT):
            kind = mujoco.mjtEq(int(model.eq_type[e])).name.removeprefix("mjEQ_").lower()
            raise MechanismDeclarationError(
                f"{where}: equality {label!r} is a {kind}; only connect equalities close loops here")
        one, two = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if int(model.eq_objtype[e]) == int(obj.mjOBJ_SITE):
            names = [_name(mujoco, model, obj.mjOBJ_SITE, i, f"site{i}") for i in (one, two)]
            p1, p2 = sites[names[0]][0], sites[names[1]][0]
        else:
            names = [body_names[one], body_names[two]]
            (P1, R1), (P2, R2) = frames[one], frames[two]
            p1 = P1 + ca.mtimes(R1, ca.DM(model.eq_data[e, 0:3]))
            p2 = P2 + ca.mtimes(R2, ca.DM(model.eq_data[e, 3:6]))
        for axis in range(3):
            rows.append(p1[axis] - p2[axis])
            labels.append(f"connect {names[0]}/{names[1]}: {'xyz'[axis]}")
    return rows, labels


def _independent(rows, labels, z: ca.SX, reference: np.ndarray, where: str):
    """The closure rows that raise the rank of the closure Jacobian at random
    configurations about ``reference`` (the same rows at each), in order."""
    if not rows:
        return ca.SX(0, 1), ()
    column = ca.vertcat(*rows)
    jacobian = ca.Function("closure_jacobian", [z], [ca.jacobian(column, z)])
    rng = np.random.default_rng(0)
    samples = [np.asarray(jacobian(reference + rng.normal(scale=0.3, size=reference.size)))
               for _ in range(3)]
    kept: list[int] = []
    for i in range(len(rows)):
        trial = kept + [i]
        if all(_rank(J[trial]) == len(trial) for J in samples):
            kept.append(i)
    values = np.asarray(ca.Function("closure", [z], [column])(reference), float).ravel()
    for i in range(len(rows)):  # a row no motion changes can never close unless it is closed
        if all(not np.any(J[i]) for J in samples) and abs(values[i]) > 1e-9:
            raise MechanismDeclarationError(
                f"{where}: {labels[i]} is {values[i]:.3g} m whatever the joints: this loop "
                "can never close")
    return ca.vertcat(*[rows[i] for i in kept]), tuple(labels[i] for i in kept)


def _rank(J: np.ndarray) -> int:
    sigma = np.linalg.svd(J, compute_uv=False)
    return int(np.count_nonzero(sigma > RANK_TOLERANCE * max(1.0, float(sigma[0]) if sigma.size else 1.0)))
