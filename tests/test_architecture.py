"""The module layout of STYLE.md: one-way imports, planners apart, heavy imports confined."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "optsing"
ORDER = ["errors", "trajectory", "mechanism", "singularity", "laws", "ocp", "retime", "verify",
         "simulate", "plots", "api", "config", "cli"]
PLANNERS = {"laws", "ocp", "retime"}


def _imports(module: str) -> tuple[set[str], set[str]]:
    """(optsing modules, third-party top-level packages) that a module imports."""
    tree = ast.parse((PACKAGE / f"{module}.py").read_text())
    internal, external = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                if node.module:
                    internal.add(node.module.split(".")[0])
                else:
                    internal.update(alias.name for alias in node.names)
            elif node.module:
                external.add(node.module.split(".")[0])
        elif isinstance(node, ast.Import):
            external.update(alias.name.split(".")[0] for alias in node.names)
    return internal, external


MODULES = [m for m in ORDER if (PACKAGE / f"{m}.py").exists()]


def test_every_module_is_in_the_layout():
    present = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__", "__main__"}
    assert present <= set(ORDER), present - set(ORDER)


@pytest.mark.parametrize("module", MODULES)
def test_imports_flow_one_way(module):
    internal, _ = _imports(module)
    later = {m for m in internal if m in ORDER and ORDER.index(m) >= ORDER.index(module)}
    assert not later, f"{module} imports {later}, which come after it"


@pytest.mark.parametrize("module", MODULES)
def test_planners_and_certifier_stay_apart(module):
    internal, _ = _imports(module)
    if module in PLANNERS:
        assert not internal & (PLANNERS - {module}), f"planner {module} imports another planner"
    if module in {"verify", "simulate"}:
        assert not internal & PLANNERS, f"{module} imports a planner"
    if module != "api":
        assert not (internal & PLANNERS and "verify" in internal), f"{module} knows planners and verify"


@pytest.mark.parametrize("module", MODULES)
def test_heavy_dependencies_have_one_home(module):
    _, external = _imports(module)
    if "matplotlib" in external:
        assert module == "plots"
    if "toppra" in external:
        assert module == "retime"


@pytest.mark.parametrize("module", MODULES)
def test_no_concrete_mechanism_in_the_library(module):
    """optsing knows mechanisms only through the declaration API (docstring examples
    may use the shipped ones; code may not)."""
    _, external = _imports(module)
    assert "optsing_problems" not in external
