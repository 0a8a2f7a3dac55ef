"""The consoles every command prints to."""

from __future__ import annotations

import os
import sys

from rich.console import Console

# Piped or redirected output is read in editors and logs: give tables room instead of 80 columns.
_WIDTH = None if sys.stdout.isatty() or "COLUMNS" in os.environ else 140
out = Console(highlight=False, width=_WIDTH)
err = Console(stderr=True, highlight=False)


def error_line(text: str) -> None:
    """The one line a user-facing error prints (no markup interpretation of the message)."""
    err.print(f"[bold red]error:[/] {escape(text)}", soft_wrap=True)


def escape(text: str) -> str:
    """``text`` from outside, safe to print: control characters shown escaped on one line
    (``readers.shown``, the one sanitiser), then rich's markup escaped."""
    from rich.markup import escape as _escape

    from ..readers import shown

    return _escape(shown(text))
