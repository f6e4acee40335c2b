"""Shared by the mechanism factories: parameter overrides checked once."""

from __future__ import annotations

from dataclasses import asdict, fields

import numpy as np

from optsing import InputError


def checked_parameters(cls, factory: str, overrides: dict, may_be_zero: tuple[str, ...] = (),
                       signed: tuple[str, ...] = ()):
    """``cls(**overrides)`` with unknown names refused and every value a positive number
    (zero allowed for ``may_be_zero``, any finite number for ``signed``).

    Raises
    ------
    TypeError
        An unknown parameter name (as a wrong keyword argument would).
    InputError
        A value that is not finite, or not positive where it must be.
    """
    unknown = set(overrides) - {f.name for f in fields(cls)}
    if unknown:
        raise TypeError(f"{factory}: unknown parameter(s) {sorted(unknown)}")
    parameters = cls(**overrides)
    for name, value in asdict(parameters).items():
        allowed_zero = name in may_be_zero and value == 0
        if isinstance(value, bool) or not np.isfinite(value):
            raise InputError(f"{factory}: {name} must be a finite number, got {value!r}")
        if value <= 0 and not allowed_zero and name not in signed:
            raise InputError(f"{factory}: {name} must be a positive number, got {value!r}")
    return parameters


def mjcf_number(value) -> str:
    """A number as MJCF wants it: full precision, no numpy ``repr``."""
    return repr(float(value))


def mjcf_closure(site1: str, site2: str) -> str:
    """An equality ``connect`` closing a loop at two coincident sites: stiff (a time
    constant of 0.2 ms, twice MuJoCo's step) and nearly hard (impedance 0.9999)."""
    return (f'<connect site1="{site1}" site2="{site2}" solref="0.0002 1" '
            'solimp="0.9999 0.9999 0.001"/>')


def mjcf_document(model: str, gravity, bodies: str, closures: str, motors: str) -> str:
    """An MJCF document of a parallel mechanism: RK4 at 0.1 ms, ``gravity`` (x, y, z in
    m/s²), contacts off (links overlap), the bodies, the loop closures and the motors."""
    g = " ".join(mjcf_number(v) for v in gravity)
    return f"""<mujoco model="{model}">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="{g}">
    <flag contact="disable"/>
  </option>
  <worldbody>
    {bodies}
  </worldbody>
  <equality>
    {closures}
  </equality>
  <actuator>
    {motors}
  </actuator>
</mujoco>
"""
