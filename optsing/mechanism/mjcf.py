"""A mechanism's MJCF description: the XML, and how its state maps onto optsing's.

optsing's coordinates are the platform's ``x`` and the actuated joints' ``q``; an MJCF model
has a tree of joints with the loops closed by equality constraints. The mapping names the
MJCF actuators that drive optsing's joints (in the order of ``joint_coordinates``; each
actuator's joint is that joint), and where each platform coordinate is read. Nothing here
imports MuJoCo (the engine does: ``optsing.simulate.mujoco_engine``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..errors import MechanismDeclarationError

__all__ = ["PlatformReading", "MjcfDescription"]


@dataclass(frozen=True)
class PlatformReading:
    """Where one platform coordinate is read in the MJCF model.

    Attributes
    ----------
    kind : {"position", "angle", "rpy"}
        ``"position"``: a component of a site's world position; ``"angle"``: the rotation
        of a body about a world axis (a planar platform's angle); ``"rpy"``: a body's
        roll, pitch or yaw, ``R = R_z(yaw) R_y(pitch) R_x(roll)``. Angles are continuous
        along a run.
    name : str
        The site (position) or the body (angles).
    axis : int
        0, 1, 2: x, y, z (position, angle); roll, pitch, yaw (rpy).
    """

    kind: Literal["position", "angle", "rpy"]
    name: str
    axis: int

    def __post_init__(self) -> None:
        if self.kind not in ("position", "angle", "rpy"):
            raise MechanismDeclarationError(f"PlatformReading: kind {self.kind!r} is not "
                                            "'position', 'angle' or 'rpy'")
        if self.axis not in (0, 1, 2):
            raise MechanismDeclarationError(f"PlatformReading: axis {self.axis!r} is not 0, 1 or 2")


@dataclass(frozen=True)
class MjcfDescription:
    """An MJCF model of a mechanism, with its mapping onto optsing's coordinates.

    Attributes
    ----------
    xml : str
        The MJCF document (loop closures as ``equality`` constraints, a motor per
        actuated joint, contacts disabled where links overlap).
    actuators : tuple of str
        The MJCF actuators of optsing's joints, in the order of ``joint_coordinates``.
    platform : tuple of PlatformReading
        How to read each platform coordinate, in the order of ``platform_coordinates``.
    path : str, optional
        The file the XML was read from, if any: MuJoCo compiles it from there, so that
        its includes and assets resolve relative to it.
    """

    xml: str
    actuators: tuple[str, ...]
    platform: tuple[PlatformReading, ...]
    path: str | None = None
