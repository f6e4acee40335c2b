"""Initial values of the decision variables that the model fixes: multipliers λ."""

from __future__ import annotations

import numpy as np

from ..mechanism import Mechanism
from ..trajectory import Trajectory

__all__ = ["multipliers"]


def multipliers(mechanism: Mechanism, trajectory: Trajectory, t) -> np.ndarray:
    """``λ`` with ``Aᵀλ = W_p`` along a platform trajectory, by least squares (exact off
    the locus, and defined on it).

    Parameters
    ----------
    mechanism : Mechanism
    trajectory : Trajectory
        Of the platform (``dof == m``).
    t : array_like
        Times, s. Shape (K,).

    Returns
    -------
    ndarray
        Shape (K, m).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x, xd, xdd = (np.atleast_2d(trajectory(t, k)).reshape(t.size, mechanism.m) for k in range(3))
    q = mechanism.joint_path(x)
    qd = mechanism.joint_velocity(x, xd, q)
    qdd = mechanism.joint_acceleration(x, xd, xdd, q)
    W_p = np.atleast_2d(mechanism.platform_wrench(x, xd, xdd, q, qd, qdd)).reshape(t.size, -1)
    A = np.asarray(mechanism.A(x, q)).reshape(t.size, mechanism.m, mechanism.m)
    return np.array([np.linalg.lstsq(A[k].T, W_p[k], rcond=None)[0] for k in range(t.size)])
