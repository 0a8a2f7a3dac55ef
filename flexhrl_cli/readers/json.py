"""Read JSON bounded: nesting checked before parsing, no NaN or infinity, no absurd numbers.

Python's ``json`` recurses once per level, so a 100,000-deep array ends in RecursionError; the
depth is measured first on the text with its strings blanked out (vectorised, linear). NaN,
``Infinity``, numbers that overflow to infinity and absurdly long numbers are refused with
their key path.
"""

from __future__ import annotations

import json as pyjson
import math
import os
import re
from typing import Any, Callable

import numpy as np

from ..errors import FlexHRLError, SpecError
from .limits import MAX_DEPTH, MAX_NUMBER_CHARS, MAX_TEXT_BYTES
from .source import KeyPath, format_path
from .text import decode, read_bytes

_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')
_OPEN, _CLOSE = np.zeros(256, np.int8), np.zeros(256, np.int8)
_OPEN[[ord("["), ord("{")]] = 1
_CLOSE[[ord("]"), ord("}")]] = 1


class _Refused:
    """Stands for a number the hooks refused, so the walk can name its key path."""

    __slots__ = ("text", "why")

    def __init__(self, text: str, why: str) -> None:
        self.text, self.why = text, why


def read_json(path: str | os.PathLike, *, what: str = "JSON file",
              error: type[FlexHRLError] = SpecError, max_bytes: int = MAX_TEXT_BYTES,
              object_pairs_hook: Callable | None = None) -> Any:
    """Read and parse ``path``; every problem is one ``error`` naming file, line and key path."""
    text = decode(read_bytes(path, what=what, error=error, max_bytes=max_bytes), str(path),
                  what=what, error=error)
    return parse_json(text, str(path), what=what, error=error,
                      object_pairs_hook=object_pairs_hook)


def parse_json(text: str, name: str, *, what: str = "JSON", error: type[FlexHRLError] = SpecError,
               first_line: int = 1, object_pairs_hook: Callable | None = None) -> Any:
    """Parse JSON ``text``; ``name`` and ``first_line`` place it in its file (a corpus line)."""
    _check_depth(text, name, first_line, error)
    refused: list[_Refused] = []

    def constant(token: str) -> _Refused:
        refused.append(_Refused(token, "is not finite"))
        return refused[-1]

    def floating(token: str) -> float | _Refused:
        value = float(token) if len(token) <= MAX_NUMBER_CHARS else math.inf
        if math.isfinite(value):
            return value
        refused.append(_Refused(token, "is not finite" if len(token) <= MAX_NUMBER_CHARS
                                else "is absurdly long"))
        return refused[-1]

    def integer(token: str) -> int | _Refused:
        if len(token) <= MAX_NUMBER_CHARS:
            return int(token)
        refused.append(_Refused(token, "is absurdly long"))
        return refused[-1]

    try:
        data = pyjson.loads(text, parse_constant=constant, parse_float=floating,
                            parse_int=integer, object_pairs_hook=object_pairs_hook)
    except pyjson.JSONDecodeError as exc:
        raise error(f"{what} is not JSON: {exc.msg} at column {exc.colno}",
                    where=f"{name}:{first_line + exc.lineno - 1}:{exc.colno}") from None
    except RecursionError:  # not reached after _check_depth; kept as the last guard
        raise error(f"{what} is nested too deeply", where=name,
                    expected=f"at most {MAX_DEPTH} levels") from None
    if refused:
        bad = refused[0]
        path = _find(data, bad, ()) or ()
        skeleton = _STRING.sub('""', text)  # strings hold no raw newline: lines are kept
        line = first_line + skeleton[:max(skeleton.find(bad.text), 0)].count("\n")
        where = f"{name}:{line}" + (f" {format_path(path)}" if path else "")
        shown = bad.text if len(bad.text) <= 30 else bad.text[:20] + "..."
        raise error(f"number {bad.why}", where=where, found=shown,
                    expected="a finite number (no NaN or infinity) of at most "
                             f"{MAX_NUMBER_CHARS} characters")
    return data


def _check_depth(text: str, name: str, first_line: int, error: type[FlexHRLError]) -> None:
    if text.count("[") + text.count("{") <= MAX_DEPTH:
        return
    skeleton = np.frombuffer(_STRING.sub('""', text).encode("utf-8", "replace"), dtype=np.uint8)
    depth = np.cumsum(_OPEN[skeleton].astype(np.int32) - _CLOSE[skeleton])
    deep = np.flatnonzero(depth > MAX_DEPTH)
    if deep.size:
        line = first_line + int(np.count_nonzero(skeleton[:deep[0]] == ord("\n")))
        raise error("JSON is nested too deeply", where=f"{name}:{line}",
                    found=f"more than {MAX_DEPTH} levels",
                    expected=f"at most {MAX_DEPTH} (docs/input-limits.md)")


def _find(data: Any, target: _Refused, path: KeyPath) -> KeyPath | None:
    """The key path of ``target`` (depth is bounded, so recursion is safe)."""
    if data is target:
        return path
    items = data.items() if isinstance(data, dict) else enumerate(data) \
        if isinstance(data, list) else ()
    for key, value in items:
        found = _find(value, target, path + (key,))
        if found is not None:
            return found
    return None
