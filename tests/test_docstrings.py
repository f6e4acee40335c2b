"""Every argument of optsing's public callables is documented (numpydoc Parameters)."""

from __future__ import annotations

import dataclasses
import enum
import inspect
import re

import pytest

import optsing

PUBLIC = [getattr(optsing, name) for name in optsing.__all__ if not name.startswith("__")]
CALLABLES = [
    obj for obj in PUBLIC
    if (inspect.isfunction(obj) or inspect.isclass(obj))
    and not (inspect.isclass(obj) and issubclass(obj, (BaseException, enum.Enum)))
    and not getattr(obj, "_is_protocol", False)
]


def _documented(doc: str) -> set[str]:
    """Names listed in the Parameters (or Attributes, for dataclasses) sections."""
    names: set[str] = set()
    for section in re.split(r"\n\s*(?=\w[\w ]*\n\s*-{3,})", doc or ""):
        header = section.strip().splitlines()[0] if section.strip() else ""
        if header.strip() in ("Parameters", "Attributes", "Other Parameters"):
            for line in section.splitlines()[2:]:
                match = re.match(r"^\s{0,8}(\*{0,2}[A-Za-z_][\w, *]*?)\s*:", line)
                if match:
                    names.update(n.strip().lstrip("*") for n in match.group(1).split(","))
    return names


@pytest.mark.parametrize("obj", CALLABLES, ids=lambda o: o.__name__)
def test_every_argument_is_documented(obj):
    target = obj.__init__ if inspect.isclass(obj) else obj
    params = [
        p for p in inspect.signature(target).parameters.values()
        if p.name not in ("self", "cls") and not p.name.startswith("_")
    ]
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
        params = [p for p in params if not p.name.startswith("_")]
    if not params:
        return
    documented = _documented(inspect.getdoc(obj))
    missing = [p.name for p in params if p.name not in documented]
    assert not missing, f"{obj.__name__}: undocumented {missing}"
