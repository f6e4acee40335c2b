"""Exception hierarchy of optsing.

Every error that optsing raises on purpose derives from :class:`OptsingError`
and from the builtin it specialises, so that callers can catch either. The
command-line interface turns these into one-line messages and exit codes
(DESIGN.md §6): :class:`InputError` and its subclasses mean bad input (exit 2);
:class:`InfeasibleError`, a well-posed problem that has no solution (exit 1).
"""

from __future__ import annotations

__all__ = [
    "OptsingError",
    "InputError",
    "ConfigError",
    "MechanismDeclarationError",
    "UnreachablePoseError",
    "Type1SingularityError",
    "InfeasibleError",
]


class OptsingError(Exception):
    """Base class of every error optsing raises on purpose."""


class InputError(OptsingError, ValueError):
    """The input (a config, an argument, a pose) cannot be used as given."""


class ConfigError(InputError):
    """A problem config is malformed or inconsistent; the message names the field."""


class MechanismDeclarationError(InputError, TypeError):
    """A mechanism declaration is incomplete or inconsistent."""


class UnreachablePoseError(InputError):
    """A platform pose has no inverse-kinematics solution in the working mode."""


class Type1SingularityError(InputError):
    """A pose or a path reaches a Type-1 (serial) singularity, ``det B = 0``."""


class InfeasibleError(OptsingError):
    """A necessary condition fails, so no plan can exist; the message names the cause (exit 1)."""
