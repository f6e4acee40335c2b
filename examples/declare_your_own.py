"""Declare a parallel robot of your own, then analyse and plan it through its singularity.

A "biglide" (2-PRR): two carriages slide on the x-axis (actuated positions q1 < q2), and
two rods of length L join them to the tool point C = (x, y). When C is on the rail line
(y = 0) the rods are aligned: a Type-2 singularity. We move C from above the rail to
below it, through that singularity.

Run: .venv/bin/python examples/declare_your_own.py   (the test suite runs it too)
"""

import casadi as ca
import numpy as np

from optsing import (LinePath, Mechanism, PathOcp, PathTrajectory, PlanarRigidBody, PointMass,
                     WorkingMode, certify, paper_method_law, rest_to_rest_quintic)

L, M_TOOL, M_CARRIAGE, M_ROD, I_ROD = 0.3, 0.5, 1.0, 0.2, 0.2 * 0.3**2 / 12


def biglide() -> Mechanism:
    def rails(q):  # the carriages' pivots
        return ca.vertcat(q[0], 0), ca.vertcat(q[1], 0)

    def closure(x, q):  # each rod keeps its length
        P1, P2 = rails(q)
        return ca.vertcat(ca.sumsqr(x - P1) - L**2, ca.sumsqr(x - P2) - L**2)

    def bodies(x, q):  # every pose written with x and q only: no passive joint angles
        P1, P2 = rails(q)
        rod = [PlanarRigidBody(M_ROD, I_ROD, 0.5 * (P + x), ca.atan2(x[1] - P[1], x[0] - P[0]))
               for P in (P1, P2)]
        return [PointMass(M_TOOL, x), PointMass(M_CARRIAGE, P1), PointMass(M_CARRIAGE, P2), *rod]

    def inverse_kinematics(x):  # the working mode q1 < x < q2
        half = ca.sqrt(ca.fmax(L**2 - x[1] ** 2, 0))
        return ca.vertcat(x[0] - half, x[0] + half)

    return Mechanism(
        "biglide", ["x", "y"], ["q1", "q2"], closure, bodies=bodies,
        working_mode=WorkingMode("carriages_apart", lambda x, q: [x[0] - q[0], q[1] - x[0]], (1, 1)),
        inverse_kinematics=inverse_kinematics,
        skeleton=lambda x, q: [[rails(q)[0], x, rails(q)[1]]],
    )


def main():
    robot = biglide()
    path = LinePath((0.05, 0.12), (-0.05, -0.06))  # from above the rail to below it
    quintic = certify(robot, PathTrajectory(path, rest_to_rest_quintic(2.0)))
    planned = paper_method_law(robot, path, duration=2.0, crossing_time=1.0, crossing_rate=1.0)
    paper = certify(robot, PathTrajectory(path, planned.law))
    limit = float(paper.peak_torque.max())
    plan = PathOcp(robot, path, torque_limit=limit, nodes=60).solve(planned.law)
    fastest = certify(robot, plan.trajectory, torque_limit=limit)
    for name, cert in (("quintic", quintic), ("paper's method", paper), ("minimum time", fastest)):
        print(f"{name:>15}: {cert.duration:.4f} s, {cert.verdict.value}, "
              f"peak |force| {np.round(cert.peak_torque, 3).tolist()} N")
    return quintic, paper, fastest


if __name__ == "__main__":
    main()
