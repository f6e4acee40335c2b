"""Model error as a box: uncertain inertial parameters and payloads of a mechanism.

With the motion fixed, a body-built mechanism's wrenches are linear in its bodies'
inertial parameters ``θ`` (:attr:`Mechanism.inertial_parameters`: masses and inertias
about fixed centres of mass, a payload's too). An :class:`UncertaintySet` is a box of
such errors: each :class:`UncertainParameter` moves ``θ`` along a fixed direction ``d_j``
by ``e_j ∈ [l_j, u_j]`` about the planner's model ``θ_p`` (the box's centre unless a
range says otherwise, ``l_j = −u_j``):

.. math::  \\theta = \\theta_p + \\sum_j e_j d_j ,
           \\qquad e_j = m_j + \\epsilon_j, \\ |\\epsilon_j| \\le h_j ,

``m_j = (l_j + u_j)/2`` the box centre's offset and ``h_j = (u_j − l_j)/2`` its half-width.

A parameter is a *group* of entries of ``θ`` (e.g. PAMINSA's three counterweights
``m7_1.mass``, ``m7_2.mass``, ``m7_3.mass`` as one ``m7``), selected by name patterns,
moved together either relatively (``d = θ_p`` on the group: ``e`` a fraction) or by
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
    """One uncertain parameter: a direction in ``θ`` and a range.

    Attributes
    ----------
    name : str
        Its label in reports (``"payload.mass"``, ``"m7"`` …).
    entries : tuple of str
        The entries of :attr:`Mechanism.inertial_parameters` it moves.
    direction : ndarray
        ``d``: the change of ``θ`` per unit of the parameter. Shape (P,).
    low, high : float
        The parameter lies in ``[low, high]`` about the planner's model (``low < 0 <
        high`` or an end at 0: the planner's model is in the box).
    unit : str
        The parameter's unit: ``"1"`` (a fraction of the planner's values), ``"kg"``,
        ``"kg·m²"``.
    """

    name: str
    entries: tuple[str, ...]
    direction: np.ndarray
    low: float
    high: float
    unit: str

    @property
    def half_width(self) -> float:
        """``h = (high − low)/2``."""
        return 0.5 * (self.high - self.low)

    @property
    def offset(self) -> float:
        """``m = (low + high)/2``: where the box's centre is, from the planner's model."""
        return 0.5 * (self.low + self.high)

    def to_dict(self) -> dict:
        return {"name": self.name, "entries": list(self.entries), "low": self.low,
                "high": self.high, "half_width": self.half_width, "unit": self.unit,
                "label": self.label()}

    def label(self) -> str:
        """The range as a person reads it: ``±0.25 kg`` or ``[0, 0.5] kg``."""
        unit = "" if self.unit == "1" else f" {self.unit}"
        if self.offset == 0.0:
            return f"{self.name} ±{self.half_width:.3g}{unit}"
        return f"{self.name} [{self.low:.3g}, {self.high:.3g}]{unit}"


@dataclass(frozen=True, eq=False)
class UncertaintySet:
    """A box of inertial errors about the planner's model (see the module).

    Attributes
    ----------
    names : tuple of str
        The names of ``θ``'s entries (the mechanism's inertial parameters), in order.
    model : ndarray
        ``θ_p``, the planner's model. Shape (P,).
    parameters : tuple of UncertainParameter
    """

    names: tuple[str, ...]
    model: np.ndarray
    parameters: tuple[UncertainParameter, ...]

    @classmethod
    def of(cls, mechanism, parameters: Sequence[dict]) -> "UncertaintySet":
        """The box of ``parameters`` on a mechanism's inertial parameters.

        Each parameter is a mapping: ``name``; ``select``, a name pattern or a list of
        them (``fnmatch``: ``"m7_*.mass"``; default: the name itself); and one of
        ``relative`` (a fraction of the planner's values: ``r`` for ``[−r, r]``, or
        ``[low, high]``), ``half_width`` (kg or kg·m², the same for every selected entry:
        ``[−h, h]``) or ``range`` (``[low, high]`` in kg or kg·m²), about the planner's
        model, which the range must contain.

        Raises
        ------
        InputError
            A pattern selects nothing, a name repeats, a range is empty or leaves out the
            planner's model, or the box reaches negative masses or inertias.
        """
        if mechanism.tree is not None:
            raise InputError(f"{mechanism.name!r} is read from MJCF: robust plans and model-error "
                             "boxes need a declared mechanism (not done for MJCF yet)")
        names = tuple(mechanism.inertial_parameters)
        model = np.array(list(mechanism.inertial_parameters.values()), dtype=float)
        if not names:
            raise InputError(f"{mechanism.name!r} has no inertial parameters (a declared "
                             "Lagrangian): nothing can be uncertain")
        built, seen = [], set()
        for k, spec in enumerate(parameters):
            if not isinstance(spec, dict) or not spec.get("name"):
                raise InputError(f"parameter {k}: a mapping with a 'name' (and 'select', "
                                 "'relative', 'half_width' or 'range')")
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
            given = [key for key in ("relative", "half_width", "range") if spec.get(key) is not None]
            if len(given) != 1:
                raise InputError(f"{where}: give one of 'relative', 'half_width' and 'range'")
            lo, hi = _range(where, given[0], spec[given[0]])
            if given[0] == "relative":
                unit, direction = "1", np.where(mask, model, 0.0)
                if not np.any(direction):
                    raise InputError(f"{where}: relative to {', '.join(entries)}, which the "
                                     "planner's model has at 0: give a half_width or range in kg")
            else:
                direction = mask.astype(float)
                masses = [e.endswith(".mass") for e in entries]
                unit = "kg" if all(masses) else "kg·m²" if not any(masses) else "kg or kg·m²"
            built.append(UncertainParameter(name, entries, direction, lo, hi, unit))
        if not built:
            raise InputError("an uncertainty set needs at least one parameter")
        box = cls(names, model, tuple(built))
        # Masses and principal inertias stay ≥ 0 over the whole box (products of inertia
        # may be negative); groups may overlap, so it is the sum over parameters.
        D = box.directions
        low = model + np.minimum(D * box.lows[:, None], D * box.highs[:, None]).sum(axis=0)
        positive = np.array([n.endswith((".mass", ".I", ".I_xx", ".I_yy", ".I_zz")) for n in names])
        below = positive & (low < -1e-12 * np.maximum(1.0, np.abs(model)))
        if below.any():
            k = int(np.argmax(below))
            raise InputError(f"the box takes {names[k]} below zero ({model[k]:g} at the model, "
                             f"{low[k]:g} at its lowest)")
        return box

    def _stacked(self, attribute: str) -> np.ndarray:
        return np.array([getattr(p, attribute) for p in self.parameters])

    directions = property(lambda self: self._stacked("direction"),
                          doc="``D``: row ``j`` is ``d_j``. Shape (k, P).")
    half_widths = property(lambda self: self._stacked("half_width"), doc="``h``. Shape (k,).")
    offsets = property(lambda self: self._stacked("offset"),
                       doc="``m``: the box centre's errors (0 when the planner's model is the "
                           "centre). Shape (k,).")
    lows = property(lambda self: self._stacked("low"), doc="Each range's low end. Shape (k,).")
    highs = property(lambda self: self._stacked("high"), doc="Each range's high end. Shape (k,).")

    def check_model(self, mechanism) -> None:
        """Raise unless ``mechanism``'s inertial parameters are this box's planner's model.

        Raises
        ------
        InputError
        """
        theta = np.array(list(mechanism.inertial_parameters.values()), dtype=float)
        if tuple(mechanism.inertial_parameters) != self.names or not np.allclose(
                theta, self.model, rtol=1e-12, atol=0.0):
            raise InputError(f"the uncertainty set is not about {mechanism.name!r}'s model "
                             "(build it on the planner's mechanism)")

    def worst(self, value, slopes) -> np.ndarray:
        """``max |value + Σ_j slopes_j e_j|`` over the box, for a linear function of the
        errors: ``|value + Σ_j slopes_j m_j| + Σ_j |slopes_j| h_j``. ``slopes`` has the
        parameters on its first axis (shape (k, …)); the result ``value``'s shape."""
        slopes = np.asarray(slopes, dtype=float)
        m = self.offsets.reshape((-1,) + (1,) * (slopes.ndim - 1))
        h = self.half_widths.reshape(m.shape)
        return np.abs(value + np.sum(slopes * m, axis=0)) + np.sum(np.abs(slopes) * h, axis=0)

    def theta(self, errors) -> np.ndarray:
        """``θ_p + Σ e_j d_j`` for errors ``e`` (shape (k,), or (V, k) for several)."""
        return self.model + np.asarray(errors, dtype=float) @ self.directions

    def vertices(self, scale: float = 1.0) -> np.ndarray:
        """The errors at the corners of ``scale``·box (scaled about the planner's model),
        ``scale·low_j`` or ``scale·high_j`` each. Shape (2**k, k).

        Raises
        ------
        InputError
            More than ``log2(MAX_VERTICES)`` parameters.
        """
        k = len(self.parameters)
        if 2 ** k > MAX_VERTICES:
            raise InputError(f"{k} uncertain parameters have {2 ** k} vertices, more than "
                             f"{MAX_VERTICES}")
        corners = np.array(list(itertools.product((0, 1), repeat=k)), dtype=bool)
        return scale * np.where(corners, self.highs, self.lows)

    def to_dict(self) -> dict:
        return {"parameters": [p.to_dict() for p in self.parameters]}


def _range(where: str, key: str, value) -> tuple[float, float]:
    """``(low, high)`` of a parameter's ``relative``, ``half_width`` or ``range``."""
    try:
        values = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{where}: {key} must be a number or [low, high]") from None
    if values.size == 1 and key != "range":
        lo, hi = -abs(float(values[0])), abs(float(values[0]))
    elif values.size == 2 and key != "half_width":
        lo, hi = float(values[0]), float(values[1])
    else:
        shape = "[low, high]" if key == "range" else "a number" if key == "half_width" else \
            "a number or [low, high]"
        raise InputError(f"{where}: {key} must be {shape}")
    if values.size == 2 and lo > hi:
        raise InputError(f"{where}: {key} [{lo:g}, {hi:g}] has its ends reversed")
    if not (np.isfinite(lo) and np.isfinite(hi) and lo <= 0.0 <= hi and lo < hi):
        raise InputError(f"{where}: {key} must span a range [{lo:g}, {hi:g}] with low ≤ 0 ≤ "
                         "high (the planner's model inside the box)")
    if key == "relative" and values.size == 1 and not hi < 1.0:
        raise InputError(f"{where}: relative must lie in (0, 1), got {hi:g}")
    if key == "relative" and not -1.0 < lo:
        raise InputError(f"{where}: relative must stay above -1 (a mass cannot vanish), got {lo:g}")
    return lo, hi


def _some(names: Sequence[str], most: int = 8) -> str:
    shown = ", ".join(names[:most])
    return shown + (f", … {len(names) - most} more" if len(names) > most else "")
