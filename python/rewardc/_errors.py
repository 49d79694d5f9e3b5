"""The exceptions and warnings of the rewardc module (docs/python.md, "Errors")."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional


@dataclass(frozen=True)
class Diagnostic:
    """One error, warning or note about a spec, where the command line prints it."""

    severity: str  # "error", "warning" or "note"
    file: str  # the spec's path, or "<string>" for text
    line: Optional[int]  # 1-based; None for an error about no place in the spec
    column: Optional[int]  # 1-based, in bytes
    message: str
    notes: List["Diagnostic"] = field(default_factory=list)

    def __str__(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}:{self.column}"
        return f"{where}: {self.severity}: {self.message}"


class SpecError(ValueError):
    """A spec that does not parse, resolve or analyze.

    `diagnostics` holds every error (rewardc.Diagnostic), `text` what `rewardc` prints for them
    (with the source lines and carets); str() of the error is that text.
    """

    def __init__(self, text: str, diagnostics=()):
        super().__init__(text.rstrip("\n"))
        self.text = text
        self.diagnostics = list(diagnostics)


class SpecWarning(UserWarning):
    """A warning about a spec, issued through Python's warnings module."""


class CheckpointWarning(UserWarning):
    """A checkpoint loaded into an agent trained otherwise (another gamma, arbiter, learner,
    reward...), or one that does not record how it was trained; issued by Agent.load."""


class CheckpointError(Exception):
    """A checkpoint that cannot be written, or read into this agent (another spec, a
    truncated or corrupted file)."""
