"""Model error: payloads, uncertainty boxes, the robust certificate and robust plans.

Every number is checked against a second computation: payload torques against the point
mass's own dynamics, sensitivities (CasADi's derivative in the symbolic θ) against
finite differences of mechanisms declared again with other masses, the linear worst case
against the box's vertices, the predicted singular coefficient against the certificate's
fit on a mechanism that really has the other payload.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from optsing import InputError, Payload
from optsing.api import solve
from optsing.cli import main
from optsing.config import SolveConfig, load_config
from optsing.mechanism.uncertainty import UncertaintySet
from optsing.ocp import RobustCrossings
from optsing.robust import robust_certificate
from optsing.singularity import condition_residual
from optsing.verify import certify
from optsing_problems.five_bar import five_bar
from optsing_problems.planar_3dof import three_rrr

from test_cli import ROOT

ROBUST_CONFIG = ROOT / "configs" / "five_bar_robust.yaml"


def test_a_payload_at_c_adds_its_own_dynamics(five_bar_rigid):
    """A point mass m at C (no gravity) adds W_p = m ẍ: τ grows by Bᵀ A⁻ᵀ m ẍ."""
    carried = five_bar_rigid.with_payload(Payload(0.3))
    x, xd, xdd = np.array([0.02, 0.3]), np.array([0.1, -0.2]), np.array([0.4, 0.7])
    q = five_bar_rigid.inverse_kinematics(x)
    A, B = five_bar_rigid.A(x, q), five_bar_rigid.B(x, q)
    expected = five_bar_rigid.torque(x, xd, xdd, q) + B.T @ np.linalg.solve(A.T, 0.3 * xdd)
    np.testing.assert_allclose(carried.torque(x, xd, xdd, q), expected, rtol=1e-12, atol=1e-14)
    assert carried.inertial_parameters["payload.mass"] == 0.3
    assert "payload.mass" not in five_bar_rigid.inertial_parameters


def test_a_payload_sits_in_the_platforms_frame():
    """Its centre of mass is p + R c with the platform's own rotation: planar (3-RRR, R(φ))
    and spatial (Gough–Stewart, roll-pitch-yaw), against numpy's rotations."""
    import casadi as ca
    from optsing_problems.gough_stewart import _numeric_rotation, gough_stewart

    for robot, x, com in ((three_rrr(), np.array([0.01, 0.02, 0.7]), (0.03, -0.02)),
                          (gough_stewart(), np.array([0.01, -0.02, 0.5, 0.1, -0.2, 0.3]),
                           (0.02, 0.01, -0.05))):
        carried = robot.with_payload(Payload(0.4, com=com, inertia=1e-3 if len(com) == 2
                                             else np.diag([1e-3, 2e-3, 3e-3])))
        X = ca.SX.sym("x", robot.m)
        body = carried.payload.body(*carried.platform_frame(X))
        where = np.asarray(ca.Function("com", [X], [ca.vertcat(body.com)])(x), float).ravel()
        if len(com) == 2:
            phi = x[2]
            R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
            expected = x[:2] + R @ np.array(com)
        else:
            expected = x[:3] + _numeric_rotation(x[3:]) @ np.array(com)
        np.testing.assert_allclose(where, expected, rtol=0, atol=1e-14)


def test_payload_errors_name_the_cause(five_bar_rigid):
    with pytest.raises(InputError, match="a point .* only a mass"):
        five_bar_rigid.with_payload(Payload(0.3, com=(0.01, 0.0)))
    with pytest.raises(InputError, match="mass must be at least 0"):
        five_bar_rigid.with_payload(Payload(-0.1))
    with pytest.raises(InputError, match="selects none"):
        UncertaintySet.of(five_bar_rigid, [{"name": "m7", "select": "m7_*.mass", "relative": 0.03}])
    with pytest.raises(InputError, match=r"in \(0, 1\)"):
        UncertaintySet.of(five_bar_rigid, [{"name": "BC.mass", "relative": 1.5}])
    with pytest.raises(InputError, match="below zero"):
        UncertaintySet.of(five_bar_rigid, [{"name": "BC.I", "half_width": 0.5}])
    # Two groups on one mass: each alone stays positive, together they do not.
    with pytest.raises(InputError, match=r"BC.mass below zero \(1.41 at the model, -0.09"):
        UncertaintySet.of(five_bar_rigid, [{"name": "a", "select": "BC.mass", "half_width": 0.1},
                                           {"name": "b", "select": "BC.mass", "half_width": 1.4}])
    with pytest.raises(InputError, match="parameter 0: a mapping with a 'name'"):
        UncertaintySet.of(five_bar_rigid, [{"select": "BC.mass", "relative": 0.1}])


@pytest.fixture(scope="module")
def centre_plan():
    """The 5R's minimum-time plan for a payload at C of 0.25 kg (the centre of 0–0.5 kg),
    N = 40."""
    built = load_config(ROBUST_CONFIG, SolveConfig).build()
    built.pop("workspace")
    options = {k: v for k, v in built["ocp_options"].items() if k != "robust"}
    report = solve(**{**built, "ocp_options": {**options, "nodes": 40}})
    assert report.success, report.reason
    return built["mechanism"], built["uncertainty"], report


def _rebuilt_residual(mechanism, crossing, trajectory):
    return condition_residual(mechanism, crossing.x, trajectory(crossing.t, 1),
                              trajectory(crossing.t, 2), crossing.q, crossing.t_s)


def test_sensitivities_agree_with_mechanisms_declared_again(centre_plan):
    mechanism, _, report = centre_plan
    trajectory, crossing = report.result.trajectory, report.certificate.crossings[0]
    box = UncertaintySet.of(mechanism, [{"name": "payload.mass", "half_width": 0.25},
                                        {"name": "m2", "select": "BC.mass", "relative": 0.05},
                                        {"name": "I3", "select": "DC.I", "half_width": 0.002}])
    robust = robust_certificate(mechanism, trajectory, report.certificate, box)
    sensitivity = robust.crossings[0].sensitivity
    eps = 1e-3
    rebuilt = {  # the factory's own parameters, another declaration each
        "payload.mass": [mechanism.with_payload(Payload(0.25 + e)) for e in (eps, -eps)],
        "m2": [five_bar(m2=1.41 * (1 + e)).with_payload(Payload(0.25)) for e in (eps, -eps)],
        "I3": [five_bar(I3=0.01 + e).with_payload(Payload(0.25)) for e in (eps, -eps)],
    }
    for name, (plus, minus) in rebuilt.items():
        difference = (_rebuilt_residual(plus, crossing, trajectory)
                      - _rebuilt_residual(minus, crossing, trajectory)) / (2 * eps)
        assert sensitivity[name] == pytest.approx(difference, rel=1e-8), name
    # Linear in θ: the worst case over the box, from the sensitivities, is the largest
    # residual of the box's 8 vertices, each evaluated with its own θ.
    c = robust.crossings[0]
    assert c.vertex_residual == pytest.approx(c.worst_residual, rel=1e-10)


def test_planar_payload_inertia_sensitivity_agrees_with_rebuilt_mechanism():
    """On the 3-RRR the payload is a planar body (offset centre of mass, inertia)."""
    robot = three_rrr()
    x = np.array([0.01, 0.02, 0.1])
    xd, xdd = np.array([0.2, -0.1, 0.5]), np.array([-0.3, 0.4, 1.0])
    q = robot.inverse_kinematics(x)
    t_s = np.array([0.3, -0.5, 0.8])
    base = robot.with_payload(Payload(0.2, com=(0.01, -0.02), inertia=1e-3))
    box = UncertaintySet.of(base, [{"name": "payload.I", "half_width": 5e-4}])
    from optsing.robust import _Derivatives, _wrench_sensitivities

    dW = _wrench_sensitivities(base, _Derivatives.of(base), box, x, xd, xdd, q,
                               base.joint_velocity(x, xd, q),
                               base.joint_acceleration(x, xd, xdd, q))[0, 0]
    eps = 1e-4
    residuals = [condition_residual(robot.with_payload(Payload(0.2, (0.01, -0.02), 1e-3 + e)),
                                    x, xd, xdd, q, t_s) for e in (eps, -eps)]
    assert dW[:3] @ t_s == pytest.approx((residuals[0] - residuals[1]) / (2 * eps), rel=1e-8)


def test_predicted_singular_coefficient_is_the_certificates_on_the_heavier_robot(centre_plan):
    """The plan for 0.25 kg run on a robot carrying 0.5 kg: the certificate fits k from
    torques near the crossing; the robust certificate predicts it from A, Ȧ and s_j."""
    mechanism, box, report = centre_plan
    robust = robust_certificate(mechanism, report.result.trajectory, report.certificate, box)
    heavier = certify(mechanism.with_payload(Payload(0.5)), report.result.trajectory,
                      report.certificate.limits, report.certificate.settings)
    assert heavier.verdict.value == "not_passable"
    np.testing.assert_allclose(robust.crossings[0].worst_singular_coefficient,
                               heavier.crossings[0].singular_coefficient, rtol=1e-4)
    assert 0 < robust.margin < 0.1  # a minimum-time plan at its limits: little headroom


def test_robust_plan_reaches_its_margin_and_costs_time(centre_plan):
    mechanism, box, nominal = centre_plan
    built = load_config(ROBUST_CONFIG, SolveConfig).build()
    built.pop("workspace")
    options = {**built["ocp_options"], "nodes": 40,
               "robust": RobustCrossings(built["uncertainty"], margin=0.5)}
    report = solve(**{**built, "ocp_options": options})
    assert report.success, report.reason
    assert report.robustness.margin == pytest.approx(0.5, rel=2e-3)
    assert np.all(report.robustness.worst_peak_ratio <= 1.0 + 2e-3)
    assert report.summary["duration"] > 1.2 * nominal.summary["duration"]


def test_solve_cli_reports_the_robust_certificate(tmp_path, capsys):
    data = yaml.safe_load(ROBUST_CONFIG.read_text())  # N = 100: at N = 40 the worst case
    data.pop("workspace", None)                        # between nodes is 0.2 % over
    config = tmp_path / "robust.yaml"
    config.write_text(yaml.safe_dump(data))
    assert main(["solve", str(config), "--out", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    assert "over the box (payload.mass ±0.25 kg): margin" in printed and ": robust" in printed
    summary = json.loads((tmp_path / "out" / "result.json").read_text())
    assert summary["robustness"]["robust"] is True
    assert (tmp_path / "out" / "robustness.png").stat().st_size > 10_000
    assert summary["robustness"]["margin"] >= 1 - 1e-3


@pytest.mark.parametrize("change, message", [
    ({"uncertainty": {"parameters": [{"name": "m7", "select": "m7_*.mass", "relative": 0.03}]}},
     "uncertainty: parameter 'm7': 'm7_\\*.mass' selects none"),
    ({"mechanism": {"name": "five_bar", "payload": {"mass": 0.2}}},
     "uncertainty.payload: the mechanism already declares a payload"),
    ({"uncertainty": {"payload": {"mass": [0.5, 0.1]}}}, "mass: a range"),
    ({"uncertainty": None}, "ocp.robust: needs the box"),
])
def test_bad_uncertainty_gets_one_line(tmp_path, capsys, change, message):
    data = yaml.safe_load(ROBUST_CONFIG.read_text())
    for key, value in change.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    config = tmp_path / "bad.yaml"
    config.write_text(yaml.safe_dump(data))
    assert main(["solve", str(config), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and __import__("re").search(message, err), err
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def free_path_plans(tmp_path_factory):
    """The robust and the nominal free-path plans of the shipped Monte Carlo, solved as its
    base config says, with N = 40 and one initial path: a folder laid out like the repo's
    (``configs/`` beside ``results/``)."""
    root = tmp_path_factory.mktemp("robust_chain")
    (root / "configs").mkdir()
    for name in ("five_bar_robust_free_path", "five_bar_robust_free_path_nominal"):
        data = yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text())
        data["ocp"]["nodes"] = 40
        data["free_path"]["bows"] = [0.25]
        config = root / "configs" / f"{name}.yaml"
        config.write_text(yaml.safe_dump(data))
        assert main(["solve", str(config), "--out", str(root / "results" / name)]) == 0
    for name in ("five_bar_robust_monte_carlo", "study_five_bar_robust_monte_carlo"):
        (root / "configs" / f"{name}.yaml").write_text((ROOT / "configs" / f"{name}.yaml").read_text())
    return root


def test_the_robust_free_path_is_insensitive_and_survives_the_box(free_path_plans, capsys):
    robust = json.loads((free_path_plans / "results" / "five_bar_robust_free_path"
                         / "result.json").read_text())["robustness"]
    nominal = json.loads((free_path_plans / "results" / "five_bar_robust_free_path_nominal"
                          / "result.json").read_text())["robustness"]
    crossing, other = robust["crossings"][0], nominal["crossings"][0]
    # The payload's sensitivity vanishes where the optimiser crosses; the nominal's does not.
    assert abs(crossing["sensitivity"]["payload.mass"]) < 1e-9 * abs(other["sensitivity"]["payload.mass"])
    assert robust["margin"] > 1e6 and nominal["margin"] < 0.1
    # Both run on plants carrying the box's ends, feed-forward on the centre plus PD.
    for payload in (0.0, 0.5):
        data = yaml.safe_load((free_path_plans / "configs" / "five_bar_robust_monte_carlo.yaml").read_text())
        for run in data["runs"]:
            run["plant_payload"] = payload
        simulate = free_path_plans / "configs" / f"simulate_{payload}.yaml"
        simulate.write_text(yaml.safe_dump(data))
        out = free_path_plans / f"simulated_{payload}"
        assert main(["simulate", str(simulate), "--out", str(out)]) == 0
        runs = {r["name"]: r for r in json.loads((out / "result.json").read_text())["runs"]}
        assert runs["robust"]["success"], (payload, runs["robust"]["max_deviation"])
        assert runs["robust"]["max_deviation"] < runs["nominal"]["max_deviation"]


def test_the_monte_carlo_study_ships_the_plans(free_path_plans, capsys):
    """The shipped Monte Carlo with 4 seeded payloads: each case gets both result files."""
    study = free_path_plans / "configs" / "study_five_bar_robust_monte_carlo.yaml"
    data = yaml.safe_load(study.read_text())
    for axis in data["axes"]:
        axis["samples"]["count"] = 4
    study.write_text(yaml.safe_dump(data))
    out = free_path_plans / "study"
    assert main(["study", str(study), "--out", str(out), "--workers", "2"]) == 0
    summary = json.loads((out / "study.json").read_text())
    assert summary["statistics"]["robust_success"]["true_fraction"] == 1.0
    rows = (out / "study.csv").read_text().splitlines()
    assert len(rows) == 5


def test_a_plan_from_another_model_is_refused(free_path_plans, capsys):
    data = yaml.safe_load((free_path_plans / "configs" / "five_bar_robust_monte_carlo.yaml").read_text())
    data["mechanism"]["payload"] = {"mass": 0.3}  # not the plans' 0.25 kg
    config = free_path_plans / "configs" / "other_model.yaml"
    config.write_text(yaml.safe_dump(data))
    assert main(["simulate", str(config), "--out", str(free_path_plans / "refused")]) == 2
    assert "was planned for another model" in capsys.readouterr().err
    assert not (free_path_plans / "refused").exists()


def test_a_simulated_plant_carries_its_own_payload(free_path_plans):
    from optsing.config import SimulateConfig

    data = yaml.safe_load((free_path_plans / "configs" / "five_bar_robust_monte_carlo.yaml").read_text())
    data["runs"][1]["plant_payload"] = 0.0
    config = SimulateConfig.model_validate({**data, "base_dir": free_path_plans / "configs"})
    built = config.build()
    assert built["mechanism"].inertial_parameters["payload.mass"] == 0.25  # the model's
    heavy, empty = (run.plant for run in built["runs"])
    assert heavy.inertial_parameters["payload.mass"] == 0.5
    assert "payload.mass" not in empty.inertial_parameters


def test_a_config_mechanism_is_built_once_per_payload():
    from optsing.config import mechanism_cache
    from optsing.config.specs import MechanismSpec

    with mechanism_cache():
        built = [MechanismSpec(name="five_bar", payload=payload).build(ROOT)
                 for payload in ({"mass": 0.2}, {"mass": 0.4}, None, {"mass": 0.2})]
    assert [m.inertial_parameters.get("payload.mass") for m in built] == [0.2, 0.4, None, 0.2]
    assert built[0] is built[3]


@pytest.mark.parametrize("content, message", [
    ("{not json", "is not a readable result.json"),
    ('{"command": "solve", "config": []}', "is not a result.json of optsing"),
    ('{"command": "solve", "status": "infeasible"}', "holds no certified plan"),
])
def test_a_bad_result_file_gets_one_line(free_path_plans, capsys, content, message):
    (free_path_plans / "bad.json").write_text(content)
    data = yaml.safe_load((free_path_plans / "configs" / "five_bar_robust_monte_carlo.yaml").read_text())
    data["runs"][0]["plan"]["file"] = "../bad.json"
    config = free_path_plans / "configs" / "bad_result.yaml"
    config.write_text(yaml.safe_dump(data))
    assert main(["simulate", str(config), "--out", str(free_path_plans / "never")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "runs.0.plan.file" in err and message in err, err
    assert not (free_path_plans / "never").exists()


def test_a_box_beside_the_planners_model(centre_plan):
    """The planner assumes no payload; the robot carries 0 to 0.5 kg. The margin's closed
    form (two linear pieces of the worst residual in ρ) against a bisection on ρ whose worst
    case is evaluated at the scaled box's vertices, W_p at each one's θ."""
    built = load_config(ROBUST_CONFIG, SolveConfig).build()
    data = yaml.safe_load(ROBUST_CONFIG.read_text())
    data["uncertainty"]["payload"]["planned"] = 0.0
    data["ocp"].pop("robust")
    data["ocp"]["nodes"] = 40
    config = SolveConfig.model_validate({**data, "base_dir": ROOT / "configs"})
    built = config.build()
    mechanism, box = built["mechanism"], built["uncertainty"]
    assert mechanism.inertial_parameters["payload.mass"] == 0.0
    assert (box.parameters[0].low, box.parameters[0].high) == (0.0, 0.5)
    report = solve(**{**built, "workspace": None})
    robust = report.robustness
    c, cert = robust.crossings[0], report.certificate.crossings[0]
    assert c.vertex_residual == pytest.approx(c.worst_residual, rel=1e-10)
    traj = report.result.trajectory
    xd, xdd = traj(cert.t, 1), traj(cert.t, 2)
    qd = mechanism.joint_velocity(cert.x, xd, cert.q)
    qdd = mechanism.joint_acceleration(cert.x, xd, xdd, cert.q)

    def fits(rho):  # every vertex of rho·box within each drive's allowance
        W = [np.asarray(mechanism.functions.inertial_wrench(cert.x, xd, xdd, cert.q, qd, qdd, th)[0],
                        float).ravel() for th in box.theta(box.vertices(rho))]
        k = c.growth * max(abs(w @ cert.t_s) for w in W) / abs(
            np.linalg.svd(mechanism.A(cert.x, cert.q))[2][-1] @ cert.t_s)
        return bool(np.all(k <= c.allowance))

    lo, hi = 0.0, 10.0
    for _ in range(60):
        lo, hi = ((lo + hi) / 2, hi) if fits((lo + hi) / 2) else (lo, (lo + hi) / 2)
    assert c.margin == pytest.approx(lo, rel=1e-6)


def test_a_robust_plan_for_a_box_beside_its_model():
    data = yaml.safe_load(ROBUST_CONFIG.read_text())
    data["uncertainty"]["payload"]["planned"] = 0.0
    data["ocp"]["nodes"] = 40
    data["ocp"]["robust"] = {"margin": 0.5, "vertex_torques": True}
    built = SolveConfig.model_validate({**data, "base_dir": ROOT / "configs"}).build()
    report = solve(**{**built, "workspace": None})
    assert report.success, report.reason
    assert report.robustness.margin == pytest.approx(0.5, rel=2e-3)


def test_a_payload_varied_from_zero_keeps_only_its_mass(tmp_path, capsys):
    """A planner's payload of 0 kg keeps ``payload.mass`` in θ (and nothing else of it); a
    simulate config can then declare that model, and MuJoCo runs a plant whose payload is
    nothing."""
    robot = three_rrr().with_payload(Payload(0.0))
    assert [k for k in robot.inertial_parameters if k.startswith("payload")] == ["payload.mass"]
    with pytest.raises(InputError, match="which the planner's model has at 0"):
        UncertaintySet.of(robot, [{"name": "payload.mass", "relative": 0.1}])
    box = UncertaintySet.of(robot, [{"name": "payload.mass", "range": [0.0, 0.3]},
                                    {"name": "links", "select": "*.I", "half_width": 1e-4}])
    assert box.parameters[0].label() == "payload.mass [0, 0.3] kg"
    assert box.parameters[1].label() == "links ±0.0001 kg·m²"
    with pytest.raises(InputError, match="ends reversed"):
        UncertaintySet.of(robot, [{"name": "payload.mass", "range": [0.3, 0.0]}])


def test_analyze_reports_each_laws_worst_case(tmp_path, capsys):
    """The paper's laws on a robot carrying 0–0.5 kg at C (planned: 0.25 kg): the paper's
    method law, planned for that model, crosses with a margin; the quintic does not cross
    boundedly even on the model, so no fraction of the box is absorbed."""
    data = yaml.safe_load((ROOT / "configs" / "five_bar_paper.yaml").read_text())
    data["uncertainty"] = {"payload": {"mass": [0.0, 0.5]}}
    data["torque_limit"] = 0.5  # N·m: the margin is measured against it
    data.pop("workspace", None)
    config = tmp_path / "paper.yaml"
    config.write_text(yaml.safe_dump(data))
    assert main(["analyze", str(config), "--out", str(tmp_path / "out")]) == 0
    assert capsys.readouterr().out.count("over the box (payload.mass ±0.25 kg): margin") == 3
    entries = {e["name"]: e for e in json.loads((tmp_path / "out" / "summary.json").read_text())["trajectories"]}
    assert entries["paper_eq39"]["verdict"] == "not_passable"
    assert entries["paper_eq39"]["robustness"]["margin"] == 0.0
    method = entries["paper_method"]["robustness"]
    assert entries["paper_method"]["verdict"] == "passable" and 0 < method["margin"]
    assert method["crossings"][0]["sensitivity"]["payload.mass"] != 0
