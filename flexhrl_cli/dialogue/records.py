"""The envelope shared by the JSON records play keeps (profiles, sessions)."""

from __future__ import annotations

from typing import Any, Callable, Iterable, NoReturn

from ..errors import SpecError
from ..readers import parse_json

Fail = Callable[..., NoReturn]


def failer(where: str) -> Fail:
    """``fail(message, key=None, found=None, expected=None)`` raising a SpecError at ``where``."""
    def fail(message: str, key: str | None = None, found: object = None,
             expected: str | None = None) -> NoReturn:
        raise SpecError(message, where=f"{where} {key}" if key else where, found=found,
                        expected=expected)
    return fail


def read_record(text: str, where: str, *, kind: str, format: str, version: int,
                known: Iterable[str], hint: str) -> dict[str, Any]:
    """Parse a record's JSON and check its format, version and keys (the first problem raises)."""
    fail = failer(where)
    data = parse_json(text, where, what=f"corrupt {kind} file")  # bounded: docs/input-limits.md
    if not isinstance(data, dict):
        fail(f"corrupt {kind} file: not a JSON object", found=type(data).__name__)
    if data.get("format") != format:
        fail(f"not a flexhrl {kind} file", "format", found=data.get("format"),
             expected=f"'{format}'")
    if data.get("version") != version or isinstance(data.get("version"), bool):
        fail(f"unsupported {kind} version", "version", found=data.get("version"),
             expected=f"version {version}")
    known = set(known)
    for key in data:
        if key not in known:
            fail(f"unknown key in {kind}", key, found=key, expected=", ".join(sorted(known)))
    return data
