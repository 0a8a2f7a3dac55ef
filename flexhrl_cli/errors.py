"""The exception hierarchy every user-facing error comes from.

Each error knows *where* it happened (``file:line[:col]`` or a dotted key path), *what* was found
and *what* was expected, so that the CLI can print one line a domain author can act on.
"""

from __future__ import annotations


class FlexHRLError(Exception):
    """Base class of every error flexhrl reports to a user (the CLI exits with status 2)."""

    def __init__(self, message: str, *, where: str | None = None, found: object = None,
                 expected: str | None = None) -> None:
        self.message = message
        self.where = where
        self.found = found
        self.expected = expected
        super().__init__(self.line())

    def line(self) -> str:
        """The one line the CLI prints: ``where: message (found ..., expected ...)``."""
        parts = [self.message]
        details = []
        if self.found is not None:
            found = repr(self.found) if not isinstance(self.found, str) else f"'{self.found}'"
            if len(found) > 80:  # one line: a whole file's text is no help here
                found = found[:60] + " ... " + found[-12:]
            details.append(f"found {found}")
        if self.expected is not None:
            details.append(f"expected {self.expected}")
        if details:
            parts.append("(" + ", ".join(details) + ")")
        text = " ".join(parts)
        return f"{self.where}: {text}" if self.where else text


class SpecError(FlexHRLError):
    """A domain YAML file is malformed or inconsistent."""


class GrammarError(FlexHRLError):
    """An initial-state grammar does not parse, refers to unknown names, recurses or explodes."""


class PolicyFileError(FlexHRLError):
    """A policy file is missing, corrupt, of another format version or of another domain."""


class UsageError(FlexHRLError):
    """A command-line option or argument has an unusable value."""


class OutputError(FlexHRLError):
    """A result file could not be written (nothing half-written is left behind)."""
