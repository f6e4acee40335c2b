"""A 6-UPS Gough–Stewart platform, declared through optsing's public API.

Six legs of actuated length ``q_i`` join base points ``a_i`` (U joints) to platform points
``b_i`` (S joints). Base and platform joints are semi-regular hexagons (pairs at
``120° k ± δ``; the platform's pairs sit between the base's), the usual zigzag of legs.

Platform coordinates ``x = (p_x, p_y, p_z, α, β, γ)``: the position of the platform's
centre (m) and roll–pitch–yaw angles (rad), ``R = R_z(γ) R_y(β) R_x(α)``. The angular
velocity in the base frame is ``ω = E_rot(β, γ) (α̇, β̇, γ̇)`` with columns
``R_z R_y e_x``, ``R_z e_y``, ``e_z``; ``E = blockdiag(I, E_rot)`` is the paper's D matrix
(``rate_to_twist``). ``det E = cos β``: at ``β = ±90°`` the parametrisation is singular
(gimbal lock), which is not a singularity of the mechanism — optsing detects Type-2
poses on ``A_t = A E⁻¹``, which stays regular there.

Bodies: the platform (a rigid body), and per leg a cylinder turning about ``a_i`` and a
piston rod, rigid bodies whose rotation has the leg's direction as third axis. The
legs' axial inertia is neglected (zero about the leg's axis): so the axial angular
velocity that the U joint imposes does not enter, and each leg's frame may turn about
its axis freely. Gravity along −z.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from optsing import Mechanism, MjcfDescription, PlatformReading, RigidBody, WorkingMode

from ._parameters import checked_parameters, mjcf_closure, mjcf_document, mjcf_number

__all__ = ["GoughStewartParameters", "gough_stewart", "gough_stewart_mjcf", "joint_points",
           "plucker_lines"]


@dataclass(frozen=True)
class GoughStewartParameters:
    """Lengths in m, angles in degrees, masses in kg, inertias in kg·m², g in m/s²."""

    R_b: float = 0.5
    R_p: float = 0.3
    delta_b: float = 10.0
    delta_p: float = 10.0
    m_platform: float = 10.0
    I_platform_xx: float = 0.25
    I_platform_zz: float = 0.45
    m_cylinder: float = 2.0
    I_cylinder: float = 0.02
    c_cylinder: float = 0.15
    m_rod: float = 1.0
    I_rod: float = 0.01
    c_rod: float = 0.15
    gravity: float = 9.81


def joint_points(p: GoughStewartParameters) -> tuple[np.ndarray, np.ndarray]:
    """Base points a_i and platform points b_i (platform frame), m. Shapes (6, 3)."""
    base, platform = [], []
    for k in range(3):
        for side in (-1, 1):
            theta = np.radians(120.0 * k + side * p.delta_b)
            base.append([p.R_b * np.cos(theta), p.R_b * np.sin(theta), 0.0])
            phi = np.radians(120.0 * k + side * (60.0 - p.delta_p))
            platform.append([p.R_p * np.cos(phi), p.R_p * np.sin(phi), 0.0])
    return np.array(base), np.array(platform)


def _rotation(angles):
    a, b, g = angles[0], angles[1], angles[2]
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(a), -ca.sin(a)),
                    ca.horzcat(0, ca.sin(a), ca.cos(a)))
    Ry = ca.vertcat(ca.horzcat(ca.cos(b), 0, ca.sin(b)), ca.horzcat(0, 1, 0),
                    ca.horzcat(-ca.sin(b), 0, ca.cos(b)))
    Rz = ca.vertcat(ca.horzcat(ca.cos(g), -ca.sin(g), 0), ca.horzcat(ca.sin(g), ca.cos(g), 0),
                    ca.horzcat(0, 0, 1))
    return ca.mtimes(Rz, ca.mtimes(Ry, Rx)), Ry, Rz


def _frame_along(u):
    """A rotation whose third column is the unit vector u (legs are never horizontal)."""
    reference = ca.DM([1.0, 0.0, 0.0])
    e1 = ca.cross(reference, u)
    e1 = e1 / ca.norm_2(e1)
    return ca.horzcat(e1, ca.cross(u, e1), u)


def plucker_lines(params: GoughStewartParameters, x) -> np.ndarray:
    """The six legs' normalised Plücker lines ``(u_i, b_i' × u_i)`` at a pose, from the
    geometry alone (an independent check of Type-2: rank below 6). Shape (6, 6)."""
    a, b = joint_points(params)
    R = _numeric_rotation(x[3:])
    rows = []
    for ai, bi in zip(a, b):
        B = np.asarray(x[:3], float) + R @ bi
        u = (B - ai) / np.linalg.norm(B - ai)
        rows.append(np.concatenate([u, np.cross(B, u)]))
    return np.array(rows)


def _numeric_rotation(angles) -> np.ndarray:
    a, b, g = angles
    Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    Rz = np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def gough_stewart(**parameters: float) -> Mechanism:
    """The 6-UPS Gough–Stewart platform as a :class:`optsing.Mechanism`.

    Parameters
    ----------
    **parameters : float
        Overrides of :class:`GoughStewartParameters`.
    """
    p = checked_parameters(GoughStewartParameters, "gough_stewart", parameters,
                           may_be_zero=("gravity",))
    a, b = joint_points(p)
    A = [ca.DM(v) for v in a]

    def platform_joints(x):
        R = _rotation(x[3:])[0]
        return [x[:3] + ca.mtimes(R, ca.DM(v)) for v in b], R

    def closure(x, q):
        B, _ = platform_joints(x)
        return ca.vertcat(*[ca.sumsqr(B[i] - A[i]) - q[i] ** 2 for i in range(6)])

    def bodies(x, q):
        B, R = platform_joints(x)
        inertia = np.diag([p.I_platform_xx, p.I_platform_xx, p.I_platform_zz])
        parts = [RigidBody(p.m_platform, inertia, x[:3], R, "platform")]
        for i in range(6):
            u = (B[i] - A[i]) / q[i]
            frame = _frame_along(u)
            parts.append(RigidBody(p.m_cylinder, np.diag([p.I_cylinder, p.I_cylinder, 0.0]),
                                   A[i] + p.c_cylinder * u, frame, f"cylinder{i + 1}"))
            parts.append(RigidBody(p.m_rod, np.diag([p.I_rod, p.I_rod, 0.0]),
                                   B[i] - p.c_rod * u, frame, f"rod{i + 1}"))
        return parts

    def rate_to_twist(x):
        _, Ry, Rz = _rotation(x[3:])
        E_rot = ca.horzcat(ca.mtimes(Rz, ca.mtimes(Ry, ca.DM([1, 0, 0]))),
                           ca.mtimes(Rz, ca.DM([0, 1, 0])), ca.DM([0, 0, 1]))
        return ca.diagcat(ca.SX.eye(3), E_rot)

    def inverse_kinematics(x):
        B, _ = platform_joints(x)
        return ca.vertcat(*[ca.norm_2(B[i] - A[i]) for i in range(6)])

    return Mechanism(
        "gough_stewart", ["px", "py", "pz", "roll", "pitch", "yaw"],
        [f"q{i + 1}" for i in range(6)], closure, bodies=bodies,
        gravity=(0.0, 0.0, -p.gravity),
        working_mode=WorkingMode("legs_extended", lambda x, q: [q[i] for i in range(6)], (1,) * 6),
        inverse_kinematics=inverse_kinematics,
        rate_to_twist=rate_to_twist,
        characteristic_length=p.R_p, angular_coordinates=["roll", "pitch", "yaw"],
        parameters=asdict(p),
        skeleton=lambda x, q: [[A[i], B] for i, B in enumerate(platform_joints(x)[0])]
        + [[*platform_joints(x)[0], platform_joints(x)[0][0]]],
        mjcf=gough_stewart_mjcf(p),
        platform_frame=lambda x: (x[:3], _rotation(x[3:])[0]),
    )


#: A leg's inertia about its own axis in MJCF, kg·m²: optsing neglects it (zero), MuJoCo
#: wants it positive; the U joint turns a leg about its axis only by the small twist of
#: its two hinges, so this leaves the dynamics unchanged to about 1e-9.
_AXIAL_INERTIA = 1e-9


def gough_stewart_mjcf(p: GoughStewartParameters = GoughStewartParameters()) -> MjcfDescription:
    """The 6-UPS as MJCF: the platform a free body; per leg a cylinder on a U joint at
    ``a_i`` (two hinges, about x then y) carrying the piston rod on the actuated slide
    along its axis (z), whose end is closed onto the platform's ``b_i`` by an equality
    ``connect`` (the S joint); a motor on each slide; gravity along −z; contacts off. A
    slide's position is the leg length ``q_i`` (the rod's frame sits at its platform end).
    """
    a, b = joint_points(p)

    f = mjcf_number
    legs, closures, sites = [], [], []
    for i in range(6):
        legs.append(
            f'<body name="cylinder{i + 1}" pos="{f(a[i, 0])} {f(a[i, 1])} {f(a[i, 2])}">'
            f'<joint name="u{i + 1}x" type="hinge" axis="1 0 0"/>'
            f'<joint name="u{i + 1}y" type="hinge" axis="0 1 0"/>'
            f'<inertial pos="0 0 {f(p.c_cylinder)}" mass="{f(p.m_cylinder)}" '
            f'diaginertia="{f(p.I_cylinder)} {f(p.I_cylinder)} {f(_AXIAL_INERTIA)}"/>'
            f'<body name="rod{i + 1}"><joint name="q{i + 1}" type="slide" axis="0 0 1"/>'
            f'<inertial pos="0 0 {f(-p.c_rod)}" mass="{f(p.m_rod)}" '
            f'diaginertia="{f(p.I_rod)} {f(p.I_rod)} {f(_AXIAL_INERTIA)}"/>'
            f'<site name="rod_end{i + 1}"/></body></body>')
        sites.append(f'<site name="b{i + 1}" pos="{f(b[i, 0])} {f(b[i, 1])} {f(b[i, 2])}"/>')
        closures.append(mjcf_closure(f"b{i + 1}", f"rod_end{i + 1}"))
    motors = "".join(f'<motor name="q{i + 1}" joint="q{i + 1}"/>' for i in range(6))
    platform = (f'<body name="platform"><freejoint name="platform"/>'
                f'<inertial pos="0 0 0" mass="{f(p.m_platform)}" diaginertia="{f(p.I_platform_xx)} '
                f'{f(p.I_platform_xx)} {f(p.I_platform_zz)}"/><site name="P"/>{"".join(sites)}</body>')
    xml = mjcf_document("gough_stewart", (0.0, 0.0, -p.gravity), platform + "".join(legs),
                        "".join(closures), motors)
    return MjcfDescription(xml, tuple(f"q{i + 1}" for i in range(6)), (
        *(PlatformReading("position", "P", k) for k in range(3)),
        *(PlatformReading("rpy", "platform", k) for k in range(3))))
