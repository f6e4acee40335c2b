"""Re-timing with toppra through the crossing: the paper's line against the OCP's limit."""

from __future__ import annotations

import numpy as np
import pytest
import toppra

from support import PAPER_LINE
from optsing import BoundaryState, LinePath, PathOcp, certify, paper_method_law
from optsing.retime import RetimeFailure, retime
from optsing.retime.engine import ToppraPath
from optsing.verify import Verdict

LINE = LinePath(*PAPER_LINE)
TAU_MAX = 0.3435


@pytest.fixture(scope="module")
def retimed(five_bar_rigid):
    return retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, grid=400)


def test_retimed_duration_is_the_minimum_time(five_bar_rigid, retimed):
    """toppra cannot impose zero end accelerations: compare with the OCP whose end
    accelerations are free (N = 200: 1.597136 s; it converges to 1.59711 s)."""
    guess = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    free = BoundaryState(0.0, None)
    ocp = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=200, start=free, end=free).solve(guess)
    assert retimed.duration == pytest.approx(ocp.duration, rel=5e-3)
    assert retimed.duration > ocp.duration * (1 - 1e-3)  # not faster than the optimum


def test_retimed_plan_is_certified_next_to_the_crossing_too(five_bar_rigid, retimed):
    cert = certify(five_bar_rigid, retimed.trajectory, torque_limit=TAU_MAX)
    assert cert.verdict is Verdict.PASSABLE
    (crossing,) = cert.crossings
    np.testing.assert_allclose(crossing.torque_before, crossing.torque_after, atol=1e-9)
    assert np.all(cert.peak_torque <= TAU_MAX * (1 + 1e-3))
    near = np.abs(cert.motion.t - crossing.t) < 1e-2
    assert np.abs(cert.motion.tau[near]).max() <= TAU_MAX * (1 + 1e-3)
    assert retimed.condition_correction < 1e-6  # toppra held the condition nearly already


def test_output_is_toppras_constant_acceleration_parametrization(retimed):
    reference = toppra.parametrizer.ParametrizeConstAccel(ToppraPath(LINE), retimed.grid, retimed.sd)
    assert retimed.duration == pytest.approx(reference.path_interval[1], rel=1e-12)
    t = np.linspace(0.0, retimed.duration, 57)
    np.testing.assert_allclose(retimed.trajectory(t), reference(t), atol=1e-9)


def test_toppra_holds_the_condition_to_its_tolerance(retimed):
    """Before the exact restoration, toppra's own solution met the condition on both
    segments to its LP tolerance: the restoration moves ṡ² by less than 1e-6."""
    assert 0.0 < retimed.condition_correction < 1e-6
    k = retimed.coefficients.crossing_index[0]
    assert retimed.grid[k] == pytest.approx(0.5002551560732234, abs=1e-12)  # on the grid


def test_stock_toppra_torque_constraint_fails_the_certificate(five_bar_rigid):
    """Inverse dynamics divides by det A: on a grid that ignores the crossing, toppra's
    stock torque constraint gives a plan (1.598 s) whose torque is unbounded there."""
    stock = retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, grid=400, stock_torque=True)
    cert = certify(five_bar_rigid, stock.trajectory, torque_limit=TAU_MAX)
    assert cert.verdict is Verdict.NOT_PASSABLE


def test_deceleration_limit_tighter_than_acceleration(five_bar_rigid):
    accel, decel = 2.0, 0.8  # rad/s²; unlimited, the plan reaches +2.34 and −1.50
    both = retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, joint_acceleration_limit=accel,
                  joint_deceleration_limit=decel, grid=400)
    symmetric = retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, joint_acceleration_limit=accel,
                       grid=400)
    assert both.duration > symmetric.duration
    cert = certify(five_bar_rigid, both.trajectory, torque_limit=TAU_MAX,
                   joint_acceleration_limit=accel, joint_deceleration_limit=decel)
    assert cert.verdict is Verdict.PASSABLE
    assert cert.checks["joint_deceleration_limit"].peak.max() == pytest.approx(decel, rel=1e-3)
    qd, qdd = cert.motion.qd, cert.motion.qdd
    along = np.sign(qd) * qdd  # > 0 speeding up, < 0 slowing down
    assert along.max() <= accel * (1 + 1e-3)
    assert along.min() >= -decel * (1 + 1e-3)
    assert along.min() <= -decel * 0.99  # the deceleration limit is active


def test_velocity_limit(five_bar_rigid):
    limited = retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, joint_velocity_limit=0.6, grid=300)
    cert = certify(five_bar_rigid, limited.trajectory, torque_limit=TAU_MAX,
                   joint_velocity_limit=0.6)
    assert cert.verdict is Verdict.PASSABLE
    assert cert.checks["joint_velocity_limit"].peak.max() == pytest.approx(0.6, rel=1e-3)


def test_a_grid_too_coarse_at_the_crossing_is_refused(five_bar_rigid):
    from optsing import InputError

    with pytest.raises(InputError, match="too coarse around a crossing"):
        retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, grid=[0.0, 0.3, 1.0])  # s* next to the end


def test_unreachable_limits_fail_cleanly():
    """On an inclined plane the drives must hold the weight: 1e-3 N·m cannot."""
    from optsing_problems.five_bar import five_bar

    with pytest.raises(RetimeFailure, match="no parametrization"):
        retime(five_bar(gravity=0.3), LINE, torque_limit=1e-3, grid=100)


def test_adjugate_on_and_off_the_locus():
    """adj(A) A = det(A) I, for regular, nearly singular and singular matrices."""
    from optsing.retime import _adjugate

    rng = np.random.default_rng(2)
    A = rng.normal(size=(6, 3, 3))
    A[3] = np.outer([1.0, 2.0, 3.0], [0.5, -1.0, 2.0]) + np.outer([0.0, 1.0, 0.0], [1.0, 0.0, 1.0])
    A[4] = A[3] + 1e-9 * rng.normal(size=(3, 3))
    A[5] = np.zeros((3, 3))
    adj = _adjugate(A)
    for k in range(6):
        np.testing.assert_allclose(adj[k] @ A[k], np.linalg.det(A[k]) * np.eye(3), atol=1e-9)
    assert np.abs(adj[3]).max() > 0.1  # rank 2: the adjugate is not zero


def test_another_limit_on_the_same_model_reuses_its_coefficients(five_bar_rigid):
    """The coefficients do not depend on the limits: a second re-timing on the same path
    model and grid takes the first one's, which no caller can edit in place."""
    from optsing.singularity import PathModel

    line = LinePath(*PAPER_LINE)
    model = PathModel(five_bar_rigid, line)
    first = retime(five_bar_rigid, line, torque_limit=0.3435, grid=200, model=model)
    second = retime(five_bar_rigid, line, torque_limit=0.3, grid=200, model=model)
    assert second.coefficients is first.coefficients and second.duration > first.duration
    fresh = retime(five_bar_rigid, line, torque_limit=0.3, grid=200)  # a model of its own
    assert fresh.duration == pytest.approx(second.duration, rel=1e-12)
    with pytest.raises(ValueError):
        first.coefficients.a_N[0, 0] = 0.0
