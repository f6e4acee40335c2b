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
