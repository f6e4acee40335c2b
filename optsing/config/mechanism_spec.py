"""The config's ``mechanism`` section: a registered mechanism, a factory in a file of
yours, or an MJCF file; the payload its platform carries; and the cache that builds one
spec once within a block."""

from __future__ import annotations

import contextlib
import importlib.util
import inspect
import json
from contextvars import ContextVar
from importlib.metadata import entry_points
from pathlib import Path
from typing import Annotated, Any, Iterator, Literal, Mapping

import numpy as np
from pydantic import Field, model_validator

from ..errors import ConfigError, InputError
from ..mechanism import DescriptorMechanism, Mechanism, Payload
from ..mechanism.mjcf_tree import PLATFORM_READINGS
from .fields import Number, _Spec

__all__ = ["MECHANISM_ENTRY_POINT_GROUP", "registered_mechanisms", "mechanism_cache",
           "PayloadSpec", "MechanismSpec", "with_payload"]

#: Entry-point group under which packages register mechanism factories.
MECHANISM_ENTRY_POINT_GROUP = "optsing.mechanisms"


def registered_mechanisms() -> dict[str, object]:
    """The registered mechanism factories, by name (entry points, not yet loaded)."""
    return {ep.name: ep for ep in entry_points(group=MECHANISM_ENTRY_POINT_GROUP)}


_BUILT: ContextVar[dict | None] = ContextVar("optsing_built_mechanisms", default=None)


@contextlib.contextmanager
def mechanism_cache() -> Iterator[dict]:
    """Within the block, a mechanism spec with the same source and options is built once.

    For validating many configs of one mechanism (the cases of a study), or a config that
    names another (a planned law's solve config): deriving a mechanism is the costly part
    of building a config. Yields the cache (spec → Mechanism); inside another such block,
    that block's.
    """
    outer = _BUILT.get()
    if outer is not None:
        yield outer
        return
    cache: dict = {}
    token = _BUILT.set(cache)
    try:
        yield cache
    finally:
        _BUILT.reset(token)


class PayloadSpec(_Spec):
    """A load on the platform (see :class:`optsing.Payload`): mass, kg; centre of mass in
    the platform's frame, m; inertia about it, kg·m² (a number on a planar platform, a 3x3
    tensor on a spatial one). A point platform takes a mass only."""

    mass: Annotated[Number, Field(ge=0.0)]
    com: list[Number] = Field(default_factory=list)
    inertia: Number | list[list[Number]] = 0.0

    def build(self, mass: float | None = None, field: str = "payload") -> Payload:
        """The payload (another ``mass`` if given); a bad inertia is one line naming ``field``."""
        try:
            inertia = np.asarray(self.inertia, dtype=float)
        except ValueError:
            raise ConfigError(f"{field}.inertia: a number, or a 3x3 tensor of numbers") from None
        return Payload(self.mass if mass is None else mass, tuple(self.com), inertia)


class MechanismSpec(_Spec):
    """Which mechanism, and the keyword arguments of its factory; optionally the payload
    its platform carries.

    Give ``name`` (a registered mechanism), ``file`` and ``factory`` (a function in a
    Python file of yours, resolved relative to the config file), or ``mjcf`` (an MJCF
    file, relative to the config file) with ``platform`` (the site or body whose pose is
    planned), ``actuated`` (its driven hinge or slide joints) and ``coordinates`` (the
    platform coordinates, from ``x, y, z, roll, pitch, yaw``): a
    :class:`~optsing.mechanism.DescriptorMechanism`, its loops its ``connect``
    equalities. ``reference`` (joint → value) sets the working mode's configuration;
    the file's first keyframe, else ``qpos0``, by default.
    """

    name: str | None = None
    file: str | None = None
    factory: str | None = None
    options: dict[str, Any] = Field(default_factory=dict)
    payload: PayloadSpec | None = None
    mjcf: str | None = None
    platform: str | None = None
    actuated: list[str] | None = None
    coordinates: list[Literal[PLATFORM_READINGS]] | None = None
    reference: dict[str, Number] | None = None
    characteristic_length: Annotated[Number, Field(gt=0.0)] | None = None

    @model_validator(mode="after")
    def _one_source(self) -> "MechanismSpec":
        sources = [key for key in ("name", "file", "mjcf") if getattr(self, key) is not None]
        if len(sources) != 1:
            raise ValueError("give one of 'name' (a registered mechanism), 'file' (with "
                             "'factory') and 'mjcf'")
        if self.file is not None and self.factory is None:
            raise ValueError("'file' needs 'factory', the function that returns the mechanism")
        if self.file is None and self.factory is not None:
            raise ValueError("'factory' goes with 'file'")
        mjcf_fields = ("platform", "actuated", "coordinates", "reference", "characteristic_length")
        if self.mjcf is None:
            given = [key for key in mjcf_fields if getattr(self, key) is not None]
            if given:
                raise ValueError(f"'{given[0]}' goes with 'mjcf'")
        else:
            missing = [key for key in ("platform", "actuated", "coordinates")
                       if getattr(self, key) is None]
            if missing:
                raise ValueError(f"'mjcf' needs '{missing[0]}'")
            if self.options:
                raise ValueError("'options' go with 'name' or 'file'; an MJCF file has its own")
            if self.payload is not None:
                raise ValueError("'payload' goes with 'name' or 'file'; put a payload into the "
                                 "MJCF file as a body")
        return self

    def build(self, base_dir: Path, overrides: Mapping[str, Any] | None = None) -> Mechanism:
        """Call the factory with the options (and ``overrides``); errors name the field."""
        cache = _BUILT.get()
        if cache is None:
            return self._build(base_dir, overrides)
        source = (self.name if self.name is not None
                  else str((base_dir / (self.file or self.mjcf)).resolve()))
        key = json.dumps([source, self.factory, {**self.options, **(overrides or {})},
                          None if self.payload is None else self.payload.model_dump(),
                          self.model_dump(include={"platform", "actuated", "coordinates",
                                                   "reference", "characteristic_length"})],
                         sort_keys=True, default=repr)
        if key not in cache:
            cache[key] = self._build(base_dir, overrides)
        return cache[key]

    def _build(self, base_dir: Path, overrides: Mapping[str, Any] | None) -> Mechanism:
        if self.mjcf is not None:
            if overrides:
                raise ConfigError(f"mechanism.mjcf: {sorted(overrides)[0]!r} cannot be set "
                                  "on a mechanism read from MJCF")
            try:
                return DescriptorMechanism.from_mjcf(
                    base_dir / self.mjcf, self.platform, self.actuated, self.coordinates,
                    reference=self.reference, where="mechanism.mjcf",
                    characteristic_length=self.characteristic_length or 1.0)
            except InputError as exc:
                message = str(exc)
                raise ConfigError(message if message.startswith("mechanism.mjcf")
                                  else f"mechanism.mjcf: {message}") from None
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
        if self.payload is not None:
            mechanism = with_payload(mechanism, self.payload.build(field="mechanism.payload"),
                                     "mechanism.payload")
        return mechanism


def with_payload(mechanism: Mechanism, payload: Payload, field: str) -> Mechanism:
    """The mechanism carrying ``payload``; errors name ``field``."""
    try:
        return mechanism.with_payload(payload)
    except InputError as exc:
        raise ConfigError(f"{field}: {exc}") from None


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
