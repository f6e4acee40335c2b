"""The parts of the configs that several commands share: numbers and names, the
mechanism, the path, the time laws, the limits, the certificate's tolerances, the
workspace map, the refinement, the objective and the controller."""

from __future__ import annotations

from typing import Annotated, Any, Literal, Mapping, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from ..api import PaperMethodRequest, RefinementPolicy, RefineMode, WorkspaceSpec
from ..errors import ConfigError, InputError
from ..limits import LIMIT_NAMES, DriveLimits
from ..mechanism import Mechanism
from ..mechanism.uncertainty import UncertaintySet
from ..simulate import Controller
from ..trajectory import (GeometricPath, LinePath, PiecewisePolynomialLaw, PolynomialLaw,
                          rest_to_rest_quintic)
from .fields import Integer, Name, Number, PositiveFloat, _Spec
from .mechanism_spec import (MECHANISM_ENTRY_POINT_GROUP, MechanismSpec, PayloadSpec,
                             mechanism_cache, registered_mechanisms, with_payload)

__all__ = [
    "MECHANISM_ENTRY_POINT_GROUP", "Number", "PositiveFloat", "Integer", "Name",
    "registered_mechanisms", "mechanism_cache", "MechanismSpec", "LinePathSpec", "QuinticLawSpec",
    "PolynomialLawSpec", "PiecewisePolynomialLawSpec", "PaperMethodLawSpec", "LawSpec",
    "CertificationSpec", "WorkspaceMapSpec", "RefinementSpec", "BoundaryStateSpec",
    "ObjectiveSpec", "ControllerSpec", "PayloadSpec", "UncertaintySpec", "with_payload",
]

class UncertainPayloadSpec(_Spec):
    """An unknown payload: its mass range, kg, the mass the planner's model carries
    (``planned``: the range's centre by default; it may be an end, 0 included), and the
    rest of it as in :class:`PayloadSpec`."""

    mass: tuple[Number, Number]
    planned: Number | None = None
    com: list[Number] = Field(default_factory=list)
    inertia: Number | list[list[Number]] = 0.0

    @model_validator(mode="after")
    def _range(self) -> "UncertainPayloadSpec":
        lo, hi = self.mass
        if not (0.0 <= lo < hi and np.isfinite(hi)):
            raise ValueError(f"mass: a range [low, high] with 0 <= low < high, got [{lo:g}, {hi:g}]")
        if self.planned is not None and not lo <= self.planned <= hi:
            raise ValueError(f"planned: the planner's payload {self.planned:g} kg lies outside "
                             f"the range [{lo:g}, {hi:g}]")
        return self

    @property
    def planned_mass(self) -> float:
        lo, hi = self.mass
        return 0.5 * (lo + hi) if self.planned is None else float(self.planned)


class UncertainParameterSpec(_Spec):
    """One uncertain inertial parameter (see :class:`optsing.UncertaintySet`): a name,
    which of the mechanism's inertial parameters it moves (``select``: patterns such as
    ``"m7_*.mass"``; the name by default), and one of ``relative`` (±fraction, or
    ``[low, high]``), ``half_width`` (±kg or kg·m²) and ``range`` (``[low, high]``, kg or
    kg·m²), about the planner's model (the declared values)."""

    name: str = Field(min_length=1)
    select: str | list[str] | None = None
    relative: PositiveFloat | tuple[Number, Number] | None = None
    half_width: PositiveFloat | None = None
    range: tuple[Number, Number] | None = None


class UncertaintySpec(_Spec):
    """Model errors the plan is checked against: an unknown payload and uncertain
    inertial parameters, and the controller period of the robustness margin, s."""

    payload: UncertainPayloadSpec | None = None
    parameters: list[UncertainParameterSpec] = Field(default_factory=list)
    controller_period: PositiveFloat = 1e-3

    @model_validator(mode="after")
    def _something(self) -> "UncertaintySpec":
        if self.payload is None and not self.parameters:
            raise ValueError("give a payload or at least one parameter")
        return self

    def planner(self, mechanism: Mechanism, declared_payload: bool) -> Mechanism:
        """The planner's mechanism: carrying the planned payload, if the box has one."""
        if self.payload is None:
            return mechanism
        if declared_payload:
            raise ConfigError("uncertainty.payload: the mechanism already declares a payload "
                              "(mechanism.payload); the planner's model carries the range's "
                              "centre or uncertainty.payload.planned: give one of them")
        payload = PayloadSpec(mass=self.payload.planned_mass, com=self.payload.com,
                              inertia=self.payload.inertia).build(field="uncertainty.payload")
        return with_payload(mechanism, payload, "uncertainty.payload")

    def box(self, mechanism: Mechanism) -> UncertaintySet:
        """The box about the planner's mechanism (:meth:`planner`'s)."""
        parameters = [p.model_dump(exclude_none=True) for p in self.parameters]
        if self.payload is not None:
            lo, hi = self.payload.mass
            planned = self.payload.planned_mass
            parameters.insert(0, {"name": "payload.mass", "half_width": 0.5 * (hi - lo)}
                              if self.payload.planned is None else
                              {"name": "payload.mass", "range": [lo - planned, hi - planned]})
        try:
            return UncertaintySet.of(mechanism, parameters)
        except InputError as exc:
            raise ConfigError(f"uncertainty: {exc}") from None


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


_Limit = Union[PositiveFloat, list[PositiveFloat], None]
#: ``[min, max]`` for every joint, or one per joint.
_Range = Union[tuple[Number, Number], list[tuple[Number, Number]], None]


class _LimitFields(_Spec):
    """The limits of :class:`optsing.limits.DriveLimits`, spelt as everywhere else."""

    torque_limit: _Limit = None
    torque_rate_limit: _Limit = None
    joint_velocity_limit: _Limit = None
    joint_acceleration_limit: _Limit = None
    joint_deceleration_limit: _Limit = None
    joint_range: _Range = None
    passive_joint_range: dict[str, tuple[Number, Number]] | None = None

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data):
        if isinstance(data, Mapping):
            for old in ("velocity_limit", "acceleration_limit", "deceleration_limit"):
                if old in data:
                    raise ValueError(f"'{old}' is now 'joint_{old}' (one spelling everywhere)")
            if "max_backoffs" in data:
                raise ValueError("'max_backoffs' is now 'refinement: {max_rounds: ...}'")
        return data

    def limits(self, mechanism: Mechanism, section: str = "") -> DriveLimits:
        """The limits, validated for the mechanism's drives (errors name the field)."""
        try:
            return DriveLimits.resolve(mechanism, **{k: getattr(self, k) for k in LIMIT_NAMES})
        except InputError as exc:
            raise ConfigError(f"{section}{exc}") from None


class RefinementSpec(_Spec):
    """The certify-and-refine loop (see :class:`optsing.api.RefinementPolicy`)."""

    mode: RefineMode = RefineMode.INTERIOR
    max_rounds: Integer = Field(4, ge=0, le=20)
    max_added_nodes: Integer | None = Field(None, ge=0, le=100_000)

    def build(self) -> RefinementPolicy:
        return RefinementPolicy(self.mode, self.max_rounds, self.max_added_nodes)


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
