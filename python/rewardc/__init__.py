"""rewardc: reward specs (.rwd) compiled into modular agents, from Python.

The compiler (check, evaluate, analyze, compile), the dynamic agent (Agent), the built-in
environments (Environment, VectorEnvironment where the build has it, their spaces in
rewardc.spaces) and training and evaluation on any environment with Gymnasium's reset/step,
a vector one too (train, GymAdapter). docs/python.md describes every function.
"""

from ._errors import CheckpointError, CheckpointWarning, Diagnostic, SpecError, SpecWarning
from ._rewardc import (
    Agent,
    Environment,
    analyze,
    check,
    compile,
    environment_names,
    evaluate,
)
from ._training import GymAdapter, train

# Parts of issue 32 that other branches add; a build without them still imports.
try:
    from ._rewardc import VectorEnvironment
except ImportError:
    pass
import importlib.util as _util

if _util.find_spec(__name__ + ".spaces") is not None:
    from . import spaces
del _util

__all__ = [
    "Agent",
    "CheckpointError",
    "CheckpointWarning",
    "Diagnostic",
    "Environment",
    "GymAdapter",
    "SpecError",
    "SpecWarning",
    "analyze",
    "check",
    "compile",
    "environment_names",
    "evaluate",
    "train",
]
if "VectorEnvironment" in globals():
    __all__.append("VectorEnvironment")
if "spaces" in globals():
    __all__.append("spaces")

__version__ = "0.1.0"
