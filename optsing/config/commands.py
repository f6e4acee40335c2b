"""The config of each command (``optsing inverse-dynamics``, ``analyze``, ``solve``,
``retime``, ``simulate``) and the keyword arguments of its API call, built from it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from ..api import PaperMethodRequest, PlanRequest, SimulationRun, solve, solve_free_path
from ..errors import ConfigError, InputError
from ..mechanism import Mechanism
from ..ocp import BoundaryState, ConditionForm, Objective, RobustCrossings
from ..simulate import ENGINES, Perturbation
from ..api.common import mechanism_record
from ..trajectory import (LinePath, PathTrajectory, PiecewisePolynomialLaw,
                          PiecewisePolynomialTrajectory)
from .load import load_config
from .specs import (BoundaryStateSpec, CertificationSpec, ControllerSpec, Integer, LawSpec,
                    LinePathSpec, MechanismSpec, Name, Number, ObjectiveSpec, PaperMethodLawSpec,
                    PiecewisePolynomialLawSpec, PolynomialLawSpec, PositiveFloat, QuinticLawSpec,
                    PayloadSpec, RefinementSpec, UncertaintySpec, WorkspaceMapSpec, _LimitFields,
                    _Spec, mechanism_cache, with_payload)

__all__ = [
    "SCHEMA_VERSION", "InverseDynamicsConfig", "AnalyzeConfig", "OcpSpec", "FreePathSpec",
    "SolveConfig", "RetimeSpec", "RetimeConfig", "SimulationRunSpec", "SimulateConfig",
    "COMMAND_CONFIGS",
]

#: The config schema version this optsing reads.
SCHEMA_VERSION = 1


class _MechanismPathConfig(_Spec):
    """A mechanism and a path on it (shared by every command's config)."""

    schema_version: Literal[1]
    mechanism: MechanismSpec
    path: LinePathSpec
    #: The folder of the config file, for relative paths (set by :func:`load_config`).
    base_dir: Path = Field(default=Path("."), exclude=True)
    #: The mapping as read from the file, recorded with the results.
    source: dict[str, Any] = Field(default_factory=dict, exclude=True)

    def _build_mechanism_path(self) -> tuple[Mechanism, LinePath]:
        mechanism = self.mechanism.build(self.base_dir)
        uncertainty = getattr(self, "uncertainty", None)
        if uncertainty is not None:  # the planner's model: the box centre, or `planned`
            mechanism = uncertainty.planner(mechanism, self.mechanism.payload is not None)
        path = self.path.build()
        if path.dof != mechanism.m:
            raise ConfigError(
                f"path.start: {path.dof} coordinates, but {mechanism.name!r} has {mechanism.m} "
                f"({', '.join(mechanism.platform_coordinates)})"
            )
        mechanism.joint_path(path(np.linspace(0.0, 1.0, 401)))  # reach and Type-1, up front
        return mechanism, path

    @staticmethod
    def _build_law(field: str, spec, mechanism: Mechanism, path: LinePath):
        try:
            return spec.build(mechanism, path)
        except ConfigError:
            raise
        except InputError as exc:
            raise ConfigError(f"{field} ({spec.name}): {exc}") from None


class _PathProblemConfig(_MechanismPathConfig):
    """A mechanism, a path, and time laws on it."""

    laws: list[LawSpec] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique_names(self) -> "_PathProblemConfig":
        names = [law.name for law in self.laws]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"law names must be unique, repeated: {duplicates}")
        return self

    def _build_problem(self) -> tuple[Mechanism, list[PathTrajectory], dict[str, dict]]:
        mechanism, path = self._build_mechanism_path()
        trajectories, annotations = [], {}
        for k, spec in enumerate(self.laws):
            law, notes = self._build_law(f"laws.{k}", spec, mechanism, path)
            trajectories.append(
                law if isinstance(law, PaperMethodRequest) else PathTrajectory(path, law, spec.name)
            )
            annotations[spec.name] = {"source": spec.source, **notes} if spec.source else notes
        return mechanism, trajectories, annotations


class InverseDynamicsConfig(_PathProblemConfig):
    """Config of ``optsing inverse-dynamics``: a mechanism, a path, time laws on it."""

    samples: Integer = Field(401, ge=2, le=1_000_000)

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.inverse_dynamics`."""
        mechanism, trajectories, _ = self._build_problem()
        return {
            "mechanism": mechanism,
            "trajectories": trajectories,
            "samples": self.samples,
            "config": self.source,
        }


class _Robustness(_Spec):
    """An optional box of model errors the results are checked against."""

    uncertainty: UncertaintySpec | None = None

    def _robustness(self, mechanism: Mechanism) -> dict[str, Any]:
        """The API's ``uncertainty`` and ``controller_period``, about the planner's
        ``mechanism`` (as :meth:`_build_mechanism_path` made it)."""
        if self.uncertainty is None:
            return {}
        return {"uncertainty": self.uncertainty.box(mechanism),
                "controller_period": self.uncertainty.controller_period}


class AnalyzeConfig(_PathProblemConfig, _LimitFields, _Robustness):
    """Config of ``optsing analyze``: certify time laws on a path; map the loci. The
    limits (top level) are what the verdicts are judged against; with ``uncertainty``,
    each law's worst case over a box of model errors."""

    certification: CertificationSpec = Field(default_factory=CertificationSpec)
    workspace: WorkspaceMapSpec | None = None

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.analyze`."""
        mechanism, trajectories, annotations = self._build_problem()
        return {
            "mechanism": mechanism,
            "trajectories": trajectories,
            "limits": self.limits(mechanism),
            "settings": self.certification.build(),
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "annotations": annotations,
            "config": self.source,
            **self._robustness(mechanism),
        }


class RobustSpec(_Spec):
    """A robust plan over the config's ``uncertainty`` box (see
    :class:`optsing.ocp.RobustCrossings`): the margin every crossing must keep (along a
    path) or sensitivities that vanish (``insensitive``, the free path), and whether the
    nodes' torques are bounded at the box's vertices too."""

    margin: PositiveFloat = 1.0
    vertex_torques: bool = True
    insensitive: bool = False

    def build(self, uncertainty, controller_period: float) -> RobustCrossings:
        return RobustCrossings(uncertainty, self.margin, controller_period, self.vertex_torques,
                               self.insensitive)


class OcpSpec(_LimitFields):
    """The optimal-control problem along the path (see :class:`optsing.ocp.PathOcp`), its
    limits (a torque limit is required), its refinement and, with ``robust``, a margin
    over the config's ``uncertainty``."""

    torque_limit: PositiveFloat | list[PositiveFloat]
    objective: ObjectiveSpec = Field(default_factory=lambda: ObjectiveSpec(time=1.0))
    final_time: PositiveFloat | None = None
    nodes: Integer = Field(100, ge=8, le=20000)
    condition_form: ConditionForm = ConditionForm.POINT
    start: BoundaryStateSpec = Field(default_factory=BoundaryStateSpec)
    end: BoundaryStateSpec = Field(default_factory=BoundaryStateSpec)
    type1_margin: Number = Field(0.0, ge=0.0)
    interior_points: Integer = Field(0, ge=0, le=8)
    jerk_regularization: Number = Field(1e-7, ge=0.0)
    #: Compile the node torque to C (cached on disk; the first compile takes a while).
    compile: bool = False
    refinement: RefinementSpec = Field(default_factory=RefinementSpec)
    ipopt: dict[str, Union[int, float, str]] = Field(default_factory=dict)
    robust: RobustSpec | None = None

    @model_validator(mode="after")
    def _time_weight_if_free(self) -> "OcpSpec":
        if self.final_time is None and self.objective.time == 0.0:
            raise ValueError("with no final_time, the objective needs a positive time weight")
        return self

    def options(self) -> dict[str, Any]:
        """The keyword arguments of :class:`~optsing.ocp.PathOcp` other than the limits."""
        return {
            "objective": Objective(self.objective.time, self.objective.effort, self.objective.jerk),
            "final_time": self.final_time,
            "nodes": self.nodes,
            "condition_form": self.condition_form,
            "start": BoundaryState(self.start.sd, self.start.sdd),
            "end": BoundaryState(self.end.sd, self.end.sdd),
            "type1_margin": self.type1_margin,
            "interior_points": self.interior_points,
            "jerk_regularization": self.jerk_regularization,
            "compile": self.compile,
            "ipopt_options": dict(self.ipopt),
        }


class FreePathSpec(_Spec):
    """Free-path mode: the path between the line's start and goal is the optimiser's."""

    crossings: Integer | None = Field(None, ge=0, le=4)
    bows: list[Number] = Field(default_factory=lambda: [0.0, 0.25, -0.25], min_length=1)


class SolveConfig(_MechanismPathConfig, _Robustness):
    """Config of ``optsing solve``: the optimal time law along a path (or, with
    ``free_path``, the optimal motion between its ends), certified; with
    ``uncertainty``, its worst case over a box of model errors."""

    initial_guess: LawSpec
    ocp: OcpSpec
    free_path: FreePathSpec | None = None
    certification: CertificationSpec = Field(default_factory=CertificationSpec)
    workspace: WorkspaceMapSpec | None = None

    @model_validator(mode="after")
    def _robust_needs_its_box(self) -> "SolveConfig":
        robust = self.ocp.robust
        if robust is None:
            return self
        if self.uncertainty is None:
            raise ValueError("ocp.robust: needs the box it is robust over (uncertainty)")
        if robust.insensitive and self.free_path is None:
            raise ValueError("ocp.robust.insensitive: only in free-path mode (along a path the "
                             "crossing rate is the one free number: ask a margin)")
        if not robust.insensitive and self.free_path is not None:
            raise ValueError("ocp.robust: in free-path mode the crossings' sensitivities vanish "
                             "(insensitive: true); a margin is the path mode's")
        return self

    def job(self):
        """The API call this config asks for: solve along the path, or the free path."""
        return solve if self.free_path is None else solve_free_path

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.solve` (or ``solve_free_path``)."""
        mechanism, path = self._build_mechanism_path()
        guess, _ = self._build_law("initial_guess", self.initial_guess, mechanism, path)
        common = {
            "mechanism": mechanism,
            "initial_guess": guess,
            "limits": self.ocp.limits(mechanism, "ocp."),
            "settings": self.certification.build(),
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "refinement": self.ocp.refinement.build(),
            "config": self.source,
            **self._robustness(mechanism),
        }
        robust = None if self.ocp.robust is None else self.ocp.robust.build(
            common["uncertainty"], self.uncertainty.controller_period)
        if self.free_path is None:
            options = self.ocp.options()
            if robust is not None:
                options["robust"] = robust
            return {**common, "path": path, "ocp_options": options}
        unsupported = [k for k in ("torque_rate_limit", "type1_margin", "interior_points",
                                   "condition_form") if getattr(self.ocp, k) != OcpSpec.model_fields[k].default]
        if unsupported:
            raise ConfigError(f"ocp.{unsupported[0]}: not available in free-path mode")
        if (self.ocp.start.sd, self.ocp.start.sdd, self.ocp.end.sd, self.ocp.end.sdd) != (0, 0, 0, 0):
            raise ConfigError("ocp.start: free-path mode is rest to rest")
        options = self.ocp.options()
        free = {k: options[k] for k in ("objective", "final_time", "nodes", "jerk_regularization",
                                        "ipopt_options", "compile")}
        free["crossings"] = self.free_path.crossings
        if robust is not None:
            free["robust"] = robust
        return {**common, "start": list(path.start), "goal": list(path.goal),
                "ocp_options": free, "bows": list(self.free_path.bows)}


class RetimeSpec(_LimitFields):
    """Drive limits, grid and refinement of the re-timing (see :func:`optsing.retime.retime`)."""

    grid: Integer = Field(400, ge=10, le=100_000)
    refinement: RefinementSpec = Field(default_factory=RefinementSpec)
    compile: bool = False  # the path's coefficients through compiled C (optsing.compiled)

    @model_validator(mode="after")
    def _some_limit(self) -> "RetimeSpec":
        if (self.torque_limit, self.joint_velocity_limit, self.joint_acceleration_limit) == (None,) * 3:
            raise ValueError("give at least one of torque_limit, joint_velocity_limit, "
                             "joint_acceleration_limit")
        return self


class RetimeConfig(_MechanismPathConfig):
    """Config of ``optsing retime``: toppra along the path, through the crossings, certified."""

    retime: RetimeSpec
    certification: CertificationSpec = Field(default_factory=CertificationSpec)
    workspace: WorkspaceMapSpec | None = None

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.retime`."""
        mechanism, path = self._build_mechanism_path()
        return {
            "mechanism": mechanism,
            "path": path,
            "limits": self.retime.limits(mechanism, "retime."),
            "grid": self.retime.grid,
            "settings": self.certification.build(),
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "refinement": self.retime.refinement.build(),
            "config": self.source,
            "compile": self.retime.compile,
        }


class PlannedLawSpec(_Spec):
    """The certified plan of a ``solve`` config (a file, relative to this config), made
    when the run starts: ``{kind: planned, name: min_time, config: five_bar_min_time.yaml}``.
    Its mechanism and path must be this config's."""

    kind: Literal["planned"]
    name: Name
    config: str
    source: str | None = None

    def request(self, field: str, base_dir: Path, mechanism: MechanismSpec, path: LinePathSpec,
                built: Mechanism) -> PlanRequest:
        try:
            solve_config = load_config(base_dir / self.config, SolveConfig)
        except ConfigError as exc:
            raise ConfigError(f"{field}.config: {exc}") from None
        def same(spec: MechanismSpec, folder: Path) -> tuple:  # a file by where it is
            source = spec.name if spec.file is None else str((folder / spec.file).resolve())
            return source, spec.factory, spec.options

        if (same(solve_config.mechanism, solve_config.base_dir) != same(mechanism, base_dir)
                or solve_config.path != path):
            raise ConfigError(f"{field}.config: {self.config} plans for another mechanism or "
                              "path than this config's")
        arguments = {**solve_config.build(), "workspace": None}
        if not same_model(model_record(arguments["mechanism"]), model_record(built)):
            raise ConfigError(f"{field}.config: {self.config} plans for another model (its "
                              "parameters or payload) than this config's mechanism")
        return PlanRequest(arguments, self.name, free_path=solve_config.free_path is not None)


def model_record(mechanism: Mechanism) -> dict:
    """A mechanism's model as ``result.json`` records it (name, parameters, payload)."""
    return json.loads(json.dumps(mechanism_record(mechanism), default=repr))


def same_model(one: Any, other: Any, rtol: float = 1e-9) -> bool:
    """Whether two model records agree: the same names, numbers equal to ``rtol``."""
    if isinstance(one, dict) and isinstance(other, dict):
        return one.keys() == other.keys() and all(same_model(one[k], other[k], rtol) for k in one)
    if isinstance(one, list) and isinstance(other, list):
        return len(one) == len(other) and all(same_model(a, b, rtol) for a, b in zip(one, other))
    numbers = (int, float)
    if isinstance(one, numbers) and isinstance(other, numbers) and not isinstance(one, bool) \
            and not isinstance(other, bool):
        return abs(one - other) <= rtol * max(abs(one), abs(other))
    return one == other


class ResultLawSpec(_Spec):
    """The certified plan that ``optsing solve`` wrote to a ``result.json`` (a file,
    relative to this config): ``{kind: result, name: robust, file: robust/result.json}``.
    Its mechanism (with its payload) and path must be this config's. Nothing is planned
    again: a study ships the file to its workers."""

    kind: Literal["result"]
    name: Name
    file: str
    source: str | None = None

    def trajectory(self, field: str, base_dir: Path, mechanism: Mechanism, path: LinePath):
        """The plan as a trajectory: a time law on ``path``, or a free path's motion."""
        where = f"{field}.file"
        try:
            result = json.loads((base_dir / self.file).read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"{where}: no such file {str(base_dir / self.file)!r} (write it "
                              "with optsing solve ... --out)") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{where}: {self.file} is not a readable result.json: "
                              f"{exc.__class__.__name__}") from None
        if not isinstance(result, dict) or not isinstance(result.get("config", {}), dict) \
                or not isinstance(result.get("config", {}).get("path", {}), dict):
            raise ConfigError(f"{where}: {self.file} is not a result.json of optsing")
        certificate = result.get("certificate")
        if result.get("command") != "solve" or not isinstance(certificate, dict):
            raise ConfigError(f"{where}: {self.file} holds no certified plan of optsing solve "
                              f"(status {result.get('status')!r})")
        recorded = result.get("mechanism")
        if not same_model(recorded, model_record(mechanism)):
            name = recorded.get("name") if isinstance(recorded, dict) else None
            raise ConfigError(f"{where}: {self.file} was planned for another model "
                              f"({name!r} with its parameters and payload) than this config's "
                              "mechanism")
        planned_path = result.get("config", {}).get("path", {})
        if [planned_path.get("start"), planned_path.get("goal")] != [list(path.start), list(path.goal)]:
            raise ConfigError(f"{where}: {self.file} joins other poses than this config's path")
        try:
            if result.get("mode") == "free_path":
                return PiecewisePolynomialTrajectory(certificate["breaks"],
                                                     np.asarray(certificate["coefficients"], float),
                                                     self.name)
            law = PiecewisePolynomialLaw(certificate["breaks"], certificate["coefficients"], self.name)
        except (InputError, KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"{where}: {self.file}: not a plan ({exc})") from None
        return PathTrajectory(path, law, self.name)


class SimulationRunSpec(_Spec):
    """One simulated scenario: a plan, a controller, perturbations."""

    name: Name
    plan: Annotated[Union[QuinticLawSpec, PolynomialLawSpec, PiecewisePolynomialLawSpec,
                          PaperMethodLawSpec, PlannedLawSpec, ResultLawSpec],
                    Field(discriminator="kind")]
    controller: ControllerSpec = Field(default_factory=ControllerSpec)
    #: Relative errors of the plant's parameters (e.g. ``{m2: 0.05}``: 5 % heavier).
    parameter_errors: dict[str, Number] = Field(default_factory=dict)
    #: The payload the plant really carries, kg (0: none), instead of the model's
    #: (``mechanism.payload``); its centre of mass and inertia are the model's.
    plant_payload: Number | None = Field(None, ge=0.0)
    torque_noise: Number = Field(0.0, ge=0.0)
    initial_pose_error: list[Number] | None = None
    seed: Integer = 0
    passive: bool = False
    start_time: Number = Field(0.0, ge=0.0)
    duration: PositiveFloat | None = None


class SimulateConfig(_MechanismPathConfig):
    """Config of ``optsing simulate``: runs of planned motions on the mechanism."""

    runs: list[SimulationRunSpec] = Field(min_length=1)
    tolerance: PositiveFloat = 1e-3
    animate: bool = True
    engine: str = "descriptor"  # a name in optsing.simulate.ENGINES

    @field_validator("engine")
    @classmethod
    def _known_engine(cls, name: str) -> str:
        if name not in ENGINES:
            raise ValueError(f"unknown engine {name!r}; known: {', '.join(sorted(ENGINES))}")
        return name
    workspace: WorkspaceMapSpec | None = None

    @model_validator(mode="after")
    def _unique_runs(self) -> "SimulateConfig":
        names = [run.name for run in self.runs]
        if len(set(names)) != len(names):
            raise ValueError(f"run names must be unique: {names}")
        return self

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.simulate` (a planned law's solve
        config names the same mechanism: it is derived once)."""
        with mechanism_cache():
            return self._build()

    def _build(self) -> dict[str, Any]:
        mechanism, path = self._build_mechanism_path()
        runs = []
        for k, spec in enumerate(self.runs):
            if isinstance(spec.plan, PlannedLawSpec):
                plan = spec.plan.request(f"runs.{k}.plan", self.base_dir, self.mechanism, self.path,
                                         mechanism)
            elif isinstance(spec.plan, ResultLawSpec):
                plan = spec.plan.trajectory(f"runs.{k}.plan", self.base_dir, mechanism, path)
            else:
                plan, _ = self._build_law(f"runs.{k}.plan", spec.plan, mechanism, path)
            if not isinstance(plan, (PaperMethodRequest, PlanRequest, PathTrajectory,
                                     PiecewisePolynomialTrajectory)):
                plan = PathTrajectory(path, plan, spec.plan.name)
            plant = None
            if spec.parameter_errors:
                values = {}
                for name, error in spec.parameter_errors.items():
                    value = mechanism.parameters.get(name)
                    if isinstance(value, bool) or not isinstance(value, (int, float)):
                        raise ConfigError(f"runs.{k}.parameter_errors.{name}: not a numeric "
                                          f"parameter of {mechanism.name!r}")
                    values[name] = value * (1.0 + error)
                plant = self.mechanism.build(self.base_dir, values)
            if spec.plant_payload is not None:
                # The model's payload, or a point load, with the plant's mass (0: none).
                declared = self.mechanism.payload or PayloadSpec(mass=spec.plant_payload)
                plant = with_payload(plant or mechanism,
                                     declared.build(spec.plant_payload, f"runs.{k}.plant_payload")
                                     if spec.plant_payload > 0
                                     else None, f"runs.{k}.plant_payload")
            if spec.initial_pose_error is not None and len(spec.initial_pose_error) != mechanism.m:
                raise ConfigError(f"runs.{k}.initial_pose_error: needs {mechanism.m} values")
            runs.append(SimulationRun(
                name=spec.name, plan=plan, plant=plant,
                controller=spec.controller.build(mechanism.n),
                perturbation=Perturbation(spec.torque_noise,
                                          None if spec.initial_pose_error is None
                                          else tuple(spec.initial_pose_error), spec.seed),
                passive=spec.passive, duration=spec.duration, start_time=spec.start_time,
            ))
        return {
            "mechanism": mechanism,
            "runs": runs,
            "tolerance": self.tolerance,
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "animate": self.animate,
            "config": self.source,
            "engine": self.engine,
        }


#: The config model of each command, by the command's name on the command line.
COMMAND_CONFIGS: dict[str, type[_MechanismPathConfig]] = {
    "inverse-dynamics": InverseDynamicsConfig,
    "analyze": AnalyzeConfig,
    "solve": SolveConfig,
    "retime": RetimeConfig,
    "simulate": SimulateConfig,
}
