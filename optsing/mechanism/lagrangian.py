"""The Lagrangian of a declaration's bodies and Lagrange's wrench from it.

:func:`lagrangian_sums` sums ``L = T − V`` over the declared bodies (a
:class:`~optsing.mechanism.bodies.SubAssembly`'s copies listed body by body) with their
non-zero inertial parameters as the symbols ``theta``; :func:`wrench` is
``W = d/dt ∂L/∂ż − ∂L/∂z``; :func:`assembled_wrench` is the same ``W`` with each kind of
sub-assembly derived once, as one Function called per copy (:func:`copy_wrench`).
:mod:`optsing.mechanism.derive` and the descriptor form build on them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import MechanismDeclarationError
from .bodies import SubAssembly

__all__ = ["LagrangianSums", "lagrangian_sums", "assembled_wrench", "copy_wrench", "wrench",
           "COPY_OPTIONS"]


@dataclass(frozen=True)
class LagrangianSums:
    """What :func:`lagrangian_sums` returns. ``L`` is an expression of ``x, ẋ, q, q̇`` and
    ``theta`` (shape (P, 1); P = 0 for a declared Lagrangian); ``rest`` the part of it
    that is not in a :class:`SubAssembly`, ``copies`` each copy with the first row of its
    parameters in ``theta``; ``names`` (``"<body>.<parameter>"``) and ``values`` the
    parameters' names and declared values."""

    L: ca.SX
    rest: ca.SX
    theta: ca.SX
    names: tuple[str, ...]
    values: tuple[float, ...]
    copies: tuple[tuple[SubAssembly, int], ...] = ()


def lagrangian_sums(name, symbols, bodies, lagrangian, gravity, potential) -> LagrangianSums:
    """``L = T − V`` from the declared Lagrangian, or summed over the declared bodies (a
    sub-assembly's listed body by body) with their non-zero inertial parameters as the
    symbols ``theta``."""
    x, xd, q, qd = symbols
    if lagrangian is not None:
        L = ca.SX(lagrangian(x, xd, q, qd))
        if L.numel() != 1:
            raise MechanismDeclarationError(f"mechanism {name!r}: the Lagrangian must be scalar")
        return LagrangianSums(L, L, ca.SX(0, 1), (), ())
    z, zd = ca.vertcat(x, q), ca.vertcat(xd, qd)
    g = None if gravity is None else ca.DM(np.asarray(gravity, float).ravel())

    def velocity_of(expr: ca.SX) -> ca.SX:
        return ca.jtimes(expr, z, zd)

    body_list, owner, first = [], [], {}  # owner: a body's copy or None; first: copies' bodies
    for item in bodies(x, q):
        if isinstance(item, SubAssembly):
            if any(item.name == c.name for c in first.values()):
                raise MechanismDeclarationError(
                    f"mechanism {name!r}: two sub-assemblies are named {item.name!r}")
            expanded = item.expanded(x, q)
            first[len(body_list)] = item
            body_list += expanded
            owner += [item] * len(expanded)
        else:
            body_list.append(item)
            owner.append(None)
    if not body_list:
        raise MechanismDeclarationError(f"mechanism {name!r}: no bodies declared")
    labels = [body.name or f"body{k}" for k, body in enumerate(body_list)]
    labels = [label if labels.count(label) == 1 else f"{label}#{k}"
              for k, label in enumerate(labels)]
    declared = [body.inertial() for body in body_list]
    names = [f"{label}.{parameter}" for label, pairs in zip(labels, declared)
             for parameter, _ in pairs]
    values = [value for pairs in declared for _, value in pairs]
    theta = ca.SX.sym("theta", len(names))
    T, T_rest = ca.SX(0), ca.SX(0)
    V = ca.SX(0) if potential is None else ca.SX(potential(x, q))
    V_rest = V
    copies, k = [], 0
    for b, (body, pairs, copy) in enumerate(zip(body_list, declared, owner)):
        if b in first:
            copies.append((first[b], k))
        own = {parameter: theta[k + i] for i, (parameter, _) in enumerate(pairs)}
        k += len(pairs)
        body = body.with_inertial(own)
        kinetic, weight = body.kinetic_energy(velocity_of), body.potential_energy(g)
        T, V = T + kinetic, V + weight
        if copy is None:
            T_rest, V_rest = T_rest + kinetic, V_rest + weight
    return LagrangianSums(T - V, T_rest - V_rest, theta, tuple(names), tuple(values), tuple(copies))


def assembled_wrench(sums: LagrangianSums, symbols, gravity) -> tuple[ca.SX, ca.SX]:
    """``W`` (with ``theta``) as the rest's wrench plus one call per sub-assembly copy of
    its wrench Function, built once per distinct ``bodies`` callable
    (:class:`SubAssembly`): PAMINSA's three pantographs are one Function of 8 071 SX
    nodes called three times, where inlined its wrench took 24 230.

    Returns ``(calls, inlined)``: the first for what is compiled (its C a fifth the size),
    the second, the same expressions with the calls inlined, for what is evaluated by
    CasADi's virtual machine (where the calls cost: PAMINSA's wrench on 4081 points 452 ms
    through them, 341 ms inlined). Without sub-assemblies the two are one."""
    x, xd, xdd, q, qd, qdd = symbols
    W = wrench(sums.rest, ca.vertcat(x, q), ca.vertcat(xd, qd), ca.vertcat(xdd, qdd))
    if not sums.copies:
        W = ca.cse(W)
        return W, W
    return tuple(ca.cse(ca.vertcat(sum(p[1:], p[0]), *[sum(t[1:], t[0]) for t in rows]))
                 for p, rows in _copies_added(sums, symbols, gravity, W))


def _copies_added(sums: LagrangianSums, symbols, gravity, W):
    """The platform's and each joint's terms of ``W`` (the rest's) with every copy's added,
    once through calls and once inlined: ``((platform, joints), (platform, joints))``."""
    x, xd, xdd, q, qd, qdd = symbols
    m, n = x.numel(), q.numel()
    forms = [([W[:m]], [[W[m + j]] for j in range(n)]) for _ in range(2)]
    built: dict[tuple, tuple[ca.Function, ca.Function, tuple[str, ...]]] = {}
    for copy, start in sums.copies:
        key = (copy.bodies, len(copy.joints), len(copy.constants))
        if key not in built:
            built[key] = copy_wrench(copy, m, gravity, len(built))
        *functions, kinds = built[key]
        rows = len(kinds)
        if tuple(label.rsplit(".", 1)[1] for label in sums.names[start:start + rows]) != kinds:
            raise MechanismDeclarationError(
                f"sub-assembly {copy.name!r}: its bodies' inertial parameters differ from those "
                "of the other copies of the same bodies")
        j = list(copy.joints)
        for F, (platform, joints) in zip(functions, forms):
            w = F(x, xd, xdd, q[j], qd[j], qdd[j], ca.DM(list(copy.constants)),
                  sums.theta[start:start + rows])
            platform.append(w[:m])
            for r, joint in enumerate(j):
                joints[joint].append(w[m + r])
    return forms


#: SX options of a sub-assembly's wrench Function: never inlined into its callers, and its
#: derivatives to the second order (an exact Hessian's) reduced as they are made
#: (PAMINSA's pantograph reverse over reverse: 70 934 SX nodes, 46 512 reduced).
COPY_OPTIONS = {"never_inline": True, "cse": True,
                "der_options": {"cse": True, "der_options": {"cse": True}}}


def copy_wrench(copy: SubAssembly, m: int, gravity, index: int):
    """``(x, xd, xdd, q, qd, qdd, constants, theta) → W`` (shape (m + k,)) of the bodies of
    one sub-assembly copy, in its own coordinates ``(x, q)``: never inlined, and the same
    Function inlined where it is called; and the kinds of its inertial parameters
    ``theta`` in their order (``("mass", "I_zz", …)``)."""
    k, c = len(copy.joints), len(copy.constants)
    x, xd, xdd = (ca.SX.sym(s, m) for s in ("x", "xd", "xdd"))
    q, qd, qdd = (ca.SX.sym(s, k) for s in ("q", "qd", "qdd"))
    constants = ca.SX.sym("constants", c)
    listed = copy.declared(x, q, constants)
    sums = lagrangian_sums(copy.name, (x, xd, q, qd), lambda *_: listed, None, gravity, None)
    W = wrench(sums.L, ca.vertcat(x, q), ca.vertcat(xd, qd), ca.vertcat(xdd, qdd))
    # (CasADi's names: a letter first, then letters, digits and single underscores)
    label = re.sub(r"_+", "_", re.sub(r"\W", "_", getattr(copy.bodies, "__name__", ""))).strip("_")
    inputs, W = [x, xd, xdd, q, qd, qdd, constants, sums.theta], ca.cse(W)
    names = ["x", "xd", "xdd", "q", "qd", "qdd", "constants", "theta"]
    try:
        F = ca.Function(f"sub_assembly{index}_{label or 'bodies'}", inputs, [W], names, ["W"],
                        {**COPY_OPTIONS, "is_diff_in": [True] * 6 + [False, True]})
    except RuntimeError as error:
        free = re.search(r"variables (\[.*?\]) are free", str(error))
        if free is None:
            raise
        raise MechanismDeclarationError(
            f"sub-assembly {copy.name!r}: its bodies depend on symbols other than its own x, q "
            f"and constants: {free.group(1)}") from None
    inlined = ca.Function(f"{F.name()}_inlined", inputs, [W], names, ["W"])
    return F, inlined, tuple(name.rsplit(".", 1)[1] for name in sums.names)


def wrench(L: ca.SX, z: ca.SX, zd: ca.SX, zdd: ca.SX) -> ca.SX:
    """Lagrange's ``W = d/dt ∂L/∂ż − ∂L/∂z = M z̈ + h``, with ``M z̈`` as a forward
    product (one directional derivative of ``∂L/∂ż``, not the m+n columns of ``M``):
    PAMINSA's wrenches take 23 026 SX nodes this way, 38 859 through ``M`` (8 204 with its
    pantographs one Function, :func:`assembled_wrench`)."""
    p = ca.gradient(L, zd)
    return ca.jtimes(p, zd, zdd) + ca.jtimes(p, z, zd) - ca.gradient(L, z)
