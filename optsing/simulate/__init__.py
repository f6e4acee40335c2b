"""Forward simulation through Type-2 singularities, behind one engine interface.

- :mod:`~optsing.simulate.common` — the controller, perturbations, the case an engine
  runs and the result it returns; the drive references and the metrics every engine shares;
- :mod:`~optsing.simulate.descriptor` — the built-in engine: the descriptor form, CVODES;
- :mod:`~optsing.simulate.mujoco_engine` — MuJoCo on the mechanism's MJCF (``pip install
  'optsing[mujoco]'``), imported when first used.
"""

from __future__ import annotations

from typing import Callable

from ..errors import InputError

from .common import (Controller, DriveReference, Engine, Perturbation, SimulationCase,
                     SimulationFailure, SimulationResult, drive_reference, feedforward_torque,
                     finish)
from .descriptor import DescriptorEngine, simulate

__all__ = ["Controller", "Perturbation", "SimulationResult", "SimulationFailure", "simulate",
           "feedforward_torque", "SimulationCase", "Engine", "DescriptorEngine", "ENGINES",
           "DriveReference", "drive_reference", "finish"]


def _mujoco_engine() -> Engine:
    try:
        from .mujoco_engine import MujocoEngine  # MuJoCo is imported only for a MuJoCo run
    except ModuleNotFoundError as exc:
        if exc.name != "mujoco":
            raise
        raise InputError("engine: mujoco needs the mujoco package: pip install 'optsing[mujoco]'") from None
    return MujocoEngine()


#: The engines by name (``engine:`` in a simulate config).
ENGINES: dict[str, Callable[[], Engine]] = {DescriptorEngine.name: DescriptorEngine,
                                            "mujoco": _mujoco_engine}
