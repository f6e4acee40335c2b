"""CasADi Functions compiled to C once, kept in a disk cache, loaded on later runs.

A planner's node functions are evaluated, with their first and second derivatives, at
every node and every IPOPT iteration; interpreted by CasADi's virtual machine they are
most of a large robot's solve time. :func:`compiled` generates C for a Function and the
derivatives an exact-Hessian NLP asks of it (``fwd1_``, ``adj1_``, ``jac_`` and
``jac_adj1_``), compiles it into the user's cache folder and loads it as a CasADi
``external``, which CasADi differentiates through those generated functions.

- The cache key is the Function itself (its serialized graph), CasADi's version and the
  compiler flags: the same Function on a later run, or in another process, is a hit.
- A new entry is written under a temporary name and renamed into place, so processes
  that build the same entry at once each get a whole library.
- With no C compiler (none on ``PATH``, or ``$CC`` not found) the Function is returned
  interpreted, with one log line: slower, the same numbers.
- A compile at -O1 that takes longer than :data:`BUDGET` is stopped and done at -O0
  (one log line); that entry is a hit on later runs.
- :func:`clear` empties the cache; ``$OPTSING_CACHE_DIR`` moves it.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import signal
import subprocess
import tempfile
import time
import weakref
from collections import OrderedDict
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Sequence

import casadi as ca

from . import progress

__all__ = ["CompileRecord", "compiled", "cache_folder", "compiler", "clear", "FLAGS",
           "FALLBACK_FLAGS", "BUDGET"]

logger = logging.getLogger(__name__)

#: Bump when the generated library's layout changes: old entries are then not used.
FORMAT = "1"
#: Compiler flags: -O1 costs about twice -O0's compile time for 2-3x faster derivatives.
FLAGS = ("-O1", "-fPIC", "-shared")
#: Used when -O1 takes longer than :data:`BUDGET`: gcc's register allocation on one very
#: large function can (the Gough–Stewart platform's node torque: 5 minutes at -O1, 5 s at
#: -O0, whose code runs at about half the speed).
FALLBACK_FLAGS = ("-O0", "-fPIC", "-shared")
#: Seconds -O1 may take (PAMINSA's node torque: 43 s, 84–90 s with its legs inlined).
BUDGET = 150.0
#: Whether this process has said that it has no compiler.
_TOLD = False



@dataclass(frozen=True)
class CompileRecord:
    """What :func:`compiled` did with one Function.

    Attributes
    ----------
    name : str
    cache : str
        ``"hit"`` (loaded), ``"miss"`` (compiled now) or ``"interpreted"`` (no compiler,
        or the compiler failed: ``reason`` says which).
    seconds : float
        Spent generating and compiling (a miss) or loading (a hit).
    key : str
    reason : str
    flags : str
        The compiler flags of the library (a hit or a miss).
    """

    name: str
    cache: str
    seconds: float
    key: str = ""
    reason: str = ""
    flags: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def cache_folder() -> Path:
    """``$OPTSING_CACHE_DIR``, else ``$XDG_CACHE_HOME/optsing``, else ``~/.cache/optsing``."""
    if os.environ.get("OPTSING_CACHE_DIR"):
        return Path(os.environ["OPTSING_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "optsing"


def compiler() -> str | None:
    """The C compiler: ``$CC`` if it is found, else ``cc`` or ``gcc`` on ``PATH``."""
    if os.environ.get("CC"):
        return shutil.which(os.environ["CC"])
    return shutil.which("cc") or shutil.which("gcc")


def clear() -> int:
    """Remove every compiled entry; returns how many files went (and forget the libraries
    this process loaded: a later compile loads what it built)."""
    _LOADED.clear()
    folder = cache_folder() / "functions"
    count = 0
    for path in folder.glob("*.so") if folder.is_dir() else ():
        path.unlink(missing_ok=True)
        count += 1
    return count


def _key(graph: str, flags: Sequence[str], derivatives: bool = True) -> str:
    """The cache key of a Function's serialized ``graph`` built with ``flags``."""
    parts = [FORMAT, ca.CasadiMeta.version(), " ".join(flags), graph]
    if not derivatives:
        parts.insert(3, "values only")
    text = "\n".join(parts)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def _reduced(function: ca.Function) -> ca.Function:
    """The same SX Function with common subexpressions merged across all its outputs:
    AD repeats itself (PAMINSA's path torque Hessian: 288 726 nodes before, fewer after),
    and the C code is evaluated at every node and iteration. Name, inputs, outputs and
    sparsities are kept: CasADi finds the derivatives in the library by them."""
    if not function.is_a("SXFunction"):
        return function
    inputs = function.sx_in()
    outputs = function.call(inputs)
    merged = ca.cse(ca.vertcat(*[ca.vertcat(*o.nonzeros()) if o.nnz() else ca.SX(0, 1)
                                 for o in outputs]))
    rebuilt, start = [], 0
    for o in outputs:
        nnz = o.nnz()
        values = [merged[start + k] for k in range(nnz)]
        rebuilt.append(ca.SX(o.sparsity(), ca.vertcat(*values)) if nnz else ca.SX(o.sparsity()))
        start += nnz
    return ca.Function(function.name(), inputs, rebuilt, function.name_in(), function.name_out(),
                       {"is_diff_in": function.is_diff_in(), "is_diff_out": function.is_diff_out()})


def compiled(function: ca.Function, flags: Sequence[str] = FLAGS,
             budget: float | None = None, derivatives: bool = True,
             finite_differences: bool = False) -> tuple[ca.Function, CompileRecord]:
    """``function`` compiled (from the cache when it is there), or interpreted.

    Parameters
    ----------
    function : casadi.Function
        An SX Function (its derivatives are generated symbolically).
    flags : sequence of str, optional
        The compiler's flags (part of the cache key).
    budget : float, optional
        Seconds the compiler may take with ``flags`` (default :data:`BUDGET`); past it the
        Function is compiled with :data:`FALLBACK_FLAGS` instead, and kept under their key.
    derivatives : bool, optional
        Also generate the derivatives an NLP asks for; False for a Function that is only
        evaluated (re-timing coefficients): quicker to build, not differentiable.
    finite_differences : bool, optional
        With ``derivatives=False``: the compiled Function answers a derivative by finite
        differences (for a caller that asks for derivatives but seldom uses them, such as
        an integrator with functional iteration).

    Returns
    -------
    (casadi.Function, CompileRecord)
        A Function with the same inputs and outputs, and what was done.
    """
    name = function.name()
    if not function.is_a("SXFunction"):  # (an implicit function inside: no C generated)
        return function, CompileRecord(name, "interpreted", 0.0, "", "not an SX Function")
    folder = cache_folder() / "functions"
    external = {"enable_fd": True} if finite_differences else {}
    started = time.perf_counter()
    graph = _GRAPHS.get(function)
    if graph is None:  # once per Function: PAMINSA's node torque takes 44 ms
        graph = _GRAPHS[function] = function.serialize()
    limit = BUDGET if budget is None else budget
    choices = [tuple(flags)] + ([FALLBACK_FLAGS] if tuple(flags) != FALLBACK_FLAGS else [])
    for option in choices:  # an entry built with the fallback flags is a hit too
        key = _key(graph, option, derivatives)
        library = folder / f"{name}-{key}.so"
        if library.is_file():
            try:
                return _load(name, library, external), CompileRecord(
                    name, "hit", time.perf_counter() - started, key, flags=" ".join(option))
            except RuntimeError as exc:  # a damaged entry: build it again
                logger.warning("cache entry %s unusable (%s): compiling again", library, exc)
                library.unlink(missing_ok=True)
    key = _key(graph, flags, derivatives)
    cc = compiler()
    if cc is None:
        global _TOLD
        if not _TOLD:  # one line per process, not one per Function
            logger.warning("no C compiler found ($CC, cc or gcc): the model's functions run "
                           "interpreted (slower, the same numbers)")
            _TOLD = True
        return function, CompileRecord(name, "interpreted", 0.0, key, "no C compiler")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        built = _build(function, name, folder, flags, derivatives, limit, graph, started, cc)
    except OSError as exc:  # a cache folder that cannot be written: run interpreted
        logger.warning("the cache folder %s cannot be written (%s): %s runs interpreted",
                       folder, exc.__class__.__name__, name)
        return function, CompileRecord(name, "interpreted", time.perf_counter() - started, key,
                                       f"cache not writable: {exc.__class__.__name__}")
    if isinstance(built, CompileRecord):
        return function, built
    key, used, reason = built
    return _load(name, folder / f"{name}-{key}.so", external), CompileRecord(
        name, "miss", time.perf_counter() - started, key, reason, " ".join(used))


#: Each Function's serialized graph (its key's part), kept while the Function lives: a
#: path's node Functions are made once per process and compiled() asked for them by
#: every problem on it.
_GRAPHS: "weakref.WeakKeyDictionary[ca.Function, str]" = weakref.WeakKeyDictionary()
#: The libraries this process loaded last, by path and options (at most :data:`LOADED`):
#: loaded once, the Function keeps the derivatives CasADi made of it for the next problem
#: (an entry's name is the hash of its contents, so a path always holds the same library).
_LOADED: "OrderedDict[tuple[str, str, bool], ca.Function]" = OrderedDict()
#: Libraries kept loaded (each path compiled is its own: a sweep over paths passes through).
LOADED = 16


def _load(name: str, library: Path, options: dict[str, Any]) -> ca.Function:
    key = (name, str(library), bool(options.get("enable_fd")))
    if key in _LOADED:
        _LOADED.move_to_end(key)
    else:
        _LOADED[key] = ca.external(name, str(library), options)
        while len(_LOADED) > LOADED:
            _LOADED.popitem(last=False)
    return _LOADED[key]


def _build(function: ca.Function, name: str, folder: Path, flags: Sequence[str],
           derivatives: bool, limit: float, graph: str, started: float, cc: str):
    """Generate and compile ``function`` into ``folder``: ``(key, flags used, reason)``, or
    the record of a compiler failure (the Function then runs interpreted)."""
    with tempfile.TemporaryDirectory(dir=folder, prefix=f".{name}-") as scratch:
        source = Path(scratch) / f"{name}.c"
        generator = ca.CodeGenerator(str(source.name), {"with_header": False})
        parts = [function]
        if derivatives:
            reverse = function.reverse(1)
            parts += [function.forward(1), reverse, function.jacobian(), reverse.jacobian()]
        for part in parts:
            generator.add(_reduced(part))
        generator.generate(str(source.parent) + os.sep)
        partial = Path(scratch) / f"{name}.so"
        used, reason = tuple(flags), ""
        failure = _compile(cc, used, source, partial, limit)
        if failure == "timeout" and used != FALLBACK_FLAGS:
            reason = f"{used[0]} took over {limit:g} s: compiled with {FALLBACK_FLAGS[0]}"
            logger.warning("compiling %s: %s (about twice slower to run; kept in the cache)",
                           name, reason)
            used = FALLBACK_FLAGS
            failure = _compile(cc, used, source, partial, None)
        if failure:
            logger.warning("compiling %s failed (%s): it runs interpreted", name, failure)
            return CompileRecord(name, "interpreted", time.perf_counter() - started,
                                 _key(graph, flags, derivatives), f"compiler failed: {failure}")
        key = _key(graph, used, derivatives)
        os.replace(partial, folder / f"{name}-{key}.so")  # atomic: a concurrent build is whole too
    return key, used, reason


def _compile(cc: str, flags: Sequence[str], source: Path, target: Path,
             budget: float | None) -> str:
    """Run the compiler; ``""`` when it succeeded, ``"timeout"`` past ``budget`` seconds
    (the compiler and its children killed), else its last line of errors."""
    with progress.task(f"compiling {source.stem} to C ({flags[0]})", unit="s"):
        run = subprocess.Popen([cc, *flags, str(source), "-o", str(target), "-lm"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
        try:
            _, errors = run.communicate(timeout=budget)
        except subprocess.TimeoutExpired:
            os.killpg(run.pid, signal.SIGKILL)  # gcc's cc1 too, not only the driver
            run.communicate()
            return "timeout"
    if run.returncode != 0:
        return (errors.strip().splitlines() or ["failed"])[-1][:200]
    return ""
