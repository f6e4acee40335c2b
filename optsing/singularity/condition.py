"""The condition ``t_sᵀ W_p = 0`` at a Type-2 pose: along a path (``α s̈ + β ṡ² + γ``),
for any motion through a pose (paper eqs. 28, 51), and the symbolic path model the
planners build it from."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from ..compiled import CompileRecord, compiled
from ..errors import InputError
from ..mechanism import Mechanism
from ..mechanism.derive import evaluate
from ..trajectory import GeometricPath
from .locus import _orient, null_direction

__all__ = ["condition_residual", "PathSample", "path_sample", "path_wrench_coefficients",
           "PathCondition", "path_condition", "PointCondition", "point_condition", "PathModel"]


def condition_residual(mechanism: Mechanism, x, xd, xdd, q, t_s=None) -> float:
    """``t_sᵀ W_p`` at a pose and motion (joint rates from the closure).

    Parameters
    ----------
    mechanism : Mechanism
    x, xd, xdd : array_like
        Platform pose, velocity and acceleration. Shape (m,).
    q : array_like
        Joints. Shape (n,).
    t_s : array_like, optional
        Direction; default :func:`null_direction` at ``(x, q)``.
    """
    if t_s is None:
        t_s, _ = null_direction(mechanism, x, q)
    qd = mechanism.joint_velocity(x, xd, q)
    qdd = mechanism.joint_acceleration(x, xd, xdd, q)
    return float(np.dot(t_s, mechanism.platform_wrench(x, xd, xdd, q, qd, qdd)))


@dataclass(frozen=True)
class PathSample:
    """A path's pose, joints and their first two ``s``-derivatives at one ``s``.

    Attributes
    ----------
    s : float
    x, dx, ddx : ndarray
        ``x(s)``, ``x'(s)``, ``x''(s)``. Shape (m,).
    q, dq, ddq : ndarray
        ``q(s)``, ``q'(s)``, ``q''(s)`` from the closure. Shape (n,).
    """

    s: float
    x: np.ndarray
    dx: np.ndarray
    ddx: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def path_sample(mechanism: Mechanism, path: GeometricPath, s: float, q=None) -> PathSample:
    """Pose and joints along a path with their ``s``-derivatives (``ṡ = 1``, ``s̈ = 0``)."""
    x, dx, ddx = (np.asarray(path(s, k), dtype=float) for k in range(3))
    q = mechanism.inverse_kinematics(x) if q is None else np.asarray(q, dtype=float)
    dq = mechanism.joint_velocity(x, dx, q)
    ddq = mechanism.joint_acceleration(x, dx, ddx, q)
    return PathSample(float(s), x, dx, ddx, q, dq, ddq)


def path_wrench_coefficients(
    mechanism: Mechanism, sample: PathSample
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a_p, b_p, c_p)`` with ``W_p = a_p s̈ + b_p ṡ² + c_p`` at a path sample.

    Exact when ``W_p`` is linear in ``(ẍ, q̈)`` and quadratic in ``(ẋ, q̇)`` (a kinetic
    energy quadratic in the velocities: every body-built Lagrangian; checked, an
    :class:`InputError` otherwise), and along a
    path ``ẋ = x' ṡ``, ``ẍ = x'' ṡ² + x' s̈`` (likewise for ``q``); so three
    evaluations of ``W_p`` at ``(ṡ, s̈) = (0, 0), (0, 1), (1, 0)`` give the three.
    Shapes (m,) each.
    """

    def wrench(sd: float, sdd: float) -> np.ndarray:
        return mechanism.platform_wrench(
            sample.x,
            sample.dx * sd,
            sample.ddx * sd**2 + sample.dx * sdd,
            sample.q,
            sample.dq * sd,
            sample.ddq * sd**2 + sample.dq * sdd,
        )

    c = wrench(0.0, 0.0)
    forward, backward = wrench(1.0, 0.0), wrench(-1.0, 0.0)
    if not np.allclose(forward, backward, rtol=1e-9, atol=1e-12 * (1.0 + np.abs(forward).max())):
        raise InputError(
            "the platform wrench is not even in the velocities (the Lagrangian has terms "
            "linear in them): the path condition is not of the form α s̈ + β ṡ² + γ"
        )
    return wrench(0.0, 1.0) - c, forward - c, c


@dataclass(frozen=True)
class PathCondition:
    """The condition ``α s̈ + β ṡ² + γ = 0`` at a crossing ``s`` of a path.

    Attributes
    ----------
    s : float
    x, q : ndarray
        Pose and joints at the crossing.
    t_s : ndarray
        The direction the coefficients are reported for (unit, largest component
        positive). Shape (m,).
    alpha, beta, gamma : float
        Units of a platform force times the path's ``x'`` units (N for a path in m).
    """

    s: float
    x: np.ndarray
    q: np.ndarray
    t_s: np.ndarray
    alpha: float
    beta: float
    gamma: float

    def acceleration_for(self, sd: float) -> float:
        """The ``s̈`` that satisfies the condition at path rate ``ṡ``."""
        if self.alpha == 0.0:
            raise ZeroDivisionError("alpha = 0: the condition does not involve s̈ here")
        return -(self.beta * sd**2 + self.gamma) / self.alpha

    def residual(self, sd: float, sdd: float) -> float:
        return self.alpha * sdd + self.beta * sd**2 + self.gamma

    def as_dict(self) -> dict[str, float]:
        return {"alpha": self.alpha, "beta": self.beta, "gamma": self.gamma}


def path_condition(mechanism: Mechanism, path: GeometricPath, s: float, t_s=None) -> PathCondition:
    """The condition's coefficients at ``s`` on a path (normally a crossing).

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    s : float
        Path parameter.
    t_s : array_like, optional
        Direction to report the coefficients for; default :func:`null_direction`.

    Returns
    -------
    PathCondition
    """
    sample = path_sample(mechanism, path, s)
    if t_s is None:
        t_s, _ = null_direction(mechanism, sample.x, sample.q)
    a, b, c = path_wrench_coefficients(mechanism, sample)
    t_s = np.asarray(t_s, dtype=float)
    return PathCondition(
        float(s), sample.x, sample.q, t_s, float(t_s @ a), float(t_s @ b), float(t_s @ c)
    )


#: Points on which the joints are solved along a path before planning: the start of
#: Newton's method inside a path model (linear between them), not its answer.
GUESS_POINTS = 201


def implicit_joints(mechanism: Mechanism, path: GeometricPath, s: ca.MX, x: ca.MX) -> ca.MX:
    """The joints along ``x(s)`` as an implicit function of ``s``: Newton's method on the
    closure (:attr:`Mechanism.newton`) started from the joints solved on
    :data:`GUESS_POINTS` points of the path, interpolated linearly. Its value is the
    closure's root to Newton's tolerance, and its derivatives in ``s`` (any order) are
    the implicit function's; the start point does not enter them."""
    grid = np.linspace(0.0, 1.0, GUESS_POINTS)
    joints = mechanism.joint_path(np.atleast_2d(path(grid)))
    start = ca.interpolant("joints_on_path", "linear", [grid], joints.ravel())
    return mechanism.newton(start(s), x)


@dataclass(frozen=True)
class PointCondition:
    """The condition at one Type-2 pose for any motion through it (the paper's eqs. 28, 51):

    .. math::  t_s^T W_p = c + a^T \\ddot x + \\dot x^T Q \\dot x = 0.

    Attributes
    ----------
    x, q : ndarray
        Pose and joints.
    t_s : ndarray
        The direction the coefficients are for. Shape (m,).
    acceleration : ndarray
        ``a``, the coefficients of ``ẍ``. Shape (m,).
    velocity : ndarray
        ``Q``, symmetric: ``ẋ_j²`` has coefficient ``Q_jj`` and ``ẋ_j ẋ_k`` (j < k)
        ``2 Q_jk``. Shape (m, m).
    constant : float
        ``c``: gravity and other forces at rest.
    """

    x: np.ndarray
    q: np.ndarray
    t_s: np.ndarray
    acceleration: np.ndarray
    velocity: np.ndarray
    constant: float

    def residual(self, xd, xdd) -> float:
        xd, xdd = np.asarray(xd, dtype=float), np.asarray(xdd, dtype=float)
        return float(self.constant + self.acceleration @ xdd + xd @ self.velocity @ xd)

    def terms(self, names: Sequence[str]) -> dict[str, float]:
        """The coefficients by monomial, named from the platform coordinates: ``"xdd"``,
        ``"xd^2"``, ``"xd*yd"``, ``"1"`` (the paper's way of printing them)."""
        m = len(names)
        terms = {f"{n}dd": float(a) for n, a in zip(names, self.acceleration)}
        terms["1"] = float(self.constant)
        for j in range(m):
            terms[f"{names[j]}d^2"] = float(self.velocity[j, j])
            for k in range(j + 1, m):
                terms[f"{names[j]}d*{names[k]}d"] = float(2.0 * self.velocity[j, k])
        return terms


def point_condition(mechanism: Mechanism, x, q=None, t_s=None) -> PointCondition:
    """The coefficients of ``t_sᵀ W_p`` at a pose as a polynomial in ``ẋ`` and ``ẍ``.

    ``W_p`` is linear in ``(ẍ, q̈)`` and quadratic in ``(ẋ, q̇)``, and the closure gives
    ``q̇`` linear in ``ẋ`` and ``q̈`` affine in ``ẍ`` and quadratic in ``ẋ``; so the
    scalar is ``c + aᵀẍ + ẋᵀQẋ`` exactly, read off from evaluations at unit rates.
    Where ``A`` is singular the joint rates are still defined (``B`` is regular).

    Parameters
    ----------
    mechanism : Mechanism
    x : array_like
        A pose, normally Type-2 singular. Shape (m,).
    q : array_like, optional
        Its joints; default from the inverse kinematics.
    t_s : array_like, optional
        Direction; default :func:`null_direction`.

    Raises
    ------
    InputError
        The Lagrangian has terms linear in the velocities.
    """
    x = np.asarray(x, dtype=float)
    q = mechanism.inverse_kinematics(x) if q is None else np.asarray(q, dtype=float)
    if t_s is None:
        t_s, _ = null_direction(mechanism, x, q)
    t_s = np.asarray(t_s, dtype=float)
    m = mechanism.m

    def g(xd, xdd) -> float:
        return condition_residual(mechanism, x, xd, xdd, q, t_s)

    zero, unit = np.zeros(m), np.eye(m)
    c = g(zero, zero)
    a = np.array([g(zero, e) - c for e in unit])
    diagonal = np.array([g(e, zero) - c for e in unit])
    if not np.allclose(diagonal, [g(-e, zero) - c for e in unit], rtol=1e-9,
                       atol=1e-12 * (1.0 + np.abs(diagonal).max())):
        raise InputError("the platform wrench is not even in the velocities: the condition "
                         "is not a quadratic form in them")
    Q = np.diag(diagonal)
    for j in range(m):
        for k in range(j + 1, m):
            Q[j, k] = Q[k, j] = 0.5 * (g(unit[j] + unit[k], zero) - c - diagonal[j] - diagonal[k])
    return PointCondition(x, q, t_s, a, Q, float(c))


class PathModel:
    """Symbolic kinematics and dynamics of a mechanism along a path ``x(s)``.

    Built once from the path's ``symbolic(s)`` and the mechanism's closed-form inverse
    kinematics; planners make their Functions from these expressions. All attributes
    are CasADi SX expressions of the symbols ``s``, ``sd`` (``ṡ``) and ``sdd`` (``s̈``)
    (the wrenches also of ``theta``).

    Attributes
    ----------
    s, sd, sdd : casadi.SX
    x, dx, ddx : casadi.SX
        ``x(s)``, ``x'``, ``x''``. Shape (m, 1).
    q, dq, ddq : casadi.SX
        ``q(s)``, ``q'``, ``q''``. Shape (n, 1).
    xd, xdd, qd, qdd : casadi.SX
        Time derivatives along the motion.
    W_p, W_b : casadi.SX
        Platform and joint wrenches along the motion; expressions of ``theta`` too.
    theta : casadi.SX
        The mechanism's inertial parameters (:attr:`Mechanism.inertial_parameters`) as
        symbols, shape (P, 1): compiled node functions take them as an input, so that
        other masses need no other code.
    theta_values : ndarray
        Their values. Shape (P,).
    A, B : casadi.SX
    coefficients : casadi.Function
        ``(s, theta) -> (a_p, b_p, c_p, a_b, b_b, c_b, A, B, x, q, dq, ddq)`` with
        ``W = a s̈ + b ṡ² + c`` (exact for a kinetic energy quadratic in the velocities);
        evaluate it on a whole grid at once (columns).

    Parameters
    ----------
    mechanism : Mechanism
        With a closed-form inverse kinematics.
    path : GeometricPath
        With a ``symbolic(s)`` method.
    compile : bool, optional
        Evaluate the coefficients (and ``A`` along the path) through C compiled into the
        cache folder of :mod:`optsing.compiled` (what was done: :attr:`compilation`).
    compiled_form : bool, optional
        Build the expressions for a caller that compiles them (a planner's node
        functions): a sub-assembly's copies stay calls of its Function
        (:attr:`~optsing.mechanism.derive.MechanismFunctions.inertial_wrench_calls`).
    """

    def __init__(self, mechanism: Mechanism, path: GeometricPath, compile: bool = False,
                 compiled_form: bool = False) -> None:
        F = mechanism.functions
        # The wrench with a sub-assembly's copies as calls where its graph is compiled
        # (here, or by a planner on these expressions: ``compiled_form``), inlined where
        # CasADi's virtual machine evaluates it.
        inertial_wrench = F.inertial_wrench_calls if compile or compiled_form else F.inertial_wrench
        if not hasattr(path, "symbolic"):
            raise InputError("the path needs a symbolic(s) method (a CasADi expression of s)")
        # Without a closed form the joints are Newton's method inside the model (an implicit
        # function: MX expressions; :attr:`Mechanism.kinematics` says which).
        kind = ca.SX if F.closed_form_ik is not None else ca.MX
        s, sd, sdd = (kind.sym(name) for name in ("s", "sd", "sdd"))
        x = kind(ca.vertcat(path.symbolic(s)))
        if F.closed_form_ik is not None:
            config = F.closed_form_ik(x)
        else:
            config = implicit_joints(mechanism, path, s, x)
        dx, dconfig = ca.jacobian(x, s), ca.jacobian(config, s)
        ddx, ddconfig = ca.jacobian(dx, s), ca.jacobian(dconfig, s)

        def motion(sd, sdd):  # (ẋ, ẍ, and the joints') along the path at (ṡ, s̈)
            return dx * sd, ddx * sd**2 + dx * sdd, dconfig * sd, ddconfig * sd**2 + dconfig * sdd

        xd, xdd, config_d, config_dd = motion(sd, sdd)
        q, dq, ddq, qd, qdd = (mechanism.actuated_joints(v) for v in
                               (config, dconfig, ddconfig, config_d, config_dd))
        self.s, self.sd, self.sdd = s, sd, sdd
        self.x, self.dx, self.ddx, self.q, self.dq, self.ddq = x, dx, ddx, q, dq, ddq
        self.xd, self.xdd, self.qd, self.qdd = xd, xdd, qd, qdd
        self.theta = kind.sym("theta", len(mechanism.inertial_parameters))
        self.theta_values = np.array(list(mechanism.inertial_parameters.values()), dtype=float)
        self.W_p, self.W_b = inertial_wrench(x, xd, xdd, config, config_d, config_dd, self.theta)
        self.A, self.B = F.A(x, config), F.B(x, config)

        # The wrenches at (ṡ, s̈) = (0, 0), (0, 1), (1, 0) built on the same kinematics
        # (substituting into W_p, W_b instead copied all of it: the 5R's coefficients took
        # 1065 instructions per point, now 887; the same values).
        (c_p, c_b), (p01, b01), (p10, b10) = (
            inertial_wrench(x, xd0, xdd0, config, config_d0, config_dd0, self.theta)
            for xd0, xdd0, config_d0, config_dd0 in
            (motion(kind(a), kind(b)) for a, b in ((0, 0), (0, 1), (1, 0))))
        outputs = [p01 - c_p, p10 - c_p, c_p, b01 - c_b, b10 - c_b, c_b]
        outputs += [ca.vec(self.A), ca.vec(self.B), x, q, dq, ddq]
        names = ["a_p", "b_p", "c_p", "a_b", "b_b", "c_b", "A", "B", "x", "q", "dq", "ddq"]
        # No ca.cse per output: it copies what the outputs share (PAMINSA: 52 768 SX
        # nodes with it, 29 420 without, and 0.43 s saved).
        self.coefficients = ca.Function("path_coefficients", [s, self.theta], outputs,
                                        ["s", "theta"], names)
        self._m, self._n = self.A.size1(), mechanism.n
        self._A = ca.Function("A_of_s", [s], [ca.vec(self.A), x])
        #: What :mod:`optsing.compiled` did with the evaluated Functions (empty if not asked).
        self.compilation: list[CompileRecord] = []
        self._evaluated = self.coefficients
        if compile:  # evaluated on whole grids, never differentiated
            self._evaluated, record = compiled(self.coefficients, derivatives=False)
            self._A, record_A = compiled(self._A, derivatives=False)
            self.compilation += [record, record_A]
        self._E = None if mechanism.rates_are_twist else F.rate_to_twist
        self._scale = mechanism.direction_scale

    def _call(self, function: ca.Function, s: np.ndarray, *inputs: np.ndarray) -> list[np.ndarray]:
        """``function`` on the points ``s`` (shape (K,)), the other inputs the same at every
        point: per output, shape (K, rows), through :func:`~optsing.mechanism.derive.evaluate`
        (numpy memory, no DM). Laid out as a DM's (rows, K) values in C order seen as
        (K, rows) were, so that numpy's reductions over the rows (einsum's) add in the same
        order as before and the results are the same to the last bit."""
        values = evaluate(function, s.reshape(-1, 1), *(np.ravel(v) for v in inputs),
                          kind="vector", all_outputs=True)
        return [np.asfortranarray(v) for v in values]

    def evaluate(self, s) -> dict[str, np.ndarray]:
        """The coefficients on a grid ``s`` (shape (K,)): arrays with a leading axis K."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        raw = self._call(self._evaluated, s, self.theta_values)
        out = {}
        for name, value in zip(self.coefficients.name_out(), raw):
            if name == "A":
                value = value.reshape(-1, self._m, self._m).transpose(0, 2, 1)
            elif name == "B":
                value = value.reshape(-1, self._n, self._m).transpose(0, 2, 1)
            out[name] = value
        return out

    def twist_jacobian(self, s) -> np.ndarray:
        """``A_t = A E⁻¹`` along the path, for :func:`~optsing.singularity.find_crossings`.
        Shape (K, m, m)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        A_vec, x = self._call(self._A, s)
        A = A_vec.reshape(-1, self._m, self._m).transpose(0, 2, 1)
        if self._E is None:
            return A
        E = evaluate(self._E, x, kind="matrix").reshape(-1, self._m, self._m)
        return np.linalg.solve(E.transpose(0, 2, 1), A.transpose(0, 2, 1)).transpose(0, 2, 1)

    def condition(self, s: float, t_s=None, at: dict[str, np.ndarray] | None = None) -> "PathCondition":
        """:func:`path_condition` from the model (one evaluation; none given ``at``, the
        model's values at ``s``: one row of :meth:`evaluate`'s arrays)."""
        v = {k: a[0] for k, a in self.evaluate([s]).items()} if at is None else at
        if t_s is None:
            _, _, vt = np.linalg.svd(v["A"])
            t_s = _orient(vt[-1], self._scale)
        t_s = np.asarray(t_s, dtype=float)
        return PathCondition(float(s), v["x"], v["q"], t_s, float(t_s @ v["a_p"]),
                             float(t_s @ v["b_p"]), float(t_s @ v["c_p"]))
