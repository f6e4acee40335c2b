"""The 3-RPR and 3-RRR, declared through the public API only: dynamics, loci, laws, plans."""

from __future__ import annotations

import numpy as np
import pytest

from support import closure_jacobians_by_differences, power_and_energy_rate, sine_motion
from optsing import LinePath, PathTrajectory, api, certify, find_crossings, paper_method_law
from optsing import rest_to_rest_quintic
from optsing.verify import Verdict
from optsing_problems.planar_3dof import leg_lines, three_rpr, three_rrr

CASES = {
    # mechanism factory, a pose well inside the workspace, the config's line
    "three_rpr": (three_rpr, np.array([0.02, -0.01, 0.25]),
                  LinePath((0.03, 0.02, -0.35), (-0.03, -0.01, 0.3))),
    "three_rrr": (three_rrr, np.array([0.01, 0.02, 0.2]),
                  LinePath((0.02, 0.01, 0.3), (-0.02, 0.0, 0.9))),
}


@pytest.fixture(scope="module", params=CASES, ids=list(CASES))
def case(request):
    factory, pose, line = CASES[request.param]
    return factory(), pose, line


def test_power_balance_along_a_smooth_motion(case):
    mech, pose, _ = case
    motion = sine_motion(pose, np.array([0.02, 0.015, 0.1]), np.array([1.1, 1.7, 2.3]))
    power, energy_rate = power_and_energy_rate(mech, motion, np.linspace(0.0, 2.0, 41))
    np.testing.assert_allclose(power, energy_rate, rtol=0, atol=1e-8 * np.abs(power).max())


def test_A_and_B_match_finite_differences(case):
    mech, pose, _ = case
    rng = np.random.default_rng(4)
    for _ in range(3):
        x = pose + rng.normal(scale=[0.01, 0.01, 0.05])
        q = mech.inverse_kinematics(x)
        A_fd, B_fd = closure_jacobians_by_differences(mech, x, q)
        np.testing.assert_allclose(mech.A(x, q), A_fd, atol=1e-8)
        np.testing.assert_allclose(mech.B(x, q), B_fd, atol=1e-8)


def _distance_to_concurrency(mech, x, q) -> float:
    """Distance from the intersection of leg lines 1 and 2 to line 3 (0: concurrent)."""
    (p1, d1), (p2, d2), (p3, d3) = leg_lines(mech, x, q)
    t = np.linalg.solve(np.column_stack([d1, -d2]), p2 - p1)
    meet = p1 + t[0] * d1
    normal = np.array([-d3[1], d3[0]]) / np.linalg.norm(d3)
    return float(abs(normal @ (meet - p3)))


def test_locus_search_recovers_concurrent_lines(case):
    mech, pose, line = case
    (crossing,) = find_crossings(mech, line, np.linspace(0.0, 1.0, 201))
    x = line(crossing.u)
    q = mech.inverse_kinematics(x)
    assert _distance_to_concurrency(mech, x, q) < 1e-12
    far = _distance_to_concurrency(mech, pose, mech.inverse_kinematics(pose))
    assert far > 1e-3  # away from the locus the lines do not meet


def test_quintic_not_passable_paper_method_passable_min_time_certified(case):
    mech, _, line = case
    quintic = certify(mech, PathTrajectory(line, rest_to_rest_quintic(2.0)))
    assert quintic.verdict is Verdict.NOT_PASSABLE
    method = paper_method_law(mech, line, 2.0, 1.0, 1.0).law
    planned = certify(mech, PathTrajectory(line, method))
    assert planned.verdict is Verdict.PASSABLE
    limit = planned.peak_torque.max()
    report = api.solve(mech, line, method, torque_limit=limit, ocp_options={"nodes": 40})
    assert report.success and report.certificate.verdict is Verdict.PASSABLE
    assert report.result.duration < 2.0
