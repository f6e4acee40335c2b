"""The fixed-path planner's node Functions, made once per mechanism, path and form.

:class:`PathNodes` holds what :class:`~optsing.ocp.path.PathOcp` evaluates at its nodes:
the node torque in the point and λ forms, the joints' rates, the crossing node's
condition and one-sided torque, and the Functions that give a crossing's data. They are
symbolic in the path parameter, with the inertial parameters θ and the crossings' data as
inputs: nothing in them depends on the limits, the node grid, the crossings found or the
objective. :func:`path_nodes` therefore keeps them for the process, per mechanism, path
and form: a later plan on the same mechanism and path (another limit, a back-off round,
a sweep from Python) reuses them, and with them the derivatives CasADi has made of them,
which each Function keeps (the 5R's IPOPT set-up 12.6 → 7.5 ms). An entry goes with its
mechanism or its path.

No ``ca.cse`` on the composed graphs: the derived Functions are already reduced, and on
PAMINSA each pass took 0.16 s for 0.2 % fewer nodes.
"""

from __future__ import annotations

import weakref
from functools import cached_property
from typing import Sequence

import casadi as ca
import numpy as np

from ..errors import InputError
from ..mechanism import Mechanism
from ..singularity import PathModel
from ..trajectory import GeometricPath
from .transcription import advance, node_function

__all__ = ["CROSSING_DATA", "PathNodes", "path_nodes", "clear", "crossing_function", "crossing_data"]

#: The crossing Function's data inputs, in order (m, n: platform coordinates and drives).
CROSSING_DATA = ("a_p", "b_p", "c_p", "da_p", "db_p", "dc_p", "a_b", "b_b", "c_b", "A", "dA",
                 "B", "t_s", "u", "pinv_AT")


class PathNodes:
    """The node Functions of one path of one mechanism (see the module).

    Attributes
    ----------
    path_model : PathModel
        Its symbols ``s, sd, sdd, theta`` are the Functions' inputs.
    functions : dict of str to casadi.Function
        ``node_kinematics`` ``(s, sd, sdd) → (q̇; q̈)``; ``point`` ``(s, sd, sdd, theta) →
        τ``; ``lambda`` ``(s, sd, sdd, lam, theta) → (τ, Aᵀλ − W_p)``; ``crossing`` (see
        :func:`crossing_function`); with a torque-rate limit, ``interval_rate`` ``(s, sd,
        sdd, jerk, h, theta) → [τ̇ at the start, τ̇ at the end]``.
    rows : int
        Rows of A (the platform's m; a descriptor mechanism's k passive joints).
    """

    def __init__(self, path_model: PathModel, functions: dict[str, ca.Function], rows: int) -> None:
        self.path_model, self.functions, self.rows = path_model, functions, rows

    @cached_property
    def crossing_functions(self) -> tuple[ca.Function, ca.Function]:
        """``(s, theta) →`` the path's data at a crossing, and ``(s, sd, sdd, theta) →
        (W_p, W_b)`` to check their form (:func:`crossing_data`); made when a path first
        has a crossing."""
        model = self.path_model
        s, theta = model.s, model.theta
        a_p, b_p, c_p, a_b, b_b, c_b, A_vec, B_vec = model.coefficients(s, theta)[:8]
        m, n = a_p.numel(), a_b.numel()
        A, B = ca.reshape(A_vec, m, m), ca.reshape(B_vec, m, n)
        at = ca.Function("at_crossing", [s, theta], [
            a_p, b_p, c_p, ca.jacobian(a_p, s), ca.jacobian(b_p, s), ca.jacobian(c_p, s),
            a_b, b_b, c_b, A, ca.reshape(ca.jacobian(ca.vec(A), s), m, m), B])
        return at, ca.Function("W_at", [s, model.sd, model.sdd, theta], [model.W_p, model.W_b])


#: (id(mechanism), id(path), compiled form, torque rate) → (the two, weakly; the nodes;
#: the finalizers that forget the entry when either goes).
_KEPT: dict[tuple[int, int, bool, bool],
            tuple[weakref.ref, weakref.ref, PathNodes, tuple[weakref.finalize, ...]]] = {}


def path_nodes(mechanism: Mechanism, path: GeometricPath, compiled_form: bool = False,
               torque_rate: bool = False) -> PathNodes:
    """The node Functions of ``path`` for ``mechanism``, made the first time they are asked
    for in this process (``compiled_form``: built for a caller that compiles them, see
    :class:`~optsing.singularity.PathModel`; ``torque_rate``: with ``interval_rate``).
    A path is a value: one changed in place after a plan on it would be planned on its
    old node Functions."""
    key = (id(mechanism), id(path), bool(compiled_form), bool(torque_rate))
    kept = _KEPT.get(key)
    if kept is not None and kept[0]() is mechanism and kept[1]() is path:
        return kept[2]
    nodes = _build(mechanism, path, compiled_form, torque_rate)
    try:
        refs = (weakref.ref(mechanism), weakref.ref(path))
    except TypeError:  # an object that cannot be referred to weakly: not kept
        return nodes
    _forget(key)
    _KEPT[key] = (*refs, nodes, tuple(weakref.finalize(owner, _forget, key)
                                      for owner in (mechanism, path)))
    return nodes


def _forget(key) -> None:
    """Drop an entry, and the finalizer of the owner that still lives."""
    kept = _KEPT.pop(key, None)
    if kept is not None:
        for finalizer in kept[3]:
            finalizer.detach()


def clear() -> None:
    """Forget every entry (a benchmark's "first plan in a process")."""
    for key in list(_KEPT):
        _forget(key)


def _build(mechanism: Mechanism, path: GeometricPath, compiled_form: bool,
           torque_rate: bool) -> PathNodes:
    path_model = PathModel(mechanism, path, compiled_form=compiled_form)
    s, sd, sdd, theta = path_model.s, path_model.sd, path_model.sdd, path_model.theta
    kind = type(s)  # SX, or MX where the joints are an implicit function of s
    jerk, h = kind.sym("jerk"), kind.sym("h")
    rows = path_model.A.size1()
    lam = kind.sym("lam", rows)
    W_p, W_b, A, B = path_model.W_p, path_model.W_b, path_model.A, path_model.B
    tau_point = W_b + ca.mtimes(B.T, ca.solve(A.T, W_p))
    functions = {
        "node_kinematics": ca.Function("kinematics", [s, sd, sdd],
                                       [ca.vertcat(path_model.qd, path_model.qdd)]),
        "point": node_function("node_point", [s, sd, sdd, theta], [tau_point], 1),
        # τ in the λ-form, at the nodes (ConditionForm.LAMBDA) and inside the marked
        # intervals, which may touch the locus, where A⁻ᵀ would blow up.
        "lambda": node_function("node_lambda", [s, sd, sdd, lam, theta], [
            W_b + ca.mtimes(B.T, lam), ca.mtimes(A.T, lam) - W_p], 1),
        "crossing": crossing_function(rows, mechanism.n),
    }
    if torque_rate:  # τ̇ at both ends of an interval, its jerk
        rate = node_function("rate", [s, sd, sdd, jerk, theta], [ca.jtimes(
            tau_point, ca.vertcat(s, sd, sdd), ca.vertcat(sd, sdd, jerk))], 1)
        functions["interval_rate"] = node_function(
            "interval_rate", [s, sd, sdd, jerk, h, theta], [ca.cse(ca.horzcat(
                rate(s, sd, sdd, jerk, theta),
                rate(*advance(s, sd, sdd, jerk, h), jerk, theta)))], 1)
    return PathNodes(path_model, functions, rows)


def crossing_function(m: int, n: int) -> ca.Function:
    """The condition and L'Hôpital's one-sided torque at a crossing node (module doc), as
    a function of the node's ``ṡ, s̈`` and the interval's jerk, with the path's data at
    ``s*`` as inputs.

    The node's ``s`` is fixed to ``s*`` (on the locus), and along a path ``W = a(s) s̈ +
    b(s) ṡ² + c(s)`` exactly, so ``Ẇ_p = (a_p' s̈ + b_p' ṡ² + c_p') ṡ + 2 b_p ṡ s̈ + a_p s⃛``
    and ``Ȧ = A'(s*) ṡ``: a polynomial in three numbers, whatever the robot. (Composed
    from the robot's graph instead, PAMINSA's was 64 591 SX nodes, whose Hessian took
    1.1 s to build at every IPOPT set-up and was evaluated interpreted at every
    iteration.)
    """
    sd, sdd, jerk = ca.SX.sym("sd"), ca.SX.sym("sdd"), ca.SX.sym("jerk")
    shapes = {"a_b": (n, 1), "b_b": (n, 1), "c_b": (n, 1), "A": (m, m), "dA": (m, m),
              "B": (m, n), "pinv_AT": (m, m)}
    data = {k: ca.SX.sym(k, *shapes.get(k, (m, 1))) for k in CROSSING_DATA}
    d = data
    W_p = d["a_p"] * sdd + d["b_p"] * sd**2 + d["c_p"]
    W_p_dot = ((d["da_p"] * sdd + d["db_p"] * sd**2 + d["dc_p"]) * sd
               + 2 * d["b_p"] * sd * sdd + d["a_p"] * jerk)
    W_b = d["a_b"] * sdd + d["b_b"] * sd**2 + d["c_b"]
    A_dot = d["dA"] * sd
    lam0 = ca.mtimes(d["pinv_AT"], W_p)
    t_s, u = d["t_s"], d["u"]
    mu = (ca.dot(t_s, W_p_dot) - ca.dot(t_s, ca.mtimes(A_dot.T, lam0))) / ca.dot(
        t_s, ca.mtimes(A_dot.T, u))
    return node_function("crossing", [sd, sdd, jerk, *data.values()],
                         [ca.dot(t_s, W_p), W_b + ca.mtimes(d["B"].T, lam0 + mu * u)],
                         len(data))


def crossing_data(nodes: PathNodes, crossings: Sequence[float]) -> list[list[ca.DM]]:
    """Per crossing ``s*``, the path's data for :func:`crossing_function` (with the path
    model's inertial parameters) and its null vectors ``t_s`` (right), ``u`` (left)."""
    if not crossings:
        return []
    model = nodes.path_model
    at, wrench = nodes.crossing_functions
    data = []
    for s_star in crossings:
        values = [np.asarray(v, dtype=float) for v in at(s_star, model.theta_values)]
        # The form above holds for a kinetic energy quadratic in the velocities (every
        # body declaration, and L = T − V of the shipped robots): checked, at ṡ = 2, s̈ = 3.
        for got, (a, b, c) in zip(wrench(s_star, 2.0, 3.0, model.theta_values),
                                  (values[0:3], values[6:9])):
            expected = 3.0 * a + 4.0 * b + c
            if not np.allclose(np.asarray(got, float), expected, rtol=1e-9,
                               atol=1e-9 * max(1.0, np.abs(expected).max())):
                raise InputError("the crossing's torque formula needs a kinetic energy quadratic "
                                 "in the velocities (W = a(s) s̈ + b(s) ṡ² + c(s) along the "
                                 "path); the declared Lagrangian is not")
        U, S, Vt = np.linalg.svd(values[9])
        pinv_AT = U[:, :-1] @ np.diag(1.0 / S[:-1]) @ Vt[:-1, :]
        data.append([ca.DM(v) for v in (*values, Vt[-1], U[:, -1], pinv_AT)])
    return data
