"""Reference time laws: polynomials from boundary conditions, and the paper's method.

The paper builds its laws by hand (eqs. 29–37): a polynomial ``s(t)`` whose value,
rate and acceleration are prescribed at the start, at the end and at the crossing,
where the acceleration is the one the condition demands. Here the same construction
is generic — :func:`polynomial_through` solves any set of derivative conditions —
and :func:`paper_method_law` applies it with the crossing that optsing finds on the
path and the condition that optsing derives (DESIGN.md §3), not printed constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .errors import InputError
from .mechanism import Mechanism
from .singularity import PathCondition, find_crossings, path_condition
from .trajectory import GeometricPath, PiecewisePolynomialLaw, PolynomialLaw

__all__ = ["DerivativeCondition", "polynomial_through", "rest_to_rest_through", "PaperMethodLaw",
           "paper_method_law"]


@dataclass(frozen=True)
class DerivativeCondition:
    """``s^(order)(time) = value``.

    Attributes
    ----------
    time : float
        s.
    order : int
        Derivative order (0: position, 1: rate, 2: acceleration, ...).
    value : float
        Prescribed value, in 1/s^order.
    """

    time: float
    order: int
    value: float


def polynomial_through(
    conditions: Sequence[DerivativeCondition], duration: float, name: str = "polynomial"
) -> PolynomialLaw:
    """The polynomial of lowest degree that meets the given derivative conditions.

    With K conditions the degree is K − 1 and the linear system for the coefficients
    is square; it is solved with time scaled to ``[0, 1]`` for conditioning.

    Parameters
    ----------
    conditions : sequence of DerivativeCondition
    duration : float
        Length of the law's interval, s.
    name : str, optional

    Returns
    -------
    PolynomialLaw

    Raises
    ------
    InputError
        The conditions are inconsistent or do not determine the polynomial (e.g. two
        conditions on the same derivative at the same time).

    Examples
    --------
    The rest-to-rest quintic over 2 s (the paper's eq. 39):

    >>> rest = [DerivativeCondition(t, k, v) for t, v in ((0, 0), (2, 1)) for k, v in
    ...         ((0, v), (1, 0), (2, 0))]
    >>> [round(c, 4) for c in polynomial_through(rest, 2.0).coefficients[3:]]
    [1.25, -0.9375, 0.1875]
    """
    K = len(conditions)
    if K == 0:
        raise InputError("a polynomial law needs at least one condition")
    T = float(duration)
    system = np.zeros((K, K))
    rhs = np.zeros(K)
    for row, cond in enumerate(conditions):
        tau = cond.time / T
        for power in range(cond.order, K):
            falling = math.perm(power, cond.order)
            system[row, power] = falling * tau ** (power - cond.order)
        rhs[row] = cond.value * T**cond.order  # d^k/dτ^k = T^k d^k/dt^k
    if np.linalg.matrix_rank(system) < K:
        raise InputError("the boundary conditions do not determine a unique polynomial")
    scaled = np.linalg.solve(system, rhs)
    return PolynomialLaw(tuple(scaled / T ** np.arange(K)), T, name)


def rest_to_rest_through(
    crossing_time: float,
    duration: float,
    crossing_state: Sequence[float],
    pieces: int = 1,
    name: str = "polynomial",
) -> PolynomialLaw | PiecewisePolynomialLaw:
    """A law from rest at ``s = 0`` to rest at ``s = 1`` through a state at ``crossing_time``.

    With ``pieces=1``, ``crossing_state = (s, ṡ, s̈)``: nine conditions, one degree-8
    polynomial (the paper's eqs. 29–37 and 61). With ``pieces=2``, ``(s, ṡ, s̈)`` or
    ``(s, ṡ, s̈, s⃛)`` (jerk 0 if not given): on each side a degree-6 polynomial with the
    rest conditions at its end and the whole state at the crossing, so the law is C³
    there (the paper's eqs. 62–63, whose printed pieces have zero jerk at ``t_s``).

    Parameters
    ----------
    crossing_time, duration : float
        s; ``0 < crossing_time < duration``.
    crossing_state : sequence of float
        Value and time derivatives of ``s`` at the crossing.
    pieces : {1, 2}, optional
    name : str, optional

    Examples
    --------
    >>> law = rest_to_rest_through(1.0, 2.0, (0.5, 1.0, 0.0), pieces=2)
    >>> [round(float(law(1.0, k)[0]), 9) for k in range(4)]
    [0.5, 1.0, 0.0, 0.0]
    """
    if not 0.0 < crossing_time < duration:
        raise InputError(f"crossing_time must lie in (0, {duration}), got {crossing_time}")
    at_rest = [(k, v) for k, v in enumerate((1.0, 0.0, 0.0))]
    if pieces == 1:
        if len(crossing_state) != 3:
            raise InputError("one polynomial takes the crossing's (s, ṡ, s̈)")
        conditions = (
            [DerivativeCondition(0.0, k, 0.0) for k in range(3)]
            + [DerivativeCondition(duration, k, v) for k, v in at_rest]
            + [DerivativeCondition(crossing_time, k, v) for k, v in enumerate(crossing_state)]
        )
        return polynomial_through(conditions, duration, name)
    if pieces != 2:
        raise InputError(f"pieces must be 1 or 2, got {pieces!r}")
    if len(crossing_state) not in (3, 4):
        raise InputError("two pieces take the crossing's (s, ṡ, s̈) or (s, ṡ, s̈, s⃛)")
    state = list(crossing_state) + [0.0] * (4 - len(crossing_state))
    first = polynomial_through(
        [DerivativeCondition(0.0, k, 0.0) for k in range(3)]
        + [DerivativeCondition(crossing_time, k, v) for k, v in enumerate(state)],
        crossing_time)
    rest = duration - crossing_time
    second = polynomial_through(
        [DerivativeCondition(0.0, k, v) for k, v in enumerate(state)]
        + [DerivativeCondition(rest, k, v) for k, v in at_rest],
        rest)
    return PiecewisePolynomialLaw((0.0, float(crossing_time), float(duration)),
                                  (first.coefficients, second.coefficients), name)


@dataclass(frozen=True)
class PaperMethodLaw:
    """The paper's method: a time law built from its boundary conditions.

    Attributes
    ----------
    law : PolynomialLaw or PiecewisePolynomialLaw
        One degree-8 polynomial, or two degree-6 pieces joined at the crossing.
    condition : PathCondition
        The condition at the crossing, as optsing derives it.
    crossing_time : float
        Time of the crossing, s.
    crossing_rate : float
        ``ṡ`` at the crossing, 1/s.
    crossing_acceleration : float
        ``s̈`` at the crossing that the condition demands, 1/s².
    """

    law: PolynomialLaw | PiecewisePolynomialLaw
    condition: PathCondition
    crossing_time: float
    crossing_rate: float
    crossing_acceleration: float


def paper_method_law(
    mechanism: Mechanism,
    path: GeometricPath,
    duration: float,
    crossing_time: float,
    crossing_rate: float,
    name: str = "paper_method",
    grid: int = 401,
    pieces: int = 1,
    crossing_jerk: float = 0.0,
) -> PaperMethodLaw:
    """The paper's eqs. (29)–(37) (5R) and (52)–(63) (PAMINSA) for a path with one
    Type-2 crossing.

    Rest-to-rest (``s, ṡ, s̈ = 0, 0, 0`` at 0 and ``1, 0, 0`` at ``duration``), and at
    ``crossing_time``: ``s = s*`` (the crossing that :func:`find_crossings` finds on
    the path), ``ṡ = crossing_rate``, and ``s̈`` from the derived condition
    ``α s̈ + β ṡ² + γ = 0``. Nine conditions, so a degree-8 polynomial; or, with
    ``pieces=2`` (the paper's eqs. 62–63), a degree-6 polynomial on each side of the
    crossing, each with the rest conditions at its end and, at the crossing, the same
    ``s*, ṡ, s̈`` and jerk ``crossing_jerk`` (the paper's printed pieces have zero jerk
    there): so the law is C³ at the crossing.

    Parameters
    ----------
    mechanism : Mechanism
    path : GeometricPath
    duration : float
        Total time, s (the paper: 2 s).
    crossing_time : float
        Time of the crossing, s (the paper: 1 s).
    crossing_rate : float
        ``ṡ`` at the crossing, 1/s (the paper: 1).
    name : str, optional
    grid : int, optional
        Samples of ``s`` for the crossing search.
    pieces : {1, 2}, optional
        One polynomial, or two joined at the crossing.
    crossing_jerk : float, optional
        ``s⃛`` at the crossing, 1/s³, for ``pieces=2``.

    Raises
    ------
    InputError
        The path does not cross the Type-2 locus exactly once, the crossing time is not
        inside the motion, or the condition does not involve ``s̈`` (``α = 0``).
    """
    if not 0.0 < crossing_time < duration:
        raise InputError(f"crossing_time must lie in (0, {duration}), got {crossing_time}")
    crossings = find_crossings(mechanism, path, np.linspace(0.0, 1.0, grid))
    if len(crossings) != 1:
        raise InputError(
            f"the paper's method needs a path with one Type-2 crossing, this one has "
            f"{len(crossings)}"
        )
    condition = path_condition(mechanism, path, crossings[0].u)
    if abs(condition.alpha) <= 1e-12 * max(abs(condition.beta), abs(condition.gamma), 1e-300):
        raise InputError("the condition does not involve s̈ at the crossing (alpha = 0)")
    if pieces == 1 and crossing_jerk != 0.0:
        raise InputError("crossing_jerk goes with pieces=2 (one polynomial has no free jerk)")
    sdd = condition.acceleration_for(crossing_rate)
    state = (condition.s, crossing_rate, sdd) + ((crossing_jerk,) if pieces == 2 else ())
    law = rest_to_rest_through(crossing_time, duration, state, pieces, name)
    return PaperMethodLaw(law, condition, float(crossing_time), float(crossing_rate), float(sdd))
