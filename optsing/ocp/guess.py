"""Initial values of the decision variables: a law's samples made usable, and the
multipliers λ that the model fixes."""

from __future__ import annotations

import numpy as np

from ..mechanism import Mechanism
from ..trajectory import Trajectory

__all__ = ["multipliers", "multipliers_at", "phase_samples"]


def phase_samples(law: Trajectory, t: np.ndarray, low: float, high: float, at=None):
    """A time law's ``(s, ṡ, s̈)`` at a phase's node times ``t`` (shape (K,)), usable as
    a starting point: ``s`` inside ``[low, high]``, the phase's range.

    A law that turns back or leaves the phase's range inside the phase (the paper's
    degree-8 law on PAMINSA's line runs to s = −0.65 and crosses the locus three
    times) would put nodes on the ends of the range, where a crossing's ``det A = 0``
    makes the torque ~1e16. There the phase follows a quintic smoothstep from ``low``
    to ``high`` instead, and its two end nodes keep the law's states (at a crossing,
    the state that meets the condition). PAMINSA's minimum time then converges in 24
    IPOPT iterations instead of 118, to the same optimum.

    Parameters
    ----------
    law : Trajectory
        A time law ``s(t)``.
    t : ndarray
        The phase's node times, s. Shape (K,).
    low, high : float
        The phase's range of ``s``.
    at : ndarray, optional
        Other times inside the phase to sample instead (interior points), s.

    Returns
    -------
    s, sd, sdd : ndarray
        Shape (K,) each (or that of ``at``).
    """
    s = law(t, 0)[:, 0]
    tolerance = 1e-9 * max(1.0, abs(high - low))
    times = t if at is None else np.atleast_1d(np.asarray(at, dtype=float))
    if np.all(np.diff(s) > 0) and s[0] >= low - tolerance and s[-1] <= high + tolerance:
        s, sd, sdd = (law(times, k)[:, 0] for k in range(3))
        return np.clip(s, low, high), np.maximum(sd, 0.0), sdd
    T = t[-1] - t[0]
    r = (times - t[0]) / T
    span = high - low
    blend = (low + span * r**3 * (10 - 15 * r + 6 * r**2),
             span / T * 30 * r**2 * (1 - r) ** 2,
             span / T**2 * 60 * r * (1 - r) * (1 - 2 * r))
    if at is None:
        for value, k in zip(blend, range(3)):
            value[[0, -1]] = law(t[[0, -1]], k)[:, 0]
    return np.clip(blend[0], low, high), np.maximum(blend[1], 0.0), blend[2]


def multipliers(mechanism: Mechanism, trajectory: Trajectory, t) -> np.ndarray:
    """``λ`` with ``Aᵀλ = W_p`` along a platform trajectory (:func:`multipliers_at` on
    its states at the times ``t``, shape (K,)). Shape (K, m)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return multipliers_at(mechanism, *(np.atleast_2d(trajectory(t, k)).reshape(t.size, mechanism.m)
                                       for k in range(3)))


def multipliers_at(mechanism: Mechanism, x, xd, xdd) -> np.ndarray:
    """``λ`` with ``Aᵀλ = W_p`` at platform states, by least squares (exact off the locus,
    and defined on it).

    Parameters
    ----------
    mechanism : Mechanism
    x, xd, xdd : array_like
        Platform coordinates and their first two time derivatives. Shape (K, m).

    Returns
    -------
    ndarray
        Shape (K, m).
    """
    x, xd, xdd = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (x, xd, xdd))
    K = x.shape[0]
    q = mechanism.joint_path(x)
    qd = mechanism.joint_velocity(x, xd, q)
    qdd = mechanism.joint_acceleration(x, xd, xdd, q)
    W_p = np.atleast_2d(mechanism.platform_wrench(x, xd, xdd, q, qd, qdd)).reshape(K, -1)
    A = np.asarray(mechanism.A(x, q)).reshape(K, mechanism.m, mechanism.m)
    return np.array([np.linalg.lstsq(A[k].T, W_p[k], rcond=None)[0] for k in range(K)])
