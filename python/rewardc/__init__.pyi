# Types of the package rewardc: what __init__.py re-exports.
from . import spaces as spaces
from ._errors import (
    CheckpointError as CheckpointError,
    CheckpointWarning as CheckpointWarning,
    Diagnostic as Diagnostic,
    SpecError as SpecError,
    SpecWarning as SpecWarning,
)
from ._rewardc import (
    Agent as Agent,
    Environment as Environment,
    VectorEnvironment as VectorEnvironment,
    analyze as analyze,
    check as check,
    compile as compile,
    environment_names as environment_names,
    evaluate as evaluate,
)
from ._training import GymAdapter as GymAdapter, train as train

__all__ = [
    "Agent",
    "CheckpointError",
    "CheckpointWarning",
    "Diagnostic",
    "Environment",
    "GymAdapter",
    "SpecError",
    "SpecWarning",
    "VectorEnvironment",
    "analyze",
    "check",
    "compile",
    "environment_names",
    "evaluate",
    "spaces",
    "train",
]

__version__: str
