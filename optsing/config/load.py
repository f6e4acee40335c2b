"""Reading a config: a YAML file validated against a model, and the first invalid
field reported in one line."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from ..errors import ConfigError

__all__ = ["load_config", "read_mapping", "validate_config"]


ConfigModel = TypeVar("ConfigModel", bound=BaseModel)


class _Loader(yaml.SafeLoader):
    """YAML's safe loader, reading ``1e-3`` and ``5E+2`` as numbers (as YAML 1.2 and JSON
    do) and not as strings (PyYAML's YAML 1.1 wants a dot: ``1.0e-3``)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def read_mapping(path: str | Path, what: str = "config") -> dict:
    """Read a YAML file that must hold a mapping.

    Raises
    ------
    ConfigError
        One line naming the cause: a missing file, invalid YAML, or not a mapping.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such {what} file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read the {what}: {exc.__class__.__name__}") from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "parse error"
        raise ConfigError(f"{path}: not valid YAML{where}: {problem}") from None
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: a {what} must be a YAML mapping, got {type(data).__name__}")
    return dict(data)


def validate_config(data: Mapping, model: type[ConfigModel], base_dir: str | Path,
                    where: str) -> ConfigModel:
    """Validate a config mapping against ``model``; relative files resolve from ``base_dir``.

    Raises
    ------
    ConfigError
        ``"<where>: <dotted field>: <message>"``, for the first invalid field.
    """
    for internal in ("base_dir", "source"):
        if internal in data:
            raise ConfigError(f"{where}: {internal}: extra inputs are not permitted")
    try:
        return model.model_validate({**data, "base_dir": Path(base_dir), "source": dict(data)})
    except ValidationError as exc:
        raise ConfigError(f"{where}: {_first_error(exc)}") from None


def load_config(path: str | Path, model: type[ConfigModel]) -> ConfigModel:
    """Read a YAML config file and validate it against ``model``.

    Raises
    ------
    ConfigError
        One line naming the cause: a missing file, invalid YAML, not a mapping, or
        the first invalid field (with its dotted path).
    """
    path = Path(path)
    return validate_config(read_mapping(path), model, path.parent, str(path))


def _first_error(exc: ValidationError) -> str:
    """One line for the first invalid field: its dotted path and a plain message.

    A union (``PositiveFloat | list[PositiveFloat]``) that fails in every member makes
    pydantic report one error per member, each located with the member's schema tag
    (``function-after[...]``, ``list[...]``, ``constrained-float``, a model's class
    name). The tags are dropped from the path, the member errors count as one, and
    the member that got furthest into the input speaks for the union: an item of a
    list (``torque_limit.1: ...``) before a type mismatch, a constraint before a type
    mismatch. Where it failed at the union's own level, the accepted forms are named
    (``(a number, or a list of numbers)``); where every member only mismatched the
    type, the message is ``Input should be a number, or a list of numbers``.
    """
    groups: dict[tuple, list[dict]] = {}
    for error in exc.errors(include_url=False):
        loc = tuple(error["loc"])
        tag_at = next((k for k, part in enumerate(loc) if _is_union_tag(part)), None)
        key = ("union", loc[:tag_at]) if tag_at is not None else ("error", len(groups))
        groups.setdefault(key, []).append({**error, "tag_at": tag_at})
    (kind, _), members = next(iter(groups.items()))
    more = f" (and {len(groups) - 1} more)" if len(groups) > 1 else ""
    if kind == "error":
        error = members[0]
        return f"{_location(error['loc'])}: {_plain_message(error)}{more}"
    tag_at = members[0]["tag_at"]
    forms = _union_forms(error["loc"][tag_at] for error in members)

    def depth(error: dict) -> int:  # how far past the union the member got
        return sum(1 for part in error["loc"][tag_at + 1:] if not _is_union_tag(part))

    best = min(members, key=lambda e: (-depth(e), _is_type_mismatch(e)))
    location = _location(best["loc"])
    if depth(best) > 0:
        return f"{location}: {_plain_message(best)}{more}"
    if forms and all(_is_type_mismatch(e) for e in members):
        return f"{location}: Input should be {forms}{more}"
    note = f" ({forms})" if forms else ""
    return f"{location}: {_plain_message(best)}{note}{more}"


#: pydantic-core's names of its bare schemas, as they appear in a union member's tag.
_BARE_SCHEMA_TAGS = frozenset({
    "any", "none", "bool", "int", "float", "str", "bytes", "decimal", "complex", "date",
    "time", "datetime", "timedelta", "url", "multi-host-url", "uuid", "callable", "json",
    "constrained-int", "constrained-float", "constrained-str", "constrained-bytes",
    "constrained-decimal", "strict-int", "strict-float", "strict-str", "strict-bool",
})
#: A schema with arguments: ``list[...]``, ``function-after[...]``, ``literal['a']``.
_SCHEMA_WITH_ARGUMENTS = re.compile(r"^[a-z][a-z0-9-]*\[.*\]$", re.DOTALL)


def _is_model_name(part: str) -> bool:
    """A model member of a union is tagged with its class name."""
    pending, seen = [BaseModel], set()
    while pending:
        cls = pending.pop()
        if cls.__name__ == part:
            return True
        for sub in cls.__subclasses__():
            if sub not in seen:
                seen.add(sub)
                pending.append(sub)
    return False


def _is_union_tag(part) -> bool:
    return isinstance(part, str) and (
        part in _BARE_SCHEMA_TAGS or bool(_SCHEMA_WITH_ARGUMENTS.match(part))
        or (part[:1].isupper() and _is_model_name(part))
    )


def _location(loc) -> str:
    return ".".join(str(part) for part in loc if not _is_union_tag(part)) or "(top level)"


def _plain_message(error: dict) -> str:
    if error["type"] == "missing":
        return "missing field"
    if error["type"] == "extra_forbidden":
        return "unknown key"
    return error["msg"]


def _is_type_mismatch(error: dict) -> bool:
    """The input is not of the member's kind at all (not a constraint it breaks)."""
    kind = error["type"]
    return kind.endswith(("_type", "_parsing")) or kind in {"literal_error", "none_required",
                                                             "is_instance_of", "enum"}


def _union_forms(tags) -> str:
    """``"a number, or a list of numbers"`` from the member tags; "" if one is unknown."""
    forms: list[str] = []
    for tag in tags:
        form = _describe_schema(tag)
        if form is None:
            return ""
        if form not in forms:
            forms.append(form)
    if len(forms) < 2:
        return ""
    return ", ".join(forms[:-1]) + ", or " + forms[-1]


_SCHEMA_NOUNS = {"float": ("a number", "numbers"), "int": ("an integer", "integers"),
                 "str": ("a string", "strings"), "bool": ("a boolean", "booleans"),
                 "none": ("null", "nulls"), "decimal": ("a number", "numbers")}


def _describe_schema(tag: str, plural: bool = False) -> str | None:
    """What a pydantic-core schema tag accepts, in words (None if it is not known)."""
    bare = tag.removeprefix("constrained-").removeprefix("strict-")
    if bare in _SCHEMA_NOUNS:
        return _SCHEMA_NOUNS[bare][plural]
    if tag[:1].isupper() and _is_model_name(tag):
        return "mappings" if plural else "a mapping"
    head, _, rest = tag.partition("[")
    if not rest.endswith("]"):
        return None
    arguments = _top_level_arguments(rest[:-1])
    if head in {"list", "set", "frozenset"} and len(arguments) == 1:
        items = _describe_schema(arguments[0], plural=True)
        return None if items is None else ("lists" if plural else f"a list of {items}")
    if head == "tuple":
        items = {_describe_schema(argument, plural=True) for argument in arguments}
        if plural:
            return "lists"
        return f"a list of {len(arguments)} {items.pop()}" if len(items) == 1 and None not in items else "a list"
    if head == "dict":
        return "mappings" if plural else "a mapping"
    if head == "literal" and not plural:
        return " or ".join(arguments)
    if head in {"nullable", "default", "lax-or-strict", "json-or-python", "chain"} or head.startswith("function-"):
        return _describe_schema(arguments[-1], plural) if arguments else None
    return None


def _top_level_arguments(text: str) -> list[str]:
    """Split ``"a[b, c], d(e, f), g"`` at the commas outside brackets and parentheses."""
    parts, depth, start = [], 0, 0
    for k, char in enumerate(text):
        if char in "[(":
            depth += 1
        elif char in "])":
            depth -= 1
        elif char == "," and depth == 0:
            parts.append(text[start:k].strip())
            start = k + 1
    parts.append(text[start:].strip())
    return [part for part in parts if part]
