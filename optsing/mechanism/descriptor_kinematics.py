"""The joints of a mechanism in descriptor form: Newton's method on its loops.

:class:`DescriptorKinematics` is the part of
:class:`~optsing.mechanism.descriptor.DescriptorMechanism` that finds all the joints ``z``
at platform poses: Newton's method on ``Ψ(x, z) = (φ(z), FK(z) − x) = 0`` from a seed or,
by default, continued from the reference configuration; along a sampled path, continued
from the previous pose (:meth:`~DescriptorKinematics.joint_path`); over a workspace map, a
flood fill (:meth:`~DescriptorKinematics.reachable`). A solution is kept only on the
reference's side of the Type-1 locus (the sign of ``det J``), which is necessary for
staying in its working mode, not sufficient (two legs flipped at once keep the sign);
continuation keeps the rest.
"""

from __future__ import annotations

import numpy as np

from ..errors import Type1SingularityError, UnreachablePoseError

__all__ = ["DescriptorKinematics"]


class DescriptorKinematics:
    """Inverse kinematics, paths and reach, mixed into ``DescriptorMechanism``.

    The host class provides ``name``, ``m``, ``n``, ``k``, ``newton``, ``functions``,
    ``reference``, ``_reference_pose``, ``mode_sign``, ``coordinate_scale``,
    ``type1_tolerance``, the wrapper ``det_B`` and ``_type1`` (``det J`` and the Type-1
    measure from one evaluation of ``J``).
    """

    def _newton(self, x: np.ndarray, seed: np.ndarray) -> np.ndarray | None:
        z = np.asarray(self.newton(seed, x), float).ravel()
        residual = np.abs(np.asarray(self.functions.closure(x, z), float)).max()
        ok = self.newton.stats()["success"] and residual <= 1e-9 * max(1.0, np.abs(x).max())
        return z if ok else None

    def _in_mode(self, x, z) -> bool:
        """On the reference's side of the Type-1 locus, and away from it."""
        det, measure = self._type1(x, z)
        return np.sign(det) == self.mode_sign and measure >= self.type1_tolerance

    def inverse_kinematics(self, x, seed=None) -> np.ndarray:
        """All the joints at platform pose ``x``, shape (n+k,): Newton's method from
        ``seed``, or by default continued along the straight line from the reference
        configuration's pose (so that the working mode is the reference's).

        Raises
        ------
        UnreachablePoseError
            Newton's method does not close the loops at ``x``, or closes them only on the
            other side of the Type-1 locus (the sign of ``det J``).
        Type1SingularityError
            The solution is on the Type-1 locus.
        """
        x = np.asarray(x, float).ravel()
        if x.size != self.m or not np.all(np.isfinite(x)):
            raise UnreachablePoseError(f"a pose of {self.name!r} has {self.m} finite coordinates, "
                                       f"got {_fmt(x)}")
        if seed is not None:
            z = self._newton(x, np.asarray(seed, float).ravel())
        else:
            z = self.reference
            for r in np.linspace(0.0, 1.0, 17)[1:]:
                z = self._newton(self._reference_pose + r * (x - self._reference_pose), z)
                if z is None:
                    break
        if z is None:
            raise UnreachablePoseError(
                f"pose {_fmt(x)} of {self.name!r} is out of reach from the reference configuration")
        det, measure = self._type1(x, z)
        if np.sign(det) != self.mode_sign:  # Newton found another working mode
            raise UnreachablePoseError(
                f"pose {_fmt(x)} of {self.name!r} is out of reach in the reference "
                "configuration's working mode")
        if measure < self.type1_tolerance:
            raise Type1SingularityError(f"pose {_fmt(x)} of {self.name!r} is at a Type-1 "
                                        f"singularity (Type-1 measure {measure:.1e})")
        return z

    def joint_path(self, xs, what: str = "path") -> np.ndarray:
        """The joints along an ordered sequence of poses, Newton's method continued from
        the previous one. Shape (N, n+k).

        Raises
        ------
        UnreachablePoseError
            The first pose is out of reach.
        Type1SingularityError
            ``det J`` changes sign between two poses, or Newton's method loses the loops
            after the first pose (a leg at the end of its reach).
        """
        xs = np.atleast_2d(np.asarray(xs, float))
        zs = np.empty((xs.shape[0], self.n + self.k))
        zs[0] = self.inverse_kinematics(xs[0])
        for i in range(1, xs.shape[0]):
            z = self._newton(xs[i], zs[i - 1])
            if z is None:
                raise Type1SingularityError(
                    f"the {what} of {self.name!r} leaves the reachable set between "
                    f"{_fmt(xs[i - 1])} and {_fmt(xs[i])}: a Type-1 singularity")
            zs[i] = z
        det_J = np.atleast_1d(self.det_B(xs, zs))
        flips = np.nonzero(np.sign(det_J[1:]) != np.sign(det_J[:-1]))[0]
        if flips.size:
            i = int(flips[0])
            raise Type1SingularityError(
                f"the {what} of {self.name!r} crosses a Type-1 singularity (det J = 0) between "
                f"{_fmt(xs[i])} and {_fmt(xs[i + 1])}")
        return zs

    def reachable(self, xs) -> tuple[np.ndarray, np.ndarray]:
        """Inverse kinematics of many poses, without raising (workspace maps): ``(z, ok)``,
        NaN rows where out of reach. Shapes (N, n+k), (N,).

        A flood fill: from the pose nearest the reference configuration's (or the nearest
        that can be solved), each pose is solved by Newton's method from a solved
        neighbour — one grid step away along an axis, each coordinate in its own step — so
        that what is reached is the reference's working mode, connected, on its side of
        the Type-1 locus.
        """
        from scipy.spatial import cKDTree

        xs = np.atleast_2d(np.asarray(xs, float))
        N = xs.shape[0]
        zs, ok = np.full((N, self.n + self.k), np.nan), np.zeros(N, bool)
        steps = []
        for column in xs.T:  # each coordinate's grid step (1 where it does not vary)
            gaps = np.diff(np.unique(column))
            steps.append(float(np.median(gaps)) if gaps.size else 1.0)
        scaled = xs / np.array(steps)
        tree = cKDTree(scaled)
        tried = np.zeros(N, bool)
        queue = []
        for first in tree.query(self._reference_pose / np.array(steps), k=min(N, 25))[1].ravel():
            try:
                zs[first] = self.inverse_kinematics(xs[first])
            except (UnreachablePoseError, Type1SingularityError):
                continue
            ok[first] = tried[first] = True
            queue = [int(first)]
            break
        while queue:
            i = queue.pop()
            for j in tree.query_ball_point(scaled[i], 1.05):  # (the neighbours along each axis)
                if tried[j]:
                    continue
                z = self._newton(xs[j], zs[i])
                if z is None or not self._in_mode(xs[j], z):
                    continue  # (another neighbour may reach it yet)
                tried[j], ok[j], zs[j] = True, True, z
                queue.append(j)
        return zs, ok


def _fmt(x) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in np.ravel(x)) + ")"
