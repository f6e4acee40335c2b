"""The paper's planar 5R parallel manipulator (Briot & Arakelian, Section 3.1).

Joints A and E on the base are actuated (angles ``q1``, ``q2`` of links AB and ED
from the x-axis); the legs A–B–C and E–D–C meet at the output point C = ``(x, y)``.
A = (−a, 0), E = (a, 0). Link lengths ``L1 = AB``, ``L2 = BC``, ``L3 = CD``,
``L4 = DE``; centres of mass at ``AS1 = r1 L1``, ``BS2 = r2 L2``, ``DS3 = r3 L3``,
``ES4 = r4 L4``. The robot moves in a horizontal plane: no gravity acts in it.

Closure (one per leg): ``|C − B|² − L2² = 0`` and ``|C − D|² − L3² = 0``.
Type-2 singularities: B, C, D aligned (legs BC and CD parallel, ``det A = 0``);
Type-1: a leg folded or stretched (``det B = 0``).

Two dynamic models of the same robot:

``rigid_bodies``
    Each link a planar rigid body (mass, axial inertia about its centre of mass).
``point_masses``
    The paper's three-point-mass model (eqs. 12–13): each link replaced by masses at
    its two joints and its centre of mass with the same mass, centre of mass and
    inertia, with the typos of DESIGN.md §7 corrected (row 2 of eq. 12 a moment
    balance, ``m_C = m23 + m33``, ``m_D = m31 + m43``). It is dynamically equivalent,
    so both models give the same torques.

The working mode ``crossing`` is the one in which the paper's straight line from
C0 = (0.1, 0.345) to Cf = (−0.1, 0.145) meets the Type-2 locus: the elbow cross
products ``(B − A) × (C − B)`` negative and ``(D − E) × (C − D)`` positive.

Passive joints: the elbow angles ``elbow_B`` and ``elbow_D``, rad, the relative angle
of each leg's distal link to its proximal link,

.. math::

    \\theta_B = \\operatorname{atan2}(u_B \\times v_B,\\; u_B \\cdot v_B), \\quad
    u_B = B - A,\\ v_B = C - B; \\qquad
    \\theta_D = \\operatorname{atan2}(u_D \\times v_D,\\; u_D \\cdot v_D), \\quad
    u_D = D - E,\\ v_D = C - D,

the signed angle from the proximal link's direction to the distal link's,
counter-clockwise positive (``u × v = u_x v_y − u_y v_x``), in ``(−π, π]``: 0 with
the leg stretched, ±π with it folded. It is smooth except at ±π (the atan2 branch
cut, a folded leg); a folded or stretched leg is a Type-1 pose, so in the working
mode ``crossing`` ``elbow_B ∈ (−π, 0)`` and ``elbow_D ∈ (0, π)`` strictly.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import Enum

import casadi as ca
import numpy as np

from optsing import (InputError, Mechanism, MjcfDescription, PlanarRigidBody, PlatformReading,
                     PointMass, WorkingMode)

from ._parameters import mjcf_closure, mjcf_document

__all__ = ["FiveBarParameters", "FiveBarModel", "five_bar", "five_bar_mjcf", "point_mass_split",
           "PAPER_PATH"]

#: The paper's straight line: C0 → Cf (m).
PAPER_PATH = ((0.1, 0.345), (-0.1, 0.145))


@dataclass(frozen=True)
class FiveBarParameters:
    """Parameters of the 5R; defaults are the paper's (Section 3.1).

    Lengths in m, masses in kg, inertias (axial, about each link's centre of mass)
    in kg·m², ``r_i`` dimensionless.
    """

    a: float = 0.2
    L1: float = 0.25
    L2: float = 0.25
    L3: float = 0.25
    L4: float = 0.25
    r1: float = 0.5
    r2: float = 0.5
    r3: float = 0.5
    r4: float = 0.5
    m1: float = 2.81
    m2: float = 1.41
    m3: float = 1.41
    m4: float = 2.81
    I1: float = 0.02
    I2: float = 0.01
    I3: float = 0.01
    I4: float = 0.02
    #: Gravity along −y of the robot's plane, m/s² (0: the paper's horizontal plane).
    gravity: float = 0.0


class FiveBarModel(str, Enum):
    """Which dynamic model represents the links."""

    RIGID_BODIES = "rigid_bodies"
    POINT_MASSES = "point_masses"


def point_mass_split(mass: float, inertia: float, length: float, r: float) -> np.ndarray:
    """Three point masses equivalent to a link (paper eq. 12, row 2 corrected).

    Masses at the joint from which ``r`` is measured (``m_i1``), at the centre of
    mass (``m_i2``) and at the other joint (``m_i3``), with the link's mass, centre
    of mass and axial inertia about the centre of mass:

    .. math::

        m_{i1} + m_{i2} + m_{i3} = m_i, \\quad
        -r m_{i1} + (1 - r) m_{i3} = 0, \\quad
        r^2 L^2 m_{i1} + (1 - r)^2 L^2 m_{i3} = I_i.

    Returns
    -------
    ndarray
        ``(m_i1, m_i2, m_i3)``, kg. Shape (3,).
    """
    system = np.array(
        [[1.0, 1.0, 1.0], [-r, 0.0, 1.0 - r], [r**2 * length**2, 0.0, (1.0 - r) ** 2 * length**2]]
    )
    return np.linalg.solve(system, np.array([mass, 0.0, inertia]))


def five_bar(
    model: FiveBarModel | str = FiveBarModel.RIGID_BODIES,
    newton_ik: bool = False,
    **parameters: float,
) -> Mechanism:
    """The paper's 5R as a :class:`optsing.Mechanism`.

    Parameters
    ----------
    model : {"rigid_bodies", "point_masses"}
        The dynamic model of the links.
    newton_ik : bool, optional
        Solve the inverse kinematics by Newton's method on the closure (from a pose
        in the middle of the workspace) instead of the closed form.
    **parameters : float
        Overrides of :class:`FiveBarParameters` (e.g. ``r2=0.3``).

    Returns
    -------
    Mechanism
        Platform coordinates ``(x, y)`` of C, m; joints ``(q1, q2)``, rad; working
        mode ``crossing``; closed-form inverse kinematics; passive joints
        ``("elbow_B", "elbow_D")``, rad (see the module docstring for their sign).

    Examples
    --------
    >>> mech = five_bar()
    >>> q = mech.inverse_kinematics([0.0, 0.3])
    >>> q.shape
    (2,)
    >>> mech.passive_joint_names
    ('elbow_B', 'elbow_D')
    """
    model = FiveBarModel(model)
    unknown = set(parameters) - set(FiveBarParameters.__dataclass_fields__)
    if unknown:
        raise TypeError(f"five_bar: unknown parameter(s) {sorted(unknown)}")
    p = FiveBarParameters(**parameters)
    for name, value in asdict(p).items():
        if isinstance(value, bool) or not np.isfinite(value):
            raise InputError(f"five_bar: {name} must be a finite number, got {value!r}")
        if name.startswith("r") and not 0.0 <= value <= 1.0:
            raise InputError(f"five_bar: {name} must lie in [0, 1], got {value!r}")
        if name[0] in "aLmI" and value <= 0.0:
            raise InputError(f"five_bar: {name} must be positive, got {value!r}")
    base_A = ca.DM([-p.a, 0.0])
    base_E = ca.DM([p.a, 0.0])

    def joints(x, q):
        B = base_A + p.L1 * ca.vertcat(ca.cos(q[0]), ca.sin(q[0]))
        D = base_E + p.L4 * ca.vertcat(ca.cos(q[1]), ca.sin(q[1]))
        return B, x, D

    def closure(x, q):
        B, C, D = joints(x, q)
        return ca.vertcat(ca.sumsqr(C - B) - p.L2**2, ca.sumsqr(C - D) - p.L3**2)

    def angle(v):
        return ca.atan2(v[1], v[0])

    def rigid_bodies(x, q):
        B, C, D = joints(x, q)
        return [
            PlanarRigidBody(p.m1, p.I1, base_A + p.r1 * (B - base_A), q[0], "AB"),
            PlanarRigidBody(p.m2, p.I2, B + p.r2 * (C - B), angle(C - B), "BC"),
            PlanarRigidBody(p.m3, p.I3, D + p.r3 * (C - D), angle(C - D), "DC"),
            PlanarRigidBody(p.m4, p.I4, base_E + p.r4 * (D - base_E), q[1], "ED"),
        ]

    # eq. 12 per link, ordered as the paper's r_i: link 1 from A, 2 from B, 3 from D, 4 from E.
    m1 = point_mass_split(p.m1, p.I1, p.L1, p.r1)
    m2 = point_mass_split(p.m2, p.I2, p.L2, p.r2)
    m3 = point_mass_split(p.m3, p.I3, p.L3, p.r3)
    m4 = point_mass_split(p.m4, p.I4, p.L4, p.r4)

    def point_masses(x, q):
        B, C, D = joints(x, q)
        return [  # eq. 13, with m_C = m23 + m33 and m_D = m31 + m43 (DESIGN.md §7)
            PointMass(m1[1], base_A + p.r1 * (B - base_A), "S1"),
            PointMass(m2[1], B + p.r2 * (C - B), "S2"),
            PointMass(m3[1], D + p.r3 * (C - D), "S3"),
            PointMass(m4[1], base_E + p.r4 * (D - base_E), "S4"),
            PointMass(m1[2] + m2[0], B, "B"),
            PointMass(m2[2] + m3[2], C, "C"),
            PointMass(m3[0] + m4[2], D, "D"),
        ]

    def elbows(x, q):
        B, C, D = joints(x, q)
        return [_cross(B - base_A, C - B), _cross(D - base_E, C - D)]

    def elbow_angles(x, q):
        B, C, D = joints(x, q)
        return {
            "elbow_B": _signed_angle(B - base_A, C - B),
            "elbow_D": _signed_angle(D - base_E, C - D),
        }

    def inverse_kinematics(x):
        # Leg through base point P with links (l1, l2) and elbow sign σ of (B−P)×(C−B):
        # (B−P)×(C−B) = L1 |C−P| sin(φ − q), so q = φ − σ acos(c).
        def leg(P, l1, l2, sigma):
            v = x - P
            d2 = ca.sumsqr(v)
            cos_angle = (l1**2 + d2 - l2**2) / (2 * l1 * ca.sqrt(d2))
            # Clamped so that a pose on the workspace boundary (a Type-1 pose) survives
            # round-off; a pose out of reach then fails optsing's closure-residual check.
            cos_angle = ca.fmin(1.0, ca.fmax(-1.0, cos_angle))
            return angle(v) - sigma * ca.acos(cos_angle)

        return [leg(base_A, p.L1, p.L2, -1), leg(base_E, p.L4, p.L3, +1)]

    bodies = rigid_bodies if model is FiveBarModel.RIGID_BODIES else point_masses
    return Mechanism(
        f"five_bar[{model.value}]",
        ["x", "y"],
        ["q1", "q2"],
        closure,
        bodies=bodies,
        gravity=None if p.gravity == 0.0 else (0.0, -p.gravity),
        working_mode=WorkingMode("crossing", elbows, (-1, +1)),
        inverse_kinematics=None if newton_ik else inverse_kinematics,
        # Newton's start: the elbows of the crossing mode, both links pointing up.
        joint_seed=(np.radians(100.0), np.radians(80.0)),
        skeleton=lambda x, q: [[base_A, *joints(x, q), base_E]],
        passive_joints=elbow_angles,
        parameters={"model": model.value, **asdict(p)},
        mjcf=five_bar_mjcf(p),
        platform_frame=lambda x: (x, None),  # the tool point C
    )


#: Inertia of a planar link about its own axis in MJCF (kg·m²): MuJoCo wants every body's
#: principal inertias to obey the triangle inequality, so a link is rod-like,
#: ``(ε, I, I)``; no joint turns a link about its axis, so ε has no effect.
_AXIAL_INERTIA = 1e-9


def five_bar_mjcf(p: FiveBarParameters = FiveBarParameters()) -> MjcfDescription:
    """The 5R as MJCF: two hinge chains A–B–C and E–D–C closed at C by an equality
    ``connect`` of the sites ``C`` (on BC) and ``C_of_DC``; motors at A and E; the links'
    masses and inertias of ``p`` (whichever dynamic model optsing uses: the two are
    equivalent); contacts off (the links overlap in their plane). The elbow hinges are
    named as the passive joints (``elbow_B``, ``elbow_D``: the same angles). Each link's
    body frame has its x-axis along the link, so that a hinge's angle is optsing's.
    """
    def link(name, joint, at, length, r, mass, inertia, inside="", site=""):
        return (f'<body name="{name}" pos="{at[0]!r} {at[1]!r} 0">'
                f'<joint name="{joint}" type="hinge" axis="0 0 1"/>'
                f'<inertial pos="{r * length!r} 0 0" mass="{mass!r}" '
                f'diaginertia="{_AXIAL_INERTIA!r} {inertia!r} {inertia!r}"/>'
                f'{site}{inside}</body>')

    left = link("AB", "q1", (-p.a, 0.0), p.L1, p.r1, p.m1, p.I1, inside=link(
        "BC", "elbow_B", (p.L1, 0.0), p.L2, p.r2, p.m2, p.I2,
        site=f'<site name="C" pos="{p.L2!r} 0 0"/>'))
    right = link("ED", "q2", (p.a, 0.0), p.L4, p.r4, p.m4, p.I4, inside=link(
        "DC", "elbow_D", (p.L4, 0.0), p.L3, p.r3, p.m3, p.I3,
        site=f'<site name="C_of_DC" pos="{p.L3!r} 0 0"/>'))
    xml = mjcf_document("five_bar", (0.0, -p.gravity, 0.0), left + right,
                        mjcf_closure("C", "C_of_DC"),
                        '<motor name="q1" joint="q1"/><motor name="q2" joint="q2"/>')
    return MjcfDescription(xml, ("q1", "q2"), (PlatformReading("position", "C", 0),
                                               PlatformReading("position", "C", 1)))


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def _signed_angle(u, v):
    """The angle from ``u`` to ``v``, counter-clockwise positive, rad, in (−π, π]."""
    return ca.atan2(_cross(u, v), ca.dot(u, v))
