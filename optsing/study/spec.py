"""A study's YAML: the base config, the command, the axes, what to collect — and the
cases it expands to, each one ordinary config, validated before anything runs.

A field is named by its dotted path in the base config: ``ocp.torque_limit``,
``laws.2.crossing_rate`` (a list item by index) or ``laws.paper_method.crossing_rate``
(a list item by its ``name``), ``mechanism.options.m2``.

Examples
--------
>>> spec = StudySpec.model_validate({
...     "schema_version": 1, "command": "solve", "base": "five_bar_min_time.yaml",
...     "axes": [{"field": "ocp.torque_limit", "range": {"start": 0.2, "stop": 0.4, "num": 3}}],
...     "collect": {"duration": "duration"}})
>>> [case for case in axis_points(spec)]
[{'ocp.torque_limit': 0.2}, {'ocp.torque_limit': 0.30000000000000004}, {'ocp.torque_limit': 0.4}]
>>> config = {"laws": [{"name": "a", "duration": 1.0}, {"name": "b", "duration": 2.0}]}
>>> set_field(config, "laws.b.duration", 3.0)["laws"][1]
{'name': 'b', 'duration': 3.0}
"""

from __future__ import annotations

import copy
import hashlib
import json
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..config import COMMAND_CONFIGS, mechanism_cache, read_mapping, validate_config
from ..config.load import _first_error
from ..errors import ConfigError, InputError

__all__ = ["MAX_CASES", "RESERVED_COLUMNS", "RangeSpec", "SamplesSpec", "AxisSpec", "StudySpec", "Case", "load_study",
           "axis_points", "set_field", "get_field", "prepare_cases", "validate_cases"]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


#: The most cases a study may have (a grid's product of axis lengths).
MAX_CASES = 100_000
#: The table's own columns, beside the axes and the collected outputs (no output takes them).
RESERVED_COLUMNS = ("case", "id", "status", "reason", "wall_time")


class RangeSpec(_Spec):
    """``num`` evenly spaced values from ``start`` to ``stop`` inclusive (geometric if ``log``)."""

    start: float
    stop: float
    num: int = Field(ge=1, le=MAX_CASES)
    log: bool = False

    @model_validator(mode="after")
    def _positive_if_log(self) -> "RangeSpec":
        if self.log and (self.start <= 0 or self.stop <= 0):
            raise ValueError("a log range needs start > 0 and stop > 0")
        return self

    def values(self) -> list[float]:
        space = np.geomspace if self.log else np.linspace
        return space(self.start, self.stop, self.num).tolist()


class SamplesSpec(_Spec):
    """``count`` seeded random values: uniform on [low, high], or normal (mean, std)."""

    distribution: Literal["uniform", "normal"]
    count: int = Field(ge=1, le=MAX_CASES)
    seed: int = Field(ge=0)
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = Field(None, ge=0.0)

    @model_validator(mode="after")
    def _parameters(self) -> "SamplesSpec":
        given = {k for k in ("low", "high", "mean", "std") if getattr(self, k) is not None}
        needed = {"uniform": {"low", "high"}, "normal": {"mean", "std"}}[self.distribution]
        if given != needed:
            raise ValueError(f"a {self.distribution} distribution takes exactly "
                             f"{' and '.join(sorted(needed))}")
        if self.distribution == "uniform" and not self.low <= self.high:
            raise ValueError("low must not exceed high")
        return self

    def values(self) -> list[float]:
        rng = np.random.default_rng(self.seed)
        if self.distribution == "uniform":
            return rng.uniform(self.low, self.high, self.count).tolist()
        return rng.normal(self.mean, self.std, self.count).tolist()


class AxisSpec(_Spec):
    """One field of the base config and the values it takes: a list, a range or samples."""

    field: str = Field(min_length=1, pattern=r"^[^.\s]+(\.[^.\s]+)*$")
    values: list[Any] | None = Field(None, min_length=1)
    range: RangeSpec | None = None
    samples: SamplesSpec | None = None

    @model_validator(mode="after")
    def _one_source(self) -> "AxisSpec":
        given = [k for k in ("values", "range", "samples") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of 'values', 'range' or 'samples'")
        return self

    def points(self) -> list[Any]:
        if self.values is not None:
            return list(self.values)
        return (self.range or self.samples).values()


class StudySpec(_Spec):
    """A study: ``command`` run on the ``base`` config with the ``axes`` varied.

    ``base`` is a config file (relative to the study file) or the config itself, inline;
    ``fixed`` sets fields of it for every case (``{workspace: null}``: no map per case).
    ``combine: grid`` runs every combination of the axes' values, ``zip`` runs them side
    by side (the axes then have one length). ``collect`` names the columns of the table:
    each a dotted path into the case's ``result.json`` (``solve``, ``retime``) or
    ``summary.json`` (the other commands). ``case_time_limit`` is the wall time a case may
    take, in seconds, before it is stopped and recorded as ``timeout``.
    """

    schema_version: Literal[1]
    command: Literal[tuple(COMMAND_CONFIGS)]  # type: ignore[valid-type]
    base: str | dict[str, Any]
    fixed: dict[str, Any] = Field(default_factory=dict)
    axes: list[AxisSpec] = Field(min_length=1)
    combine: Literal["grid", "zip"] = "grid"
    collect: dict[str, str] = Field(default_factory=dict)
    case_time_limit: float | None = Field(None, gt=0)

    @model_validator(mode="after")
    def _consistent(self) -> "StudySpec":
        fields = [axis.field for axis in self.axes]

        def overlap(one: str, other: str) -> bool:  # the same field, or one inside the other
            return one == other or other.startswith(f"{one}.") or one.startswith(f"{other}.")

        # Fixed fields are set first, then the axes: an axis may refine a fixed field
        # (``runs`` fixed, ``runs.0.seed`` an axis) but not overwrite one.
        for group in (fields, list(self.fixed)):
            for k, one in enumerate(group):
                for other in group[k + 1:]:
                    if overlap(one, other):
                        raise ValueError(f"{one!r} and {other!r} set the same field")
        for axis in fields:
            for fixed in self.fixed:
                if axis == fixed or fixed.startswith(f"{axis}."):
                    raise ValueError(f"the axis {axis!r} would overwrite the fixed {fixed!r}")
        lengths = {axis.field: len(axis.points()) for axis in self.axes}
        if self.combine == "zip" and len(set(lengths.values())) > 1:
            raise ValueError(f"zipped axes need one length, got {lengths}")
        total = int(np.prod(list(lengths.values()))) if self.combine == "grid" else max(lengths.values())
        if total > MAX_CASES:
            raise ValueError(f"{total} cases; a study may have at most {MAX_CASES}")
        for name, path in self.collect.items():
            if not path or any(not part for part in path.split(".")):
                raise ValueError(f"collect.{name}: {path!r} is not a dotted field path")
            if name in RESERVED_COLUMNS or name in fields or any(name.startswith(f"{f}.") for f in fields):
                raise ValueError(f"collect.{name}: the name of a column of the table already "
                                 f"({', '.join(RESERVED_COLUMNS)} and the axes)")
        return self


def load_study(path: str | Path) -> tuple[StudySpec, Path]:
    """Read and validate a study file; returns the spec and the study file's folder."""
    path = Path(path)
    data = read_mapping(path, "study")
    try:
        return StudySpec.model_validate(data), path.parent
    except ValidationError as exc:
        raise ConfigError(f"{path}: {_first_error(exc)}") from None


def axis_points(spec: StudySpec) -> list[dict[str, Any]]:
    """The value of every axis in each case, in case order (the last axis fastest)."""
    columns = [axis.points() for axis in spec.axes]
    rows = product(*columns) if spec.combine == "grid" else zip(*columns)
    return [dict(zip((axis.field for axis in spec.axes), row)) for row in rows]


def _step(node: Any, part: str, path: str) -> tuple[Any, Any]:
    """The container and the key of ``part`` inside ``node``."""
    if isinstance(node, dict):
        return node, part
    if isinstance(node, list):
        if part.lstrip("-").isdigit():
            index = int(part)
            if not 0 <= index < len(node):
                raise InputError(f"{path}: {part} is past the end of a list of {len(node)}")
            return node, index
        named = [k for k, item in enumerate(node) if isinstance(item, dict) and item.get("name") == part]
        if len(named) != 1:
            raise InputError(f"{path}: no list item named {part!r}")
        return node, named[0]
    raise InputError(f"{path}: {part!r} is inside a {type(node).__name__}, not a mapping or list")


def set_field(config: dict, path: str, value: Any) -> dict:
    """``config`` with the field at dotted ``path`` set to ``value`` (in place; returned).

    A missing key of a mapping is created (the config's validation then decides whether it
    is a field); a list item is named by index or by its ``name``.
    """
    parts = path.split(".")
    value = copy.deepcopy(value)  # a case's own copy: one grid value serves many cases
    node = config
    for part in parts[:-1]:
        container, key = _step(node, part, path)
        if isinstance(container, dict) and key not in container:
            container[key] = {}
        node = container[key]
    container, key = _step(node, parts[-1], path)
    container[key] = value
    return config


def get_field(data: Any, path: str) -> Any:
    """The value at dotted ``path`` in ``data`` (``KeyError`` naming the part if absent)."""
    node = data
    for part in path.split("."):
        try:
            container, key = _step(node, part, path)
            node = container[key]
        except (InputError, KeyError):
            raise KeyError(part) from None
    return node


@dataclass(frozen=True)
class Case:
    """One run of a study: its place, its axis values, its command and config, its id.

    Examples
    --------
    >>> Case(0, {}, "solve", {"ocp": {"torque_limit": 0.3}}).id
    '3fd92ee1cbb967ea'
    """

    index: int
    values: dict[str, Any]
    command: str
    config: dict[str, Any]
    #: Files the config names (a ``mechanism.file``), shipped with the case: name → bytes.
    files: dict[str, bytes] = field(default_factory=dict, repr=False)
    #: Where each shipped file is on the client.
    origins: dict[str, str] = field(default_factory=dict, repr=False)
    #: A hash of the command's input: the command, the config, the shipped files' contents.
    id: str = field(init=False)

    def __post_init__(self) -> None:
        text = json.dumps([self.command, self.config], sort_keys=True, default=str)
        digest = hashlib.sha256(text.encode())
        for name in sorted(self.files):
            digest.update(name.encode() + hashlib.sha256(self.files[name]).digest())
        object.__setattr__(self, "id", digest.hexdigest()[:16])

    def label(self) -> str:
        return ", ".join(f"{k} = {v!r}" for k, v in self.values.items())


def _base_dir(spec: StudySpec, study_dir: Path) -> Path:
    """The folder the base config's relative files resolve from."""
    return study_dir if isinstance(spec.base, dict) else (study_dir / spec.base).parent


def _base_config(spec: StudySpec, study_dir: Path) -> tuple[dict, Path]:
    """The base config mapping and the folder its relative files resolve from."""
    if isinstance(spec.base, dict):
        return copy.deepcopy(spec.base), study_dir
    return read_mapping(study_dir / spec.base, "base config"), _base_dir(spec, study_dir)


def _file_fields(config: dict) -> list[tuple[str, dict]]:
    """The config's fields that name a file a case needs: ``(where, the mapping whose
    "file" it is)`` — a ``mechanism.file``, a simulate run's ``plan`` of kind ``result``."""
    fields = []
    mechanism = config.get("mechanism")
    if isinstance(mechanism, dict) and isinstance(mechanism.get("file"), str):
        fields.append(("mechanism.file", mechanism))
    for k, run in enumerate(config.get("runs") or []):
        plan = run.get("plan") if isinstance(run, dict) else None
        if isinstance(plan, dict) and plan.get("kind") == "result" and isinstance(plan.get("file"), str):
            fields.append((f"runs.{k}.plan.file", plan))
    return fields


def _shipped(config: dict, base_dir: Path, read: dict[Path, bytes]
             ) -> tuple[dict[str, bytes], dict[str, str]]:
    """The files a case needs are read here (once for all the cases: ``read``, path →
    bytes) and shipped: the config then names each by a name of its own (``<k>_<file
    name>``).

    Returns the files (name → bytes) and where each is on the client.
    """
    files, origins = {}, {}
    for k, (where, holder) in enumerate(_file_fields(config)):
        path = (base_dir / holder["file"]).resolve()
        if path not in read:
            try:
                read[path] = path.read_bytes()
            except OSError:
                raise ConfigError(f"{where}: no such file {str(path)!r}") from None
        content = read[path]
        name = path.name if where == "mechanism.file" else f"{k}_{path.name}"
        holder["file"] = name
        files[name], origins[name] = content, str(path)
    return files, origins


def prepare_cases(spec: StudySpec, study_dir: Path) -> list[Case]:
    """Every case of the study, each config checked against the command's schema.

    Raises
    ------
    ConfigError
        The first bad case, in one line naming the axis field or the config field.
    """
    base, base_dir = _base_config(spec, study_dir)
    model = COMMAND_CONFIGS[spec.command]
    validate_config(base, model, base_dir, f"base config ({spec.command})")
    for path, value in spec.fixed.items():
        try:
            set_field(base, path, value)
        except InputError as exc:
            raise ConfigError(f"fixed.{path}: {exc}") from None
    validate_config(base, model, base_dir, f"base config with fixed fields ({spec.command})")
    cases, read = [], {}
    for index, values in enumerate(axis_points(spec)):
        config = copy.deepcopy(base)
        for k, (path, value) in enumerate(values.items()):
            try:
                set_field(config, path, value)
            except InputError as exc:
                raise ConfigError(f"axes.{k}.field: {exc}") from None
        where = f"case {index} ({', '.join(f'{k} = {v!r}' for k, v in values.items())})"
        validate_config(config, model, base_dir, where)
        for k, run in enumerate(config.get("runs") or []):
            if isinstance(run, dict) and isinstance(run.get("plan"), dict) \
                    and run["plan"].get("kind") == "planned":
                raise ConfigError(f"{where}: runs.{k}.plan: a planned law names another config "
                                  "file, which a study does not ship to its workers; plan "
                                  "in the study (command: solve) or give the law itself")
        files, origins = _shipped(config, base_dir, read)
        cases.append(Case(index, values, spec.command, config, files, origins))
    seen: dict[str, int] = {}
    for case in cases:
        if case.id in seen:
            raise ConfigError(f"cases {seen[case.id]} and {case.index} are the same config "
                              f"({case.label()}): give each value once")
        seen[case.id] = case.index
    return cases


def validate_cases(spec: StudySpec, study_dir: Path, cases: list[Case]) -> int:
    """Build each case's command input as the command would (each distinct mechanism once).

    Returns the number of distinct mechanisms built.

    Raises
    ------
    ConfigError
        The first case the command would refuse: an unknown mechanism option, a pose out of
        reach, a Type-1 singularity on the path…
    """
    base_dir = _base_dir(spec, study_dir)  # the base itself was read by prepare_cases
    model = COMMAND_CONFIGS[spec.command]
    with mechanism_cache() as built:
        for case in cases:
            where = f"case {case.index} ({case.label()})"
            config = validate_config(_unshipped(case), model, base_dir, where)
            try:
                config.build()
            except InputError as exc:
                raise ConfigError(f"{where}: {exc}") from None
    return len(built)


def _unshipped(case: Case) -> dict:
    """The case's config with its shipped files named as on the client."""
    if not case.origins:
        return case.config
    config = copy.deepcopy(case.config)
    for _, holder in _file_fields(config):
        holder["file"] = case.origins[holder["file"]]
    return config
