"""Model error as a box: uncertain inertial parameters and payloads of a mechanism.

With the motion fixed, a body-built mechanism's wrenches are linear in its bodies'
inertial parameters ``θ`` (:attr:`Mechanism.inertial_parameters`: masses and inertias
about fixed centres of mass, a payload's too). An :class:`UncertaintySet` is a box of
such errors: each :class:`UncertainParameter` moves ``θ`` along a fixed direction ``d_j``
by ``e_j ∈ [−h_j, h_j]`` about the planner's model ``θ_c``, the box centre:

.. math::  \\theta = \\theta_c + \\sum_j e_j d_j .

A parameter is a *group* of entries of ``θ`` (e.g. PAMINSA's three counterweights
``m7_1.mass``, ``m7_2.mass``, ``m7_3.mass`` as one ``m7``), selected by name patterns,
moved together either relatively (``d = θ_c`` on the group: ``e`` a fraction) or by
the same amount each (``d = 1`` on the group: ``e`` in kg or kg·m²). Centre-of-mass
offsets and lengths are not linear parameters (they move the locus): they are not here.
"""

from __future__ import annotations

import fnmatch
import itertools
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import InputError

__all__ = ["UncertainParameter", "UncertaintySet", "MAX_VERTICES"]

#: Most parameters whose box vertices are enumerated (2**12 vertices).
MAX_VERTICES = 2 ** 12


@dataclass(frozen=True, eq=False)
class UncertainParameter:
    """One uncertain parameter: a direction in ``θ`` and a half-width.

    Attributes
    ----------
    name : str
        Its label in reports (``"payload.mass"``, ``"m7"`` …).
    entries : tuple of str
        The entries of :attr:`Mechanism.inertial_parameters` it moves.
    direction : ndarray
        ``d``: the change of ``θ`` per unit of the parameter. Shape (P,).
    half_width : float
        ``h``: the parameter lies in ``[−h, h]`` about the planner's model.
    unit : str
        The parameter's unit: ``"1"`` (a fraction of the planner's values), ``"kg"``,
        ``"kg·m²"``.
    """

    name: str
    entries: tuple[str, ...]
    direction: np.ndarray
    half_width: float
    unit: str

    def to_dict(self) -> dict:
        return {"name": self.name, "entries": list(self.entries), "half_width": self.half_width,
                "unit": self.unit}


@dataclass(frozen=True, eq=False)
class UncertaintySet:
    """A box of inertial errors about the planner's model (see the module).

    Attributes
    ----------
    names : tuple of str
        The names of ``θ``'s entries (the mechanism's inertial parameters), in order.
    centre : ndarray
        ``θ_c``, the planner's model. Shape (P,).
    parameters : tuple of UncertainParameter
    """

    names: tuple[str, ...]
    centre: np.ndarray
    parameters: tuple[UncertainParameter, ...]

    @classmethod
    def of(cls, mechanism, parameters: Sequence[dict]) -> "UncertaintySet":
        """The box of ``parameters`` on a mechanism's inertial parameters.

        Each parameter is a mapping: ``name``; ``select``, a name pattern or a list of
        them (``fnmatch``: ``"m7_*.mass"``; default: the name itself); and either
        ``relative`` (the half-width as a fraction, below 1) or ``half_width`` (kg or
        kg·m², the same for every selected entry).

        Raises
        ------
        InputError
            A pattern selects nothing, a name repeats, a half-width is not positive, or
            the box reaches negative masses or inertias.
        """
        names = tuple(mechanism.inertial_parameters)
        centre = np.array(list(mechanism.inertial_parameters.values()), dtype=float)
        if not names:
            raise InputError(f"{mechanism.name!r} has no inertial parameters (a declared "
                             "Lagrangian): nothing can be uncertain")
        built, seen = [], set()
        for k, spec in enumerate(parameters):
            if not isinstance(spec, dict) or not spec.get("name"):
                raise InputError(f"parameter {k}: a mapping with a 'name' (and 'select', "
                                 "'relative' or 'half_width')")
            where = f"parameter {spec['name']!r}"
            name = str(spec["name"])
            if name in seen:
                raise InputError(f"{where}: named twice")
            seen.add(name)
            patterns = spec.get("select") or name
            patterns = [patterns] if isinstance(patterns, str) else list(patterns)
            mask = np.zeros(len(names), dtype=bool)
            for pattern in patterns:
                hits = np.array([fnmatch.fnmatchcase(entry, pattern) for entry in names])
                if not hits.any():
                    raise InputError(f"{where}: {pattern!r} selects none of {mechanism.name!r}'s "
                                     f"inertial parameters ({_some(names)})")
                mask |= hits
            entries = tuple(np.asarray(names)[mask])
            relative, half_width = spec.get("relative"), spec.get("half_width")
            if (relative is None) == (half_width is None):
                raise InputError(f"{where}: give one of 'relative' and 'half_width'")
            try:
                h = float(relative if relative is not None else half_width)
            except (TypeError, ValueError):
                raise InputError(f"{where}: relative or half_width must be a number") from None
            if relative is not None:
                unit, direction = "1", np.where(mask, centre, 0.0)
                if not 0.0 < h < 1.0:
                    raise InputError(f"{where}: relative must lie in (0, 1), got {h:g}")
            else:
                direction = mask.astype(float)
                masses = [e.endswith(".mass") for e in entries]
                unit = "kg" if all(masses) else "kg·m²" if not any(masses) else "kg or kg·m²"
                if not (np.isfinite(h) and h > 0.0):
                    raise InputError(f"{where}: half_width must be positive, got {h:g}")
            built.append(UncertainParameter(name, entries, direction, h, unit))
        if not built:
            raise InputError("an uncertainty set needs at least one parameter")
        box = cls(names, centre, tuple(built))
        # Masses and principal inertias stay ≥ 0 over the whole box (products of inertia
        # may be negative); groups may overlap, so it is the sum over parameters.
        low = centre - np.abs(box.directions).T @ box.half_widths
        positive = np.array([n.endswith((".mass", ".I", ".I_xx", ".I_yy", ".I_zz")) for n in names])
        below = positive & (low < -1e-12 * np.maximum(1.0, np.abs(centre)))
        if below.any():
            k = int(np.argmax(below))
            raise InputError(f"the box takes {names[k]} below zero ({centre[k]:g} at the model, "
                             f"{low[k]:g} at its lowest)")
        return box

    @property
    def directions(self) -> np.ndarray:
        """``D``: row ``j`` is ``d_j``. Shape (k, P)."""
        return np.array([p.direction for p in self.parameters])

    @property
    def half_widths(self) -> np.ndarray:
        """``h``. Shape (k,)."""
        return np.array([p.half_width for p in self.parameters])

    def check_centred(self, mechanism) -> None:
        """Raise unless ``mechanism``'s inertial parameters are this box's centre.

        Raises
        ------
        InputError
        """
        theta = np.array(list(mechanism.inertial_parameters.values()), dtype=float)
        if tuple(mechanism.inertial_parameters) != self.names or not np.allclose(
                theta, self.centre, rtol=1e-12, atol=0.0):
            raise InputError(f"the uncertainty set is not centred on {mechanism.name!r}'s model "
                             "(build it on the planner's mechanism)")

    def theta(self, errors) -> np.ndarray:
        """``θ_c + Σ e_j d_j`` for errors ``e`` (shape (k,), or (V, k) for several)."""
        return self.centre + np.asarray(errors, dtype=float) @ self.directions

    def vertices(self, scale: float = 1.0) -> np.ndarray:
        """The errors at the box's corners, ``±scale·h_j`` each. Shape (2**k, k).

        Raises
        ------
        InputError
            More than ``log2(MAX_VERTICES)`` parameters.
        """
        k = len(self.parameters)
        if 2 ** k > MAX_VERTICES:
            raise InputError(f"{k} uncertain parameters have {2 ** k} vertices, more than "
                             f"{MAX_VERTICES}")
        signs = np.array(list(itertools.product((-1.0, 1.0), repeat=k)))
        return signs * (scale * self.half_widths)

    def to_dict(self) -> dict:
        return {"parameters": [p.to_dict() for p in self.parameters]}


def _some(names: Sequence[str], most: int = 8) -> str:
    shown = ", ".join(names[:most])
    return shown + (f", … {len(names) - most} more" if len(names) > most else "")
