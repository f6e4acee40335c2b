"""Optimal control along a path: an analytic oracle, the paper's line, the two forms."""

from __future__ import annotations

import numpy as np
import pytest

from support import PAPER_LINE
from optsing import (
    InputError, LinePath, Mechanism, PathTrajectory, PointMass, certify, paper_method_law,
    rest_to_rest_quintic,
)
from optsing.ocp.guess import phase_samples
from optsing.ocp import BoundaryState, ConditionForm, Objective, OcpStatus, PathOcp, solve_path_ocp
from optsing.verify import Verdict

LINE = LinePath(*PAPER_LINE)
TAU_MAX = 0.3435  # N·m: configs/five_bar_min_time.yaml


@pytest.fixture(scope="module")
def guess(five_bar_rigid):
    return paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law


@pytest.fixture(scope="module")
def min_time(five_bar_rigid, guess):
    return {
        N: PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=N).solve(guess) for N in (25, 50, 100)
    }


def test_bang_bang_oracle_for_a_slider():
    """A mass m moved by d under |F| ≤ F_max, rest to rest: T* = 2 √(m d / F_max).

    Jerk control smooths the switch, so T_N approaches T* from above as N grows."""
    slider = Mechanism("slider", ["x"], ["q"], closure=lambda x, q: x - q,
                       bodies=lambda x, q: [PointMass(2.0, x)], inverse_kinematics=lambda x: x)
    path = LinePath((0.0,), (1.0,))
    exact = 2.0 * np.sqrt(2.0 * 1.0 / 4.0)
    durations = [solve_path_ocp(slider, path, rest_to_rest_quintic(2.0), 4.0, nodes=N).duration
                 for N in (40, 160)]
    assert exact < durations[1] < durations[0] < exact * 1.05
    assert durations[1] - exact < 0.3 * (durations[0] - exact)


def test_min_time_on_the_paper_line_is_certified_and_fast(five_bar_rigid, min_time):
    result = min_time[100]
    assert result.status is OcpStatus.SOLVED
    # 1.613347 s at N = 100 (an independent review's acceleration-controlled
    # transcription converges to about 1.60 s); the paper's law takes 2 s.
    assert result.duration == pytest.approx(1.613347, abs=2e-6)
    cert = certify(five_bar_rigid, result.trajectory, torque_limit=TAU_MAX)
    assert cert.verdict is Verdict.PASSABLE
    (crossing,) = cert.crossings
    np.testing.assert_allclose(crossing.torque_before, crossing.torque_after, atol=1e-6)
    assert np.all(cert.peak_torque <= TAU_MAX * (1 + 1e-3))


def test_crossing_torque_formula_matches_the_certificate(five_bar_rigid, min_time):
    """The OCP bounds the crossing torque by L'Hôpital's λ = λ0 + μu formula; the
    certificate fits it independently from τ(t_c ± δ) on the exact cubic."""
    result = min_time[100]
    cert = certify(five_bar_rigid, result.trajectory, torque_limit=TAU_MAX)
    k = int(np.argmin(np.abs(result.nodes.t - cert.crossings[0].t)))
    np.testing.assert_allclose(result.nodes.tau[k], cert.crossings[0].torque_after, atol=1e-6)


def test_crossing_formula_with_gravity_and_uneven_links():
    """The same check where γ ≠ 0 (an inclined plane, g = 0.3 m/s²) and r_i ≠ 0.5."""
    from optsing_problems.five_bar import five_bar

    robot = five_bar(gravity=0.3, r2=0.3, r4=0.7)
    guess = paper_method_law(robot, LINE, 2.0, 1.0, 1.0).law
    result = PathOcp(robot, LINE, torque_limit=0.5, nodes=40).solve(guess)
    cert = certify(robot, result.trajectory, torque_limit=0.5)
    (crossing,) = cert.crossings  # (at N = 40 the limit is overshot between nodes: not the point)
    assert crossing.bounded and abs(crossing.condition.gamma) > 0.1
    k = int(np.argmin(np.abs(result.nodes.t - crossing.t)))
    np.testing.assert_allclose(result.nodes.tau[k], crossing.torque_after, atol=1e-6)


def test_node_arrays_line_up(min_time):
    nodes = min_time[100].nodes
    assert nodes.tau.shape == (nodes.t.size, 2)
    assert nodes.jerk.size == nodes.t.size - 1
    # At the nodes off the locus the torque is the inverse dynamics of the plan.
    result = min_time[100]
    cert_motion = result.trajectory
    t = nodes.t[[0, 10, 80]]
    x, xd, xdd = (cert_motion(t, k) for k in range(3))
    from optsing_problems.five_bar import five_bar

    robot = five_bar()
    tau = robot.torque(x, xd, xdd, robot.joint_path(x))
    np.testing.assert_allclose(nodes.tau[[0, 10, 80]], tau, atol=1e-9)


def test_durations_converge_with_the_grid(min_time):
    """Each doubling of N shortens the plan, by less each time (first order here)."""
    T = [min_time[N].duration for N in (25, 50, 100)]
    assert T[0] > T[1] > T[2]
    assert 0.3 < (T[1] - T[2]) / (T[0] - T[1]) < 0.7


def test_point_and_lambda_forms_agree(five_bar_rigid, guess, min_time):
    lam = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=50, condition_form=ConditionForm.LAMBDA)
    result = lam.solve(guess)
    # The issue asks for 1e-4; the two forms share the optimum to IPOPT's tolerance.
    assert result.duration == pytest.approx(min_time[50].duration, rel=1e-8)


def test_a_guess_that_crosses_back_starts_from_a_smoothstep_in_that_phase(five_bar_rigid):
    """The paper's method crossing at t = 0.6 s with ṡ_c = 2 gives a degree-8 law that
    comes back to s = 0.24 after the crossing at s* = 0.5: sampled and clipped, nodes of
    the phase after the crossing would sit on the locus (det A = 0)."""
    turning = paper_method_law(five_bar_rigid, LINE, 2.0, 0.6, 2.0).law
    s_star = 0.5002551560732234
    t = np.linspace(0.6, 2.0, 21)
    assert turning(t[1:-1])[:, 0].min() < s_star  # it comes back over the locus
    s, sd, sdd = phase_samples(turning, t, s_star, 1.0, on_locus=(True, False))
    assert np.all(np.diff(s) > 0) and s[0] == pytest.approx(s_star, abs=1e-12) and s[-1] == 1.0
    np.testing.assert_allclose([sd[0], sdd[0]], [turning(0.6, 1)[0], turning(0.6, 2)[0]])
    # Off the locus, a law that strays is clipped as before (onto the path's start here).
    early = np.linspace(0.0, 0.6, 21)
    assert turning(early)[:, 0].min() < 0.0
    kept = phase_samples(turning, early, 0.0, s_star, on_locus=(False, True))
    np.testing.assert_allclose(kept[0], np.clip(turning(early)[:, 0], 0.0, s_star))


@pytest.mark.parametrize("form", [ConditionForm.POINT, ConditionForm.LAMBDA])
def test_a_guess_that_crosses_back_reaches_the_same_optimum(five_bar_rigid, guess, form):
    turning = paper_method_law(five_bar_rigid, LINE, 2.0, 0.6, 2.0).law
    ocp = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=50, condition_form=form)
    result = ocp.solve(turning)
    assert result.success and result.grid.split == (15, 35)  # the guess's crossing time
    expected = ocp.solve(guess, grid=result.grid)  # the well-behaved guess, the same grid
    assert result.duration == pytest.approx(expected.duration, rel=1e-8)


def test_warm_start_converges_at_once(five_bar_rigid, guess, min_time):
    result = min_time[50]
    again = result.problem.solve(warm_start=result)
    assert again.duration == pytest.approx(result.duration, rel=1e-8)
    assert again.iterations <= max(3, result.iterations // 3)


def test_min_effort_in_the_paper_time(five_bar_rigid, guess):
    result = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=60, objective=Objective(effort=1.0),
                     final_time=2.0).solve(guess)
    assert result.duration == pytest.approx(2.0, abs=1e-9)
    cert = certify(five_bar_rigid, result.trajectory, torque_limit=TAU_MAX)
    paper = certify(five_bar_rigid, PathTrajectory(LINE, guess))
    assert cert.verdict is Verdict.PASSABLE
    assert cert.peak_torque.max() < paper.peak_torque.max()
    effort = [np.trapezoid(np.sum(c.motion.tau**2, axis=1), c.motion.t) for c in (cert, paper)]
    assert effort[0] < effort[1]


def test_joint_velocity_limit_lengthens_the_plan(five_bar_rigid, guess, min_time):
    limited = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=50, joint_velocity_limit=0.8).solve(guess)
    assert limited.duration > min_time[50].duration
    cert = certify(five_bar_rigid, limited.trajectory, torque_limit=TAU_MAX)
    assert np.abs(cert.motion.qd).max() <= 0.8 * (1 + 1e-3)


def test_free_end_state(five_bar_rigid, guess, min_time):
    free = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=50, end=BoundaryState(None, None)).solve(guess)
    assert free.duration < min_time[50].duration
    assert free.nodes.rate[-1, 0] > 0.1


def test_limits_that_cannot_be_met_are_infeasible(five_bar_rigid, guess):
    result = PathOcp(five_bar_rigid, LINE, torque_limit=0.05, nodes=40, objective=Objective(effort=1.0),
                     final_time=2.0).solve(guess)
    assert result.status is OcpStatus.INFEASIBLE and not result.success
    assert result.trajectory is None and "infeasible" in result.message


@pytest.mark.parametrize("kwargs, match", [
    ({"objective": Objective(effort=1.0)}, "positive time weight"),
    ({"nodes": 5}, "nodes must be at least 8"),
    ({"type1_margin": 0.9}, "below the margin"),
])
def test_bad_problems_are_input_errors(five_bar_rigid, kwargs, match):
    with pytest.raises(InputError, match=match):
        PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, **kwargs)


def test_acceptable_level_is_not_solved(five_bar_rigid, guess):
    loose = {"acceptable_iter": 1, "acceptable_tol": 1e3, "acceptable_constr_viol_tol": 1e-1,
             "acceptable_dual_inf_tol": 1e10, "acceptable_compl_inf_tol": 1e3,
             "acceptable_obj_change_tol": 1e20}
    result = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30, ipopt_options=loose).solve(guess)
    assert result.ipopt_status == "Solved_To_Acceptable_Level"
    assert result.status is OcpStatus.FAILED and result.trajectory is None


def test_interior_points_reduce_the_overshoot(five_bar_rigid, guess):
    peaks = []
    for points in (0, 2):
        result = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=16, interior_points=points).solve(guess)
        peaks.append(certify(five_bar_rigid, result.trajectory, torque_limit=TAU_MAX).peak_torque.max())
    assert peaks[1] < peaks[0]
    assert peaks[1] / TAU_MAX - 1 < 0.5 * (peaks[0] / TAU_MAX - 1)


def test_solve_refines_where_the_certificate_finds_an_overshoot(five_bar_rigid, guess):
    """At N = 10 the cubic overshoots the limit between nodes; the loop bounds the
    offending intervals inside and solves again, with the configured limit, until the
    fine-grid certificate passes (no back-off: the limit planned is the one asked)."""
    from optsing import api

    report = api.solve(five_bar_rigid, LINE, guess, ocp_options={"nodes": 10}, torque_limit=TAU_MAX)
    assert report.success and report.backoffs == 0
    first, *_, last = report.summary["refinement"]
    assert first["verdict"] == "limits_exceeded" and "torque_limit" in first["overshoots"]
    assert "bounded inside" in first["change"] and last["verdict"] == "passable"
    assert report.summary["planned_limits"]["torque_limit"] == [TAU_MAX, TAU_MAX]
    assert report.certificate.peak_torque.max() <= TAU_MAX * (1 + 1e-3)
    assert report.summary["iterations"] > report.summary["last_solve"]["iterations"]
    assert sum(report.result.grid.to_dict()["interior_bounded"]) >= 1


def test_torque_rate_limit_is_planned_and_certified(five_bar_rigid, guess):
    from optsing import api

    report = api.solve(five_bar_rigid, LINE, guess, ocp_options={"nodes": 60},
                       torque_limit=TAU_MAX, torque_rate_limit=2.0)
    assert report.success
    assert report.certificate.checks["torque_rate_limit"].peak.max() <= 2.0 * (1 + 1e-3)
    free = api.solve(five_bar_rigid, LINE, guess, ocp_options={"nodes": 60}, torque_limit=TAU_MAX)
    assert report.result.duration > free.result.duration


def test_an_objective_of_ones_own_is_one_class(five_bar_rigid, guess):
    """A term written outside optsing (``weight`` and ``cost(phase)``) enters the NLP as the
    built-in one does: the same minimum-effort plan."""
    import casadi as ca

    class SquaredEfforts:
        weight = 1.0

        def cost(self, phase):  # ∫ τᵀτ dt, trapezoidal, written out anew
            squares = ca.sum1(phase.tau**2)
            return ca.sum2(phase.H * (squares[:, :-1] + squares[:, 1:]) / 2)

    own = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30, final_time=2.0,
                  objective=Objective(extra=(SquaredEfforts(),))).solve(guess)
    built_in = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30, final_time=2.0,
                       objective=Objective(effort=1.0)).solve(guess)
    assert own.success and own.objective == pytest.approx(built_in.objective, rel=1e-9)


def test_a_later_plan_on_the_same_mechanism_and_path_reuses_its_node_functions(five_bar_rigid, guess):
    """Another limit on the same mechanism and path: the node Functions made once in the
    process, and the plan the same to the last bit as on Functions made anew; another
    path has its own, and they go with it."""
    import gc
    import weakref

    from optsing.ocp import path_nodes

    line = LinePath(*PAPER_LINE)
    first = PathOcp(five_bar_rigid, line, torque_limit=0.3, nodes=30)
    again = PathOcp(five_bar_rigid, line, torque_limit=0.32, nodes=30)
    assert again._model["point"] is first._model["point"]
    reused = again.solve(guess)
    path_nodes.clear()
    anew = PathOcp(five_bar_rigid, line, torque_limit=0.32, nodes=30)
    assert anew._model["point"] is not first._model["point"]
    made = anew.solve(guess)
    assert reused.success and reused.iterations == made.iterations
    np.testing.assert_array_equal(reused.warm_start["x"], made.warm_start["x"])
    other = LinePath(PAPER_LINE[0], (-0.1, 0.15))
    assert PathOcp(five_bar_rigid, other, torque_limit=0.32, nodes=30)._model["point"] is not (
        anew._model["point"])
    kept, watching = len(path_nodes._KEPT), len(weakref.finalize._registry)
    del other
    gc.collect()
    # Its entry is gone, and so is the mechanism's finalizer for it (none piles up).
    assert len(path_nodes._KEPT) == kept - 1
    assert len(weakref.finalize._registry) == watching - 2
