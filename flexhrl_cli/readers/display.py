"""Text from outside, made safe to print: the one sanitiser (docs/input-limits.md).

Whatever came from outside the program (typed text, names, file contents, values quoted in an
error message) goes through :func:`shown` before it reaches a terminal. Control characters
(C0 but for nothing, DEL, C1, and the Unicode format characters that reorder or hide text) are
written as escapes, so a person or a file cannot move the cursor, retitle the window, hide text
or split a one-line message. The data itself is never changed: only what is printed.
"""

from __future__ import annotations

import unicodedata

_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(ch: str) -> str:
    if ch in _NAMED:
        return _NAMED[ch]
    code = ord(ch)
    if code <= 0xFF:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


def _unsafe(ch: str) -> bool:
    code = ord(ch)
    if code < 0x20 or 0x7F <= code < 0xA0:
        return True
    return code > 0xA0 and unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp")


def shown(text: object, limit: int | None = None) -> str:
    """``text`` as one printable line: control characters escaped, optionally cut to ``limit``.

    A backslash is left as it is: the escapes are for a reader, not a round trip.
    """
    s = text if isinstance(text, str) else str(text)
    if any(_unsafe(ch) for ch in s):
        s = "".join(_escape(ch) if _unsafe(ch) else ch for ch in s)
    if limit is not None and len(s) > limit:
        s = s[: max(0, limit - 1)] + "…"
    return s
