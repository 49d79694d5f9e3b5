# Types of rewardc._errors, as _errors.py declares them; a stub of its own so that the names it
# imports (dataclasses.field) are not taken for its own by stubtest.
from dataclasses import dataclass
from typing import Iterable, List, Optional

@dataclass(frozen=True)
class Diagnostic:
    severity: str
    file: str
    line: Optional[int]
    column: Optional[int]
    message: str
    notes: List[Diagnostic] = ...

class SpecError(ValueError):
    text: str
    diagnostics: List[Diagnostic]
    def __init__(self, text: str, diagnostics: Iterable[Diagnostic] = ...) -> None: ...

class SpecWarning(UserWarning): ...
class CheckpointWarning(UserWarning): ...
class CheckpointError(Exception): ...
