"""The 6-UPS Gough–Stewart platform: 6-DOF dynamics, the singular orientation, the laws."""

from __future__ import annotations

import numpy as np
import pytest

from support import closure_jacobians_by_differences, power_and_energy_rate, sine_motion
from optsing import LinePath, PathTrajectory, api, certify, find_crossings, paper_method_law
from optsing import rest_to_rest_quintic
from optsing.verify import CertificationSettings, Verdict
from optsing_problems.gough_stewart import GoughStewartParameters, gough_stewart, plucker_lines

YAW_TURN = LinePath((0.0, 0.0, 0.5, 0.0, 0.0, 1.2), (0.0, 0.0, 0.5, 0.0, 0.0, 1.9))
HOME = np.array([0.01, -0.02, 0.5, 0.05, -0.04, 0.3])


@pytest.fixture(scope="module")
def platform():
    return gough_stewart()


def test_power_balance_along_a_smooth_6dof_motion(platform):
    """Σ τ_i q̇_i = dE/dt with gravity, orientation and all six legs moving."""
    motion = sine_motion(HOME, np.array([0.02, 0.015, 0.03, 0.08, 0.06, 0.2]),
                         np.array([1.1, 1.7, 2.3, 1.3, 1.9, 0.7]))
    power, energy_rate = power_and_energy_rate(platform, motion, np.linspace(0.0, 2.0, 21))
    np.testing.assert_allclose(power, energy_rate, rtol=0, atol=1e-7 * np.abs(power).max())


def test_A_and_B_match_finite_differences(platform):
    q = platform.inverse_kinematics(HOME)
    A_fd, B_fd = closure_jacobians_by_differences(platform, HOME, q)
    np.testing.assert_allclose(platform.A(HOME, q), A_fd, atol=1e-8)
    np.testing.assert_allclose(platform.B(HOME, q), B_fd, atol=1e-8)


def test_singular_orientation_confirmed_by_the_plucker_lines(platform):
    """optsing's search on A_t finds yaw = π/2; the rank of the six legs' Plücker lines,
    computed from the geometry alone, drops there and only there."""
    (crossing,) = find_crossings(platform, YAW_TURN, np.linspace(0.0, 1.0, 101))
    x = YAW_TURN(crossing.u)
    assert x[5] == pytest.approx(np.pi / 2, abs=1e-9)
    sigma = np.linalg.svd(plucker_lines(GoughStewartParameters(), x), compute_uv=False)
    assert sigma[-1] / sigma[0] < 1e-12
    sigma_home = np.linalg.svd(plucker_lines(GoughStewartParameters(), HOME), compute_uv=False)
    assert sigma_home[-1] / sigma_home[0] > 1e-2


def test_the_parametrisation_singularity_is_not_a_type2_singularity(platform):
    """det A = det A_t · det E with det E = cos(pitch): det A vanishes at pitch ±90° where
    the mechanism is regular; optsing judges Type-2 on A_t."""
    for pitch in (0.3, 1.2, 1.5):
        x = np.array([0.0, 0.0, 0.55, 0.0, pitch, 0.4])
        q = platform.inverse_kinematics(x)
        A_t = platform.twist_jacobian(x, q)
        assert platform.det_A(x, q) == pytest.approx(np.linalg.det(A_t) * np.cos(pitch), rel=1e-9)
    ratio_t = [np.linalg.svd(platform.twist_jacobian(x, platform.inverse_kinematics(x)), compute_uv=False)
               for x in (np.array([0.0, 0.0, 0.55, 0.0, 1.5, 0.4]),)]
    assert ratio_t[0][-1] / ratio_t[0][0] > 1e-3  # regular, though cos(pitch) = 0.07


def test_laws_and_minimum_time_plan(platform):
    quick = CertificationSettings(samples=1001)
    quintic = certify(platform, PathTrajectory(YAW_TURN, rest_to_rest_quintic(0.8)), settings=quick)
    assert quintic.verdict is Verdict.NOT_PASSABLE
    method = paper_method_law(platform, YAW_TURN, 0.8, 0.3, 3.0)
    assert method.crossing_acceleration == pytest.approx(63.75, rel=1e-3)  # the weight's due
    planned = certify(platform, PathTrajectory(YAW_TURN, method.law), settings=quick)
    assert planned.verdict is Verdict.PASSABLE
    report = api.solve(platform, YAW_TURN, method.law, torque_limit=863.2,
                       ocp_options={"nodes": 30, "jerk_regularization": 1e-12},
                       settings={"samples": 1001})
    assert report.success and report.certificate.verdict is Verdict.PASSABLE
    assert report.result.duration < 0.5 * 0.8
