"""Inverse kinematics, reach and the Type-1 locus of a declared mechanism.

:class:`Kinematics` is the part of :class:`optsing.Mechanism` that maps poses to
joints: the declared closed form or Newton's method on the closure, continued along
a sampled path (:meth:`~Kinematics.joint_path`), reach maps
(:meth:`~Kinematics.reachable`), the working-mode check and the scale-free Type-1
measure, the smallest singular value of ``B`` with the closure rows normalised.
"""

from __future__ import annotations

import numpy as np

from ..errors import Type1SingularityError, UnreachablePoseError
from .derive import evaluate

__all__ = ["Kinematics"]


class Kinematics:
    """Inverse kinematics, reach and Type-1 checks, mixed into :class:`optsing.Mechanism`.

    The host class provides ``name``, ``m``, ``n``, ``working_mode``, ``joint_seed``,
    ``type1_tolerance``, ``functions`` (a :class:`MechanismFunctions`), ``_newton``
    (the Newton solver, or None with a closed form) and the wrappers ``closure``,
    ``det_B`` and ``constraint_jacobian``.
    """

    # ---------------------------------------------------------------- inverse kinematics

    def inverse_kinematics(self, x, seed=None) -> np.ndarray:
        """Joint coordinates of a pose in the working mode.

        Uses the declared closed form, else Newton's method on the closure from
        ``seed`` (default: the declared ``joint_seed``).

        Parameters
        ----------
        x : array_like
            Platform pose. Shape (m,).
        seed : array_like, optional
            Starting point for Newton's method. Shape (n,).

        Returns
        -------
        ndarray
            Shape (n,).

        Raises
        ------
        UnreachablePoseError
            No solution in the working mode.
        Type1SingularityError
            The solution is (numerically) on the Type-1 locus, ``det B = 0``, where
            working modes meet.
        """
        x = _pose(x, self.m)
        qs, ok = self._solve_ik(x[None, :], seed)
        if not ok[0]:
            raise UnreachablePoseError(
                f"pose {_fmt(x)} of {self.name!r} is out of reach{self._in_mode()}"
            )
        return qs[0]

    def joint_path(self, xs, what: str = "path") -> np.ndarray:
        """Inverse kinematics along an ordered sequence of poses (a sampled path).

        Newton's method continues from the previous sample. The path must stay in the
        working mode and away from Type-1 singularities between samples: a sign change
        of ``det B``, a sample near ``det B = 0``, or a pose that becomes unreachable
        after a reachable one (a working mode's reachable set is bounded by the Type-1
        locus) raises :class:`Type1SingularityError`.

        Parameters
        ----------
        xs : array_like
            Poses in path order. Shape (N, m).
        what : str, optional
            What the poses sample, for the messages (``"path"``, ``"motion"``).

        Returns
        -------
        ndarray
            Shape (N, n).
        """
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        if xs.shape[1] != self.m:
            raise UnreachablePoseError(f"poses must have {self.m} coordinates, got {xs.shape[1]}")
        qs, ok = self._solve_ik(xs, None)
        if not ok[0]:
            raise UnreachablePoseError(
                f"pose {_fmt(xs[0])} of {self.name!r} is out of reach{self._in_mode()}"
            )
        if not ok.all():
            k = int(np.argmin(ok))
            raise Type1SingularityError(
                f"the {what} of {self.name!r} leaves the reachable set{self._in_mode()} "
                f"between {_fmt(xs[k - 1])} and {_fmt(xs[k])}: it reaches a Type-1 "
                "singularity (a leg at the end of its reach) there"
            )
        det_B = np.atleast_1d(self.det_B(xs, qs))
        flips = np.nonzero(np.sign(det_B[1:]) != np.sign(det_B[:-1]))[0]
        if flips.size:
            k = int(flips[0])
            raise Type1SingularityError(
                f"the {what} of {self.name!r} crosses a Type-1 singularity (det B = 0) between "
                f"{_fmt(xs[k])} and {_fmt(xs[k + 1])}"
            )
        return qs

    def type1_measure(self, x, q):
        """Distance-like measure to the Type-1 locus: 0 there, at most 1. Float or (N,).

        The smallest singular value of ``B`` after each closure equation is scaled to a
        unit row of ``G = [A, −B]`` (which keeps full rank at Type-2 poses): it does
        not depend on how the closure equations are scaled.
        """
        batch = np.ndim(x) == 2
        G = np.asarray(self.constraint_jacobian(x, q)).reshape(-1, self.m, self.m + self.n)
        row_norms = np.linalg.norm(G, axis=2, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            B = -G[:, :, self.m :] / row_norms
        measure = np.linalg.svd(np.nan_to_num(B), compute_uv=False)[:, -1]
        return measure if batch else float(measure[0])

    def in_working_mode(self, x, q):
        """Whether ``(x, q)`` has the working mode's signs (True when no mode is declared).

        A bool for one pose, shape (N,) for a batch.
        """
        batch = np.ndim(x) == 2
        if self.functions.mode_values is None:
            inside = np.ones(np.atleast_2d(x).shape[0], dtype=bool)
        else:
            values = np.atleast_2d(evaluate(self.functions.mode_values, x, q))
            inside = np.all(np.sign(values) == np.asarray(self.working_mode.signs), axis=1)
        return inside if batch else bool(inside[0])

    def _solve_ik(self, xs: np.ndarray, seed) -> tuple[np.ndarray, np.ndarray]:
        """Candidate joints for poses ``xs`` (N, m) and which of them are valid (N,).

        A candidate is valid when it is finite, closes the loop and lies in the working
        mode. A valid-looking candidate on the Type-1 locus raises.
        """
        if self.functions.closed_form_ik is not None:
            qs = np.atleast_2d(evaluate(self.functions.closed_form_ik, xs))
        else:
            qs = np.full((xs.shape[0], self.n), np.nan)
            start = self.joint_seed if seed is None else np.asarray(seed, float).ravel()
            for k, x in enumerate(xs):
                q = np.asarray(self._newton(start, x), dtype=float).ravel()
                if self._newton.stats()["success"]:
                    qs[k] = start = q
        ok = np.all(np.isfinite(qs), axis=1)
        safe = np.where(ok[:, None], qs, 0.0)
        residual = np.max(np.abs(np.atleast_2d(self.closure(xs, safe))), axis=1)
        ok &= residual <= 1e-9 * np.maximum(1.0, np.max(np.abs(xs), axis=1))
        measure = self.type1_measure(xs, safe)
        singular = ok & (measure < self.type1_tolerance)
        if singular.any():
            k = int(np.argmax(singular))
            raise Type1SingularityError(
                f"pose {_fmt(xs[k])} of {self.name!r} is at a Type-1 singularity "
                f"(Type-1 measure {measure[k]:.1e} below {self.type1_tolerance:.0e})"
            )
        ok &= self.in_working_mode(xs, safe)
        return qs, ok

    def reachable(self, xs) -> tuple[np.ndarray, np.ndarray]:
        """Inverse kinematics of independent poses, without raising (for workspace maps).

        Parameters
        ----------
        xs : array_like
            Shape (N, m).

        Returns
        -------
        q : ndarray
            Shape (N, n); NaN rows where the pose is out of reach in the working mode
            or on the Type-1 locus.
        ok : ndarray of bool
            Shape (N,).
        """
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        if self.functions.closed_form_ik is None:
            rows = [self._solve_ik_or_none(x) for x in xs]
            ok = np.array([r is not None for r in rows])
            qs = np.array([r if r is not None else np.full(self.n, np.nan) for r in rows])
            return qs, ok
        try:
            qs, ok = self._solve_ik(xs, None)
        except Type1SingularityError:
            ok_rows = [self._solve_ik_or_none(x) is not None for x in xs]
            qs, ok = np.atleast_2d(evaluate(self.functions.closed_form_ik, xs)), np.array(ok_rows)
        qs = np.where(ok[:, None], qs, np.nan)
        return qs, ok

    def _solve_ik_or_none(self, x: np.ndarray) -> np.ndarray | None:
        try:
            qs, ok = self._solve_ik(x[None, :], None)
        except Type1SingularityError:
            return None
        return qs[0] if ok[0] else None

    def _in_mode(self) -> str:
        return "" if self.working_mode is None else f" in working mode {self.working_mode.name!r}"


def _pose(x, m: int) -> np.ndarray:
    x = np.asarray(x, dtype=float).ravel()
    if x.size != m:
        raise UnreachablePoseError(f"a pose has {m} coordinates, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise UnreachablePoseError(f"pose {_fmt(x)} is not finite")
    return x


def _fmt(x) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in np.ravel(x)) + ")"
