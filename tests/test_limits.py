"""DriveLimits, joint ranges, and the certify-and-refine loop (issue: one limits object).

Each refinement test checks what the loop is for: a plan whose limit is overshot between
nodes ends certified with the limit the user asked for, not a tighter one.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from support import PAPER_LINE
from optsing import (DriveLimits, InputError, LinePath, PathTrajectory, Verdict, api, certify,
                     paper_method_law, rest_to_rest_quintic)
from optsing.cli import main
from optsing.ocp import FreePathOcp, NodeGrid, PathOcp

LINE = LinePath(*PAPER_LINE)
TAU_MAX = 0.3435
DRIVES = ("q1", "q2")


# ------------------------------------------------------------------------ DriveLimits


def test_one_value_or_one_per_drive():
    limits = DriveLimits.resolve(DRIVES, torque_limit=0.3, joint_velocity_limit=[1.0, 2.0],
                                 joint_range=[-1.0, 1.0])
    assert limits.torque_limit.tolist() == [0.3, 0.3]
    assert limits.joint_velocity_limit.tolist() == [1.0, 2.0]
    assert limits.joint_range.tolist() == [[-1.0, 1.0], [-1.0, 1.0]]
    assert limits.given() == ("torque_limit", "joint_velocity_limit", "joint_range")
    assert DriveLimits.resolve(DRIVES, **limits.to_dict()) == limits  # JSON round trip


def test_a_mechanism_names_its_drives_and_passive_joints(five_bar_rigid):
    limits = DriveLimits.resolve(five_bar_rigid, passive_joint_range={"elbow_D": [1.4, 1.75]})
    assert limits.drives == ("q1", "q2")
    assert limits.passive_joint_range["elbow_D"].tolist() == [1.4, 1.75]


@pytest.mark.parametrize("values, match", [
    ({"torque_limit": 0.0}, r"torque_limit: every value must be a positive number"),
    ({"torque_limit": [1.0, -1.0]}, r"torque_limit: every value must be a positive"),
    ({"joint_velocity_limit": [1.0, 1.0, 1.0]}, r"joint_velocity_limit: 3 values for 2 drives"),
    ({"joint_acceleration_limit": np.inf}, r"joint_acceleration_limit: every value"),
    ({"joint_deceleration_limit": 1.0}, r"joint_deceleration_limit needs joint_acceleration_limit"),
    ({"joint_range": [[0.0, 1.0], [1.0, 1.0]]}, r"joint_range: each range needs finite min < max"),
    ({"joint_range": [-np.inf, 2.5]}, r"joint_range: each range needs finite min < max"),
    ({"joint_range": [[0, 1], [2]]}, r"joint_range: expected numbers"),
    ({"torque_limit": "abc"}, r"torque_limit: expected numbers, got 'abc'"),
    ({"torque_limit": "0.3"}, r"torque_limit: expected numbers, got '0.3'"),
    ({"torque_limit": True}, r"torque_limit: expected numbers, got a boolean"),
    ({"torque_limit": [[1.0, 2.0]]}, r"torque_limit: one number, or one per drive"),
    ({"passive_joint_range": "elbow_D"}, r"passive_joint_range: a mapping"),
    ({"joint_range": [[0.0, 1.0]]}, r"joint_range: give \[min, max\] or one \[min, max\] per drive"),
    ({"passive_joint_range": {"knee": [0, 1]}}, r"passive_joint_range\.knee: not a passive joint"),
    ({"velocity_limit": 1.0}, r"velocity_limit: not a limit"),
])
def test_bad_limits_name_the_field(values, match):
    with pytest.raises(InputError, match=match):
        DriveLimits.resolve(DRIVES, **values)


def test_limits_are_copies():
    values, ranges = np.array([1.0, 2.0]), np.array([[0.0, 1.0], [0.0, 2.0]])
    limits = DriveLimits.resolve(DRIVES, torque_limit=values, joint_range=ranges)
    values[0], ranges[0, 0] = 9.0, -5.0  # the caller's arrays stay theirs, and writable
    assert limits.torque_limit.tolist() == [1.0, 2.0] and limits.joint_range[0, 0] == 0.0


def test_back_off_changes_one_limit_alone():
    limits = DriveLimits.resolve(DRIVES, torque_limit=1.0, joint_velocity_limit=2.0)
    tighter = limits.with_limit("torque_limit", [0.5, 0.9])
    assert tighter.torque_limit.tolist() == [0.5, 0.9]
    assert tighter.joint_velocity_limit.tolist() == [2.0, 2.0]
    assert limits.torque_limit.tolist() == [1.0, 1.0]  # frozen: the original stays


# ------------------------------------------------------------------------ warm starts


def test_two_warm_starts_in_a_row_give_the_same_duration(five_bar_rigid):
    """The cached warm solver was once called with no arguments on the second warm start."""
    guess = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    ocp = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30)
    first = ocp.solve(guess)
    second = ocp.solve(warm_start=first)
    third = ocp.solve(warm_start=second)
    assert first.success and second.success and third.success
    assert third.duration == pytest.approx(first.duration, rel=1e-8)
    assert second.iterations <= 3 and third.iterations <= 3


def test_building_leaves_the_problem_as_it_was(five_bar_rigid):
    guess = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    ocp = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30)
    before = dict(vars(ocp))
    before.pop("_built")
    ocp.solve(guess)
    after = dict(vars(ocp))
    after.pop("_built")
    assert after.keys() == before.keys() and all(after[k] is before[k] for k in before)


# ------------------------------------------------------------------------ node grids


def test_node_grid_refinement_halves_and_marks_locally():
    grid = NodeGrid.uniform([4, 2])
    finer = grid.refined(split={0: {1}}, bound={1: {0}})
    assert finer.split == (5, 2)
    assert finer.fractions[0] == pytest.approx((0.25, 0.125, 0.125, 0.25, 0.25))
    assert finer.interior == ((), ((0, 3),))
    # A marked interval stays marked in both halves.
    assert finer.refined(split={1: {0}}).interior == ((), ((0, 3), (1, 3)))
    assert grid.locate([0.3, 1.0, 1.0001, 1.7, 2.0], [1.0, 1.0]) == [(0, 1), (0, 3), (1, 0), (1, 1), (1, 1)]
    np.testing.assert_allclose(finer.interior_times(1, 1.0, 2.0), [1.25, 1.5, 1.75])
    assert finer.refined(bound={1: {0}}).interior == ((), ((0, 7),))  # denser when marked again


def test_a_nonuniform_grid_solves_to_the_same_optimum_class(five_bar_rigid):
    """Halving every interval of a phase doubles its nodes: the optimum moves as for N."""
    guess = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    ocp = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=40)
    coarse = ocp.solve(guess)
    halves = coarse.grid.refined(split={p: set(range(N)) for p, N in enumerate(coarse.grid.split)})
    fine = ocp.solve(guess, grid=halves)
    uniform = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=80).solve(guess)
    assert fine.grid.split == uniform.grid.split
    assert fine.duration == pytest.approx(uniform.duration, rel=1e-7)


# ------------------------------------------------------------------------ the loop


def test_free_path_is_refined_inside_not_backed_off(five_bar_rigid):
    """configs/five_bar_free_path.yaml's straight-line start: N = 100 overshoots τ_max at the
    switches; interior bounds there give a certified plan with τ_max itself (the issue:
    1.51712 s before any back-off, +0.45 % after a global one)."""
    report = api.solve_free_path(five_bar_rigid, PAPER_LINE[0], PAPER_LINE[1],
                                 rest_to_rest_quintic(2.0), torque_limit=TAU_MAX,
                                 ocp_options={"nodes": 100}, bows=(0.0,))
    assert report.success and report.backoffs == 0
    assert report.summary["planned_limits"]["torque_limit"] == [TAU_MAX, TAU_MAX]
    first = report.summary["refinement"][0]
    assert first["verdict"] == "limits_exceeded" and report.summary["nodes_added"] == 0
    assert report.result.grid.intervals == 100
    assert report.result.duration == pytest.approx(1.51712, rel=5e-4)
    assert report.certificate.peak_torque.max() <= TAU_MAX * (1 + 1e-3)


def test_free_path_with_nodes_where_the_certificate_asks(five_bar_rigid):
    """Nodes added at the overshoots and at the switches (at most as many again) bring the
    N = 100 plan within 0.5 % of the N → ∞ estimate 1.5019 s (about 12 s)."""
    report = api.solve_free_path(five_bar_rigid, PAPER_LINE[0], PAPER_LINE[1],
                                 rest_to_rest_quintic(2.0), torque_limit=TAU_MAX,
                                 ocp_options={"nodes": 100}, bows=(0.0,),
                                 refinement={"mode": "nodes", "max_rounds": 16})
    assert report.success and report.backoffs == 0
    assert 0 < report.summary["nodes_added"] <= 100
    assert report.result.grid.intervals == 100 + report.summary["nodes_added"]
    assert report.result.duration == pytest.approx(1.5019, rel=5e-3)
    assert report.result.duration < 1.51712 * (1 - 5e-3)


def test_free_path_certificate_checks_a_binding_joint_velocity_limit(five_bar_rigid):
    unlimited = FreePathOcp(five_bar_rigid, *PAPER_LINE, torque_limit=TAU_MAX, nodes=40).solve(
        PathTrajectory(LINE, rest_to_rest_quintic(2.0)))
    peak = np.abs(certify(five_bar_rigid, unlimited.trajectory).motion.qd).max()
    limit = 0.8 * peak
    report = api.solve_free_path(five_bar_rigid, *PAPER_LINE, rest_to_rest_quintic(2.0),
                                 torque_limit=TAU_MAX, joint_velocity_limit=limit,
                                 ocp_options={"nodes": 40}, bows=(0.0,))
    assert report.success
    check = report.certificate.checks["joint_velocity_limit"]
    assert check.peak.max() == pytest.approx(limit, rel=2e-3)  # it binds
    assert not check.exceeded and report.result.duration > unlimited.duration
    assert set(report.summary["certificate"]["limits"]) == {"torque_limit", "joint_velocity_limit"}


def test_retime_deceleration_overshoot_is_refined_not_rejected():
    """The 3-RPR's line on 16 segments: sign(q̇) changes inside a segment and the
    deceleration limit is overshot on the fine grid (17 %); grid points added there end
    certified (a re-timing used to back off torque and velocity only, and re-ran the
    same problem until it gave up)."""
    from optsing.config import SolveConfig, load_config

    robot, path = load_config("configs/three_rpr_min_time.yaml", SolveConfig)._build_mechanism_path()
    report = api.retime(robot, path, grid=16, joint_acceleration_limit=2.0,
                        joint_deceleration_limit=0.5)
    first = report.summary["refinement"][0]
    assert first["verdict"] == "limits_exceeded"
    assert "joint_deceleration_limit" in first["overshoots"]
    assert report.success and report.backoffs == 0 and report.summary["nodes_added"] >= 1
    check = report.certificate.checks["joint_deceleration_limit"]
    assert check.peak.max() <= 0.5 * (1 + 1e-3)


def test_retime_without_a_torque_limit_keeps_the_condition(five_bar_rigid):
    """Joint-rate limits only: the condition is still imposed at the crossing (it was
    dropped with the torque rows, and restoring it afterwards broke the acceleration
    limit next to the crossing by 58 %)."""
    from optsing.retime import retime

    result = retime(five_bar_rigid, LINE, joint_acceleration_limit=1.0, grid=20)
    cert = certify(five_bar_rigid, result.trajectory, joint_acceleration_limit=1.0)
    assert cert.verdict is Verdict.PASSABLE
    assert result.condition_correction < 1e-4


# ------------------------------------------------------------------------ joint ranges

RANGE_CONFIG = "configs/five_bar_joint_range.yaml"


def test_a_fixed_path_that_leaves_a_joint_range_is_refused(five_bar_rigid):
    guess = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    with pytest.raises(InputError, match=r"leaves the range of joint elbow_D at s = 0\.\d+, "
                                         r"pose \(0\.0\d+, 0\.2\d+\)"):
        api.solve(five_bar_rigid, LINE, guess, torque_limit=TAU_MAX,
                  passive_joint_range={"elbow_D": [1.4, 1.75]})
    with pytest.raises(InputError, match=r"joint q2 at s = 0"):
        api.retime(five_bar_rigid, LINE, torque_limit=TAU_MAX, joint_range=[[0, 3], [1.1, 2]])


def test_analyze_gives_a_law_that_leaves_a_range_its_verdict(five_bar_rigid):
    report = api.analyze(five_bar_rigid, [PathTrajectory(LINE, rest_to_rest_quintic(2.0), "q")],
                         passive_joint_range={"elbow_D": [1.4, 1.75]})
    (entry,) = report.summary["trajectories"]
    assert entry["verdict"] == "joint_range_exceeded"
    where = entry["limits"]["passive_joint_range"]
    assert where["exceeded"] and 0.0 < where["overshoot_span"][0] < where["overshoot_span"][1] < 2.0
    assert where["peak"][0][1] == pytest.approx(1.780, abs=2e-3)  # the line's largest bend


def test_joint_range_config_cli(tmp_path, capsys):
    """Along the line: exit 2, the joint and the pose named, nothing written. Free path:
    the plan keeps inside the ranges, certified, with the margins in result.json."""
    data = yaml.safe_load(open(RANGE_CONFIG))
    line = {k: v for k, v in data.items() if k != "free_path"}
    (tmp_path / "line.yaml").write_text(yaml.safe_dump(line))
    assert main(["solve", str(tmp_path / "line.yaml"), "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "joint elbow_D" in err[0] and "pose (" in err[0]
    assert not (tmp_path / "a").exists()
    assert main(["solve", RANGE_CONFIG, "--out", str(tmp_path / "b")]) == 0
    result = json.loads((tmp_path / "b" / "result.json").read_text())
    checks = result["certificate"]["limits"]
    assert result["certificate"]["verdict"] == "passable"
    width = 1.75 - 1.4
    assert checks["passive_joint_range"]["peak"][0][1] <= 1.75 + 1e-3 * width
    assert checks["passive_joint_range"]["margin"][0] >= -1e-3 * width
    assert min(checks["joint_range"]["margin"]) > 0
    assert result["refinement"] and result["planned_limits"] == result["limits"]


# ------------------------------------------------------------------------ the loop itself


class _StubPlanner:
    """Plans whose success and certificate a test dictates, round by round."""

    def __init__(self, script):
        self.script, self.lasts = list(script), []

    def plan(self, settings):
        from types import SimpleNamespace

        ok, verdict = self.script[settings]
        return SimpleNamespace(success=ok, status="solved" if ok else "failed", message="stub",
                               duration=2.0 - 0.1 * settings, trajectory=None, verdict=verdict)

    def certify(self, result):
        from types import SimpleNamespace

        exceeded = {} if result.verdict is not Verdict.LIMITS_EXCEEDED else {"torque_limit": SimpleNamespace(
            peak=np.array([1.1]), limit=np.array([1.0]), overshoot_times=np.array([0.5]))}
        return SimpleNamespace(verdict=result.verdict, exceeded=exceeded, crossings=[],
                               passable=result.verdict is Verdict.PASSABLE,
                               peak_torque=np.array([1.0]))

    def refine(self, settings, result, certificate, last=False):
        from optsing.api import Change

        self.lasts.append(last)
        return Change(settings + 1, f"round {settings + 1}") if settings + 1 < len(self.script) else None


def test_a_failed_later_round_keeps_the_certified_plan():
    stub = _StubPlanner([(True, Verdict.PASSABLE), (True, Verdict.PASSABLE), (False, None)])
    outcome = api.certify_and_refine(stub, 0, max_rounds=4)
    assert outcome.success and outcome.result.duration == pytest.approx(1.9)
    assert "round 1" in outcome.reason and len(outcome.rounds) == 3
    assert outcome.rounds[-1].status == "failed"


def test_the_last_change_is_told_so():
    stub = _StubPlanner([(True, Verdict.LIMITS_EXCEEDED)] * 5)
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert stub.lasts == [False, False, True]
    assert outcome.status.value == "rejected" and len(outcome.rounds) == 4


@pytest.mark.parametrize("grid, refinement", [(40, None), (40, {"max_added_nodes": 10})])
def test_retime_splits_a_segment_where_a_drive_turns(grid, refinement):
    """Where q'_i changes sign inside a segment, |q̇_i| turns from shrinking (bound d_i) to
    growing (bound a_i) between grid points: one grid point at the zero certifies it."""
    from optsing.config import SolveConfig, load_config

    robot, path = load_config("configs/three_rpr_min_time.yaml", SolveConfig)._build_mechanism_path()
    report = api.retime(robot, path, grid=grid, joint_acceleration_limit=2.0,
                        joint_deceleration_limit=0.5, refinement=refinement)
    assert report.success and report.backoffs == 0 and report.summary["nodes_added"] == 1


def test_a_warm_start_from_another_problem_starts_from_its_law(five_bar_rigid):
    guess = paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law
    other = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30).solve(guess)
    limited = PathOcp(five_bar_rigid, LINE, torque_limit=TAU_MAX, nodes=30, joint_velocity_limit=5.0)
    again = limited.solve(warm_start=other)  # other rows: its duals do not fit
    # Its law's phase durations split the 30 nodes anew (the velocity limit does not bind).
    assert again.success and again.duration == pytest.approx(other.duration, rel=2e-4)
    assert again.grid != other.grid or again.duration == pytest.approx(other.duration, rel=1e-8)


def test_free_path_input_errors_are_input_errors(tmp_path, capsys):
    data = yaml.safe_load(open("configs/five_bar_free_path.yaml"))
    data["free_path"]["crossings"] = 2
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    assert main(["solve", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "must be 1 plus an even number, got 2" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_later_input_error_is_a_failed_round_not_bad_input():
    """Round 0 is planned (and rejected); the refined problem refuses its guess: that is a
    failed round of the loop, reported with the rounds, not the user's bad input."""
    from optsing import InputError as Refused

    class Refusing(_StubPlanner):
        def plan(self, settings):
            if settings == 1:
                raise Refused("the refined guess crosses twice")
            return super().plan(settings)

    stub = Refusing([(True, Verdict.LIMITS_EXCEEDED), (True, Verdict.PASSABLE)])
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert outcome.status.value == "failed" and "refined problem was refused" in outcome.reason
    assert len(outcome.rounds) == 2


def test_a_later_certified_but_worse_plan_does_not_replace_a_better_one():
    class Slower(_StubPlanner):
        def plan(self, settings):
            result = super().plan(settings)
            result.duration = 2.0 + settings  # each round longer
            return result

    stub = Slower([(True, Verdict.PASSABLE), (True, Verdict.PASSABLE)])
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert outcome.success and outcome.result.duration == 2.0 and "round 0" in outcome.reason


class _Choosy(_StubPlanner):
    """Accepts only the rounds it names (as a robust planner accepts only plans within the
    limits over its box); each round's plan lasts ``durations[round]``."""

    refusal = "over its box"

    def __init__(self, script, durations, accepted):
        super().__init__(script)
        self.durations, self.accepted = durations, set(accepted)

    def plan(self, settings):
        result = super().plan(settings)
        result.duration, result.round = self.durations[settings], settings
        return result

    def accepts(self, result, certificate):
        return result.round in self.accepted


def test_an_accepted_plan_replaces_a_shorter_one_not_accepted():
    stub = _Choosy([(True, Verdict.PASSABLE)] * 2, durations=[2.0, 2.5], accepted={1})
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert outcome.success and outcome.accepted and outcome.result.round == 1


def test_a_plan_not_accepted_is_kept_when_no_round_makes_one():
    """Round 0 is certified but over its box; round 1 fails: round 0 comes back, saying so."""
    stub = _Choosy([(True, Verdict.PASSABLE), (False, None)], durations=[2.0, 2.0], accepted=())
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert outcome.success and not outcome.accepted and outcome.result.round == 0
    assert "not accepted: over its box" in outcome.reason and len(outcome.rounds) == 2
    # Of two plans not accepted, the better one.
    stub = _Choosy([(True, Verdict.PASSABLE)] * 2, durations=[2.0, 2.5], accepted=())
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert outcome.result.round == 0 and not outcome.accepted
    # An accepted plan is never replaced by a better one not accepted.
    stub = _Choosy([(True, Verdict.PASSABLE)] * 2, durations=[2.5, 2.0], accepted={0})
    outcome = api.certify_and_refine(stub, 0, max_rounds=3)
    assert outcome.result.round == 0 and outcome.accepted
