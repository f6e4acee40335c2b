"""Forward simulation in descriptor form through the Type-2 locus (the paper's Fig. 13-14)."""

from __future__ import annotations

import numpy as np
import pytest

from support import PAPER_LINE
from optsing import LinePath, PathTrajectory, paper_method_law, rest_to_rest_quintic
from optsing.simulate import Controller, Perturbation, simulate
from optsing_problems.five_bar import FiveBarParameters, five_bar

LINE = LinePath(*PAPER_LINE)
TAU_MAX = 0.3435


@pytest.fixture(scope="module")
def planned(five_bar_rigid):
    return PathTrajectory(LINE, paper_method_law(five_bar_rigid, LINE, 2.0, 1.0, 1.0).law)


def test_passive_motion_through_the_locus_conserves_energy(five_bar_rigid, planned):
    """τ = 0 from the plan's state at 0.6 s: the platform coasts through the locus
    (det A changes sign) and E = T stays constant to 1e-8 (CVODES at 1e-13)."""
    run = simulate(five_bar_rigid, planned, passive=True, start_time=0.6, duration=1.0)
    det_A = five_bar_rigid.det_A(run.x, run.q)
    assert np.count_nonzero(np.diff(np.sign(det_A))) == 1
    assert run.energy_error < 1e-8
    assert run.drift < 1e-9


def test_planned_law_in_feedforward_follows_the_path(five_bar_rigid, planned):
    """Fig. 14: feeding the planned torques forward reproduces the plan — forward and
    inverse dynamics agree through the crossing (0.15 µm here)."""
    run = simulate(five_bar_rigid, planned, tolerance=1e-3)
    assert run.success and run.final_mode_planned
    assert run.max_deviation < 1e-6


def test_saturated_quintic_leaves_the_path(five_bar_rigid):
    """Fig. 13: the quintic (39) needs unbounded torques at the crossing; saturated at
    τ_max it leaves the path there (2.0 mm by the end, more than the 1 mm tolerance)."""
    quintic = PathTrajectory(LINE, rest_to_rest_quintic(2.0))
    run = simulate(five_bar_rigid, quintic, controller=Controller(torque_limit=(TAU_MAX, TAU_MAX)),
                   tolerance=1e-3)
    assert not run.success
    assert 1.5e-3 < run.max_deviation < 3e-3
    before = run.t < 0.95
    assert np.linalg.norm(run.x[before] - run.x_planned[before], axis=1).max() < 1e-5


def test_pd_on_a_perfect_model_leaves_the_plan_alone(five_bar_rigid, planned):
    """With no error to correct the feedback must add (almost) nothing: the reference
    moves within each period, so the PD does not drag the plant back to its samples."""
    pd = Controller(kp=(50.0, 50.0), kd=(5.0, 5.0))
    run = simulate(five_bar_rigid, planned, controller=pd)
    assert run.max_deviation < 1e-6
    assert np.abs(run.tau_applied - run.tau_planned).max() < 1e-4 * TAU_MAX


def test_coarse_controller_periods_still_integrate(five_bar_rigid, planned):
    run = simulate(five_bar_rigid, planned, controller=Controller(dt=1e-2), tolerance=1e-3)
    assert run.success and run.integrator_tolerance >= 1e-13  # the default, or a retry's
    assert run.integrator_method in ("adams", "bdf")


def test_mass_errors_with_pd_feedback_still_cross(five_bar_rigid, planned):
    p = FiveBarParameters()
    plant = five_bar(m1=p.m1 * 1.05, m2=p.m2 * 0.95, m3=p.m3 * 1.05, m4=p.m4 * 0.95)
    pd = Controller(kp=(50.0, 50.0), kd=(5.0, 5.0), torque_limit=(TAU_MAX, TAU_MAX))
    run = simulate(plant, planned, model=five_bar_rigid, controller=pd, tolerance=1e-3)
    assert run.success
    alone = simulate(plant, planned, model=five_bar_rigid, tolerance=1e-3)
    assert run.max_deviation < alone.max_deviation  # the feedback helps


def test_noise_is_seeded(five_bar_rigid, planned):
    noisy = Perturbation(torque_noise=0.01, seed=3)
    a = simulate(five_bar_rigid, planned, perturbation=noisy, duration=0.3)
    b = simulate(five_bar_rigid, planned, perturbation=noisy, duration=0.3)
    c = simulate(five_bar_rigid, planned, perturbation=Perturbation(torque_noise=0.01, seed=4),
                 duration=0.3)
    np.testing.assert_array_equal(a.x, b.x)
    assert np.abs(a.x - c.x).max() > 0


def test_initial_pose_error_is_corrected_by_pd(five_bar_rigid, planned):
    offset = Perturbation(initial_pose_error=(1e-3, 0.0))
    pd = Controller(kp=(50.0, 50.0), kd=(5.0, 5.0))
    run = simulate(five_bar_rigid, planned, controller=pd, perturbation=offset, duration=0.8)
    alone = simulate(five_bar_rigid, planned, perturbation=offset, duration=0.8)
    start = np.linalg.norm(run.x[0] - run.x_planned[0])
    assert start == pytest.approx(1e-3, rel=1e-9)
    assert alone.final_deviation > 0.9 * start  # feed-forward alone keeps the offset
    assert run.final_deviation < 0.2 * start  # PD takes out most of it (to 14 % in 0.8 s)


def test_the_gif_shows_the_mechanism_moving(five_bar_rigid, planned, tmp_path):
    """Read back: as many frames as asked, the skeleton drawn in its colour, the
    mechanism in another place at the end than at the start, the title's clock moving."""
    from PIL import Image, ImageChops

    from optsing.plots import save_animation

    run = simulate(five_bar_rigid, planned, passive=True, start_time=0.6, duration=0.6)
    save_animation(five_bar_rigid, run, tmp_path / "run.gif", frames=12)
    gif = Image.open(tmp_path / "run.gif")
    assert gif.n_frames == 12
    frames = []
    for k in (0, 11):
        gif.seek(k)
        frames.append(gif.convert("RGB"))
    blue = np.array([31, 119, 180])  # matplotlib's tab:blue, the skeleton
    for frame in frames:
        pixels = np.asarray(frame).reshape(-1, 3).astype(int)
        assert np.count_nonzero(np.abs(pixels - blue).sum(axis=1) < 30) > 200
    moved = ImageChops.difference(*frames).getbbox()
    assert moved is not None and (moved[2] - moved[0]) > 50  # the links swept across


def test_the_api_hands_each_run_to_its_engine_as_a_case(five_bar_rigid, planned, tmp_path):
    """An engine of one's own (here one that records its cases, then runs the built-in
    engine) gets the plan, the true plant and the planner's model apart; the report and
    result.json name it, and its numbers are the built-in engine's."""
    import json

    from optsing import api
    from optsing.errors import InputError
    from optsing.simulate import DescriptorEngine

    class Recording:
        name = "recording"

        def __init__(self):
            self.cases = []

        def run(self, case):
            self.cases.append(case)
            return DescriptorEngine().run(case)

    heavier = five_bar(m2=1.5)
    runs = [api.SimulationRun("nominal", planned, duration=0.3),
            api.SimulationRun("heavier", planned, plant=heavier, duration=0.3)]
    engine = Recording()
    report = api.simulate(five_bar_rigid, runs, engine=engine, animate=False,
                          out_dir=tmp_path / "out")
    assert [case.plant for case in engine.cases] == [five_bar_rigid, heavier]
    assert all(case.model is five_bar_rigid and case.plan is planned for case in engine.cases)
    assert json.loads((tmp_path / "out" / "result.json").read_text())["engine"] == "recording"
    direct = simulate(five_bar_rigid, planned, duration=0.3, tolerance=1e-3)
    assert report.results["nominal"].max_deviation == pytest.approx(direct.max_deviation, rel=1e-12)
    assert direct.engine == "descriptor"
    with pytest.raises(InputError, match="engine: unknown 'bullet'"):
        api.simulate(five_bar_rigid, runs[:1], engine="bullet")
