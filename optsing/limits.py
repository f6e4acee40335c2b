"""Drive and joint limits: one object, one spelling, validated and resolved once.

Every planner, the certificate, the configs and the reports use :class:`DriveLimits`
and the names of its fields — in config keys, in API keywords and in JSON:

=========================  ==========================================  ============
name                       meaning                                      shape
=========================  ==========================================  ============
``torque_limit``           ``|τ_i| ≤ τ_max,i``                          (n,)
``torque_rate_limit``      ``|τ̇_i| ≤ r_i``                             (n,)
``joint_velocity_limit``   ``|q̇_i| ≤ v_i``                              (n,)
``joint_acceleration_limit``  ``q̈_i`` while ``|q̇_i|`` grows (or both    (n,)
                           ways without a deceleration limit)
``joint_deceleration_limit``  ``q̈_i`` while ``|q̇_i|`` shrinks:          (n,)
                           ``−d_i ≤ sign(q̇_i) q̈_i ≤ a_i``
``joint_range``            ``lo_i ≤ q_i ≤ hi_i``                        (n, 2)
``passive_joint_range``    ``lo_j ≤ p_j(x, q) ≤ hi_j`` per named        {name: (2,)}
                           passive joint the mechanism declares
=========================  ==========================================  ============

A rate limit is one positive number for every drive or one per drive; a range is one
``[min, max]`` for every joint or one per joint. Units are the drives' own (N·m or N,
rad or m, per s).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence

import numpy as np

from .errors import InputError

__all__ = ["RATE_LIMITS", "RANGE_LIMITS", "LIMIT_NAMES", "DriveLimits"]

#: Bounds on efforts and joint rates: one positive value per drive.
RATE_LIMITS = ("torque_limit", "torque_rate_limit", "joint_velocity_limit",
               "joint_acceleration_limit", "joint_deceleration_limit")
#: Bounds on joint positions: ``[min, max]`` per joint.
RANGE_LIMITS = ("joint_range", "passive_joint_range")
#: Every limit, in the order reports list them.
LIMIT_NAMES = RATE_LIMITS + RANGE_LIMITS


def _numbers(value, name: str) -> np.ndarray:
    """A copy of ``value`` as floats (booleans are not numbers here), or InputError."""
    flat = np.ravel(np.asarray(value, dtype=object))
    if any(isinstance(v, (bool, np.bool_)) for v in flat):
        raise InputError(f"{name}: expected numbers, got a boolean")
    if any(isinstance(v, (str, bytes)) for v in flat):
        raise InputError(f"{name}: expected numbers, got {value!r}")
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected numbers, got {value!r}") from None


def _rate(value, name: str, n: int) -> np.ndarray | None:
    if value is None:
        return None
    array = _numbers(value, name)
    if array.ndim > 1:
        raise InputError(f"{name}: one number, or one per drive (got shape {list(array.shape)})")
    array = array.ravel()
    if array.size == 1:
        array = np.full(n, float(array[0]))
    if array.size != n:
        raise InputError(f"{name}: {array.size} values for {n} drives")
    if not np.all(np.isfinite(array)) or np.any(array <= 0):
        raise InputError(f"{name}: every value must be a positive number, got {array.tolist()}")
    array.setflags(write=False)
    return array


def _range(value, name: str, count: int, what: str) -> np.ndarray:
    array = _numbers(value, name)
    if array.shape == (2,):
        array = np.tile(array, (count, 1))
    if array.shape != (count, 2):
        raise InputError(f"{name}: give [min, max] or one [min, max] per {what} "
                         f"({count}), got shape {list(array.shape)}")
    if not np.all(np.isfinite(array)) or np.any(array[:, 0] >= array[:, 1]):
        raise InputError(f"{name}: each range needs finite min < max, got {array.tolist()}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class DriveLimits:
    """Every limit of a plan, resolved to arrays (see the module's table).

    Build it with :meth:`resolve`, which validates each value once and names the field
    in its errors; a field left ``None`` (or an empty ``passive_joint_range``) is not
    imposed.

    Attributes
    ----------
    drives : tuple of str
        The actuated joints' names, length n.
    torque_limit, torque_rate_limit, joint_velocity_limit : ndarray or None
        Shape (n,).
    joint_acceleration_limit, joint_deceleration_limit : ndarray or None
        Shape (n,). A deceleration limit needs an acceleration limit.
    joint_range : ndarray or None
        Shape (n, 2): ``[min, max]`` per drive.
    passive_joint_range : dict of str to ndarray
        ``[min, max]`` (shape (2,)) per named passive joint.

    Examples
    --------
    >>> limits = DriveLimits.resolve(("q1", "q2"), torque_limit=0.3435,
    ...                              joint_range=[[-1.0, 3.0], [0.0, 3.5]])
    >>> limits.torque_limit.tolist(), limits.given()
    ([0.3435, 0.3435], ('torque_limit', 'joint_range'))
    """

    drives: tuple[str, ...]
    torque_limit: np.ndarray | None = None
    torque_rate_limit: np.ndarray | None = None
    joint_velocity_limit: np.ndarray | None = None
    joint_acceleration_limit: np.ndarray | None = None
    joint_deceleration_limit: np.ndarray | None = None
    joint_range: np.ndarray | None = None
    passive_joint_range: Mapping[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def resolve(cls, drives: Sequence[str] | Any, passive_joints: Sequence[str] = (),
                limits: "DriveLimits | None" = None, **values: Any) -> "DriveLimits":
        """Validate and resolve limits for a mechanism's drives.

        Parameters
        ----------
        drives : sequence of str or Mechanism
            The actuated joints' names; a mechanism gives its ``joint_coordinates`` and
            ``passive_joint_names``.
        passive_joints : sequence of str, optional
            Names of the passive joints that ``passive_joint_range`` may bound.
        limits : DriveLimits, optional
            Limits resolved before (returned as they are; give either this or values).
        **values
            The limits by their names (module table); ``None`` leaves one out.

        Raises
        ------
        InputError
            An unknown name, a wrong count, a non-positive rate limit, an empty range.
        """
        if hasattr(drives, "joint_coordinates"):
            passive_joints = tuple(getattr(drives, "passive_joint_names", ()))
            drives = drives.joint_coordinates
        drives = tuple(drives)
        if limits is not None and not isinstance(limits, DriveLimits):
            raise InputError(f"limits: a DriveLimits, not {type(limits).__name__} (or give the "
                             "limits by name: torque_limit=...)")
        if limits is not None:
            if any(v is not None for v in values.values()):
                raise InputError("give either limits or the individual limit keywords, not both")
            if limits.drives != drives:
                raise InputError(f"the limits are for drives {limits.drives}, not {drives}")
            return limits
        unknown = sorted(set(values) - set(LIMIT_NAMES))
        if unknown:
            raise InputError(f"{unknown[0]}: not a limit (known: {', '.join(LIMIT_NAMES)})")
        n = len(drives)
        resolved: dict[str, Any] = {name: _rate(values.get(name), name, n) for name in RATE_LIMITS}
        if resolved["joint_deceleration_limit"] is not None and resolved["joint_acceleration_limit"] is None:
            raise InputError("joint_deceleration_limit needs joint_acceleration_limit")
        if values.get("joint_range") is not None:
            resolved["joint_range"] = _range(values["joint_range"], "joint_range", n, "drive")
        passive = {}
        ranges = values.get("passive_joint_range") or {}
        if not isinstance(ranges, Mapping):
            raise InputError("passive_joint_range: a mapping {passive joint: [min, max]}")
        for joint, value in ranges.items():
            if joint not in passive_joints:
                known = ", ".join(passive_joints) or "none declared"
                raise InputError(f"passive_joint_range.{joint}: not a passive joint of the "
                                 f"mechanism ({known})")
            passive[joint] = _range(value, f"passive_joint_range.{joint}", 1, "joint")[0]
        return cls(drives=drives, passive_joint_range=passive, **resolved)

    def given(self) -> tuple[str, ...]:
        """Names of the limits that are imposed, in the module table's order."""
        def imposed(name):
            value = getattr(self, name)
            return bool(value) if name == "passive_joint_range" else value is not None

        return tuple(name for name in LIMIT_NAMES if imposed(name))

    def __bool__(self) -> bool:
        return bool(self.given())

    @property
    def deceleration(self) -> np.ndarray | None:
        """The bound while ``|q̇_i|`` shrinks: the deceleration limit, else the acceleration's."""
        if self.joint_deceleration_limit is not None:
            return self.joint_deceleration_limit
        return self.joint_acceleration_limit

    def with_limit(self, name: str, value: np.ndarray) -> "DriveLimits":
        """A copy with one rate limit replaced (a back-off of that limit alone)."""
        if name not in RATE_LIMITS:
            raise InputError(f"{name}: only rate limits can be backed off")
        return replace(self, **{name: _rate(value, name, len(self.drives))})

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every limit by its name, ``None`` where not imposed."""
        out: dict[str, Any] = {}
        for name in LIMIT_NAMES:
            value = getattr(self, name)
            if name == "passive_joint_range":
                out[name] = {k: v.tolist() for k, v in value.items()} or None
            else:
                out[name] = None if value is None else value.tolist()
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DriveLimits):
            return NotImplemented
        return self.to_dict() == other.to_dict() and self.drives == other.drives

    __hash__ = None  # type: ignore[assignment]
