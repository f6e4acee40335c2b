"""PAMINSA with 4 DOF (Briot & Arakelian, Section 3.2, appendices A–D), declared through
optsing's public API.

Three pantograph legs move a platform ``x = (x, y, z, φ)`` (m, m, m, rad): the horizontal
motion ``(x, y, φ)`` by three rotary drives ``q_1..q_3`` (rad) and the vertical motion
``z`` by one linear drive ``q_v`` (m), common to the three legs.

The pantograph, reconstructed from the appendices' formulas (the paper's Fig. 7 is not in
the text). Leg ``i`` lives in the vertical plane through the base axis ``(R_b cos γ_i,
R_b sin γ_i)`` with horizontal direction ``d_i = (cos q_i, sin q_i)``:

- point 3 on the base axis at height ``z_3 = z_5 / k`` (appendix A), moved by the linear
  drive: ``q_v = z_3``, so that ``ż_5 = k q̇_v`` (appendix D's B rows 4–6);
- point 8 on the rotating link B10 of drive ``M_i``, sliding in its horizontal guide at
  height 0, at ``−X_5/(k − 1)`` along ``d_i`` (appendix A's ``X_8``);
- point 5 on the platform, ``x + R_pl (cos(φ + γ_i), sin(φ + γ_i)) + (0, 0, L_c)``, at
  ``X_5 = ρ_i`` along ``d_i``; so the closure is ``d_i ⊥ (5_i − 3_i)`` horizontally;
- point 9, the elbow: ``|9 − 8| = L_B3`` and ``|9 − 5| = L_B4`` (the two circles that
  appendix A's ``X_9, F`` solve, on its branch ``F = −(D − K)/(2E)``);
- the parallelogram 8–9–4–7: 4 on 9–5 at ``L_B4/k`` from 9, 7 = 8 + (4 − 9), so that
  3 lies on 7–4 at ``1/k`` of its length and 8, 3, 5 are aligned with
  ``5 = k·3 − (k − 1)·8``: the pantograph's law.

Links (checked term by term against appendix C's ``C_c1..C_c5`` and appendix B's
``C_v1, C_v2``, which fixes which link joins which points): B8 = 8–9, B4 = 9–5 and
B7 = 8–7 turn with ``ζ`` (B4, B7) or ``ε`` (B3, B8) in the leg's plane, and the plane
turns with ``q_i``; B3 = 7–4 carries point 3; B1 and B2 move with point 3 (B2 also turns
with ``q_i``); B10 turns about the base axis. Links are "perfect tubes" (eq. 44):
inertia ``diag(I_XX, I_YY, I_YY)`` with X along the link. Joint masses ``m_2..m_9`` are
point masses at their points (``m_2`` with point 3). Gravity along −z.

What the text does not give, and what is assumed here:

- ``L_c``, the vertical offset of the joints 5 above the platform point (appendix A),
  is a parameter, 0 by default;
- where B1's and B2's centres of mass sit along the base axis only adds a constant to
  the potential (appendix B's ``C_v4``): they are put at point 3;
- B2 and B10 turn about the vertical only, so only their vertical moments enter;
- appendix C's ``C_c4`` has ``m_7/(k²(k − 1))`` where the point positions give
  ``2 m_7/(k²(k − 1))`` (DESIGN.md §7); here the energy comes from the positions.

The three pantographs are one :class:`optsing.SubAssembly` (``_pantograph``: a leg's 14
bodies as expressions of ``x``, ``q_i`` and ``γ_i``), so that their wrench is derived once
and called per leg (benchmarks/README.md: the compiled node torque's C 4.7 times smaller,
its compile half as long).

Twist coordinates: the paper's 6-component twist ``(v_x, v_y, v_z, ω_x, ω_y, ω_z)`` of
point P restricted to the 4 DOF (``ω_x = ω_y = 0``) is ``(ẋ, ẏ, ż, φ̇)``; its A (6 × 6)
keeps rows 1–4 and columns 1, 2, 3, 6 (rows 5 and 6 repeat row 4 when ``ω_x = ω_y = 0``).
Its A and B satisfy ``A v + B q̇ = 0``; optsing's ``A ẋ = B q̇``: same A, opposite B.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from optsing import Mechanism, PointMass, RigidBody, SubAssembly, WorkingMode

from ._parameters import checked_parameters

__all__ = ["PaminsaParameters", "paminsa", "GAMMA", "leg_lines", "singular_circle_radius"]

#: Angular positions γ_i of the legs on the base and platform circles (appendix A), rad.
GAMMA = (-5.0 * np.pi / 6.0, -np.pi / 6.0, np.pi / 2.0)


@dataclass(frozen=True)
class PaminsaParameters:
    """The paper's Section 3.2 values. Lengths in m, masses in kg, inertias in kg·m²
    (printed as kg/m², DESIGN.md §7), g in m/s². ``L_c`` is not given (see the module)."""

    R_b: float = 0.35
    R_pl: float = 0.1
    k: float = 3.0
    L_B3: float = 0.42  # = L_B8: |8–9| and |7–4|
    L_B4: float = 0.63  # = k L_B7: |9–5|
    L_B10: float = 0.3635
    L_c: float = 0.0
    m_2: float = 0.214
    m_3: float = 0.338
    m_4: float = 0.262
    m_5: float = 0.233
    m_7: float = 3.08
    m_8: float = 0.305
    m_9: float = 0.259
    m_pl: float = 2.301
    m_B1: float = 1.221
    m_B2: float = 0.921
    m_B3: float = 0.406
    m_B4: float = 0.672
    m_B7: float = 0.107
    m_B8: float = 0.403
    m_B10: float = 0.436
    I_pl: float = 0.015
    I_XX_B3: float = 0.0038
    I_YY_B3: float = 0.02
    I_XX_B4: float = 0.0012
    I_YY_B4: float = 0.048
    I_XX_B7: float = 8e-4
    I_YY_B7: float = 0.003
    I_XX_B8: float = 0.0024
    I_YY_B8: float = 0.02
    I_B2: float = 0.003
    I_B10: float = 0.02
    gravity: float = 9.81


def singular_circle_radius(params: PaminsaParameters, phi: float) -> float:
    """The paper's eq. (40): the radius of case (c)'s circle of Type-2 poses, m."""
    return float(np.sqrt(params.R_pl**2 + params.R_b**2
                         - 2.0 * params.R_pl * params.R_b * np.cos(phi)))


def leg_lines(params: PaminsaParameters, x) -> np.ndarray:
    """The lines of the legs' horizontal wrenches on the platform, from the geometry alone
    (an independent check of Type-2): leg ``i`` can only push the platform's joint
    ``5_i`` normal to its plane, along ``n_i = (sin q_i, −cos q_i)``. Rows are the planar
    Plücker coordinates ``(n_x, n_y, (5_i − P) × n_i)``; Type-2 is rank < 3. Shape (3, 3).
    """
    x = np.asarray(x, dtype=float)
    rows = []
    for g in GAMMA:
        arm = params.R_pl * np.array([np.cos(x[3] + g), np.sin(x[3] + g)])
        d = x[:2] + arm - params.R_b * np.array([np.cos(g), np.sin(g)])
        n = np.array([d[1], -d[0]]) / np.linalg.norm(d)
        rows.append([n[0], n[1], arm[0] * n[1] - arm[1] * n[0]])
    return np.array(rows)


def _link_frame(axis, normal):
    """A rotation whose first column is the unit vector ``axis`` and second ``normal``."""
    axis = axis / ca.norm_2(axis)
    return ca.horzcat(axis, normal, ca.cross(axis, normal))


def _elbow(p: PaminsaParameters, rho, z5):
    """Appendix A: the elbow 9 from the circles ``|9 − 8| = L_B3``, ``|9 − 5| = L_B4`` in
    the leg's plane. Returns ``X_8, X_9, F`` (9's reach along ``d_i`` and height) and the
    discriminant ``D² − 4EC`` (negative where the pantograph cannot reach)."""
    X8 = -rho / (p.k - 1.0)
    A = (p.L_B4**2 - p.L_B3**2 - rho**2 + X8**2 - z5**2) / (2.0 * p.k * X8)
    B = z5 / (p.k * X8)
    C = p.L_B3**2 - X8**2 + 2.0 * A * X8 - A**2
    D = 2.0 * B * (X8 - A)
    E = -(B**2 + 1.0)
    discriminant = D**2 - 4.0 * E * C
    F = -(D - ca.sqrt(discriminant)) / (2.0 * E)
    return X8, A + B * F, F, discriminant


def _platform_joint(p: PaminsaParameters, x, g):
    """Point 5 of the leg at angle ``g`` (γ_i, a number or a CasADi symbol)."""
    return ca.vertcat(x[0] + p.R_pl * ca.cos(x[3] + g), x[1] + p.R_pl * ca.sin(x[3] + g),
                      x[2] + p.L_c)


def _base_point(p: PaminsaParameters, g):
    return ca.vertcat(p.R_b * ca.cos(g), p.R_b * ca.sin(g), 0.0)


def _leg(p: PaminsaParameters, x, qi, g):
    """Every point of the pantograph at angle ``g`` (γ_i) driven by ``q_i``, as CasADi
    expressions of ``x``, ``q_i`` and ``g``."""
    e_z = ca.DM([0.0, 0.0, 1.0])
    base, p5 = _base_point(p, g), _platform_joint(p, x, g)
    d = ca.vertcat(ca.cos(qi), ca.sin(qi), 0.0)
    normal = ca.vertcat(-ca.sin(qi), ca.cos(qi), 0.0)
    rho = ca.dot(p5 - base, d)  # X_5: the horizontal reach of point 5
    X8, X9, F, _ = _elbow(p, rho, p5[2])
    p3 = base + e_z * (p5[2] / p.k)
    p8 = base + X8 * d
    p9 = base + X9 * d + e_z * F
    return {"base": base, "d": d, "normal": normal, "rho": rho, "3": p3,
            "4": p9 + (p5 - p9) / p.k, "5": p5, "7": p8 + (p5 - p9) / p.k, "8": p8, "9": p9}


def _legs(p: PaminsaParameters, x, q):
    """Every point of the three pantographs, as CasADi expressions of ``x`` and ``q``."""
    return [_leg(p, x, q[i], GAMMA[i]) for i in range(3)]


def _pantograph(p: PaminsaParameters):
    """``bodies(x, q, gamma)``: one pantograph's 14 bodies, driven by ``q = (q_i,)``, at
    ``gamma = (γ_i,)`` (a :class:`optsing.SubAssembly`: the three legs are one Function)."""
    # "Perfect tubes" (eq. 44): X along the link, I_YY = I_ZZ.
    tube = {name: np.diag([ixx, iyy, iyy]) for name, ixx, iyy in (
        ("B3", p.I_XX_B3, p.I_YY_B3), ("B4", p.I_XX_B4, p.I_YY_B4),
        ("B7", p.I_XX_B7, p.I_YY_B7), ("B8", p.I_XX_B8, p.I_YY_B8))}

    def pantograph(x, q, gamma):
        leg = _leg(p, x, q[0], gamma[0])
        n, d = leg["normal"], leg["d"]
        turn = _link_frame(d, n)  # turns about the vertical with q_i
        return [
            PointMass(p.m_2, leg["3"], "m2"),
            PointMass(p.m_3, leg["3"], "m3"),
            PointMass(p.m_4, leg["4"], "m4"),
            PointMass(p.m_5, leg["5"], "m5"),
            PointMass(p.m_7, leg["7"], "m7"),
            PointMass(p.m_8, leg["8"], "m8"),
            PointMass(p.m_9, leg["9"], "m9"),
            PointMass(p.m_B1, leg["3"], "B1"),
            RigidBody(p.m_B2, np.diag([0.0, 0.0, p.I_B2]), leg["3"], turn, "B2"),
            RigidBody(p.m_B10, np.diag([0.0, 0.0, p.I_B10]),
                      leg["base"] - 0.5 * p.L_B10 * d, turn, "B10"),
            RigidBody(p.m_B8, tube["B8"], 0.5 * (leg["8"] + leg["9"]),
                      _link_frame(leg["9"] - leg["8"], n), "B8"),
            RigidBody(p.m_B4, tube["B4"], 0.5 * (leg["9"] + leg["5"]),
                      _link_frame(leg["5"] - leg["9"], n), "B4"),
            RigidBody(p.m_B7, tube["B7"], 0.5 * (leg["8"] + leg["7"]),
                      _link_frame(leg["7"] - leg["8"], n), "B7"),
            RigidBody(p.m_B3, tube["B3"], 0.5 * (leg["7"] + leg["4"]),
                      _link_frame(leg["4"] - leg["7"], n), "B3"),
        ]

    return pantograph


def paminsa(**parameters: float) -> Mechanism:
    """PAMINSA with 4 DOF as a :class:`optsing.Mechanism`.

    Parameters
    ----------
    **parameters : float
        Overrides of :class:`PaminsaParameters` (``L_c`` may be any finite number, the
        others must be positive; ``gravity`` may be 0).

    Examples
    --------
    At the paper's P_s = (0.25, 0) the platform is Type-2 singular (eq. 40's circle):

    >>> import numpy as np
    >>> robot = paminsa()
    >>> x = np.array([0.25, 0.0, -0.45, 0.0])
    >>> bool(abs(robot.det_A(x, robot.inverse_kinematics(x))) < 1e-15)
    True
    """
    p = checked_parameters(PaminsaParameters, "paminsa", parameters,
                           may_be_zero=("gravity", "L_c"), signed=("L_c",))

    def closure(x, q):
        rows = []
        for i in range(3):
            arm = _platform_joint(p, x, GAMMA[i]) - _base_point(p, GAMMA[i])
            rows.append(arm[0] * ca.sin(q[i]) - arm[1] * ca.cos(q[i]))
        rows.append(p.k * q[3] - x[2] - p.L_c)
        return ca.vertcat(*rows)

    pantograph = _pantograph(p)

    def bodies(x, q):
        platform = RigidBody(p.m_pl, np.diag([0.0, 0.0, p.I_pl]), x[:3],
                             _link_frame(ca.vertcat(ca.cos(x[3]), ca.sin(x[3]), 0.0),
                                         ca.vertcat(-ca.sin(x[3]), ca.cos(x[3]), 0.0)),
                             "platform")
        # The three identical pantographs, derived once (their bodies m2_1 … B3_3).
        return [platform, *(SubAssembly(f"{i + 1}", pantograph, [i], [GAMMA[i]])
                            for i in range(3))]

    def inverse_kinematics(x):
        q = []
        for i in range(3):
            arm = _platform_joint(p, x, GAMMA[i]) - _base_point(p, GAMMA[i])
            reach = _elbow(p, ca.norm_2(arm[:2]), arm[2])[3]
            # NaN (out of reach) where the pantograph's two circles do not meet.
            q.append(ca.if_else(reach >= 0, ca.atan2(arm[1], arm[0]), np.nan))
        q.append((x[2] + p.L_c) / p.k)
        return ca.vertcat(*q)

    def mode(x, q):
        return [leg["rho"] for leg in _legs(p, x, q)]

    def skeleton(x, q):
        legs = _legs(p, x, q)
        lines = [[leg["5"] for leg in legs] + [legs[0]["5"]]]
        for leg in legs:
            lines += [[leg["base"], leg["8"], leg["9"], leg["5"]],
                      [leg["7"], leg["3"], leg["4"]], [leg["8"], leg["7"]],
                      [leg["base"], leg["3"]]]
        return lines

    return Mechanism(
        "paminsa", ["x", "y", "z", "phi"], ["q1", "q2", "q3", "qv"], closure, bodies=bodies,
        gravity=(0.0, 0.0, -p.gravity),
        working_mode=WorkingMode("points_5_ahead", mode, (1, 1, 1)),
        inverse_kinematics=inverse_kinematics,
        characteristic_length=p.R_pl, angular_coordinates=["phi"],
        parameters=asdict(p), skeleton=skeleton,
        platform_frame=lambda x: (x[:3], _link_frame(ca.vertcat(ca.cos(x[3]), ca.sin(x[3]), 0.0),
                                                     ca.vertcat(-ca.sin(x[3]), ca.cos(x[3]), 0.0))),
    )
