"""From a declaration to named CasADi Functions: the only place the model's symbols live.

:func:`derive` creates the symbols ``x, ẋ, ẍ`` (platform, shape (m,)) and
``q, q̇, q̈`` (actuated joints, shape (n,)), calls the declaration on them and
differentiates once: the closure Jacobians ``A``, ``B`` and bias ``c``, the
Lagrangian's wrenches ``W_p``, ``W_b`` and descriptor form ``M``, ``h``, and the
composed inverse dynamics (linear solves in MX, so that they scale to 6 DOF); the
Lagrangian's sums and wrench are :mod:`~optsing.mechanism.lagrangian`'s. It returns a
:class:`MechanismFunctions` of named :class:`casadi.Function`; :func:`build_newton`
makes the Newton inverse-kinematics solver on the closure, and
:func:`evaluate` calls any of these Functions on one pose or a batch of numpy rows.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Callable, Sequence

import casadi as ca
import numpy as np

from ..errors import MechanismDeclarationError
from .bodies import Body, Expression, WorkingMode, as_column
from .lagrangian import assembled_wrench, lagrangian_sums

__all__ = ["MechanismFunctions", "Derivation", "derive", "build_newton", "evaluate"]


@dataclass(frozen=True)
class MechanismFunctions:
    """The named CasADi Functions derived from a declaration.

    Inputs are named ``x, xd, xdd`` (platform coordinates and their first two time
    derivatives, shape (m,)) and ``q, qd, qdd`` (actuated joints, shape (n,)).

    Attributes
    ----------
    closure : ca.Function
        (x, q) -> f, shape (m,)
    A : ca.Function
        (x, q) -> ∂f/∂x, shape (m, m)
    B : ca.Function
        (x, q) -> −∂f/∂q, shape (m, n)
    det_A : ca.Function
        (x, q) -> det A
    det_B : ca.Function
        (x, q) -> det B
    closure_bias : ca.Function
        (x, xd, q, qd) -> c with A ẍ + c = B q̈
    joint_velocity : ca.Function
        (x, xd, q) -> q̇ = B⁻¹ A ẋ
    joint_acceleration : ca.Function
        (x, xd, xdd, q) -> q̈
    platform_wrench : ca.Function
        (x, xd, xdd, q, qd, qdd) -> W_p
    joint_wrench : ca.Function
        (x, xd, xdd, q, qd, qdd) -> W_b
    wrench : ca.Function
        (x, xd, xdd, q, qd, qdd) -> W_p, W_b: both from one graph (what the planners
        compose, so that the parts the two share are built once)
    inertial_wrench : ca.Function
        (x, xd, xdd, q, qd, qdd, theta) -> W_p, W_b with the bodies' inertial
        parameters as the input ``theta`` (:attr:`Derivation.inertial_names`), so that
        other masses need no other code; a sub-assembly's calls inlined (CasADi's virtual
        machine pays for calls)
    inertial_wrench_calls : ca.Function
        The same with each sub-assembly copy one call of its Function: the form to compile
        (PAMINSA's C a fifth the size, half the compile); ``inertial_wrench`` itself
        without sub-assemblies
    inertial_mass_matrix : ca.Function
        (x, q, theta) -> M with ``theta`` as for ``inertial_wrench``: the simulation's
        (from the Lagrangian, the sub-assemblies' bodies listed one by one: through the
        calls of a sub-assembly's Function, ``∂W/∂z̈`` would take a derivative call per
        column and copy)
    inverse_dynamics : ca.Function
        (x, xd, xdd, q) -> qd, qdd, W_p, W_b, lambda, tau
    torque_rate : ca.Function
        (x, xd, xdd, xddd, q) -> dτ/dt along the motion
    mass_matrix : ca.Function
        (x, q) -> M, shape (m+n, m+n)
    dynamic_bias : ca.Function
        (x, xd, q, qd) -> h with W_z = M z̈ + h
    constraint_jacobian : ca.Function
        (x, q) -> G = [A, −B], shape (m, m+n)
    lagrangian : ca.Function
        (x, xd, q, qd) -> L
    energy : ca.Function
        (x, xd, q, qd) -> E = żᵀ ∂L/∂ż − L
    rate_to_twist : ca.Function
        (x) -> E(x), parameter rates to twist, shape (m, m)
    twist_jacobian : ca.Function
        (x, q) -> A_t = A E⁻¹, shape (m, m)
    mode_values : ca.Function | None
        (x, q) -> working-mode functions
    closed_form_ik : ca.Function | None
        (x) -> q, the declared closed form
    skeleton : ca.Function | None
        (x, q) -> polylines (P, 2 or 3) that draw the mechanism
    passive_joints : ca.Function
        (x, q) -> the declared passive-joint angles, rad, shape (p,); p = 0 (an empty
        column) when none are declared
    """

    closure: ca.Function
    A: ca.Function
    B: ca.Function
    det_A: ca.Function
    det_B: ca.Function
    closure_bias: ca.Function
    joint_velocity: ca.Function
    joint_acceleration: ca.Function
    platform_wrench: ca.Function
    joint_wrench: ca.Function
    wrench: ca.Function
    inertial_wrench: ca.Function
    inertial_wrench_calls: ca.Function
    inertial_mass_matrix: ca.Function
    inverse_dynamics: ca.Function
    torque_rate: ca.Function
    mass_matrix: ca.Function
    dynamic_bias: ca.Function
    constraint_jacobian: ca.Function
    lagrangian: ca.Function
    energy: ca.Function
    rate_to_twist: ca.Function
    twist_jacobian: ca.Function
    mode_values: ca.Function | None
    closed_form_ik: ca.Function | None
    skeleton: ca.Function | None
    passive_joints: ca.Function

    def __iter__(self):
        return (getattr(self, name) for name in self.__dataclass_fields__)


@dataclass(frozen=True)
class Derivation:
    """What :func:`derive` returns: the Functions and the names of what they list.

    Attributes
    ----------
    functions : MechanismFunctions
        The derived Functions.
    passive_joint_names : tuple of str
        Names of the rows of ``functions.passive_joints``, in order (length p).
    inertial_names, inertial_values : tuple
        The declared bodies' non-zero inertial parameters, ``"<body>.<parameter>"``
        (``mass``, ``I`` or ``I_xx`` …, body frame), and their values: the rows of
        ``functions.inertial_wrench``'s ``theta`` (empty for a declared Lagrangian).
    """

    functions: MechanismFunctions
    passive_joint_names: tuple[str, ...]
    inertial_names: tuple[str, ...] = ()
    inertial_values: tuple[float, ...] = ()


def derive(
    name: str,
    m: int,
    n: int,
    closure: Callable[[ca.SX, ca.SX], Sequence[Expression] | ca.SX],
    *,
    bodies: Callable[[ca.SX, ca.SX], Sequence[Body]] | None = None,
    lagrangian: Callable[[ca.SX, ca.SX, ca.SX, ca.SX], Expression] | None = None,
    gravity: Sequence[float] | None = None,
    potential: Callable[[ca.SX, ca.SX], Expression] | None = None,
    working_mode: WorkingMode | None = None,
    inverse_kinematics: Callable[[ca.SX], Sequence[Expression] | ca.SX] | None = None,
    rate_to_twist: Callable[[ca.SX], ca.SX] | None = None,
    skeleton: Callable[[ca.SX, ca.SX], Sequence[Sequence[Expression]]] | None = None,
    passive_joints: Callable[[ca.SX, ca.SX], Mapping[str, Expression]] | None = None,
) -> Derivation:
    """Derive the named CasADi Functions of a declaration, symbolically and once.

    Parameters
    ----------
    name : str
        The mechanism's label, used in messages.
    m, n : int
        Numbers of platform coordinates and of actuated joints.
    closure : callable
        ``closure(x, q)``: the m closure equations.
    bodies, lagrangian, gravity, potential, working_mode : optional
        The dynamic model (exactly one of ``bodies`` and ``lagrangian``) and the
        working mode, as described in :class:`optsing.Mechanism`.
    inverse_kinematics, rate_to_twist, skeleton, passive_joints : callable, optional
        The rest of the declaration, as described in :class:`optsing.Mechanism`.

    Returns
    -------
    Derivation

    Raises
    ------
    MechanismDeclarationError
        A declared expression has the wrong size (closure, Lagrangian, ``E(x)``,
        working-mode functions, closed-form inverse kinematics, passive joints).
    """
    x, xd, xdd = (ca.SX.sym(s, m) for s in ("x", "xd", "xdd"))
    q, qd, qdd = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
    z, zd, zdd = ca.vertcat(x, q), ca.vertcat(xd, qd), ca.vertcat(xdd, qdd)

    f = as_column(closure(x, q))
    if f.shape != (m, 1):
        raise MechanismDeclarationError(
            f"mechanism {name!r}: closure must return {m} equations, got {f.numel()}"
        )
    A = ca.jacobian(f, x)
    B = -ca.jacobian(f, q)
    # d/dt (A ẋ − B q̇) = A ẍ − B q̈ + c,   c = ∂(A ẋ − B q̇)/∂z · ż
    c = ca.jtimes(ca.mtimes(A, xd) - ca.mtimes(B, qd), z, zd)

    sums = lagrangian_sums(name, (x, xd, q, qd), bodies, lagrangian, gravity, potential)
    theta, inertial_names, inertial_values = sums.theta, sums.names, sums.values
    L = ca.substitute(sums.L, theta, ca.DM(inertial_values)) if inertial_names else sums.L
    # The wrench is derived once, with theta, and reduced once (ca.cse: PAMINSA's 38 537 SX
    # nodes to 23 026, 0.2 s), each sub-assembly's bodies once for all its copies; the
    # declared values substituted give the numeric one.
    # (the calls of sub-assemblies kept for what is compiled, inlined for what CasADi's
    # virtual machine evaluates)
    W_theta, W_inlined = assembled_wrench(sums, (x, xd, xdd, q, qd, qdd), gravity)
    W = ca.substitute(W_inlined, theta, ca.DM(inertial_values)) if inertial_names else W_inlined
    W_p, W_b = W[:m], W[m:]
    p = ca.gradient(L, zd)
    # M with theta, reduced once; the declared values substituted give the numeric one.
    M_theta = ca.cse(ca.jacobian(ca.gradient(sums.L, zd), zd))
    M = ca.substitute(M_theta, theta, ca.DM(inertial_values)) if inertial_names else M_theta
    h = ca.substitute(W, zdd, ca.DM.zeros(m + n))  # W at z̈ = 0
    energy = ca.dot(zd, p) - L
    G = ca.horzcat(A, -B)

    fn = ca.Function
    xq, xq_names = [x, q], ["x", "q"]
    state, state_names = [x, xd, q, qd], ["x", "xd", "q", "qd"]
    full, full_names = [x, xd, xdd, q, qd, qdd], ["x", "xd", "xdd", "q", "qd", "qdd"]
    F_A = fn("A", xq, [A], xq_names, ["A"])
    F_B = fn("B", xq, [B], xq_names, ["B"])
    F_c = fn("closure_bias", state, [c], state_names, ["c"])
    F_Wp = fn("platform_wrench", full, [W_p], full_names, ["W_p"])
    F_Wb = fn("joint_wrench", full, [W_b], full_names, ["W_b"])
    F_W = fn("wrench", full, [W_p, W_b], full_names, ["W_p", "W_b"])
    F_W_theta = fn("inertial_wrench", full + [theta], [W_inlined[:m], W_inlined[m:]],
                   full_names + ["theta"], ["W_p", "W_b"])
    F_W_calls = F_W_theta if W_theta is W_inlined else fn(
        "inertial_wrench_calls", full + [theta], [W_theta[:m], W_theta[m:]],
        full_names + ["theta"], ["W_p", "W_b"])
    F_M_theta = fn("inertial_mass_matrix", xq + [theta], [M_theta], xq_names + ["theta"], ["M"])

    # The composed quantities: linear solves in MX, so that they scale to 6 DOF.
    X, Xd, Xdd = (ca.MX.sym(s, m) for s in ("x", "xd", "xdd"))
    Q = ca.MX.sym("q", n)
    A_, B_ = F_A(X, Q), F_B(X, Q)
    Qd = ca.solve(B_, ca.mtimes(A_, Xd))
    Qdd = ca.solve(B_, ca.mtimes(A_, Xdd) + F_c(X, Xd, Q, Qd))
    Wp_, Wb_ = F_W(X, Xd, Xdd, Q, Qd, Qdd)
    lam = ca.solve(A_.T, Wp_)
    tau = Wb_ + ca.mtimes(B_.T, lam)
    Xddd = ca.MX.sym("xddd", m)
    tau_rate = ca.jtimes(tau, ca.vertcat(X, Xd, Xdd, Q), ca.vertcat(Xd, Xdd, Xddd, Qd))

    if rate_to_twist is None:
        E = ca.SX.eye(m)
    else:
        E = ca.SX(rate_to_twist(x))
        if E.shape != (m, m):
            raise MechanismDeclarationError(f"rate_to_twist must return a {m}x{m} matrix")
    F_E = fn("rate_to_twist", [x], [E], ["x"], ["E"])
    A_t = ca.solve(F_E(X).T, A_.T).T

    mode_values = None
    if working_mode is not None:
        values = as_column(working_mode.functions(x, q))
        if values.numel() != len(working_mode.signs):
            raise MechanismDeclarationError(
                f"working mode {working_mode.name!r}: {values.numel()} functions "
                f"but {len(working_mode.signs)} signs"
            )
        mode_values = fn("mode_values", xq, [values], xq_names, ["values"])
    closed_form = None
    if inverse_kinematics is not None:
        q_of_x = as_column(inverse_kinematics(x))
        if q_of_x.shape != (n, 1):
            raise MechanismDeclarationError(f"inverse_kinematics must return {n} joints")
        closed_form = fn("inverse_kinematics", [x], [q_of_x], ["x"], ["q"])
    drawing = None
    if skeleton is not None:
        lines = [ca.horzcat(*[as_column(point) for point in line]).T for line in skeleton(x, q)]
        drawing = fn("skeleton", xq, lines, xq_names, [f"line{k}" for k in range(len(lines))])
    passive_names, passive = _passive_joints(name, passive_joints, x, q)

    functions = MechanismFunctions(
        closure=fn("closure", xq, [f], xq_names, ["f"]),
        A=F_A,
        B=F_B,
        det_A=fn("det_A", xq, [ca.det(A)], xq_names, ["det_A"]),
        det_B=fn("det_B", xq, [ca.det(B)], xq_names, ["det_B"]),
        closure_bias=F_c,
        joint_velocity=fn("joint_velocity", [X, Xd, Q], [Qd], ["x", "xd", "q"], ["qd"]),
        joint_acceleration=fn(
            "joint_acceleration", [X, Xd, Xdd, Q], [Qdd], ["x", "xd", "xdd", "q"], ["qdd"]
        ),
        platform_wrench=F_Wp,
        joint_wrench=F_Wb,
        wrench=F_W,
        inertial_wrench=F_W_theta,
        inertial_wrench_calls=F_W_calls,
        inertial_mass_matrix=F_M_theta,
        inverse_dynamics=fn(
            "inverse_dynamics",
            [X, Xd, Xdd, Q],
            [Qd, Qdd, Wp_, Wb_, lam, tau],
            ["x", "xd", "xdd", "q"],
            ["qd", "qdd", "W_p", "W_b", "lambda", "tau"],
        ),
        torque_rate=fn(
            "torque_rate", [X, Xd, Xdd, Xddd, Q], [tau_rate],
            ["x", "xd", "xdd", "xddd", "q"], ["tau_rate"],
        ),
        mass_matrix=fn("mass_matrix", xq, [M], xq_names, ["M"]),
        dynamic_bias=fn("dynamic_bias", state, [h], state_names, ["h"]),
        constraint_jacobian=fn("constraint_jacobian", xq, [G], xq_names, ["G"]),
        lagrangian=fn("lagrangian", state, [L], state_names, ["L"]),
        energy=fn("energy", state, [ca.cse(energy)], state_names, ["E"]),
        rate_to_twist=F_E,
        twist_jacobian=fn("twist_jacobian", [X, Q], [A_t], ["x", "q"], ["A_t"]),
        mode_values=mode_values,
        closed_form_ik=closed_form,
        skeleton=drawing,
        passive_joints=passive,
    )
    return Derivation(functions=functions, passive_joint_names=passive_names,
                      inertial_names=inertial_names, inertial_values=inertial_values)


def _passive_joints(name, declaration, x, q) -> tuple[tuple[str, ...], ca.Function]:
    """Names and the Function ``(x, q) → column`` of the declared passive-joint angles."""
    where = f"mechanism {name!r}: passive_joints"
    if declaration is not None and not callable(declaration):
        raise MechanismDeclarationError(f"{where} must be a callable (x, q) -> mapping")
    named = {} if declaration is None else declaration(x, q)
    if not isinstance(named, Mapping):
        raise MechanismDeclarationError(
            f"{where} must return a mapping of names to scalar CasADi expressions of (x, q), "
            f"got {type(named).__name__}"
        )
    names, rows = [], []
    for joint, value in named.items():
        if not isinstance(joint, str) or not joint:
            raise MechanismDeclarationError(
                f"{where}: names must be non-empty strings, got {joint!r}"
            )
        try:
            expr = as_column(value)
        except (NotImplementedError, TypeError, ValueError, RuntimeError):
            raise MechanismDeclarationError(
                f"{where}: {joint!r} is not a CasADi expression (got {type(value).__name__})"
            ) from None
        if expr.numel() != 1:
            shape = "x".join(str(d) for d in getattr(value, "shape", (expr.numel(),)))
            raise MechanismDeclarationError(
                f"{where}: {joint!r} must be a scalar expression, got {expr.numel()} entries "
                f"(shape {shape})"
            )
        names.append(joint)
        rows.append(ca.reshape(expr, 1, 1))
    column = ca.vertcat(*rows) if rows else ca.SX(0, 1)
    try:
        function = ca.Function("passive_joints", [x, q], [column], ["x", "q"], ["passive"])
    except RuntimeError as error:
        raise MechanismDeclarationError(
            f"{where}: the expressions must depend on x and q only ({error})"
        ) from None
    return tuple(names), function


def build_newton(closure: ca.Function) -> ca.Function:
    """Newton's method on the closure: ``(x0 = q seed, p = x) → q`` with ``f(x, q) = 0``.

    Parameters
    ----------
    closure : casadi.Function
        ``(x, q) → f``, as :attr:`MechanismFunctions.closure`.

    Returns
    -------
    casadi.Function
        A rootfinder that does not raise on failure: check ``stats()["success"]``.
    """
    x = ca.SX.sym("x", closure.size1_in(0))
    q = ca.SX.sym("q", closure.size1_in(1))
    f = closure(x, q)
    return ca.rootfinder(
        "newton_ik",
        "newton",
        {"x": q, "p": x, "g": f},
        {"error_on_fail": False, "abstol": 1e-12, "max_iter": 50},
    )


def evaluate(function: ca.Function, *args, kind: str = "vector", all_outputs: bool = False):
    """Call a CasADi Function on one point (1-D inputs) or a batch (2-D inputs, rows).

    ``kind`` says what every output is: ``"scalar"`` (a float, or shape (N,)),
    ``"vector"`` (shape (k,) or (N, k)) or ``"matrix"`` (shape (r, c) or (N, r, c)).
    A 1-D input beside 2-D ones is the same for every row (a single number fills a vector
    input); a matrix input is given as its column-major values. The values go to and from
    CasADi through numpy's memory (:func:`_batch`), not through ``DM``.
    """
    if len(args) != function.n_in():
        raise ValueError(f"{function.name()} takes {function.n_in()} inputs, got {len(args)}")
    arrays = [np.ascontiguousarray(a, dtype=float) for a in args]
    if any(a.ndim > 2 for a in arrays):
        raise ValueError(f"{function.name()}: inputs are a point (1-D) or rows of points (2-D)")
    arrays = [np.full(function.nnz_in(k), a.item()) if a.size == 1 != function.nnz_in(k) else a
              for k, a in enumerate(arrays)]  # (a number filling a vector input)
    batch = [a.shape[0] for a in arrays if a.ndim == 2]
    N = max(batch) if batch else None
    if N == 0:  # no rows: nothing to evaluate
        return _shaped(function, [np.zeros(0)] * function.n_out(), 0, kind, all_outputs)
    shared = tuple(k for k, a in enumerate(arrays) if a.ndim < 2 or (a.shape[0] == 1 and N > 1))
    raw = _batch(function, _chunk(N or 1), shared if N is not None else ())(arrays, N or 1)
    return _shaped(function, raw, N, kind, all_outputs)


def _shaped(function: ca.Function, raw, N: int | None, kind: str, all_outputs: bool):
    """:func:`evaluate`'s outputs from their flat values (``N`` rows, or one point)."""
    shaped = []
    for k, value in enumerate(raw):
        rows, cols = function.size_out(k)
        value = value.reshape(1 if N is None else N, cols, rows).transpose(0, 2, 1)
        if kind == "scalar":
            value = value.reshape(-1)
        elif kind == "vector":
            value = value.reshape(value.shape[0], -1)
        shaped.append(value if N is not None else (float(value[0]) if kind == "scalar" else value[0]))
    return shaped if all_outputs else shaped[0]


#: Per thread (a buffer is one call's memory): ``(function, chunk, shared) -> _Batch``,
#: the most recently used last; an entry keeps its Function (and a compiled one's library)
#: alive until it is evicted.
_BATCHES = threading.local()
#: How many mapped Functions each thread keeps.
_BATCHES_KEPT = 64
#: The largest mapped width: a map's construction costs about 0.3 µs per column, so a
#: batch of 62 500 poses goes through one 3907-wide map 16 times (the last chunk padded
#: by a few rows), not a map of its own.
_CHUNK = 4096


def _chunk(n: int) -> int:
    """The mapped width for ``n`` rows: ``n`` itself up to :data:`_CHUNK`, then the width
    that cuts them into the fewest chunks of at most :data:`_CHUNK` rows, the last padded
    by fewer rows than there are chunks (4097 rows: two chunks of 2049, not 8192 rows)."""
    chunks = -(-n // _CHUNK)
    return -(-n // chunks)


def _batch(function: ca.Function, width: int, shared: tuple[int, ...]) -> "_Batch":
    """``function`` mapped over ``width`` columns (the ``shared`` inputs not repeated), with
    its buffer: made once per thread for each such triple, then reused."""
    cache = getattr(_BATCHES, "entries", None)
    if cache is None:
        cache = _BATCHES.entries = OrderedDict()
    key = (id(function), width, shared)
    entry = cache.get(key)
    if entry is None:  # (the entry holds the Function: its id is not reused meanwhile)
        entry = cache[key] = _Batch(function, width, shared)
        while len(cache) > _BATCHES_KEPT:
            cache.popitem(last=False)
    cache.move_to_end(key)
    return entry


class _Batch:
    """One Function mapped over ``width`` columns, called on numpy arrays through a CasADi
    ``FunctionBuffer``: rows of a C-ordered ``(n, k)`` array are the columns CasADi reads,
    ``width`` rows at a time (the last chunk padded with the last row), and each output is
    written straight into a numpy array (its nonzeros, scattered into a dense one when the
    output is sparse)."""

    def __init__(self, function: ca.Function, width: int, shared: tuple[int, ...]):
        self.function, self.width, self.shared = function, width, shared
        mapped = function if width == 1 else function.map(
            f"{function.name()}_batch", "serial", width, list(shared), [])
        self.buffer, self.run = mapped.buffer()
        self.sizes = [function.numel_out(k) for k in range(function.n_out())]
        self.nonzeros = [None if function.sparsity_out(k).is_dense()
                         else np.asarray(function.sparsity_out(k).find(), dtype=np.intp)
                         for k in range(function.n_out())]
        self.inputs = [function.nnz_in(k) for k in range(function.n_in())]
        if any(not function.sparsity_in(k).is_dense() for k in range(function.n_in())):
            raise ValueError(f"{function.name()}: sparse inputs are not supported")

    def __call__(self, arrays: Sequence[np.ndarray], n: int) -> list[np.ndarray]:
        chunks = -(-n // self.width)
        padded = chunks * self.width
        inputs = []
        for k, a in enumerate(arrays):
            values = a.reshape(-1)
            if k not in self.shared:
                if a.size != self.inputs[k] * n:
                    raise ValueError(f"{self.function.name()}: input {k} has {a.size} values, "
                                     f"expected {self.inputs[k] * n}")
                if padded > n:
                    values = np.concatenate([values, np.tile(values[-self.inputs[k]:], padded - n)])
            elif a.size != self.inputs[k]:
                raise ValueError(f"{self.function.name()}: input {k} has {a.size} values, "
                                 f"expected {self.inputs[k]}")
            inputs.append(values)
        nnz = [size if rows is None else rows.size for size, rows in zip(self.sizes, self.nonzeros)]
        outputs = [np.empty(padded * count) for count in nnz]
        for k in self.shared:  # the same for every chunk
            self.buffer.set_arg(k, memoryview(inputs[k]))
        for c in range(chunks):
            for k, values in enumerate(inputs):
                if k not in self.shared:
                    step = self.inputs[k] * self.width
                    self.buffer.set_arg(k, memoryview(values[c * step:(c + 1) * step]))
            for k, out in enumerate(outputs):
                step = nnz[k] * self.width
                self.buffer.set_res(k, memoryview(out[c * step:(c + 1) * step]))
            self.run()
            if self.buffer.ret() != 0:
                raise RuntimeError(f"{self.function.name()}: evaluation failed "
                                   f"(return code {self.buffer.ret()})")
        result = []
        for k, rows in enumerate(self.nonzeros):
            out = outputs[k][: n * nnz[k]]
            if rows is not None:
                dense = np.zeros((n, self.sizes[k]))
                dense[:, rows] = out.reshape(n, -1)
                out = dense
            result.append(out)
        return result
