"""Read a file's bytes or text, refusing it before reading when it is larger than its bound."""

from __future__ import annotations

import os

from ..errors import FlexHRLError, SpecError
from .limits import MAX_TEXT_BYTES


def read_bytes(path: str | os.PathLike, *, what: str = "file",
               error: type[FlexHRLError] = SpecError, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The file's bytes; a missing, unreadable or too large file is one ``error``."""
    name = str(path)
    try:
        with open(path, "rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            if size > max_bytes:
                raise error(f"{what} is too large", where=name, found=f"{size} bytes",
                            expected=f"at most {max_bytes} bytes (docs/input-limits.md)")
            data = handle.read(max_bytes + 1)  # a growing file or a pipe is bounded too
    except FileNotFoundError:
        raise error(f"cannot read {what}: file not found", where=name) from None
    except IsADirectoryError:
        raise error(f"cannot read {what}: it is a folder", where=name, expected="a file") from None
    except OSError as exc:
        raise error(f"cannot read {what}: {exc.strerror or exc}", where=name) from None
    if len(data) > max_bytes:
        raise error(f"{what} is too large", where=name, found=f"more than {max_bytes} bytes",
                    expected=f"at most {max_bytes} bytes (docs/input-limits.md)")
    return data


def read_text(path: str | os.PathLike, *, what: str = "file",
              error: type[FlexHRLError] = SpecError, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The file as UTF-8 text (a byte-order mark is dropped); bad bytes name their line."""
    data = read_bytes(path, what=what, error=error, max_bytes=max_bytes)
    return decode(data, str(path), what=what, error=error)


def decode(data: bytes, where: str, *, what: str = "file",
           error: type[FlexHRLError] = SpecError) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise error(f"{what} is not valid UTF-8", where=f"{where}:{line}",
                    found=f"byte 0x{data[exc.start]:02x}", expected="UTF-8 text") from None
