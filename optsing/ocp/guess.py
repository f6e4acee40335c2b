"""Initial values of the decision variables: a law's samples made usable, and the
multipliers λ that the model fixes."""

from __future__ import annotations

import numpy as np

from ..mechanism import Mechanism
from ..trajectory import Trajectory

__all__ = ["multipliers", "multipliers_at", "phase_samples"]


def phase_samples(law: Trajectory, t: np.ndarray, low: float, high: float, at=None,
                  on_locus: tuple[bool, bool] = (False, False)):
    """A time law's ``(s, ṡ, s̈)`` at a phase's node times ``t`` (shape (K,)), usable as
    a starting point: ``s`` clipped to ``[low, high]``, the phase's range.

    A law that strays out of the range and back (the paper's degree-8 law on PAMINSA's
    line crosses the locus three times) is clipped onto an end of the range. At the
    path's ends that is harmless; at an end on the locus (a crossing) those nodes would
    sit where ``det A = 0`` and the torque is ~1e16. Where interior nodes reach or pass
    an end on the locus, the phase follows a quintic smoothstep
    from ``low`` to ``high`` instead, and its two end nodes keep the law's states (at a
    crossing, the state that meets the condition): PAMINSA's minimum time converges in 24
    IPOPT iterations instead of 118, to the same optimum. (A smoothstep everywhere a law
    strays was tried: on the Gough–Stewart turn, whose law overshoots the path's end to
    s = 2.6, it took 287 iterations instead of 21.)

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
    on_locus : (bool, bool), optional
        Whether ``low`` and ``high`` are crossings.

    Returns
    -------
    s, sd, sdd : ndarray
        Shape (K,) each (or that of ``at``).
    """
    s = law(t, 0)[:, 0]
    span = high - low
    times = t if at is None else np.atleast_1d(np.asarray(at, dtype=float))
    inner = s[1:-1]
    strays = inner.size > 0 and ((on_locus[0] and inner.min() <= low)
                                 or (on_locus[1] and inner.max() >= high))
    if not strays:
        s, sd, sdd = (law(times, k)[:, 0] for k in range(3))
        return np.clip(s, low, high), np.maximum(sd, 0.0), sdd
    T = t[-1] - t[0]
    r = (times - t[0]) / T
    blend = (low + span * r**3 * (10 - 15 * r + 6 * r**2),
             span / T * 30 * r**2 * (1 - r) ** 2,
             span / T**2 * 60 * r * (1 - r) * (1 - 2 * r))
    if at is None:
        for value, k in zip(blend, range(3)):
            value[[0, -1]] = law(t[[0, -1]], k)[:, 0]
    return np.clip(blend[0], low, high), np.maximum(blend[1], 0.0), blend[2]


def multipliers(mechanism: Mechanism, trajectory: Trajectory, t) -> np.ndarray:
    """``λ`` with ``Aᵀλ = W_p`` along a platform trajectory (:func:`multipliers_at` on
    its states at the times ``t``, shape (K,)). Shape (K, m) (a descriptor mechanism's:
    (K, k))."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    order = np.argsort(t, kind="stable")  # in time order: the joints are continued along them
    lam = multipliers_at(mechanism, *(np.atleast_2d(trajectory(t[order], k)).reshape(t.size, mechanism.m)
                                      for k in range(3)))
    out = np.empty_like(lam)
    out[order] = lam
    return out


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
    A = np.asarray(mechanism.A(x, q)).reshape(K, W_p.shape[1], W_p.shape[1])
    return np.array([np.linalg.lstsq(A[k].T, W_p[k], rcond=None)[0] for k in range(K)])
