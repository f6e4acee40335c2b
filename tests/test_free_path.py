"""Free-path optimal control: the optimiser chooses the path and where it crosses."""

from __future__ import annotations

import numpy as np
import pytest

from support import PAPER_LINE
from optsing import BowedPath, LinePath, PathOcp, PathTrajectory, api, certify, rest_to_rest_quintic
from optsing.ocp import FreePathOcp
from optsing.verify import Verdict

START, GOAL = PAPER_LINE
TAU_MAX = 0.3435


def test_free_path_fixed_to_the_line_is_the_path_constrained_problem(five_bar_rigid):
    """Same transcription when every node is held on the line: the same optimum."""
    line = LinePath(START, GOAL)
    guess = rest_to_rest_quintic(2.0)
    free = FreePathOcp(five_bar_rigid, START, GOAL, torque_limit=TAU_MAX, nodes=40, fixed_line=True)
    on_line = free.solve(PathTrajectory(line, guess))
    path = PathOcp(five_bar_rigid, line, torque_limit=TAU_MAX, nodes=40).solve(guess)
    assert on_line.success and path.success
    assert on_line.duration == pytest.approx(path.duration, rel=1e-8)


def test_free_path_beats_the_line_and_is_certified(five_bar_rigid):
    report = api.solve_free_path(five_bar_rigid, START, GOAL, rest_to_rest_quintic(2.0),
                                 ocp_options={"nodes": 40}, torque_limit=TAU_MAX, bows=(0.0,))
    line = PathOcp(five_bar_rigid, LinePath(START, GOAL), torque_limit=TAU_MAX, nodes=40).solve(
        rest_to_rest_quintic(2.0))
    assert report.success
    assert report.certificate.verdict is Verdict.PASSABLE
    assert report.result.duration < 0.97 * line.duration
    (crossing,) = report.certificate.crossings
    assert np.linalg.norm(crossing.x - LinePath(START, GOAL)(0.5002552)) > 0.02  # elsewhere
    np.testing.assert_allclose(crossing.torque_before, crossing.torque_after, atol=1e-6)
    assert report.summary["joinable_without_crossing"] is None  # no map asked


def test_start_and_goal_on_the_same_side_do_not_cross(five_bar_rigid):
    goal = (0.05, 0.40)  # the line to it stays on C0's side of the locus
    workspace = api.WorkspaceSpec(((-0.5, 0.5), (-0.3, 0.55)), resolution=80)
    report = api.solve_free_path(five_bar_rigid, START, goal, rest_to_rest_quintic(1.0),
                                 ocp_options={"nodes": 30}, torque_limit=TAU_MAX, bows=(0.0,), workspace=workspace)
    assert report.success and report.certificate.verdict is Verdict.NO_CROSSING
    x = report.result.trajectory(np.linspace(0.0, report.result.duration, 400))
    det_A = five_bar_rigid.det_A(x, five_bar_rigid.joint_path(x))
    assert np.all(np.sign(det_A) == np.sign(det_A[0]))
    assert report.summary["joinable_without_crossing"] is True


def test_a_crossing_count_that_the_signs_forbid_is_an_input_error(five_bar_rigid):
    from optsing import InputError

    with pytest.raises(InputError, match="must be 1 plus an even number"):
        FreePathOcp(five_bar_rigid, START, GOAL, torque_limit=TAU_MAX, crossings=0)


def test_bowed_path_derivatives():
    from support import five_point_derivative

    path = BowedPath(START, GOAL, 0.3)
    s = np.linspace(0.1, 0.9, 7)
    np.testing.assert_allclose(path(np.array([0.0, 1.0])), [START, GOAL], atol=1e-15)
    for order in (1, 2, 3):
        np.testing.assert_allclose(path(s, order), five_point_derivative(lambda v: path(v, order - 1), s, 1e-4),
                                   rtol=1e-7, atol=1e-9)
