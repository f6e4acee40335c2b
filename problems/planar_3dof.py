"""Two planar 3-DOF parallel robots: the 3-RPR and the 3-RRR, declared through optsing's API.

Both move a triangular platform, pose ``(x, y, φ)`` (m, m, rad), in a horizontal plane
(no gravity). Base joints ``A_i`` lie on a circle of radius ``R_b`` at 90°, 210°, 330°;
platform joints ``B_i = p + R(φ) b_i`` on a circle of radius ``R_p``.

``three_rpr``: three legs A_i–B_i of actuated length ``q_i`` (prismatic). Each leg is a
cylinder turning about ``A_i`` (centre of mass at ``c_cyl`` from A_i) and a piston rod
turning with it (centre of mass at ``c_rod`` from B_i). Type-2: the three leg lines
concurrent or parallel. With the platform's joints at the base joints' angles, every
pose with ``φ = 0`` is singular: the two triangles are then homothetic, and the lines
through corresponding vertices meet at the centre of homothety. Its forward kinematics has several assembly modes; sign(det A)
alone does not tell them apart, which is why optsing works in the platform coordinates.

``three_rrr``: three legs A_i–C_i–B_i with actuated base revolutes ``q_i`` (proximal links
of length ``l1``, distal links ``l2``). Type-2: the three distal links' lines concurrent.

Parameters are plausible for a desktop robot (stated in the dataclasses). The
characteristic length for the rotational coordinate is the platform radius.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from optsing import Mechanism, MjcfDescription, PlanarRigidBody, PlatformReading, WorkingMode

from ._parameters import checked_parameters, mjcf_closure, mjcf_document, mjcf_number

__all__ = ["ThreeRPRParameters", "ThreeRRRParameters", "three_rpr", "three_rrr", "three_rpr_mjcf",
           "three_rrr_mjcf", "base_points", "platform_points", "leg_lines"]

ANGLES = np.radians([90.0, 210.0, 330.0])


@dataclass(frozen=True)
class ThreeRPRParameters:
    """3-RPR: lengths in m, masses in kg, inertias about the centres of mass in kg·m²."""

    R_b: float = 0.5
    R_p: float = 0.15
    m_platform: float = 2.0
    I_platform: float = 0.02
    m_cylinder: float = 0.8
    I_cylinder: float = 0.006
    c_cylinder: float = 0.12
    m_rod: float = 0.4
    I_rod: float = 0.003
    c_rod: float = 0.10


@dataclass(frozen=True)
class ThreeRRRParameters:
    """3-RRR: lengths in m, masses in kg, inertias about the centres of mass in kg·m²."""

    R_b: float = 0.5
    R_p: float = 0.15
    l1: float = 0.3
    l2: float = 0.3
    m_platform: float = 1.5
    I_platform: float = 0.012
    m_proximal: float = 0.6
    I_proximal: float = 0.005
    m_distal: float = 0.4
    I_distal: float = 0.003


def base_points(R_b: float) -> list[np.ndarray]:
    """The base joints A_i, m."""
    return [R_b * np.array([np.cos(a), np.sin(a)]) for a in ANGLES]


def platform_points(x, R_p: float) -> list:
    """The platform joints B_i at pose x = (x, y, φ), as CasADi expressions or arrays."""
    c, s = ca.cos(x[2]), ca.sin(x[2])
    points = []
    for a in ANGLES:
        b = R_p * np.array([np.cos(a), np.sin(a)])
        points.append(ca.vertcat(x[0] + c * b[0] - s * b[1], x[1] + s * b[0] + c * b[1]))
    return points


def leg_lines(mechanism: Mechanism, x, q) -> list[tuple[np.ndarray, np.ndarray]]:
    """(point, direction) of each leg's line at a pose — the lines whose concurrency is
    the Type-2 condition (the RPR legs; the RRR distal links). From the skeleton."""
    lines = []
    for polyline in mechanism.skeleton(x, q)[:3]:  # the legs (the fourth is the platform)
        lines.append((polyline[-1], polyline[-1] - polyline[-2]))
    return lines


def _angle(v):
    return ca.atan2(v[1], v[0])


def three_rpr(**parameters: float) -> Mechanism:
    """The 3-RPR as a :class:`optsing.Mechanism` (see the module docstring).

    Parameters
    ----------
    **parameters : float
        Overrides of :class:`ThreeRPRParameters`.
    """
    p = checked_parameters(ThreeRPRParameters, "three_rpr", parameters)
    A = [ca.DM(a) for a in base_points(p.R_b)]

    def closure(x, q):
        B = platform_points(x, p.R_p)
        return ca.vertcat(*[ca.sumsqr(B[i] - A[i]) - q[i] ** 2 for i in range(3)])

    def bodies(x, q):
        B = platform_points(x, p.R_p)
        parts = [PlanarRigidBody(p.m_platform, p.I_platform, x[:2], x[2], "platform")]
        for i in range(3):
            direction = (B[i] - A[i]) / q[i]
            angle = _angle(B[i] - A[i])
            parts.append(PlanarRigidBody(p.m_cylinder, p.I_cylinder, A[i] + p.c_cylinder * direction,
                                         angle, f"cylinder{i + 1}"))
            parts.append(PlanarRigidBody(p.m_rod, p.I_rod, B[i] - p.c_rod * direction, angle,
                                         f"rod{i + 1}"))
        return parts

    def inverse_kinematics(x):
        B = platform_points(x, p.R_p)
        return ca.vertcat(*[ca.norm_2(B[i] - A[i]) for i in range(3)])

    return Mechanism(
        "three_rpr", ["x", "y", "phi"], ["q1", "q2", "q3"], closure, bodies=bodies,
        working_mode=WorkingMode("extended", lambda x, q: [q[0], q[1], q[2]], (1, 1, 1)),
        inverse_kinematics=inverse_kinematics,
        characteristic_length=p.R_p, angular_coordinates=["phi"],
        parameters=asdict(p),
        platform_frame=lambda x: (x[:2], x[2]),
        skeleton=lambda x, q: [[A[i], B] for i, B in enumerate(platform_points(x, p.R_p))]
        + [[*platform_points(x, p.R_p), platform_points(x, p.R_p)[0]]],
        mjcf=three_rpr_mjcf(p),
    )


def three_rpr_mjcf(p: ThreeRPRParameters = ThreeRPRParameters()) -> MjcfDescription:
    """The 3-RPR as MJCF: the platform a body with two slides and a hinge (its planar pose);
    per leg a cylinder on a base hinge at A_i (``a1``…) carrying the rod on the actuated
    slide along the leg (``q1``…, its position the leg length: the rod's frame sits at its
    platform end), closed at the platform's joint B_i by an equality ``connect``; contacts
    off. Cylinder and rod turn with the leg; their inertias are ``(ε, I, I)`` (rod-like,
    only I about z is used).
    """
    f = mjcf_number
    legs, closures = [], []
    for i, a in enumerate(base_points(p.R_b), start=1):
        legs.append(
            f'<body name="cylinder{i}" pos="{f(a[0])} {f(a[1])} 0">'
            f'<joint name="a{i}" type="hinge" axis="0 0 1"/>'
            f'<inertial pos="{f(p.c_cylinder)} 0 0" mass="{f(p.m_cylinder)}" '
            f'diaginertia="1e-09 {f(p.I_cylinder)} {f(p.I_cylinder)}"/>'
            f'<body name="rod{i}"><joint name="q{i}" type="slide" axis="1 0 0"/>'
            f'<inertial pos="{f(-p.c_rod)} 0 0" mass="{f(p.m_rod)}" '
            f'diaginertia="1e-09 {f(p.I_rod)} {f(p.I_rod)}"/>'
            f'<site name="B{i}_of_rod"/></body></body>')
        closures.append(mjcf_closure(f"B{i}", f"B{i}_of_rod"))
    return _planar_mjcf("three_rpr", p, legs, closures)


def _planar_mjcf(model: str, p, legs: list[str], closures: list[str]) -> MjcfDescription:
    """A planar 3-DOF robot's MJCF around its ``legs`` and their ``closures``: the platform a
    body on two slides and a hinge (its pose x, y, φ; inertia ``(I, I, I)``, only the one
    about z is used) with the site P and the joints B_i; motors on q1, q2, q3."""
    f = mjcf_number
    joints = "".join(f'<site name="B{i}" pos="{f(p.R_p * np.cos(a))} {f(p.R_p * np.sin(a))} 0"/>'
                     for i, a in enumerate(ANGLES, start=1))
    platform = (f'<body name="platform"><joint name="x" type="slide" axis="1 0 0"/>'
                f'<joint name="y" type="slide" axis="0 1 0"/>'
                f'<joint name="phi" type="hinge" axis="0 0 1"/>'
                f'<inertial pos="0 0 0" mass="{f(p.m_platform)}" diaginertia="{f(p.I_platform)} '
                f'{f(p.I_platform)} {f(p.I_platform)}"/><site name="P"/>{joints}</body>')
    motors = "".join(f'<motor name="q{i}" joint="q{i}"/>' for i in (1, 2, 3))
    xml = mjcf_document(model, (0.0, 0.0, 0.0), platform + "".join(legs), "".join(closures), motors)
    return MjcfDescription(xml, ("q1", "q2", "q3"), (
        PlatformReading("position", "P", 0), PlatformReading("position", "P", 1),
        PlatformReading("angle", "platform", 2)))


def three_rrr(**parameters: float) -> Mechanism:
    """The 3-RRR as a :class:`optsing.Mechanism` (see the module docstring).

    Working mode: every elbow ``(C_i − A_i) × (B_i − C_i)`` positive.

    Parameters
    ----------
    **parameters : float
        Overrides of :class:`ThreeRRRParameters`.
    """
    p = checked_parameters(ThreeRRRParameters, "three_rrr", parameters)
    A = [ca.DM(a) for a in base_points(p.R_b)]

    def elbows(q):
        return [A[i] + p.l1 * ca.vertcat(ca.cos(q[i]), ca.sin(q[i])) for i in range(3)]

    def closure(x, q):
        B, C = platform_points(x, p.R_p), elbows(q)
        return ca.vertcat(*[ca.sumsqr(B[i] - C[i]) - p.l2**2 for i in range(3)])

    def bodies(x, q):
        B, C = platform_points(x, p.R_p), elbows(q)
        parts = [PlanarRigidBody(p.m_platform, p.I_platform, x[:2], x[2], "platform")]
        for i in range(3):
            parts.append(PlanarRigidBody(p.m_proximal, p.I_proximal, 0.5 * (A[i] + C[i]), q[i],
                                         f"proximal{i + 1}"))
            parts.append(PlanarRigidBody(p.m_distal, p.I_distal, 0.5 * (C[i] + B[i]),
                                         _angle(B[i] - C[i]), f"distal{i + 1}"))
        return parts

    def cross(u, v):
        return u[0] * v[1] - u[1] * v[0]

    def working_mode(x, q):
        B, C = platform_points(x, p.R_p), elbows(q)
        return [cross(C[i] - A[i], B[i] - C[i]) for i in range(3)]

    def inverse_kinematics(x):
        # As the 5R's legs: q = φ_AB − σ acos(...), σ = +1 (elbow cross product positive).
        B, joints = platform_points(x, p.R_p), []
        for i in range(3):
            v = B[i] - A[i]
            d2 = ca.sumsqr(v)
            cos_angle = (p.l1**2 + d2 - p.l2**2) / (2 * p.l1 * ca.sqrt(d2))
            joints.append(_angle(v) - ca.acos(ca.fmin(1.0, ca.fmax(-1.0, cos_angle))))
        return ca.vertcat(*joints)

    return Mechanism(
        "three_rrr", ["x", "y", "phi"], ["q1", "q2", "q3"], closure, bodies=bodies,
        working_mode=WorkingMode("elbows_positive", working_mode, (1, 1, 1)),
        inverse_kinematics=inverse_kinematics,
        characteristic_length=p.R_p, angular_coordinates=["phi"],
        parameters=asdict(p),
        platform_frame=lambda x: (x[:2], x[2]),
        skeleton=lambda x, q: [[A[i], elbows(q)[i], B] for i, B in enumerate(platform_points(x, p.R_p))]
        + [[*platform_points(x, p.R_p), platform_points(x, p.R_p)[0]]],
        mjcf=three_rrr_mjcf(p),
    )


def three_rrr_mjcf(p: ThreeRRRParameters = ThreeRRRParameters()) -> MjcfDescription:
    """The 3-RRR as MJCF: the platform a body with two slides and a hinge (its planar pose),
    three hinge chains A_i–C_i–B_i closed at the platform's joints by equality
    ``connect`` s; motors at the A_i; contacts off. Link frames have their x-axis along
    the link (a base hinge's angle is optsing's ``q_i``); every body's inertia is
    ``(I, I, I)`` about its centre of mass (only the planar one, about z, is ever used).
    """
    def inertial(mass, inertia, at=0.0):
        return (f'<inertial pos="{at!r} 0 0" mass="{mass!r}" '
                f'diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>')

    legs, closures = [], []
    for i, (a, angle) in enumerate(zip(base_points(p.R_b), ANGLES), start=1):
        legs.append(
            f'<body name="proximal{i}" pos="{mjcf_number(a[0])} {mjcf_number(a[1])} 0">'
            f'<joint name="q{i}" type="hinge" axis="0 0 1"/>{inertial(p.m_proximal, p.I_proximal, p.l1 / 2)}'
            f'<body name="distal{i}" pos="{p.l1!r} 0 0">'
            f'<joint name="elbow{i}" type="hinge" axis="0 0 1"/>{inertial(p.m_distal, p.I_distal, p.l2 / 2)}'
            f'<site name="B{i}_of_distal" pos="{p.l2!r} 0 0"/></body></body>')
        closures.append(mjcf_closure(f"B{i}", f"B{i}_of_distal"))
    return _planar_mjcf("three_rrr", p, legs, closures)
