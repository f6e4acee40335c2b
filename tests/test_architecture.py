"""The module layout of STYLE.md: one-way imports, planners apart, heavy imports confined.

A module is a file ``optsing/<name>.py`` or a package ``optsing/<name>/``; a package's
files import their siblings freely but, like any module, only modules before it in
``ORDER``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "optsing"
ORDER = ["errors", "progress", "compiled", "trajectory", "limits", "mechanism", "singularity", "feasibility", "laws",
         "ocp", "retime", "verify", "robust", "simulate", "plots", "output", "api", "config", "study", "cli"]
PLANNERS = {"laws", "ocp", "retime"}
#: Longest module file (STYLE.md: a reader loses the thread past it).
MAX_LINES = 600


def _files(module: str) -> list[Path]:
    single = PACKAGE / f"{module}.py"
    return [single] if single.exists() else sorted((PACKAGE / module).glob("*.py"))


def _imports(module: str) -> tuple[set[str], set[str]]:
    """(optsing modules, third-party top-level packages) that a module imports; inside a
    package, ``from .sibling`` is the package itself and ``from ..other`` is ``other``."""
    packaged = (PACKAGE / module).is_dir()
    internal, external = set(), set()
    for path in _files(module):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                up = node.level - (1 if packaged else 0)  # levels above optsing/<module>
                if node.level and up == 1:
                    if node.module:
                        internal.add(node.module.split(".")[0])
                    else:
                        internal.update(alias.name for alias in node.names)
                elif node.level and up == 0:  # a sibling inside the package
                    continue
                elif node.level:
                    raise AssertionError(f"{path}: import above the package")
                elif node.module:
                    external.add(node.module.split(".")[0])
            elif isinstance(node, ast.Import):
                external.update(alias.name.split(".")[0] for alias in node.names)
    internal.discard(module)
    return internal, external


MODULES = [m for m in ORDER if _files(m)]


def test_every_module_is_in_the_layout():
    present = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__", "__main__"}
    present |= {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert present <= set(ORDER), present - set(ORDER)
    assert set(MODULES) == present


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
    if {"dask", "distributed"} & external:
        assert module == "study"
    if "mujoco" in external:  # the engine, and the compiler that reads an MJCF file
        assert module in ("simulate", "mechanism")


@pytest.mark.parametrize("module", MODULES)
def test_no_concrete_mechanism_in_the_library(module):
    """optsing knows mechanisms only through the declaration API (docstring examples
    may use the shipped ones; code may not)."""
    _, external = _imports(module)
    assert "optsing_problems" not in external


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_modules_stay_readable(path):
    lines = len(path.read_text().splitlines())
    assert lines <= MAX_LINES, f"{path.name}: {lines} lines"


def test_the_architecture_check_sees_inside_packages():
    """The checks above would pass vacuously if packages were skipped."""
    internal, external = _imports("ocp")
    assert {"errors", "limits", "mechanism", "trajectory"} <= internal
    assert "casadi" in external
    assert "api" in MODULES and "mechanism" in MODULES


def test_importing_optsing_leaves_the_heavy_packages_for_later():
    """toppra (and matplotlib's pyplot with it), matplotlib and scipy.optimize cost about a
    second to import: ``import optsing`` brings none of them; the commands do, when used."""
    import subprocess
    import sys

    code = ("import sys, optsing; print(sorted(m for m in ('toppra', 'matplotlib', "
            "'scipy.optimize', 'distributed', 'mujoco') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
