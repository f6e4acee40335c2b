"""Mechanisms in descriptor form, read from MJCF: the tree against MuJoCo's own kinematics
and kinetic energy, the Type-2 analysis and the torques against the declared (x, q) robots,
minimum-time plans without a closed-form inverse kinematics against the declared robots'
(the same optimum), and bad files or mappings refused in one line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from optsing import LinePath, PathTrajectory, paper_method_law  # noqa: E402
from optsing.api.plan import solve  # noqa: E402
from optsing.cli import main  # noqa: E402
from optsing.errors import MechanismDeclarationError, Type1SingularityError  # noqa: E402
from optsing.mechanism import DescriptorMechanism  # noqa: E402
from optsing.mechanism.mjcf_tree import read_mjcf  # noqa: E402
from optsing.singularity import find_crossings, path_condition  # noqa: E402
from optsing_problems.five_bar import five_bar  # noqa: E402
from optsing_problems.gough_stewart import gough_stewart  # noqa: E402
from optsing_problems.planar_3dof import three_rpr, three_rrr  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FILES = ROOT / "examples" / "mjcf"
#: The shipped robots' MJCF files, how optsing reads them, the declared robot, a path
#: through its Type-2 locus and the minimum-time settings of its config.
ROBOTS = {
    "five_bar": dict(
        file="five_bar.xml", platform="C", actuated=["q1", "q2"], coordinates=["x", "y"],
        declared=five_bar, path=((0.1, 0.345), (-0.1, 0.145)),
        plan=dict(law=(2.0, 1.0, 1.0), torque_limit=0.3435, options={"nodes": 100})),
    "three_rrr": dict(
        file="three_rrr.xml", platform="P", actuated=["q1", "q2", "q3"],
        coordinates=["x", "y", "yaw"], declared=three_rrr,
        path=((0.02, 0.01, 0.3), (-0.02, 0.0, 0.9)),
        plan=dict(law=(2.0, 1.0, 1.0), torque_limit=0.09067, options={"nodes": 100})),
    "three_rpr": dict(
        file="three_rpr.xml", platform="P", actuated=["q1", "q2", "q3"],
        coordinates=["x", "y", "yaw"], declared=three_rpr,
        path=((0.03, 0.02, -0.35), (-0.03, -0.01, 0.3)),
        plan=dict(law=(2.0, 1.0, 1.0), torque_limit=0.4721, options={"nodes": 100})),
    "gough_stewart": dict(
        file="gough_stewart.xml", platform="P", actuated=[f"q{i}" for i in range(1, 7)],
        coordinates=["x", "y", "z", "roll", "pitch", "yaw"], declared=gough_stewart,
        path=((0.0, 0.0, 0.5, 0.0, 0.0, 1.2), (0.0, 0.0, 0.5, 0.0, 0.0, 1.9)),
        plan=dict(law=(0.8, 0.3, 3.0), torque_limit=863.2,
                  options={"nodes": 60, "jerk_regularization": 1e-12},
                  settings={"samples": 2001})),
}


def _read(name: str) -> DescriptorMechanism:
    spec = ROBOTS[name]
    return DescriptorMechanism.from_mjcf(FILES / spec["file"], spec["platform"], spec["actuated"],
                                         spec["coordinates"])


@pytest.fixture(scope="module")
def robots():
    return {name: (_read(name), spec["declared"](), LinePath(*spec["path"]))
            for name, spec in ROBOTS.items()}


@pytest.mark.parametrize("name", ROBOTS)
def test_the_files_are_the_shipped_robots(name, tmp_path):
    """The committed file is the declared robot's generated MJCF plus a keyframe: the same
    bodies, joints, sites and closures (so that the comparisons below compare one robot)."""
    generated = tmp_path / "generated.xml"
    generated.write_text(ROBOTS[name]["declared"]().mjcf.xml)
    shipped, made = (mujoco.MjModel.from_xml_path(str(f)) for f in (FILES / ROBOTS[name]["file"], generated))
    for field in ("body_parentid", "body_pos", "body_quat", "body_ipos", "body_iquat", "body_mass",
                  "body_inertia", "jnt_type", "jnt_axis", "jnt_pos", "site_pos", "eq_obj1id",
                  "eq_obj2id", "opt.gravity"):
        a, b = (np.asarray(eval(f"model.{field}", {"model": model})) for model in (shipped, made))
        assert np.array_equal(a, b), field
    assert shipped.nkey == 1


@pytest.mark.parametrize("name", ROBOTS)
def test_the_tree_is_mujocos_kinematics(name):
    """Bodies, sites and centres of mass at random configurations against MuJoCo's
    mj_kinematics (quaternion charts included): an independent implementation."""
    import casadi as ca

    tree = read_mjcf(FILES / ROBOTS[name]["file"])
    model = mujoco.MjModel.from_xml_path(str(FILES / ROBOTS[name]["file"]))
    data = mujoco.MjData(model)
    frames = ca.Function("frames", [tree.z], [p for P, R in tree.frames.values() for p in (P, R)])
    sites = ca.Function("sites", [tree.z], [P for P, _ in tree.sites.values()])
    coms = ca.Function("coms", [tree.z], [body.com for body in tree.bodies])
    rng = np.random.default_rng(3)
    for _ in range(5):
        z = tree.reference + rng.normal(scale=0.4, size=tree.reference.size)
        data.qpos[:] = tree.qpos(z)
        mujoco.mj_kinematics(model, data)
        got = [np.asarray(v) for v in frames(z)]
        for b, body in enumerate(tree.frames):
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
            assert np.allclose(got[2 * b].ravel(), data.xpos[i], atol=1e-14)
            assert np.allclose(got[2 * b + 1], data.xmat[i].reshape(3, 3), atol=1e-14)
        for site, P in zip(tree.sites, sites(z)):
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
            assert np.allclose(np.asarray(P).ravel(), data.site_xpos[i], atol=1e-14)
        for body, P in zip(tree.bodies, coms(z)):
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body.name)
            assert np.allclose(np.asarray(P).ravel(), data.xipos[i], atol=1e-14)


@pytest.mark.parametrize("name", ["five_bar", "three_rrr", "three_rpr"])
def test_the_kinetic_energy_is_mujocos(name, robots):
    """½ żᵀ M ż with MuJoCo's mass matrix (mj_fullM; hinge and slide joints, so qvel = ż)
    against the descriptor's energy (no gravity on these robots): the inertias read right."""
    mechanism = robots[name][0]
    model = mujoco.MjModel.from_xml_path(str(FILES / ROBOTS[name]["file"]))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(4)
    for _ in range(5):
        z = mechanism.reference + rng.normal(scale=0.4, size=mechanism.reference.size)
        zd = rng.normal(size=z.size)
        data.qpos[:] = z
        mujoco.mj_forward(model, data)
        M = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, M)
        kinetic = 0.5 * zd @ M @ zd
        assert mechanism.energy(None, None, z, zd) == pytest.approx(kinetic, rel=1e-12)


@pytest.mark.parametrize("name", ["five_bar", "three_rrr", "three_rpr"])
def test_the_crossing_and_the_condition_are_the_declared_robots(name, robots):
    """The Type-2 test on the closure's passive Jacobian finds the declared robot's crossing
    of the path, and the condition's ratio s̈/ṡ² there (the virtual power along the
    uncontrollable motion: the same number in either form), both to 1e-8."""
    mechanism, declared, path = robots[name]
    grid = np.linspace(0.0, 1.0, 401)
    ours = find_crossings(mechanism, path, grid, joints=mechanism.joint_path(path(grid)))
    theirs = find_crossings(declared, path, grid, joints=declared.joint_path(path(grid)))
    assert [c.kind for c in ours] == [c.kind for c in theirs] and len(ours) == 1
    assert ours[0].u == pytest.approx(theirs[0].u, abs=1e-8)
    a, b = (path_condition(m, path, c.u) for m, c in ((mechanism, ours[0]), (declared, theirs[0])))
    assert a.gamma == b.gamma == 0.0  # no gravity: the ratio is -β/α
    assert a.beta / a.alpha == pytest.approx(b.beta / b.alpha, rel=1e-8)


def test_the_gough_stewarts_singular_orientation_is_the_declared_ones(robots):
    """The yaw where the line meets the locus (π/2, the legs' lines in one linear complex)
    and the crossing acceleration the condition demands at ṡ = 3 (gravity: not a ratio),
    to 1e-8 (the MJCF's legs carry an axial inertia of 1e-9 kg·m² that the declared ones
    do not)."""
    mechanism, declared, path = robots["gough_stewart"]
    grid = np.linspace(0.0, 1.0, 401)
    ours = find_crossings(mechanism, path, grid, joints=mechanism.joint_path(path(grid)))
    theirs = find_crossings(declared, path, grid, joints=declared.joint_path(path(grid)))
    assert len(ours) == len(theirs) == 1
    assert path(ours[0].u)[5] == pytest.approx(np.pi / 2, abs=1e-8)
    assert ours[0].u == pytest.approx(theirs[0].u, abs=1e-8)
    a, b = (path_condition(m, path, c.u).acceleration_for(3.0)
            for m, c in ((mechanism, ours[0]), (declared, theirs[0])))
    assert a == pytest.approx(b, rel=1e-8)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_torques_are_the_declared_robots(name, robots):
    """τ = W_q + Bᵀ A⁻ᵀ W_p of the descriptor form against the declared robot's inverse
    dynamics, along a motion on the path away from the locus: rel 1e-8."""
    mechanism, declared, path = robots[name]
    for s in (0.1, 0.3, 0.8):
        x, dx, ddx = (np.asarray(path(s, k)) for k in range(3))
        xd, xdd = 0.7 * dx, 0.49 * ddx + 0.3 * dx
        ours = mechanism.torque(x, xd, xdd, mechanism.inverse_kinematics(x))
        theirs = declared.torque(x, xd, xdd, declared.inverse_kinematics(x))
        assert np.allclose(ours, theirs, rtol=1e-8, atol=1e-8 * np.abs(theirs).max())


def _minimum_time(mechanism, name):
    spec, path = ROBOTS[name]["plan"], LinePath(*ROBOTS[name]["path"])
    law = paper_method_law(mechanism, path, *spec["law"])
    report = solve(mechanism, path, PathTrajectory(path, law.law), torque_limit=spec["torque_limit"],
                   ocp_options=spec["options"], settings=spec.get("settings"))
    assert report.summary["certificate"]["verdict"] == "passable"
    return report.summary


@pytest.mark.parametrize("name", ["three_rrr", "three_rpr", "gough_stewart"])
def test_minimum_time_from_the_mjcf_is_the_declared_robots(name, robots):
    """Planned and certified with the joints as Newton's method inside the NLP, the same
    optimum as the declared robot's closed form, to 1e-6."""
    mechanism, declared, _ = robots[name]
    ours, theirs = _minimum_time(mechanism, name), _minimum_time(declared, name)
    assert (ours["kinematics"], theirs["kinematics"]) == ("implicit (Newton)", "closed form")
    assert ours["duration"] == pytest.approx(theirs["duration"], rel=1e-6)


def test_newtons_method_in_the_nlp_gives_the_closed_forms_optimum():
    """The declared 5R without its closed form (Newton's method on its closure, in the
    NLP): the same minimum time, to 1e-9."""
    ours = _minimum_time(five_bar(newton_ik=True), "five_bar")
    theirs = _minimum_time(five_bar(), "five_bar")
    assert ours["kinematics"] == "implicit (Newton)"
    assert ours["duration"] == pytest.approx(theirs["duration"], rel=1e-9)


def test_the_five_bar_config_from_mjcf_plans_the_declared_robots_minimum_time(tmp_path):
    """The issue's check: ``optsing solve configs/five_bar_mjcf.yaml`` gives the minimum time
    of ``configs/five_bar_min_time.yaml`` to 1e-6, certified, and says how the joints were
    solved."""
    results = {}
    for config in ("five_bar_mjcf", "five_bar_min_time"):
        out = tmp_path / config
        assert main(["solve", str(ROOT / "configs" / f"{config}.yaml"), "--out", str(out)]) == 0
        results[config] = json.loads((out / "result.json").read_text())
    ours, theirs = results["five_bar_mjcf"], results["five_bar_min_time"]
    assert ours["certificate"]["verdict"] == "passable"
    assert ours["kinematics"] == "implicit (Newton)"
    assert ours["duration"] == pytest.approx(theirs["duration"], rel=1e-6)
    crossing = ours["certificate"]["crossings"][0]
    assert len(crossing["configuration"]) == 4 and len(crossing["q"]) == 2
    assert {p.name for p in (tmp_path / "five_bar_mjcf").iterdir()} >= {
        "result.json", "trajectory.csv", "torques.png", "workspace.png"}


def test_a_path_out_of_the_working_mode_is_a_type1_error(robots):
    mechanism = robots["five_bar"][0]
    with pytest.raises(Type1SingularityError, match="leaves the reachable set"):
        mechanism.joint_path(np.linspace((0.1, 0.345), (0.1, 0.6), 50))


BAD_XML = {
    "malformed": "<mujoco><worldbody><body></mujoco>",
    "weld": """<mujoco><worldbody>
      <body name="a"><joint name="q1" type="hinge" axis="0 0 1"/><geom size="0.1" mass="1"/></body>
      <body name="b" pos="1 0 0"><joint name="q2" type="hinge" axis="0 0 1"/><geom size="0.1" mass="1"/></body>
      </worldbody><equality><weld name="glued" body1="a" body2="b"/></equality></mujoco>""",
}


@pytest.mark.parametrize("case, change, message", [
    ("no file", {"mjcf": "missing.xml"}, "mechanism.mjcf: no MJCF file"),
    ("malformed", {"mjcf": "bad.xml", "xml": "malformed"}, "mechanism.mjcf: bad.xml: "),
    ("weld", {"mjcf": "bad.xml", "xml": "weld", "platform": "a", "actuated": ["q1", "q2"]},
     "equality 'glued' is a weld; only connect equalities close loops here"),
    ("no site", {"platform": "D"}, "mechanism.mjcf: no site or body 'D' in the MJCF"),
    ("no joint", {"actuated": ["q1", "q3"]}, "no hinge or slide joint 'q3' to actuate"),
    ("too few actuated", {"actuated": ["q1"], "coordinates": ["x"]},
     "mechanism.mjcf: 2 independent loop closures for 3 passive joints: "
     "the mechanism has 2 degrees of freedom and 1 actuated joints"),
    ("coordinate", {"coordinates": ["x", "theta"]}, "mechanism.coordinates"),
    ("no platform", {"platform": None}, "'mjcf' needs 'platform'"),
    ("options", {"options": {"r1": 0.3}}, "'options' go with 'name' or 'file'"),
    ("reference", {"reference": {"q9": 1.0}}, "reference names no joint 'q9'"),
])
def test_a_bad_file_or_mapping_is_one_line(case, change, message, tmp_path, capsys):
    import yaml

    config = yaml.safe_load((ROOT / "configs" / "five_bar_mjcf.yaml").read_text())
    config["mechanism"]["mjcf"] = str(FILES / "five_bar.xml")
    if "xml" in change:
        (tmp_path / "bad.xml").write_text(BAD_XML[change.pop("xml")])
    for key, value in change.items():
        if value is None:
            config["mechanism"].pop(key)
        else:
            config["mechanism"][key] = value
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    out = tmp_path / "out"
    assert main(["solve", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err and "Traceback" not in err
    assert not out.exists()


def _five_bar_variant(tmp_path, old: str, new: str, keyframe: bool = True) -> Path:
    """The 5R's file with one change (``old`` → ``new``), without its keyframe if asked."""
    text = (FILES / "five_bar.xml").read_text()
    assert old in text
    text = text.replace(old, new)
    if not keyframe:
        text = text[:text.index("<keyframe>")] + text[text.index("</keyframe>") + 11:]
    path = tmp_path / "variant.xml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("old, new, keyframe, message", [
    ('<joint name="elbow_B" type="hinge" axis="0 0 1"/>',
     '<joint name="elbow_B" type="hinge" axis="0 0 1" stiffness="0.05"/>', True,
     "joint 'elbow_B' has stiffness 0.05, which optsing's model of the tree leaves out"),
    ('<joint name="q1" type="hinge" axis="0 0 1"/>',
     '<joint name="q1" type="hinge" axis="0 0 1" armature="0.01"/>', True,
     "joint 'q1' has armature 0.01"),
    ('<site name="C_of_DC" pos="0.25 0 0"/>', '<site name="C_of_DC" pos="0.25 0 0.05"/>', True,
     "connect C/C_of_DC: z is -0.05 m whatever the joints: this loop can never close"),
    ('name="crossing"', 'name="crossing"', False,
     "the reference configuration does not close the loops (connect C/C_of_DC: x is"),
    ('<body name="AB" pos="-0.2 0.0 0">', '<body name="AB" pos="-0.2 0.0 0" gravcomp="1">', True,
     "body 'AB' has gravcomp 1"),
    ('gravity="0 0 0">', 'gravity="0 0 0" density="1.2">', True,
     "option density is not zero"),
    # leg A-B-C stretched (q1 = 60°, elbow_B = 0), the other leg closing the loop at C
    ('qpos="1.2718627590245664 -0.8336200437971 1.0836246790264061 1.5385907598224118"',
     'qpos="1.0471975511965976 0.0 1.4927526529792403 0.8230336921349766"', True,
     "the reference configuration is at a Type-1 singularity"),
])
def test_a_file_optsing_would_misread_is_refused(tmp_path, old, new, keyframe, message):
    """What the tree's model would leave out (a spring, an armature), a loop that can never
    close (a constant row that is not zero, which the rank test drops), and a reference
    that does not close the loops: one line naming the joint or the loop."""
    with pytest.raises(MechanismDeclarationError, match="mechanism.mjcf: ") as error:
        DescriptorMechanism.from_mjcf(_five_bar_variant(tmp_path, old, new, keyframe), "C",
                                      ["q1", "q2"], ["x", "y"])
    assert message in str(error.value) and "\n" not in str(error.value)


def test_platform_coordinates_that_cannot_be_the_robots_are_refused():
    """(x, z) of the 5R's tool point: z never moves, so the loops and the platform do not
    determine the joints: one line, not CasADi's rootfinder error."""
    with pytest.raises(MechanismDeclarationError, match="do not determine the joints"):
        DescriptorMechanism.from_mjcf(FILES / "five_bar.xml", "C", ["q1", "q2"], ["x", "z"])
    with pytest.raises(MechanismDeclarationError, match="reference configuration is not finite"):
        DescriptorMechanism.from_mjcf(FILES / "five_bar.xml", "C", ["q1", "q2"], ["x", "y"],
                                      reference={"q1": float("nan")})


def test_the_workspace_map_of_an_mjcf_robot_is_the_declared_robots(robots):
    """The flood fill reaches what the declared robot's inverse kinematics reaches, on a grid
    whose steps differ by 3× between its axes, to a grid point or two at the boundary."""
    from optsing.singularity import workspace_map

    maps = [workspace_map(robot, [[-0.5, 0.5], [0.15, 0.45]], 60) for robot in robots["five_bar"][:2]]
    ours, theirs = (int(m.reachable.sum()) for m in maps)
    assert theirs > 1000 and abs(ours - theirs) <= 4
    both = maps[0].reachable & maps[1].reachable
    assert np.array_equal(np.sign(maps[0].det_A[both]), np.sign(maps[1].det_A[both]) * np.sign(
        maps[0].det_A[both][0] * maps[1].det_A[both][0]))


def test_a_partial_reference_is_closed_onto_the_loops():
    """``reference`` may give only the joints that pick the working mode (here the file's
    keyframe moved by 0.05 rad on q1): the rest is solved so that the loops close."""
    shipped = _read("five_bar")
    moved = {"q1": float(shipped.reference[0]) + 0.05}
    mechanism = DescriptorMechanism.from_mjcf(FILES / "five_bar.xml", "C", ["q1", "q2"], ["x", "y"],
                                              reference=moved)
    assert mechanism.reference[0] != shipped.reference[0]
    assert np.max(np.abs(mechanism.closure(mechanism.platform(mechanism.reference),
                                           mechanism.reference))) < 1e-12


def test_newton_does_not_wander_into_another_working_mode(robots):
    """A pose that Newton's method from the reference reaches only in another working mode
    (the other sign of det J: elbow_D past π) is out of reach, not silently the other
    branch."""
    from optsing.errors import UnreachablePoseError

    mechanism = robots["five_bar"][0]
    with pytest.raises(UnreachablePoseError, match="working mode"):
        mechanism.inverse_kinematics([0.25, -0.2])


def test_a_missing_motor_names_the_joint_when_a_replay_asks(tmp_path):
    path = _five_bar_variant(tmp_path, '<motor name="q2" joint="q2"/>', "")
    mechanism = DescriptorMechanism.from_mjcf(path, "C", ["q1", "q2"], ["x", "y"])
    assert mechanism.mjcf is None  # planned all the same: the motors are the replay's
    assert mechanism.mjcf_missing == "no motor in the MJCF drives joint 'q2'"


def test_a_coordinate_of_a_free_joint_cannot_be_actuated():
    with pytest.raises(MechanismDeclarationError, match="a coordinate of a ball or free joint"):
        DescriptorMechanism.from_mjcf(FILES / "gough_stewart.xml", "P",
                                      ["platform.x", "q2", "q3", "q4", "q5", "q6"],
                                      ["x", "y", "z", "roll", "pitch", "yaw"])


def test_retiming_an_mjcf_robot_gives_the_declared_robots_law(robots):
    """toppra on the 3-RRR from its MJCF: its passive joints' det A is another scale than the
    declared robot's; with every torque row divided by its bound the same law, to 1e-9."""
    from optsing.retime import retime

    durations = []
    for robot in robots["three_rrr"][:2]:
        result = retime(robot, robots["three_rrr"][2], torque_limit=0.2, grid=300)
        durations.append(result.duration)
    assert durations[0] == pytest.approx(durations[1], rel=1e-9)


def test_one_config_block_builds_each_mjcf_mapping_once(tmp_path):
    """The mechanism cache tells MJCF mappings apart (another platform, another reference)."""
    from optsing.config.mechanism_spec import MechanismSpec, mechanism_cache

    base = {"mjcf": str(FILES / "five_bar.xml"), "platform": "C", "actuated": ["q1", "q2"],
            "coordinates": ["x", "y"]}
    with mechanism_cache():
        a, b, c = (MechanismSpec(**spec).build(tmp_path) for spec in (
            base, base, {**base, "reference": {"q1": 1.3}}))
    assert a is b and a is not c


def test_a_reference_of_the_wrong_size_is_a_clear_error():
    with pytest.raises(MechanismDeclarationError, match="reference has 3 values for 4 joints"):
        DescriptorMechanism.from_mjcf(FILES / "five_bar.xml", "C", ["q1", "q2"], ["x", "y"],
                                      reference=[0.0, 0.0, 0.0])


def test_a_robot_given_only_as_mjcf_is_analysed_planned_certified_and_replayed(tmp_path):
    """The 3-PRR of examples/mjcf/three_prr.xml, which no declaration covers: planned through
    its Type-2 locus and certified, the crossing where the file's geometry says it is (the
    three links' lines concurrent, from the crossing's joints alone), and the plan replayed
    in MuJoCo on the same file, fed forward, ending in the planned assembly mode within
    1 mm."""
    out, replay = tmp_path / "plan", tmp_path / "replay"
    assert main(["solve", str(ROOT / "configs" / "three_prr_mjcf.yaml"), "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["certificate"]["verdict"] == "passable"
    assert result["kinematics"] == "implicit (Newton)"
    [crossing] = result["certificate"]["crossings"]
    assert crossing["kind"] == "transversal" and crossing["bounded"]
    _, _, _, s1, r1, s2, r2, s3, r3 = crossing["configuration"]
    rows = []
    for s, r, angle in ((s1, r1, 90.0), (s2, r2, 210.0), (s3, r3, 330.0)):
        rail = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
        normal = np.array([-np.sin(r), np.cos(r)])  # the link's line: normal · p = c
        rows.append([*normal, normal @ (s * rail)])
    assert abs(np.linalg.det(rows)) < 1e-9  # (|det| of the rows is ~0.05 away from the locus)
    assert main(["simulate", str(ROOT / "configs" / "three_prr_mujoco.yaml"),
                 "--out", str(replay)]) == 0
    runs = json.loads((replay / "result.json").read_text())["runs"]
    assert {run["name"]: run["success"] for run in runs} == {
        "minimum_time_feedforward": True, "paper_method_feedforward": True}
    assert all(run["final_assembly_mode"] == "planned" and run["engine"] == "mujoco" for run in runs)


def test_joint_ranges_bound_the_mjcf_joints_as_the_declared_ones(robots):
    """A passive-joint range names an MJCF hinge (the 5R's elbow_D is the declared robot's
    elbow angle): the same refusal of the path, at the same sample and value, in both forms;
    a range the path keeps passes in both."""
    from optsing.errors import InputError
    from optsing.feasibility import check_path_ranges
    from optsing.limits import DriveLimits

    mechanism, declared, path = robots["five_bar"]
    messages = []
    for robot in (mechanism, declared):
        def limits(high, robot=robot):
            return DriveLimits.resolve(robot, torque_limit=0.3435, joint_range=[[1.0, 2.5], [1.05, 2.0]],
                                       passive_joint_range={"elbow_D": [1.4, high]})
        with pytest.raises(InputError, match="leaves the range of joint elbow_D") as error:
            check_path_ranges(robot, path, limits(1.75))
        messages.append(str(error.value))
        assert check_path_ranges(robot, path, limits(1.8)) is None
    assert messages[0] == messages[1]


def test_a_free_path_without_a_closed_form_is_the_declared_robots(robots):
    """The free-path OCP on the 5R read from MJCF: the joints at every node held on the
    loops, Newton's method on them inside the node functions; the same optimum as the
    declared robot's closed form from the same start, to 1e-9 (one solve, 40 nodes)."""
    from optsing import rest_to_rest_quintic
    from optsing.ocp import FreePathOcp

    mechanism, declared, line = robots["five_bar"]
    guess = PathTrajectory(line, rest_to_rest_quintic(2.0))
    ours, theirs = (FreePathOcp(robot, line.start, line.goal, torque_limit=0.3435, nodes=40)
                    for robot in (mechanism, declared))
    assert (ours.mechanism.kinematics, theirs.mechanism.kinematics) == ("implicit (Newton)",
                                                                         "closed form")
    a, b = ours.solve(guess), theirs.solve(guess)
    assert a.success and b.success
    assert a.duration == pytest.approx(b.duration, rel=1e-9)
    assert np.allclose(a.trajectory(np.linspace(0, a.duration, 50)),
                       b.trajectory(np.linspace(0, b.duration, 50)), atol=1e-7)


SHIPPED_PATHS = {name: (spec["declared"], spec["path"]) for name, spec in ROBOTS.items()}
SHIPPED_PATHS["paminsa"] = (None, ((0.0, 0.0, -0.45, 0.0), (0.3, 0.0, -0.45, 0.0)))


@pytest.mark.parametrize("name", SHIPPED_PATHS)
def test_every_shipped_robot_in_descriptor_form_is_itself(name):
    """Each shipped declaration written in descriptor form (its platform coordinates as the
    passive joints, ``FK(z) = x``): the same crossing of its config's line, the same
    crossing acceleration the condition demands at ṡ = 1, and the same torques along the
    line — the joint rates and torques through the descriptor's equations (J, W_q + Bᵀμ),
    not the (x, q) form's (B⁻¹A, W_b + Bᵀλ); PAMINSA's four coordinates included."""
    from optsing_problems.paminsa import paminsa

    factory, ends = SHIPPED_PATHS[name]
    declared = (factory or paminsa)()
    path = LinePath(*ends)
    mechanism = DescriptorMechanism.of_mechanism(declared, path(0.0))
    grid = np.linspace(0.0, 1.0, 201)
    ours, theirs = (find_crossings(m, path, grid, joints=m.joint_path(path(grid)))
                    for m in (mechanism, declared))
    assert len(ours) == len(theirs) == 1
    assert ours[0].u == pytest.approx(theirs[0].u, abs=1e-10)
    a, b = (path_condition(m, path, c.u).acceleration_for(1.0)
            for m, c in ((mechanism, ours[0]), (declared, theirs[0])))
    assert a == pytest.approx(b, rel=1e-9)
    for s in (0.2, 0.7):
        x, dx, ddx = (np.asarray(path(s, k)) for k in range(3))
        expected = declared.torque(x, dx, ddx + dx, declared.inverse_kinematics(x))
        got = mechanism.torque(x, dx, ddx + dx, mechanism.inverse_kinematics(x))
        assert np.allclose(got, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_the_built_in_engine_integrates_an_mjcf_robot_as_the_declared_one(robots):
    """The built-in engine on the 5R read from MJCF (its DAE in all the joints, the loops as
    the constraint) through the locus, the paper's method fed forward: it ends in the
    planned mode, as close to the plan as the declared robot's run (0.04 µm, integration
    error), with the loops closed to 1e-11; and a quintic clipped at the limit fails alike."""
    from optsing import rest_to_rest_quintic
    from optsing.simulate import Controller, simulate

    mechanism, declared, path = robots["five_bar"]
    law = paper_method_law(declared, path, 2.0, 1.0, 1.0).law
    for plan, controller in (
            (PathTrajectory(path, law), Controller()),
            (PathTrajectory(path, rest_to_rest_quintic(2.0)), Controller(torque_limit=(0.3435,) * 2))):
        ours, theirs = (simulate(robot, plan, controller=controller, tolerance=1e-3)
                        for robot in (mechanism, declared))
        assert ours.final_mode_planned == theirs.final_mode_planned
        assert ours.success == theirs.success
        assert ours.max_deviation == pytest.approx(theirs.max_deviation, rel=0.2, abs=1e-8)
        assert ours.drift < 1e-11 and ours.configurations.shape[1] == 4


def test_a_plan_of_another_model_starts_the_plant_from_its_own_joints(robots):
    """The plan's model another mechanism (the declared 5R written in descriptor form: the
    same size of joint vector, another order; or the declared 5R itself): the plant starts
    from its own inverse kinematics, not from the model's joints, runs as with itself as
    the model, and its final mode is judged in its own form."""
    from optsing.simulate import simulate

    mechanism, declared, path = robots["five_bar"]
    model = DescriptorMechanism.of_mechanism(declared, path(0.0))
    plan = PathTrajectory(path, paper_method_law(declared, path, 2.0, 1.0, 1.0).law)
    alone = simulate(mechanism, plan)
    for other in (model, declared):  # (the declared robot itself: the (x, q) form's det A)
        ours = simulate(mechanism, plan, model=other)
        assert ours.final_mode_planned  # judged on the plant's det A, whatever the model's form
        assert ours.max_deviation == pytest.approx(alone.max_deviation, rel=0.05, abs=1e-9)


def test_a_passive_run_of_an_mjcf_robot_keeps_its_energy(robots):
    """No torque from t = 0.5 s of the paper's method, through the locus, in both engines:
    the energy of the tree (its joints' rates from the platform's) stays within 1e-6 of the
    largest kinetic energy, the same check as the declared robot's passive runs."""
    from optsing.simulate import ENGINES, SimulationCase

    mechanism, declared, path = robots["five_bar"]
    plan = PathTrajectory(path, paper_method_law(declared, path, 2.0, 1.0, 1.0).law)
    for engine in ("descriptor", "mujoco"):
        result = ENGINES[engine]().run(SimulationCase(plan, mechanism, passive=True,
                                                      start_time=0.5, duration=0.5))
        assert result.energy_error is not None and result.energy_error < 1e-6, engine


def test_a_path_tangent_to_the_locus_is_refused_read_from_mjcf_too(robots):
    """y = √0.06 touches the 5R's Type-2 locus at its top: the planner finds its crossings
    on the path model's A_t (the joints Newton's method inside it), and refuses the
    tangency in one line, as for the declared robot (it once took it for two crossings
    1e-8 apart, from the inverse kinematics' continuation)."""
    from optsing import InputError
    from optsing.ocp import PathOcp

    top = np.sqrt(0.06)
    touching = LinePath((-0.1, top), (0.1, top))
    for mechanism in (robots["five_bar"][0], robots["five_bar"][1]):
        with pytest.raises(InputError, match=r"meets the Type-2 locus at s = 0\.5 as a tangent"):
            PathOcp(mechanism, touching, torque_limit=0.3435, nodes=30)
