"""Necessary conditions checked before planning: static torques, rest ends, slow motion."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from optsing import (
    InfeasibleError,
    InputError,
    LinePath,
    Mechanism,
    OptsingError,
    PointMass,
    SlowMotionReport,
    check_rest_ends,
    check_slow_motion,
    static_torque,
)
from optsing_problems.five_bar import FiveBarParameters, five_bar

G = 9.81


def _slider(mass: float = 2.0) -> Mechanism:
    """A point mass on a vertical linear drive: holding it takes ``τ = m g``."""
    return Mechanism("slider", ["x"], ["q"], closure=lambda x, q: x - q,
                     bodies=lambda x, q: [PointMass(mass, x)], gravity=[-G],
                     inverse_kinematics=lambda x: x)


def _pendulum(mass: float = 1.0, length: float = 0.5) -> Mechanism:
    """A point mass on a rod turned by its drive (angle from the horizontal): ``τ = m g l cos q``."""
    return Mechanism(
        "pendulum", ["phi"], ["q"], closure=lambda x, q: x - q,
        bodies=lambda x, q: [PointMass(mass, length * ca.vertcat(ca.cos(q[0]), ca.sin(q[0])))],
        gravity=[0.0, -G], inverse_kinematics=lambda x: x, angular_coordinates=["phi"],
    )


@pytest.fixture(scope="module")
def slider():
    return _slider()


@pytest.fixture(scope="module")
def pendulum():
    return _pendulum()


@pytest.mark.parametrize("x", [-0.3, 0.0, 0.1, 2.0])
def test_static_torque_of_a_slider_is_its_weight(slider, x):
    np.testing.assert_allclose(static_torque(slider, [x]), [2.0 * G], rtol=1e-12)


@pytest.mark.parametrize("q", [-1.2, 0.0, 0.5, 1.5, 2.0])
def test_static_torque_of_a_pendulum_is_m_g_l_cos_q(pendulum, q):
    np.testing.assert_allclose(static_torque(pendulum, [q]), [1.0 * G * 0.5 * math.cos(q)],
                               rtol=1e-12, atol=1e-12)


def test_static_torque_without_gravity_is_zero(five_bar_rigid):
    np.testing.assert_allclose(static_torque(five_bar_rigid, [0.0, 0.3]), [0.0, 0.0], atol=1e-12)


# ------------------------------------------------------------------------ the issue's 5R

#: The issue's case: the 5R made smaller, in a vertical plane, with a 0.5 kg load at C,
#: along (0.06, 0.28) → (−0.06, 0.14) with 6 N·m drives. The factory has no payload: the
#: load is shared by the two distal links (a point mass at C is the same on either), each
#: link's mass, centre of mass and inertia about it combined with half the load. The
#: lengths are not the issue's (not given): the round ones among those scanned whose goal
#: torque on q1 comes closest to the issue's 39.5 N·m (38.9 N·m).
GEOMETRY = {"a": 0.075, "L1": 0.175, "L4": 0.175, "L2": 0.15, "L3": 0.15}
LOAD = 0.5
LINE = ((0.06, 0.28), (-0.06, 0.14))


def _with_load_at_c(load: float, **geometry: float) -> dict[str, float]:
    """five_bar options: gravity on and ``load`` kg at C, half on each of links 2 and 3."""
    p = FiveBarParameters(**geometry)
    options = dict(geometry, gravity=G)
    half = load / 2
    for i in (2, 3):
        m, r, inertia, length = (getattr(p, f"{k}{i}") for k in ("m", "r", "I", "L"))
        total = m + half
        r_c = (m * r + half) / total  # the combined centre of mass, from the link's far joint
        options.update({
            f"m{i}": total, f"r{i}": r_c,
            f"I{i}": inertia + m * (r - r_c) ** 2 * length**2 + half * (1 - r_c) ** 2 * length**2,
        })
    return options


@pytest.fixture(scope="module")
def loaded_five_bar():
    return five_bar(**_with_load_at_c(LOAD, **GEOMETRY))


@pytest.mark.parametrize("x", LINE)
def test_the_load_adds_the_static_torque_of_a_point_mass_at_c(loaded_five_bar, x):
    """The load's share of the static torque is ``Bᵀ A⁻ᵀ (0, m g)`` (its weight at C,
    ``Aᵀ λ = ∂V/∂x``), computed here from A and B alone."""
    bare = five_bar(gravity=G, **GEOMETRY)
    q = loaded_five_bar.inverse_kinematics(x)
    A, B = loaded_five_bar.A(np.array(x), q), loaded_five_bar.B(np.array(x), q)
    expected = B.T @ np.linalg.solve(A.T, [0.0, LOAD * G])
    np.testing.assert_allclose(static_torque(loaded_five_bar, x) - static_torque(bare, x),
                               expected, rtol=1e-9)


def test_the_issue_goal_needs_38_9_n_m_on_q1(loaded_five_bar):
    np.testing.assert_allclose(static_torque(loaded_five_bar, LINE[1]), [38.913, -51.956], atol=1e-3)
    np.testing.assert_allclose(static_torque(loaded_five_bar, LINE[0]), [-0.465, 3.545], atol=1e-3)


def test_rest_ends_name_the_goal_its_drives_the_torques_and_the_limit(loaded_five_bar):
    message = (r"^holding the goal \(-0\.06, 0\.14\) at rest needs 38\.9 N·m on q1, over its limit "
               r"6 N·m, and 52 N·m on q2, over its limit 6 N·m$")
    with pytest.raises(InfeasibleError, match=message):
        check_rest_ends(loaded_five_bar, {"start": LINE[0], "goal": LINE[1]}, 6.0)


@pytest.mark.parametrize("limit, message", [
    ([30.0, 60.0], r"^holding the goal .* needs 38\.9 N·m on q1, over its limit 30 N·m$"),
    ([40.0, 50.0], r"^holding the goal .* needs 52 N·m on q2, over its limit 50 N·m$"),
    (3.0, r"^holding the start \(0\.06, 0\.28\) at rest needs 3\.54 N·m on q2, over its limit 3 N·m; "
          r"holding the goal "),
], ids=["q1-only", "q2-only", "both-ends"])
def test_rest_ends_name_only_the_drives_and_ends_over_their_limits(loaded_five_bar, limit, message):
    with pytest.raises(InfeasibleError, match=message):
        check_rest_ends(loaded_five_bar, {"start": LINE[0], "goal": LINE[1]}, limit)


@pytest.mark.parametrize("limit", [60.0, [40.0, 53.0]])
def test_rest_ends_pass_within_the_limits(loaded_five_bar, limit):
    assert check_rest_ends(loaded_five_bar, {"start": LINE[0], "goal": LINE[1]}, limit) is None


@pytest.mark.parametrize("limit, passes", [(4.0, False), (5.0, True)])
def test_rest_end_of_a_pendulum(pendulum, limit, passes):
    poses = {"start": [0.0], "goal": [0.5]}  # 4.905 and 4.30 N·m
    if passes:
        check_rest_ends(pendulum, poses, limit)
    else:
        with pytest.raises(InfeasibleError, match=r"^holding the start \(0\) at rest needs 4\.91 N·m "
                                                  r"on q, over its limit 4 N·m; holding the goal "
                                                  r"\(0\.5\) at rest needs 4\.3 N·m on q"):
            check_rest_ends(pendulum, poses, limit)


def test_rest_ends_in_the_drives_units(slider):
    with pytest.raises(InfeasibleError, match=r"needs 19\.6 N on q, over its limit 10 N$"):
        check_rest_ends(slider, {"goal": [0.2]}, 10.0, units="N")


def test_infeasible_is_not_bad_input():
    """The CLI maps InputError to exit 2 and other OptsingErrors to exit 1."""
    assert issubclass(InfeasibleError, OptsingError) and not issubclass(InfeasibleError, InputError)


# ------------------------------------------------------------------------ slow motion


def test_slow_motion_on_the_issue_line_is_a_report_not_an_error(loaded_five_bar):
    path = LinePath(*LINE)
    report = check_slow_motion(loaded_five_bar, path, 6.0)
    assert isinstance(report, SlowMotionReport) and report.exceeded
    # One crossing, near the goal; the worst sample is next to its window.
    assert len(report.crossings) == 1 and report.crossings[0] == pytest.approx(0.94556, abs=1e-5)
    assert (report.drive, report.s) == ("q2", pytest.approx(0.925))
    assert report.torque == pytest.approx(129.79, abs=0.01) and report.limit == 6.0
    assert report.crossing_distance == pytest.approx(0.0206, abs=1e-4)
    np.testing.assert_allclose(report.pose, path(report.s))
    assert report.message.startswith(
        "a slow motion cannot follow the path: at s = 0.925, (-0.051, 0.1505), 0.0206 from the "
        "Type-2 crossing at s = 0.9456, the quasi-static torque on q2 is 130 N·m, over its limit 6 N·m"
    )
    assert "necessary condition for quasi-static motions only" in str(report)


def test_slow_motion_worst_sample_agrees_with_static_torques(loaded_five_bar):
    """Oracle: static_torque pose by pose, outside the window around the crossing."""
    path, window, limit = LinePath(*LINE), 0.1, np.array([6.0, 8.0])
    report = check_slow_motion(loaded_five_bar, path, limit, samples=51, crossing_window=window)
    s = np.linspace(0.0, 1.0, 51)
    kept = s[np.abs(s - report.crossings[0]) >= window]
    ratios = np.array([np.abs(static_torque(loaded_five_bar, path(v))) / limit for v in kept])
    k, i = np.unravel_index(np.argmax(ratios), ratios.shape)
    assert (report.s, report.drive) == (pytest.approx(kept[k]), ("q1", "q2")[i])
    assert abs(report.torque) == pytest.approx(ratios[k, i] * limit[i])
    assert report.excluded == (pytest.approx((report.crossings[0] - window, 1.0)),)


def test_slow_motion_within_the_limits_reports_the_margin(loaded_five_bar):
    first_40_percent = LinePath(LINE[0], (0.012, 0.224))
    report = check_slow_motion(loaded_five_bar, first_40_percent, 6.0)
    assert not report.exceeded and report.crossings == () and report.crossing_distance == math.inf
    assert (report.drive, report.s) == ("q2", 1.0)
    assert report.message == ("the quasi-static torque stays within the limits along the path: at "
                              "most 5.59 N·m on q2 (93% of its limit 6 N·m) at s = 1, (0.012, 0.224)")


def test_slow_motion_without_gravity_is_zero_torque(five_bar_rigid):
    report = check_slow_motion(five_bar_rigid, LinePath((0.1, 0.345), (-0.1, 0.145)), 0.3435)
    assert not report.exceeded and abs(report.torque) < 1e-12 and len(report.crossings) == 1


@pytest.mark.parametrize("call, message", [
    (lambda m: check_rest_ends(m, {"goal": [0.5]}, -1.0), r"torque_limit: every value must be a positive number"),
    (lambda m: check_rest_ends(m, {"goal": [0.5]}, [1.0, 2.0]), r"torque_limit: 2 values for 1 drives"),
    (lambda m: check_rest_ends(m, {"goal": [0.5]}, 1.0, units=["N·m", "N"]), r"units: 2 for 1 drives"),
    (lambda m: check_slow_motion(m, LinePath((0.0,), (1.0,)), 1.0, samples=2), r"samples must be an integer of at least 3"),
    (lambda m: check_slow_motion(m, LinePath((0.0,), (1.0,)), 1.0, crossing_window=0.5), r"crossing_window must lie in \[0, 0\.5\)"),
], ids=["negative-limit", "limit-length", "units-length", "few-samples", "wide-window"])
def test_bad_arguments(pendulum, call, message):
    with pytest.raises(InputError, match=message):
        call(pendulum)


# ------------------------------------------------------------------------ through the API


def test_solve_names_the_cause_of_an_infeasible_rest_end(loaded_five_bar, tmp_path):
    """The issue's case: no IPOPT run of 16 s ending in 'Infeasible_Problem_Detected', but
    the drive, the end and the torque it needs; only result.json is written."""
    import json

    from optsing import LinePath, api, rest_to_rest_quintic

    report = api.solve(loaded_five_bar, LinePath(*LINE), rest_to_rest_quintic(2.0),
                       torque_limit=6.0, out_dir=tmp_path / "out")
    assert report.status.value == "infeasible" and not report.success
    assert "holding the goal (-0.06, 0.14) at rest needs 38.9 N·m on q1" in report.reason
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["result.json"]
    written = json.loads((tmp_path / "out" / "result.json").read_text())
    assert written["status"] == "infeasible" and "q1" in written["reason"]
    free = api.solve_free_path(loaded_five_bar, *LINE, rest_to_rest_quintic(2.0), torque_limit=6.0)
    assert free.status.value == "infeasible" and "on q1" in free.reason


def test_an_infeasible_solve_names_the_limits_at_their_bounds(five_bar_rigid):
    from optsing import LinePath, paper_method_law
    from optsing.ocp import Objective, PathOcp

    line = LinePath((0.1, 0.345), (-0.1, 0.145))
    guess = paper_method_law(five_bar_rigid, line, 2.0, 1.0, 1.0).law
    result = PathOcp(five_bar_rigid, line, torque_limit=0.05, nodes=40,
                     objective=Objective(effort=1.0), final_time=2.0).solve(guess)
    assert result.status.value == "infeasible"
    assert "at or over their bounds: torque_limit (" in result.message
