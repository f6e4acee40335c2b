"""YAML problem configs: validated pydantic models that build API objects.

A config is a YAML mapping validated by a frozen pydantic model with unknown keys
forbidden, so that every mistake is reported with the path of the field
(``laws.1.duration: ...``). Mechanisms are named by the name they are registered
under in the entry-point group ``optsing.mechanisms`` (the ``optsing_problems``
package registers its own; a user's package can register more), or by a Python
file of the user's and the factory function in it.

Example (``configs/five_bar_inverse_dynamics.yaml``)::

    schema_version: 1
    mechanism: {name: five_bar, options: {model: rigid_bodies}}
    path: {kind: line, start: [0.1, 0.345], goal: [-0.1, 0.145]}
    laws:
      - {name: quintic, kind: quintic, duration: 2.0}
    samples: 401
"""

from __future__ import annotations

import importlib.util
import inspect
from importlib.metadata import entry_points
from pathlib import Path
from typing import Annotated, Any, Literal, Mapping, TypeVar, Union

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from .api import PaperMethodRequest, SimulationRun, WorkspaceSpec, solve, solve_free_path
from .errors import ConfigError, InputError
from .mechanism import Mechanism
from .ocp import BoundaryState, ConditionForm, Objective
from .simulate import Controller, Perturbation
from .trajectory import (GeometricPath, LinePath, PathTrajectory, PiecewisePolynomialLaw,
                         PolynomialLaw, rest_to_rest_quintic)

__all__ = [
    "MECHANISM_ENTRY_POINT_GROUP",
    "SCHEMA_VERSION",
    "MechanismSpec",
    "LinePathSpec",
    "QuinticLawSpec",
    "PolynomialLawSpec",
    "PiecewisePolynomialLawSpec",
    "PaperMethodLawSpec",
    "CertificationSpec",
    "WorkspaceMapSpec",
    "InverseDynamicsConfig",
    "AnalyzeConfig",
    "OcpSpec",
    "SolveConfig",
    "RetimeSpec",
    "RetimeConfig",
    "SimulationRunSpec",
    "SimulateConfig",
    "registered_mechanisms",
    "load_config",
]

#: Entry-point group under which packages register mechanism factories.
MECHANISM_ENTRY_POINT_GROUP = "optsing.mechanisms"
#: The config schema version this optsing reads.
SCHEMA_VERSION = 1


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _not_a_bool(value):
    if isinstance(value, bool):
        raise ValueError("expected a number, got a boolean")
    return value


#: A number (YAML's true/false are not numbers here).
Number = Annotated[float, BeforeValidator(_not_a_bool)]
PositiveFloat = Annotated[Number, Field(gt=0)]
Integer = Annotated[int, BeforeValidator(_not_a_bool)]
#: A law's name, which names its CSV file.
Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")]


def registered_mechanisms() -> dict[str, object]:
    """The registered mechanism factories, by name (entry points, not yet loaded)."""
    return {ep.name: ep for ep in entry_points(group=MECHANISM_ENTRY_POINT_GROUP)}


class MechanismSpec(_Spec):
    """Which mechanism, and the keyword arguments of its factory.

    Give ``name`` (a registered mechanism) or ``file`` and ``factory`` (a function in
    a Python file of yours, resolved relative to the config file).
    """

    name: str | None = None
    file: str | None = None
    factory: str | None = None
    options: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _one_source(self) -> "MechanismSpec":
        if (self.name is None) == (self.file is None):
            raise ValueError("give either 'name' (a registered mechanism) or 'file'")
        if self.file is not None and self.factory is None:
            raise ValueError("'file' needs 'factory', the function that returns the mechanism")
        if self.name is not None and self.factory is not None:
            raise ValueError("'factory' goes with 'file', not with 'name'")
        return self

    def build(self, base_dir: Path, overrides: Mapping[str, Any] | None = None) -> Mechanism:
        """Call the factory with the options (and ``overrides``); errors name the field."""
        if self.name is not None:
            factories = registered_mechanisms()
            if self.name not in factories:
                known = ", ".join(sorted(factories)) or "none"
                raise ConfigError(
                    f"mechanism.name: unknown mechanism {self.name!r} (registered: {known})"
                )
            factory = factories[self.name].load()
        else:
            factory = _load_factory(base_dir / self.file, self.factory)
        options = {**self.options, **(overrides or {})}
        try:
            inspect.signature(factory).bind(**options)
        except TypeError as exc:
            raise ConfigError(f"mechanism.options: {exc}") from None
        try:
            mechanism = factory(**options)
        except InputError as exc:
            raise ConfigError(f"mechanism.options: {exc}") from None
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"mechanism.options: {exc}") from None
        if not isinstance(mechanism, Mechanism):
            raise ConfigError(f"mechanism: the factory returned {type(mechanism).__name__}, not a Mechanism")
        return mechanism


def _load_factory(path: Path, name: str):
    if not path.is_file():
        raise ConfigError(f"mechanism.file: no such file {str(path)!r}")
    spec = importlib.util.spec_from_file_location(f"optsing_user_mechanism_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # a user's file: report what broke, in one line
        raise ConfigError(f"mechanism.file: {path} failed to import: {exc!r}") from None
    factory = getattr(module, name, None)
    if not callable(factory):
        raise ConfigError(f"mechanism.factory: {path} has no function {name!r}")
    return factory


class LinePathSpec(_Spec):
    """A straight line from ``start`` to ``goal`` (platform coordinates)."""

    kind: Literal["line"] = "line"
    start: list[Number] = Field(min_length=1)
    goal: list[Number] = Field(min_length=1)

    @model_validator(mode="after")
    def _same_length(self) -> "LinePathSpec":
        if len(self.start) != len(self.goal):
            raise ValueError(
                f"start has {len(self.start)} coordinates but goal has {len(self.goal)}"
            )
        return self

    def build(self) -> LinePath:
        return LinePath(tuple(self.start), tuple(self.goal))


class QuinticLawSpec(_Spec):
    """The rest-to-rest quintic ``s = 10τ³ − 15τ⁴ + 6τ⁵`` over ``duration`` s."""

    kind: Literal["quintic"]
    name: Name
    duration: PositiveFloat
    source: str | None = None

    def build(self, mechanism: Mechanism, path: GeometricPath) -> tuple[PolynomialLaw, dict]:
        return rest_to_rest_quintic(self.duration, self.name), {}


def _coordinate_to_path(mechanism: Mechanism, path: GeometricPath, variable: str | None
                        ) -> tuple[float, float]:
    """``(offset, span)`` with ``s = (x_j − offset) / span`` for the platform coordinate
    named ``variable`` on a line path (``(0, 1)`` for ``s`` itself)."""
    if variable is None:
        return 0.0, 1.0
    names = list(mechanism.platform_coordinates)
    if variable not in names:
        raise InputError(f"variable: {variable!r} is not a platform coordinate of "
                         f"{mechanism.name!r} ({', '.join(names)})")
    if not isinstance(path, LinePath):
        raise InputError("variable: a law in a platform coordinate needs a line path")
    j = names.index(variable)
    start, goal = float(path(0.0)[j]), float(path(1.0)[j])
    if start == goal:
        raise InputError(f"variable: {variable!r} does not change along the path, so a law "
                         "in it does not give s")
    return start, goal - start


def _as_path_law(coefficients, offset: float, span: float) -> list[float]:
    """Coefficients of ``x_j(t)`` (ascending powers) as coefficients of ``s(t)``."""
    return [(c - (offset if k == 0 else 0.0)) / span for k, c in enumerate(coefficients)]


def _variable_note(variable: str | None, offset: float, span: float) -> dict:
    """What the reported coefficients (in ``s``) mean in the config's coordinate."""
    if variable is None:
        return {}
    return {"variable": {"name": variable, "offset": offset, "span": span,
                         "meaning": f"{variable} = offset + span * s"}}


class PolynomialLawSpec(_Spec):
    """A polynomial ``s(t)``, coefficients in ascending powers of ``t`` (s); or, with
    ``variable``, a polynomial in that platform coordinate (e.g. the paper's ``x(t)`` in m
    along a line)."""

    kind: Literal["polynomial"]
    name: Name
    duration: PositiveFloat
    coefficients: list[Number] = Field(min_length=1)
    variable: str | None = None
    source: str | None = None

    def build(self, mechanism: Mechanism, path: GeometricPath) -> tuple[PolynomialLaw, dict]:
        offset, span = _coordinate_to_path(mechanism, path, self.variable)
        return PolynomialLaw(tuple(_as_path_law(self.coefficients, offset, span)),
                             self.duration, self.name), _variable_note(self.variable, offset, span)


class PiecewisePolynomialLawSpec(_Spec):
    """Polynomial pieces between ``breaks`` (``0 = t_0 < ... < t_J``, the last is the
    duration), each in ascending powers of its local time ``t − t_j``; in ``s`` or, with
    ``variable``, in that platform coordinate."""

    kind: Literal["piecewise_polynomial"]
    name: Name
    breaks: list[Number] = Field(min_length=2)
    pieces: list[list[Number]] = Field(min_length=1)
    variable: str | None = None
    source: str | None = None

    @model_validator(mode="after")
    def _one_piece_per_interval(self) -> "PiecewisePolynomialLawSpec":
        if len(self.pieces) != len(self.breaks) - 1:
            raise ValueError(f"{len(self.breaks)} breaks need {len(self.breaks) - 1} pieces, "
                             f"got {len(self.pieces)}")
        if self.breaks[0] != 0 or any(b <= a for a, b in zip(self.breaks, self.breaks[1:])):
            raise ValueError("breaks must increase strictly from 0")
        if any(not piece for piece in self.pieces):
            raise ValueError("every piece needs at least one coefficient")
        return self

    def build(self, mechanism: Mechanism, path: GeometricPath
              ) -> tuple[PiecewisePolynomialLaw, dict]:
        offset, span = _coordinate_to_path(mechanism, path, self.variable)
        width = max(len(piece) for piece in self.pieces)
        rows = [_as_path_law(piece + [0.0] * (width - len(piece)), offset, span)
                for piece in self.pieces]
        law = PiecewisePolynomialLaw(tuple(self.breaks), rows, self.name)
        # Printed pieces need not join: report the jumps of value, rate and acceleration
        # at each inner break, in the config's units.
        P = np.polynomial.polynomial
        jumps = []
        for j, t in enumerate(self.breaks[1:-1]):
            left = [P.polyval(t - self.breaks[j], P.polyder(rows[j], k)) for k in range(3)]
            jumps.append({"t": t, "jump": [float(span * (law(t, k)[0] - left[k]))
                                           for k in range(3)]})
        return law, {**_variable_note(self.variable, offset, span), "breaks_jumps": jumps}


class PaperMethodLawSpec(_Spec):
    """The paper's method (eqs. 29–37; 52–63) with the condition optsing derives on the
    path: one degree-8 polynomial, or (``pieces: 2``) two degree-6 pieces joined at the
    crossing. With ``variable``, ``crossing_rate`` and ``crossing_jerk`` are in that
    platform coordinate's units per s (per s³), else in ``s``."""

    kind: Literal["paper_method"]
    name: Name
    duration: PositiveFloat
    crossing_time: PositiveFloat
    crossing_rate: Number
    pieces: Literal[1, 2] = 1
    crossing_jerk: Number = 0.0
    variable: str | None = None
    source: str | None = None

    @model_validator(mode="after")
    def _jerk_with_two_pieces(self) -> "PaperMethodLawSpec":
        if self.pieces == 1 and self.crossing_jerk != 0.0:
            raise ValueError("crossing_jerk goes with pieces: 2 (one polynomial has no free jerk)")
        return self

    def build(self, mechanism: Mechanism, path: GeometricPath) -> tuple[PaperMethodRequest, dict]:
        # Built by the API when used: the config only describes it.
        offset, span = _coordinate_to_path(mechanism, path, self.variable)
        return PaperMethodRequest(
            path, self.duration, self.crossing_time, self.crossing_rate / span, self.name,
            self.pieces, self.crossing_jerk / span,
        ), _variable_note(self.variable, offset, span)


LawSpec = Annotated[
    Union[QuinticLawSpec, PolynomialLawSpec, PiecewisePolynomialLawSpec, PaperMethodLawSpec],
    Field(discriminator="kind"),
]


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


class CertificationSpec(_Spec):
    """Tolerances of the certificate (defaults: DESIGN.md §4)."""

    samples: Integer = Field(4001, ge=101, le=1_000_000)
    bounded_tolerance: PositiveFloat = 1e-6
    limit_tolerance: Number = Field(1e-3, ge=0.0)
    window: Number = Field(0.01, gt=0.0, lt=0.5)
    fit_range: tuple[PositiveFloat, PositiveFloat] = (1e-6, 1e-3)
    fit_points: Integer = Field(16, ge=8, le=200)

    @model_validator(mode="after")
    def _fit_inside_window(self) -> "CertificationSpec":
        lo, hi = self.fit_range
        if not lo < hi < self.window:
            raise ValueError(
                f"fit_range [{lo:g}, {hi:g}] must be increasing and below window {self.window:g}"
            )
        return self

    def build(self) -> dict[str, Any]:
        """The keyword arguments of the certificate's settings."""
        return self.model_dump()


class WorkspaceMapSpec(_Spec):
    """Where to map the Type-1 and Type-2 loci: two platform coordinates' ranges."""

    bounds: tuple[tuple[Number, Number], tuple[Number, Number]]
    resolution: Integer = Field(250, ge=10, le=2000)
    axes: tuple[Integer, Integer] = (0, 1)
    fixed: list[Number] | None = None

    @field_validator("bounds")
    @classmethod
    def _increasing(cls, bounds):
        for lo, hi in bounds:
            if not lo < hi:
                raise ValueError(f"bounds must be increasing ranges, got [{lo}, {hi}]")
        return bounds

    @field_validator("axes")
    @classmethod
    def _distinct(cls, axes):
        if axes[0] == axes[1]:
            raise ValueError("axes must be two different platform coordinates")
        return axes

    def build(self, mechanism: Mechanism) -> WorkspaceSpec:
        if max(self.axes) >= mechanism.m or min(self.axes) < 0:
            raise ConfigError(f"workspace.axes: {mechanism.name!r} has {mechanism.m} coordinates")
        if self.fixed is not None and len(self.fixed) != mechanism.m:
            raise ConfigError(f"workspace.fixed: needs {mechanism.m} coordinates")
        fixed = None if self.fixed is None else tuple(self.fixed)
        return WorkspaceSpec(self.bounds, self.resolution, self.axes, fixed)


class AnalyzeConfig(_PathProblemConfig):
    """Config of ``optsing analyze``: certify time laws on a path; map the loci."""

    torque_limit: PositiveFloat | list[PositiveFloat] | None = None
    certification: CertificationSpec = Field(default_factory=CertificationSpec)
    workspace: WorkspaceMapSpec | None = None

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.analyze`."""
        mechanism, trajectories, annotations = self._build_problem()
        if isinstance(self.torque_limit, list) and len(self.torque_limit) != mechanism.n:
            raise ConfigError(
                f"torque_limit: {len(self.torque_limit)} values for {mechanism.n} drives"
            )
        return {
            "mechanism": mechanism,
            "trajectories": trajectories,
            "torque_limit": self.torque_limit,
            "settings": self.certification.build(),
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "annotations": annotations,
            "config": self.source,
        }


class BoundaryStateSpec(_Spec):
    """``ṡ`` and ``s̈`` at an end of the motion; ``null`` leaves one free."""

    sd: Number | None = 0.0
    sdd: Number | None = 0.0


class ObjectiveSpec(_Spec):
    """Weights of the objectives (minimum time, effort ∫τᵀτ dt, jerk ∫s⃛² dt)."""

    time: Number = Field(0.0, ge=0.0)
    effort: Number = Field(0.0, ge=0.0)
    jerk: Number = Field(0.0, ge=0.0)

    @model_validator(mode="after")
    def _some_weight(self) -> "ObjectiveSpec":
        if not (self.time or self.effort or self.jerk):
            raise ValueError("give at least one positive weight (time, effort, jerk)")
        return self


_Limit = Union[PositiveFloat, list[PositiveFloat], None]


class OcpSpec(_Spec):
    """The optimal-control problem along the path (see :class:`optsing.ocp.PathOcp`)."""

    torque_limit: PositiveFloat | list[PositiveFloat]
    objective: ObjectiveSpec = Field(default_factory=lambda: ObjectiveSpec(time=1.0))
    final_time: PositiveFloat | None = None
    nodes: Integer = Field(100, ge=8, le=20000)
    condition_form: ConditionForm = ConditionForm.POINT
    torque_rate_limit: _Limit = None
    joint_velocity_limit: _Limit = None
    joint_acceleration_limit: _Limit = None
    start: BoundaryStateSpec = Field(default_factory=BoundaryStateSpec)
    end: BoundaryStateSpec = Field(default_factory=BoundaryStateSpec)
    type1_margin: Number = Field(0.0, ge=0.0)
    interior_points: Integer = Field(0, ge=0, le=8)
    jerk_regularization: Number = Field(1e-7, ge=0.0)
    max_backoffs: Integer = Field(4, ge=0, le=20)
    ipopt: dict[str, Union[int, float, str]] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _time_weight_if_free(self) -> "OcpSpec":
        if self.final_time is None and self.objective.time == 0.0:
            raise ValueError("with no final_time, the objective needs a positive time weight")
        return self

    def options(self, mechanism: Mechanism) -> dict[str, Any]:
        for name in ("torque_limit", "torque_rate_limit", "joint_velocity_limit",
                     "joint_acceleration_limit"):
            value = getattr(self, name)
            if isinstance(value, list) and len(value) != mechanism.n:
                raise ConfigError(f"ocp.{name}: {len(value)} values for {mechanism.n} drives")
        return {
            "objective": Objective(self.objective.time, self.objective.effort, self.objective.jerk),
            "final_time": self.final_time,
            "nodes": self.nodes,
            "condition_form": self.condition_form,
            "torque_rate_limit": self.torque_rate_limit,
            "joint_velocity_limit": self.joint_velocity_limit,
            "joint_acceleration_limit": self.joint_acceleration_limit,
            "start": BoundaryState(self.start.sd, self.start.sdd),
            "end": BoundaryState(self.end.sd, self.end.sdd),
            "type1_margin": self.type1_margin,
            "interior_points": self.interior_points,
            "jerk_regularization": self.jerk_regularization,
            "ipopt_options": dict(self.ipopt),
        }


class FreePathSpec(_Spec):
    """Free-path mode: the path between the line's start and goal is the optimiser's."""

    crossings: Integer | None = Field(None, ge=0, le=4)
    bows: list[Number] = Field(default_factory=lambda: [0.0, 0.25, -0.25], min_length=1)


class SolveConfig(_MechanismPathConfig):
    """Config of ``optsing solve``: the optimal time law along a path (or, with
    ``free_path``, the optimal motion between its ends), certified."""

    initial_guess: LawSpec
    ocp: OcpSpec
    free_path: FreePathSpec | None = None
    certification: CertificationSpec = Field(default_factory=CertificationSpec)
    workspace: WorkspaceMapSpec | None = None

    def job(self):
        """The API call this config asks for: solve along the path, or the free path."""
        return solve if self.free_path is None else solve_free_path

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.solve` (or ``solve_free_path``)."""
        mechanism, path = self._build_mechanism_path()
        guess, _ = self._build_law("initial_guess", self.initial_guess, mechanism, path)
        if self.free_path is not None:
            options = self.ocp.options(mechanism)
            unsupported = [k for k in ("torque_rate_limit", "type1_margin", "interior_points",
                                       "condition_form")
                           if getattr(self.ocp, k) != OcpSpec.model_fields[k].default]
            if unsupported:
                raise ConfigError(f"ocp.{unsupported[0]}: not available in free-path mode")
            if (self.ocp.start.sd, self.ocp.start.sdd, self.ocp.end.sd, self.ocp.end.sdd) != (0, 0, 0, 0):
                raise ConfigError("ocp.start: free-path mode is rest to rest")
            keep = ("objective", "final_time", "nodes", "joint_velocity_limit",
                    "joint_acceleration_limit", "jerk_regularization")
            free = {k: options[k] for k in keep}
            free["ipopt_options"] = options["ipopt_options"]
            free["crossings"] = self.free_path.crossings
            return {
                "mechanism": mechanism,
                "start": list(path.start),
                "goal": list(path.goal),
                "torque_limit": self.ocp.torque_limit,
                "initial_guess": guess,
                "ocp_options": free,
                "bows": list(self.free_path.bows),
                "settings": self.certification.build(),
                "workspace": None if self.workspace is None else self.workspace.build(mechanism),
                "max_backoffs": self.ocp.max_backoffs,
                "config": self.source,
            }
        return {
            "mechanism": mechanism,
            "path": path,
            "torque_limit": self.ocp.torque_limit,
            "initial_guess": guess,
            "ocp_options": self.ocp.options(mechanism),
            "settings": self.certification.build(),
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "max_backoffs": self.ocp.max_backoffs,
            "config": self.source,
        }


class RetimeSpec(_Spec):
    """Drive limits and grid of the re-timing (see :func:`optsing.retime.retime`)."""

    torque_limit: _Limit = None
    velocity_limit: _Limit = None
    acceleration_limit: _Limit = None
    deceleration_limit: _Limit = None
    grid: Integer = Field(400, ge=10, le=100_000)
    max_backoffs: Integer = Field(4, ge=0, le=20)

    @model_validator(mode="after")
    def _some_limit(self) -> "RetimeSpec":
        if self.torque_limit is None and self.velocity_limit is None and self.acceleration_limit is None:
            raise ValueError("give at least one of torque_limit, velocity_limit, acceleration_limit")
        if self.deceleration_limit is not None and self.acceleration_limit is None:
            raise ValueError("deceleration_limit needs acceleration_limit")
        return self


class RetimeConfig(_MechanismPathConfig):
    """Config of ``optsing retime``: toppra along the path, through the crossings, certified."""

    retime: RetimeSpec
    certification: CertificationSpec = Field(default_factory=CertificationSpec)
    workspace: WorkspaceMapSpec | None = None

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.retime`."""
        mechanism, path = self._build_mechanism_path()
        for name in ("torque_limit", "velocity_limit", "acceleration_limit", "deceleration_limit"):
            value = getattr(self.retime, name)
            if isinstance(value, list) and len(value) != mechanism.n:
                raise ConfigError(f"retime.{name}: {len(value)} values for {mechanism.n} drives")
        return {
            "mechanism": mechanism,
            "path": path,
            "torque_limit": self.retime.torque_limit,
            "velocity_limit": self.retime.velocity_limit,
            "acceleration_limit": self.retime.acceleration_limit,
            "deceleration_limit": self.retime.deceleration_limit,
            "grid": self.retime.grid,
            "settings": self.certification.build(),
            "workspace": None if self.workspace is None else self.workspace.build(mechanism),
            "max_backoffs": self.retime.max_backoffs,
            "config": self.source,
        }


class ControllerSpec(_Spec):
    """Feed-forward (``kind: feedforward``) or feed-forward plus joint PD (``kind: pd``)."""

    kind: Literal["feedforward", "pd"] = "feedforward"
    kp: PositiveFloat | list[PositiveFloat] | None = None
    kd: PositiveFloat | list[PositiveFloat] | None = None
    torque_limit: _Limit = None
    dt: PositiveFloat = 1e-3

    @model_validator(mode="after")
    def _gains(self) -> "ControllerSpec":
        if self.kind == "pd" and (self.kp is None or self.kd is None):
            raise ValueError("a pd controller needs kp and kd")
        if self.kind == "feedforward" and (self.kp is not None or self.kd is not None):
            raise ValueError("gains kp, kd go with kind: pd")
        return self

    def build(self, n: int) -> Controller:
        def per_drive(value):
            return None if value is None else tuple(np.broadcast_to(np.asarray(value, float), (n,)))

        return Controller(per_drive(self.kp), per_drive(self.kd), per_drive(self.torque_limit),
                          self.dt)


class SimulationRunSpec(_Spec):
    """One simulated scenario: a plan, a controller, perturbations."""

    name: Name
    plan: LawSpec
    controller: ControllerSpec = Field(default_factory=ControllerSpec)
    #: Relative errors of the plant's parameters (e.g. ``{m2: 0.05}``: 5 % heavier).
    parameter_errors: dict[str, Number] = Field(default_factory=dict)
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
    workspace: WorkspaceMapSpec | None = None

    @model_validator(mode="after")
    def _unique_runs(self) -> "SimulateConfig":
        names = [run.name for run in self.runs]
        if len(set(names)) != len(names):
            raise ValueError(f"run names must be unique: {names}")
        return self

    def build(self) -> dict[str, Any]:
        """The keyword arguments of :func:`optsing.api.simulate`."""
        mechanism, path = self._build_mechanism_path()
        runs = []
        for k, spec in enumerate(self.runs):
            plan, _ = self._build_law(f"runs.{k}.plan", spec.plan, mechanism, path)
            if not isinstance(plan, PaperMethodRequest):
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
        }


ConfigModel = TypeVar("ConfigModel", bound=BaseModel)


def load_config(path: str | Path, model: type[ConfigModel]) -> ConfigModel:
    """Read a YAML config file and validate it against ``model``.

    Raises
    ------
    ConfigError
        One line naming the cause: a missing file, invalid YAML, not a mapping, or
        the first invalid field (with its dotted path).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read the config: {exc.__class__.__name__}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "parse error"
        raise ConfigError(f"{path}: not valid YAML{where}: {problem}") from None
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: a config must be a YAML mapping, got {type(data).__name__}")
    for internal in ("base_dir", "source"):
        if internal in data:
            raise ConfigError(f"{path}: {internal}: extra inputs are not permitted")
    try:
        return model.model_validate({**data, "base_dir": path.parent, "source": dict(data)})
    except ValidationError as exc:
        raise ConfigError(f"{path}: {_first_error(exc)}") from None


def _first_error(exc: ValidationError) -> str:
    errors = exc.errors(include_url=False)
    first = errors[0]
    location = ".".join(str(part) for part in first["loc"]) or "(top level)"
    message = first["msg"]
    if first["type"] == "missing":
        message = "missing field"
    elif first["type"] == "extra_forbidden":
        message = "unknown key"
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{location}: {message}{more}"
