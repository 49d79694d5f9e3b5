"""rewardc: reward specs (.rwd) compiled into modular agents, from Python.

The compiler (check, evaluate, analyze, compile), the dynamic agent (Agent), the built-in
environments (Environment, VectorEnvironment, their spaces in rewardc.spaces), and training
and evaluation on any environment with Gymnasium's reset/step, a vector one too (train,
GymAdapter). docs/python.md describes every function.
"""

from ._errors import CheckpointError, CheckpointWarning, Diagnostic, SpecError, SpecWarning
from ._rewardc import (
    Agent,
    Environment,
    VectorEnvironment,
    analyze,
    check,
    compile,
    environment_names,
    evaluate,
)
from ._training import GymAdapter, train
from . import spaces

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

__version__ = "0.1.0"
