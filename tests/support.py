"""Helpers shared by the tests (importable: tests/ is on pytest's pythonpath)."""

from __future__ import annotations

import numpy as np

#: r_i away from 0.5, where the misprints of eqs. 12-13 would show (DESIGN.md §7).
OFF_CENTRE_R = {"r1": 0.4, "r2": 0.3, "r3": 0.65, "r4": 0.45}


def five_point_derivative(f, t, h):
    """Fourth-order central difference of ``f`` (a function of an array of times)."""
    return (f(t - 2 * h) - 8 * f(t - h) + 8 * f(t + h) - f(t + 2 * h)) / (12 * h)


def sine_motion(centre, amp, freq, phase=0.0):
    """``motion(t, order)``: ``centre + amp sin(freq t + phase)`` and its derivatives,
    each of shape (N, m) for times of shape (N,)."""

    def motion(t, order=0):
        t = np.asarray(t, dtype=float)[:, None]
        wave = amp * freq**order * np.sin(freq * t + phase + order * np.pi / 2)
        return wave + (centre if order == 0 else 0)

    return motion


def closure_jacobians_by_differences(mechanism, x, q, h=1e-6):
    """``A = ∂f/∂x`` and ``B = −∂f/∂q`` by central differences of the closure."""
    x, q = np.asarray(x, dtype=float), np.asarray(q, dtype=float)
    A = np.column_stack([(mechanism.closure(x + h * e, q) - mechanism.closure(x - h * e, q))
                         / (2 * h) for e in np.eye(x.size)])
    B = -np.column_stack([(mechanism.closure(x, q + h * e) - mechanism.closure(x, q - h * e))
                          / (2 * h) for e in np.eye(q.size)])
    return A, B


def power_and_energy_rate(mechanism, motion, t, h=1e-3):
    """``Σ τ_i q̇_i`` along ``motion`` (from the inverse dynamics) and ``dE/dt`` (fourth-order
    differences of the bodies' energy, step ``h``): two computations of the same power."""

    def energy(times):
        x, xd = motion(times), motion(times, 1)
        q = mechanism.joint_path(x)
        return mechanism.energy(x, xd, q, mechanism.joint_velocity(x, xd, q))

    x, xd, xdd = motion(t), motion(t, 1), motion(t, 2)
    q = mechanism.joint_path(x)
    power = np.sum(mechanism.torque(x, xd, xdd, q) * mechanism.joint_velocity(x, xd, q), axis=1)
    return power, five_point_derivative(energy, t, h)


#: The paper's eq. (38) as printed, ascending powers of t (s), over 2 s.
PAPER_EQ38 = (0.0, 0.0, 0.0, -0.25851, 3.84228, -5.72792, 3.58909, -1.07101, 0.12606)
#: The paper's line C0 -> Cf, m.
PAPER_LINE = ((0.1, 0.345), (-0.1, 0.145))
