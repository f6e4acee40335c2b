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
- :func:`clear` empties the cache; ``$OPTSING_CACHE_DIR`` moves it.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Sequence

import casadi as ca

from . import progress

__all__ = ["CompileRecord", "compiled", "cache_folder", "compiler", "clear", "FLAGS"]

logger = logging.getLogger(__name__)

#: Bump when the generated library's layout changes: old entries are then not used.
FORMAT = "1"
#: Compiler flags: -O1 costs about twice -O0's compile time for 2-3x faster derivatives.
FLAGS = ("-O1", "-fPIC", "-shared")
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
    """

    name: str
    cache: str
    seconds: float
    key: str = ""
    reason: str = ""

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
    """Remove every compiled entry; returns how many files went."""
    folder = cache_folder() / "functions"
    count = 0
    for path in folder.glob("*.so") if folder.is_dir() else ():
        path.unlink(missing_ok=True)
        count += 1
    return count


def _key(function: ca.Function, flags: Sequence[str]) -> str:
    text = "\n".join([FORMAT, ca.CasadiMeta.version(), " ".join(flags), function.serialize()])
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


def compiled(function: ca.Function, flags: Sequence[str] = FLAGS) -> tuple[ca.Function, CompileRecord]:
    """``function`` compiled (from the cache when it is there), or interpreted.

    Parameters
    ----------
    function : casadi.Function
        An SX Function (its derivatives are generated symbolically).
    flags : sequence of str, optional
        The compiler's flags (part of the cache key).

    Returns
    -------
    (casadi.Function, CompileRecord)
        A Function with the same inputs and outputs, and what was done.
    """
    name, key = function.name(), _key(function, flags)
    folder = cache_folder() / "functions"
    library = folder / f"{name}-{key}.so"
    started = time.perf_counter()
    if library.is_file():
        try:
            return ca.external(name, str(library)), CompileRecord(
                name, "hit", time.perf_counter() - started, key)
        except RuntimeError as exc:  # a damaged entry: build it again
            logger.warning("cache entry %s unusable (%s): compiling again", library, exc)
    cc = compiler()
    if cc is None:
        global _TOLD
        if not _TOLD:  # one line per process, not one per Function
            logger.warning("no C compiler found ($CC, cc or gcc): the model's functions run "
                           "interpreted (slower, the same numbers)")
            _TOLD = True
        return function, CompileRecord(name, "interpreted", 0.0, key, "no C compiler")
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=folder, prefix=f".{name}-") as scratch:
        source = Path(scratch) / f"{name}.c"
        generator = ca.CodeGenerator(str(source.name), {"with_header": False})
        reverse = function.reverse(1)
        for part in (function, function.forward(1), reverse, function.jacobian(), reverse.jacobian()):
            generator.add(_reduced(part))
        generator.generate(str(source.parent) + os.sep)
        partial = Path(scratch) / f"{name}.so"
        with progress.task(f"compiling {name} to C ({' '.join(flags[:1])})", unit="s"):
            done = subprocess.run([cc, *flags, str(source), "-o", str(partial), "-lm"],
                                  capture_output=True, text=True)
        if done.returncode != 0:
            reason = (done.stderr.strip().splitlines() or ["failed"])[-1][:200]
            logger.warning("compiling %s failed (%s): it runs interpreted", name, reason)
            return function, CompileRecord(name, "interpreted", time.perf_counter() - started,
                                           key, f"compiler failed: {reason}")
        os.replace(partial, library)  # atomic: a concurrent build of the same entry is whole too
    return ca.external(name, str(library)), CompileRecord(
        name, "miss", time.perf_counter() - started, key)
