"""optsing: motion planning of parallel manipulators through Type-2 singularities.

Declare a mechanism once (:class:`Mechanism`); optsing derives its kinematics and
dynamics with CasADi, and plans and certifies motions that cross the Type-2 locus
with bounded efforts (Briot & Arakelian's condition ``t_sᵀ W_p = 0``).
"""

from __future__ import annotations

import logging
from importlib.metadata import PackageNotFoundError, version

from .errors import (
    ConfigError,
    InfeasibleError,
    InputError,
    MechanismDeclarationError,
    OptsingError,
    Type1SingularityError,
    UnreachablePoseError,
)
from .mechanism import (
    Mechanism,
    MechanismFunctions,
    MjcfDescription,
    MotionSamples,
    PlatformReading,
    PlanarRigidBody,
    Payload,
    PointMass,
    RigidBody,
    SubAssembly,
    WorkingMode,
)
from .ocp import (
    BoundaryState,
    FreePathOcp,
    ConditionForm,
    Objective,
    OcpResult,
    OcpStatus,
    PathOcp,
    solve_path_ocp,
)
from .laws import (DerivativeCondition, PaperMethodLaw, paper_method_law, polynomial_through,
                   rest_to_rest_through)
from .singularity import (
    DetectedCrossing,
    PathModel,
    PathCondition,
    WorkspaceMap,
    condition_residual,
    find_crossings,
    null_direction,
    path_condition,
    PointCondition,
    point_condition,
    workspace_map,
)
from .feasibility import (SlowMotionReport, check_path_ranges, check_rest_ends,
                          check_slow_motion, path_range_violation, static_torque)
from .limits import LIMIT_NAMES, DriveLimits
from .verify import (CertificationSettings, Certificate, CrossingReport, LimitCheck, Verdict,
                     certify)
from .ocp import NodeGrid, OcpNodes
from .retime import RetimeFailure, RetimeResult, retime

#: The commands (and what they import) load when first used: ``import optsing`` stays quick.
_LAZY = {"api": (".api", None), "RefineMode": (".api", "RefineMode"),
         "RefinementPolicy": (".api", "RefinementPolicy")}


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'optsing' has no attribute {name!r}")
    import importlib

    module_name, attribute = _LAZY[name]
    module = importlib.import_module(module_name, __name__)
    value = module if attribute is None else getattr(module, attribute)
    globals()[name] = value
    return value
from .trajectory import (
    BowedPath,
    GeometricPath,
    LinePath,
    PathTrajectory,
    PiecewisePolynomialLaw,
    PiecewisePolynomialTrajectory,
    PolynomialLaw,
    Trajectory,
    rest_to_rest_quintic,
)

try:
    __version__ = version("optsing")
except PackageNotFoundError:  # pragma: no cover - running from a bare checkout
    __version__ = "0.0.0+unknown"

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "ConfigError",
    "InfeasibleError",
    "DriveLimits",
    "LIMIT_NAMES",
    "LimitCheck",
    "NodeGrid",
    "OcpNodes",
    "RefineMode",
    "RefinementPolicy",
    "check_path_ranges",
    "path_range_violation",
    "InputError",
    "MechanismDeclarationError",
    "OptsingError",
    "Type1SingularityError",
    "UnreachablePoseError",
    "Mechanism",
    "MechanismFunctions",
    "MjcfDescription",
    "MotionSamples",
    "PlatformReading",
    "PlanarRigidBody",
    "Payload",
    "PointMass",
    "RigidBody",
    "SubAssembly",
    "WorkingMode",
    "BowedPath",
    "GeometricPath",
    "LinePath",
    "PathTrajectory",
    "PiecewisePolynomialLaw",
    "PiecewisePolynomialTrajectory",
    "PolynomialLaw",
    "Trajectory",
    "rest_to_rest_quintic",
    "BoundaryState",
    "FreePathOcp",
    "ConditionForm",
    "Objective",
    "OcpResult",
    "OcpStatus",
    "PathOcp",
    "solve_path_ocp",
    "RetimeFailure",
    "RetimeResult",
    "retime",
    "DerivativeCondition",
    "PaperMethodLaw",
    "paper_method_law",
    "polynomial_through",
    "rest_to_rest_through",
    "DetectedCrossing",
    "PathModel",
    "PathCondition",
    "WorkspaceMap",
    "condition_residual",
    "find_crossings",
    "null_direction",
    "path_condition",
    "PointCondition",
    "point_condition",
    "workspace_map",
    "SlowMotionReport",
    "check_rest_ends",
    "check_slow_motion",
    "static_torque",
    "CertificationSettings",
    "Certificate",
    "CrossingReport",
    "Verdict",
    "certify",
    "__version__",
]
