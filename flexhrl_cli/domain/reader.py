"""Typed access to raw YAML data, failing with ``file:line key.path`` on the first problem."""

from __future__ import annotations

import difflib
import math
from typing import Any, Iterable, Sequence

from ..errors import SpecError
from ..readers import safe_name
from ..readers.limits import MAX_GRID_CELLS
from .yamlsource import KeyPath, SourceMap


class Reader:
    """Reads values out of the YAML tree of one file, each read naming its key path."""

    def __init__(self, source: SourceMap) -> None:
        self.source = source

    def fail(self, path: KeyPath, message: str, *, found: object = None,
             expected: str | None = None) -> SpecError:
        return SpecError(message, where=self.source.where(path), found=found, expected=expected)

    def mapping(self, value: Any, path: KeyPath, *, allowed: Iterable[str] | None = None,
                required: Sequence[str] = (), what: str = "a mapping") -> dict:
        if value is None and not required:
            return {}
        if not isinstance(value, dict):
            raise self.fail(path, f"expected {what}", found=_kind(value), expected=what)
        for key in value:
            if not isinstance(key, str):
                raise self.fail(path, "keys must be strings", found=key, expected="a name")
        if allowed is not None:
            allowed = list(allowed)
            for key in value:
                if key not in allowed:
                    raise self.fail(path + (key,), f"unknown key '{key}'", found=key,
                                    expected=suggest(key, allowed))
        for key in required:
            if key not in value:
                raise self.fail(path, f"missing required key '{key}'",
                                expected=f"'{key}' under {_where_key(path)}")
        return value

    def sequence(self, value: Any, path: KeyPath, *, what: str = "a list") -> list:
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.fail(path, f"expected {what}", found=_kind(value), expected=what)
        return value

    def name(self, value: Any, path: KeyPath, *, what: str = "a name") -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f"expected {what}", found=value, expected=what)
        return value

    def text(self, value: Any, path: KeyPath) -> str | None:
        if value is None:
            return None
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            raise self.fail(path, "expected a text", found=_kind(value), expected="a string")
        return str(value)

    def value(self, value: Any, path: KeyPath) -> str:
        """A variable value: strings, numbers and booleans are all spelled as text."""
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, (str, int, float)):
            return str(value)
        raise self.fail(path, "expected a value", found=_kind(value),
                        expected="a string or number")

    def number(self, value: Any, path: KeyPath, *, low: float | None = None,
               high: float | None = None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(path, "expected a number", found=value, expected=_range(low, high))
        if not math.isfinite(value):  # NaN passes every comparison below
            raise self.fail(path, "number is not finite", found=value,
                            expected=_range(low, high))
        if (low is not None and value < low) or (high is not None and value > high):
            raise self.fail(path, "number out of range", found=value, expected=_range(low, high))
        return float(value)

    def file_name(self, value: Any, path: KeyPath, *, what: str = "a name") -> str:
        """A name that becomes part of a file or folder name: it cannot leave its folder."""
        return safe_name(self.name(value, path), self.source.where(path),
                         what=what.removeprefix("a ").removeprefix("an "))

    def grid(self, width: int, height: int, path: KeyPath) -> tuple[int, int]:
        """A grid's size, bounded before its cells are listed."""
        if width * height > MAX_GRID_CELLS:
            raise self.fail(path, "grid is too large", found=f"{width} x {height} cells",
                            expected=f"at most {MAX_GRID_CELLS} cells (docs/input-limits.md)")
        return width, height

    def integer(self, value: Any, path: KeyPath, *, low: int = 0) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise self.fail(path, "expected a whole number", found=value,
                            expected=f"an integer >= {low}")
        return value


def suggest(key: str, allowed: Sequence[str]) -> str:
    """``one of a, b, c`` with a did-you-mean when a close match exists."""
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f"'{close[0]}' (did you mean it?) or " if close else ""
    listed = ", ".join(allowed[:20]) + (", ..." if len(allowed) > 20 else "")
    return f"{hint}one of {listed}" if allowed else "nothing here"


def _kind(value: Any) -> str:
    if value is None:
        return "nothing"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


def _range(low: float | None, high: float | None) -> str:
    if low is not None and high is not None:
        return f"a number in [{low:g}, {high:g}]"
    if low is not None:
        return f"a number >= {low:g}"
    return "a number"


def _where_key(path: KeyPath) -> str:
    return ".".join(str(p) for p in path) or "the top level"
