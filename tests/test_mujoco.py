"""MuJoCo as a second engine: the shipped MJCF against optsing's dynamics, plans replayed in
MuJoCo against the built-in engine, and a bad MJCF or mapping refused in one line."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from optsing import LinePath, PathTrajectory, PolynomialLaw, paper_method_law  # noqa: E402
from optsing.cli import main  # noqa: E402
from optsing.simulate import (ENGINES, Controller, DescriptorEngine, SimulationCase,  # noqa: E402
                              drive_reference)
from optsing.simulate.mujoco_engine import MjcfModel  # noqa: E402
from optsing_problems.five_bar import five_bar  # noqa: E402
from optsing_problems.gough_stewart import gough_stewart  # noqa: E402
from optsing_problems.planar_3dof import three_rrr  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PATH = LinePath((0.1, 0.345), (-0.1, 0.145))
QUINTIC = PathTrajectory(PATH, PolynomialLaw((0, 0, 0, 1.25, -0.9375, 0.1875), 2.0, "quintic"),
                         "quintic")  # the paper's eq. (39)


def _mjcf_state(mjcf: MjcfModel, robot, plan, t: float) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's (qpos, qvel) at the plan's state at time t (the loops closed)."""
    case = SimulationCase(plan, robot, start_time=t, duration=1e-3)
    data = mujoco.MjData(mjcf.model)
    mjcf.start(data, robot, drive_reference(case).state)
    return data.qpos.copy(), data.qvel.copy()


ROBOTS = {
    "five_bar": (lambda: five_bar(), PATH),
    "five_bar-with-gravity": (lambda: five_bar(gravity=9.81), PATH),
    "three_rrr": (lambda: three_rrr(), LinePath((0.02, 0.01, 0.3), (-0.02, 0.0, 0.9))),
    "gough_stewart": (lambda: gough_stewart(), LinePath((0.0, 0.0, 0.5, 0.0, 0.0, 1.2),
                                                         (0.02, -0.01, 0.52, 0.1, -0.05, 1.9))),
}


@pytest.mark.parametrize("robot, path", ROBOTS.values(), ids=ROBOTS)
def test_the_mjcf_has_optsings_inverse_dynamics(robot, path):
    """Away from the locus: MuJoCo's inverse dynamics with the loops cut (equality off),
    the closure forces split off by the closure Jacobian, gives optsing's τ to 1e-6 of the
    peak — an independent formulation (MuJoCo's tree, not optsing's descriptor form)."""
    robot = robot()
    plan = PathTrajectory(path, PolynomialLaw((0, 0, 0, 1.25, -0.9375, 0.1875), 2.0, "quintic"),
                          "quintic")
    mjcf = MjcfModel(robot.mjcf, robot)
    model, data = mjcf.model, mujoco.MjData(mjcf.model)
    grid = np.linspace(0.05, 1.95, 39)
    det = np.abs([robot.det_A(plan(t), robot.inverse_kinematics(plan(t))) for t in grid])
    times = grid[det > 0.2 * det.max()][::3]  # away from the locus
    assert len(times) >= 4
    h = 1e-4
    taus, ours = [], []
    for t in times:
        x, xd, xdd = (plan(t, k) for k in range(3))
        qpos, qvel = _mjcf_state(mjcf, robot, plan, t)
        qacc = (_mjcf_state(mjcf, robot, plan, t + h)[1]
                - _mjcf_state(mjcf, robot, plan, t - h)[1]) / (2 * h)
        J = mjcf._jacobian(data, qpos)[:-robot.m]  # the closure's rows
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_EQUALITY)
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos, qvel, qacc
        mujoco.mj_inverse(model, data)
        model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_EQUALITY)
        S = np.zeros((model.nv, robot.n))
        S[mjcf.dof_of_joints, np.arange(robot.n)] = 1.0
        split = np.linalg.lstsq(np.hstack([J.T, S]), data.qfrc_inverse, rcond=None)[0]
        taus.append(split[-robot.n:])
        ours.append(robot.torque(x, xd, xdd, robot.inverse_kinematics(x)))
    taus, ours = np.array(taus), np.array(ours)
    assert np.max(np.abs(taus - ours)) <= 1e-6 * np.max(np.abs(ours))


def _both_engines(folder: Path, name: str) -> dict:
    """``optsing simulate configs/<name>.yaml`` in MuJoCo and in the built-in engine."""
    out = {}
    for engine in ("mujoco", "descriptor"):
        config = folder / f"{engine}.yaml"
        text = (ROOT / "configs" / f"{name}.yaml").read_text()
        text = re.sub(r"config: (\S+\.yaml)", lambda m: f"config: {ROOT / 'configs' / m.group(1)}", text)
        config.write_text(text.replace("engine: mujoco", f"engine: {engine}"))
        assert main(["simulate", str(config), "--out", str(folder / engine)]) == 0
        result = json.loads((folder / engine / "result.json").read_text())
        out[engine] = result | {"by_name": {run["name"]: run for run in result["runs"]}}
    return out


@pytest.fixture(scope="module")
def mujoco_runs(tmp_path_factory):
    return _both_engines(tmp_path_factory.mktemp("five_bar"), "five_bar_mujoco")


def test_plans_cross_the_locus_in_mujoco(mujoco_runs):
    runs = mujoco_runs["mujoco"]
    assert runs["engine"] == "mujoco"
    for name in ("minimum_time_feedforward", "paper_method_feedforward"):
        run = runs["by_name"][name]
        assert run["engine"] == "mujoco" and run["success"] and run["max_deviation"] < 1e-5
        assert run["closure_gap"] < 1e-9 and run["final_assembly_mode"] == "planned"


def test_mujoco_and_the_built_in_engine_agree(mujoco_runs):
    """The clipped quintic (a 2-mm miss) within 5 %; the mass-error run with PD (its MJCF
    has the plant's masses) within 1 %; the same verdicts."""
    ours, theirs = mujoco_runs["descriptor"]["by_name"], mujoco_runs["mujoco"]["by_name"]
    quintic = theirs["quintic_saturated"]["max_deviation"]
    assert quintic == pytest.approx(ours["quintic_saturated"]["max_deviation"], rel=0.05)
    assert quintic > 1e-3
    masses = theirs["paper_method_pd_mass_errors"]["max_deviation"]
    assert masses == pytest.approx(ours["paper_method_pd_mass_errors"]["max_deviation"], rel=0.01)
    assert masses > 10 * theirs["paper_method_feedforward"]["max_deviation"]  # the masses matter
    assert {n: r["success"] for n, r in ours.items()} == {n: r["success"] for n, r in theirs.items()}


SPATIAL = {  # config: (largest deviation expected, agreement of the two engines)
    # Sub-micrometre deviations (the plans' own discretisation): the same to 10 %.
    "three_rrr_mujoco": (1e-5, 0.1),
    # The legs' large jerks against the 1-ms hold: 0.15 and 0.62 mm, the same to 1 %.
    "gough_stewart_mujoco": (1e-3, 0.01),
}


@pytest.mark.parametrize("name, expected", SPATIAL.items(), ids=SPATIAL)
def test_plans_cross_in_both_engines_alike(tmp_path, name, expected):
    largest, agreement = expected
    runs = _both_engines(tmp_path, name)
    ours, theirs = runs["descriptor"]["by_name"], runs["mujoco"]["by_name"]
    for run_name, run in theirs.items():
        assert run["success"] and ours[run_name]["success"] and run["max_deviation"] < largest
        assert run["closure_gap"] < 1e-8
        assert run["max_deviation"] == pytest.approx(ours[run_name]["max_deviation"], rel=agreement)


def test_the_plants_mjcf_has_the_plants_masses():
    heavier = five_bar(m2=1.5)
    masses = MjcfModel(heavier.mjcf, heavier).model.body_mass  # world, AB, BC, ED, DC
    assert masses.tolist() == [0.0, 2.81, 1.5, 2.81, 1.41]


ROBOT = '''
import dataclasses
from optsing_problems.five_bar import five_bar

def robot(old="", new=""):
    mechanism = five_bar()
    mechanism.mjcf = dataclasses.replace(mechanism.mjcf, xml=mechanism.mjcf.xml.replace(old, new))
    return mechanism

def renamed_site():
    from optsing import PlatformReading

    mechanism = five_bar()
    mechanism.mjcf = dataclasses.replace(mechanism.mjcf, platform=(
        PlatformReading("position", "Z", 0), PlatformReading("position", "Z", 1)))
    return mechanism

def renamed_actuator():
    mechanism = five_bar()
    mechanism.mjcf = dataclasses.replace(mechanism.mjcf, actuators=("q1", "q3"))
    return mechanism
'''
BAD_MJCF = {
    "no-such-site": ({"factory": "renamed_site"}, r"mjcf\.platform\.0: no site 'Z' in the MJCF"),
    "equality-on-no-site": ({"old": 'site name="C" ', "new": 'site name="Z" '},
                            r"mjcf of 'five_bar\[rigid_bodies\]': Error: unknown element 'C' in equality"),
    "no-actuated-joint": ({"factory": "renamed_actuator"}, r"mjcf\.actuators: no actuator 'q3' in the MJCF"),
    "loop-does-not-close": ({"old": '<site name="C" pos="0.25 0 0"/>', "new": '<site name="C" pos="0.3 0 0"/>'},
                            r"mjcf: the loops do not close at the start pose"),
    "massless-link": ({"old": 'mass="1.41"', "new": 'mass="0"'},
                      r"mass and inertia of moving bodies must be larger than mjMINVAL|zero mass"),
    "not-xml": ({"old": "</mujoco>", "new": ""}, r"mjcf of 'five_bar\[rigid_bodies\]': "),
}


@pytest.mark.parametrize("options, message", BAD_MJCF.values(), ids=BAD_MJCF)
def test_a_bad_mjcf_or_mapping_is_one_line_exit_2(tmp_path, capsys, options, message):
    (tmp_path / "robot.py").write_text(ROBOT)
    factory = options.pop("factory", "robot")
    mechanism = {"file": "robot.py", "factory": factory, **({"options": options} if options else {})}
    config = (ROOT / "configs" / "five_bar_mujoco.yaml").read_text()
    config = re.sub(r"mechanism:\n  name: five_bar\n  options: \{model: rigid_bodies\}",
                    "mechanism: " + json.dumps(mechanism), config)
    config = config.split("runs:")[0] + (
        "runs:\n  - name: quintic\n    plan: {name: q, kind: quintic, duration: 2.0}\n")
    (tmp_path / "config.yaml").write_text(config)
    out = tmp_path / "out"
    code = main(["simulate", str(tmp_path / "config.yaml"), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith("optsing: error: "), err
    assert re.search(message, err), err
    assert not out.exists()


def test_a_mechanism_without_mjcf_is_refused_by_the_mujoco_engine():
    from optsing.errors import InputError

    robot = five_bar()
    robot.mjcf = None
    with pytest.raises(InputError, match=r"engine mujoco: 'five_bar\[rigid_bodies\]' has no MJCF"):
        ENGINES["mujoco"]().run(SimulationCase(QUINTIC, robot, duration=0.01))
    assert DescriptorEngine().run(SimulationCase(QUINTIC, robot, duration=0.01)).engine == "descriptor"


def test_a_plant_with_a_payload_is_refused_by_the_mujoco_engine():
    """Its MJCF is the declared robot's: simulating it would silently drop the payload."""
    from optsing import Payload
    from optsing.errors import InputError

    robot = five_bar().with_payload(Payload(0.2))
    with pytest.raises(InputError, match="carries a payload its MJCF does not describe"):
        ENGINES["mujoco"]().run(SimulationCase(QUINTIC, robot, duration=0.01))


def test_mujocos_rates_are_the_plans():
    """The recorded ẋ (MuJoCo's site velocity) follows the plan's as closely as x does."""
    robot = five_bar()
    plan = PathTrajectory(PATH, paper_method_law(robot, PATH, 2.0, 1.0, 1.0).law, "pm")
    result = ENGINES["mujoco"]().run(SimulationCase(plan, robot, duration=1.5))
    planned = np.array([plan(t, 1) for t in result.t])
    assert np.max(np.abs(result.xd - planned)) < 1e-5 * np.max(np.abs(planned))


def test_an_unstable_mujoco_run_fails_in_one_line():
    from optsing.simulate import Perturbation, SimulationFailure

    robot = five_bar()
    case = SimulationCase(QUINTIC, robot, perturbation=Perturbation(torque_noise=1e9), duration=0.2)
    with pytest.raises(SimulationFailure, match=r"MuJoCo's integration became unstable at t = "):
        ENGINES["mujoco"]().run(case)


MAPPINGS = {  # XML edits that MuJoCo accepts but that are not optsing's model
    "position-servo": ('<motor name="q1" joint="q1"/>', '<position name="q1" joint="q1" kp="10"/>',
                       r"'q1' must be a plain motor"),
    "gear-2": ('<motor name="q1" joint="q1"/>', '<motor name="q1" joint="q1" gear="2"/>',
               r"'q1' must be a plain motor"),
    "clipped": ('<motor name="q1" joint="q1"/>', '<motor name="q1" joint="q1" ctrlrange="-1 1"/>',
                r"'q1' must be a plain motor"),
    "extra-actuator": ('<motor name="q2" joint="q2"/>',
                       '<motor name="q2" joint="q2"/><motor name="e" joint="elbow_B"/>',
                       r"3 actuators in the MJCF, 'five_bar\[rigid_bodies\]' has 2"),
    "open-loop": ('<connect site1', '<connect active="false" site1', r"an equality constraint is inactive"),
    "damped": ('<joint name="elbow_B" type="hinge" axis="0 0 1"/>',
               '<joint name="elbow_B" type="hinge" axis="0 0 1" damping="0.1"/>', r"damping"),
}


@pytest.mark.parametrize("old, new, message", MAPPINGS.values(), ids=MAPPINGS)
def test_an_mjcf_that_is_not_the_mechanism_is_refused(old, new, message):
    from optsing.errors import InputError

    robot = five_bar()
    assert old in robot.mjcf.xml
    with pytest.raises(InputError, match=message):
        MjcfModel(dataclasses.replace(robot.mjcf, xml=robot.mjcf.xml.replace(old, new)), robot)


def test_a_body_without_joints_may_be_massless():
    """A frame that only carries sites (no joint of its own) is lumped by MuJoCo: allowed."""
    robot = five_bar()
    xml = robot.mjcf.xml.replace('<site name="C" ', '<body name="tip"><site name="C_tip"/></body><site name="C" ')
    mjcf = MjcfModel(dataclasses.replace(robot.mjcf, xml=xml), robot)
    assert mjcf.model.nbody == 6


def test_a_platform_reading_is_checked_when_declared():
    from optsing import PlatformReading
    from optsing.errors import MechanismDeclarationError

    with pytest.raises(MechanismDeclarationError, match="axis 3 is not 0, 1 or 2"):
        PlatformReading("position", "C", 3)
    with pytest.raises(MechanismDeclarationError, match="kind 'orientation'"):
        PlatformReading("orientation", "platform", 0)
