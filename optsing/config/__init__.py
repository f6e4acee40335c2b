"""YAML problem configs: validated pydantic models that build API objects.

A config is a YAML mapping validated by a frozen pydantic model with unknown keys
forbidden, so that every mistake is reported with the path of the field
(``laws.1.duration: ...``). Mechanisms are named by the name they are registered
under in the entry-point group ``optsing.mechanisms`` (the ``optsing_problems``
package registers its own; a user's package can register more), or by a Python
file of the user's and the factory function in it.

Example (``configs/five_bar_inverse_dynamics.yaml``)::

    schema_version: 1
    mechanism: {name: five_bar, options: {model: rigid_bodies}}
    path: {kind: line, start: [0.1, 0.345], goal: [-0.1, 0.145]}
    laws:
      - {name: quintic, kind: quintic, duration: 2.0}
    samples: 401

- :mod:`~optsing.config.specs` — the parts several commands share (mechanism, path, time
  laws, limits, certification, workspace map, refinement, objective, controller);
- :mod:`~optsing.config.commands` — the config of each command;
- :mod:`~optsing.config.load` — :func:`load_config` and its one-line errors.
"""

from __future__ import annotations

from .commands import (COMMAND_CONFIGS, SCHEMA_VERSION, AnalyzeConfig, InverseDynamicsConfig, OcpSpec,
                       RetimeConfig, RetimeSpec, SimulateConfig, SimulationRunSpec, SolveConfig)
from .load import load_config, read_mapping, validate_config
from .specs import (MECHANISM_ENTRY_POINT_GROUP, CertificationSpec, LinePathSpec, MechanismSpec,
                    PaperMethodLawSpec, PiecewisePolynomialLawSpec, PolynomialLawSpec,
                    QuinticLawSpec, WorkspaceMapSpec, mechanism_cache, registered_mechanisms)

__all__ = [
    "MECHANISM_ENTRY_POINT_GROUP",
    "SCHEMA_VERSION",
    "COMMAND_CONFIGS",
    "MechanismSpec",
    "LinePathSpec",
    "QuinticLawSpec",
    "PolynomialLawSpec",
    "PiecewisePolynomialLawSpec",
    "PaperMethodLawSpec",
    "CertificationSpec",
    "WorkspaceMapSpec",
    "InverseDynamicsConfig",
    "AnalyzeConfig",
    "OcpSpec",
    "SolveConfig",
    "RetimeSpec",
    "RetimeConfig",
    "SimulationRunSpec",
    "SimulateConfig",
    "registered_mechanisms",
    "mechanism_cache",
    "load_config",
    "read_mapping",
    "validate_config",
]
