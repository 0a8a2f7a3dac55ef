"""Read a file's bytes, text or lines: only a regular file, refused before reading when it is
larger than its bound."""

from __future__ import annotations

import os
import stat
from typing import BinaryIO, Iterator

from ..errors import FlexHRLError, SpecError, UsageError
from .limits import MAX_LINE_BYTES, MAX_TEXT_BYTES


_READ: set[tuple[int, int]] = set()  # (device, inode) of every file this command opened to read


def forget_reads() -> None:
    """A new command starts: what earlier commands in this process read is not its input (their
    files may be gone, and a new file may have been given one of their inode numbers)."""
    _READ.clear()


def was_read(path: str | os.PathLike) -> bool:
    """Whether this command has read ``path`` (the file itself, by any name or link)."""
    try:
        status = os.stat(path)
    except OSError:
        return False
    return (status.st_dev, status.st_ino) in _READ


def not_an_input(path: str | os.PathLike, where: str) -> None:
    """Refuse to write ``path`` when this command has read it: an output never replaces an
    input (``plot RUN --out RUN/curve.png`` would have written its table over RUN/curve.csv)."""
    if was_read(path):
        raise UsageError("would write over a file this command read", where=where,
                         found=str(path), expected="another name for the output")


def open_regular(path: str | os.PathLike, *, what: str = "file",
                 error: type[FlexHRLError] = SpecError, max_bytes: int = MAX_TEXT_BYTES,
                 expected: str | None = None) -> BinaryIO:
    """``path`` opened for reading when it is a regular file of at most ``max_bytes`` bytes.

    A FIFO, a device or a socket is refused without waiting for it (the file is opened
    non-blocking and checked on its descriptor), a folder too; the bound is on the file's size
    as the file system gives it, so a sparse file counts all its bytes."""
    name = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise error(f"cannot read {what}: file not found", where=name,
                    expected=expected) from None
    except IsADirectoryError:
        raise error(f"cannot read {what}: it is a folder", where=name,
                    expected=expected or "a file") from None
    except OSError as exc:
        raise error(f"cannot read {what}: {exc.strerror or exc}", where=name) from None
    try:
        status = os.fstat(fd)
        if stat.S_ISDIR(status.st_mode):
            raise error(f"cannot read {what}: it is a folder", where=name,
                        expected=expected or "a file")
        if not stat.S_ISREG(status.st_mode):
            raise error(f"cannot read {what}: not a regular file", where=name,
                        found=_kind(status.st_mode), expected=expected or "a regular file")
        if status.st_size > max_bytes:
            raise error(f"{what} is too large", where=name, found=f"{status.st_size} bytes",
                        expected=f"at most {max_bytes} bytes (docs/input-limits.md)")
        os.set_blocking(fd, True)
        _READ.add((status.st_dev, status.st_ino))
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _kind(mode: int) -> str:
    for test, kind in ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a device"),
                       (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "a special file"


def read_bytes(path: str | os.PathLike, *, what: str = "file",
               error: type[FlexHRLError] = SpecError, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The file's bytes; a missing, unreadable, special or too large file is one ``error``."""
    name = str(path)
    with open_regular(path, what=what, error=error, max_bytes=max_bytes) as handle:
        try:
            data = handle.read(max_bytes + 1)  # a growing file is bounded too
        except OSError as exc:
            raise error(f"cannot read {what}: {exc.strerror or exc}", where=name) from None
    if len(data) > max_bytes:
        raise error(f"{what} is too large", where=name, found=f"more than {max_bytes} bytes",
                    expected=f"at most {max_bytes} bytes (docs/input-limits.md)")
    return data


def read_lines(path: str | os.PathLike, *, what: str = "file",
               error: type[FlexHRLError] = SpecError, max_bytes: int = MAX_TEXT_BYTES,
               max_line: int = MAX_LINE_BYTES, expected: str | None = None) -> Iterator[bytes]:
    """The file's lines (bytes, newline kept), bounded in all and one by one."""
    name = str(path)
    handle = open_regular(path, what=what, error=error, max_bytes=max_bytes, expected=expected)
    total, number = 0, 0
    with handle:
        while True:
            try:
                line = handle.readline(max_line + 1)
            except OSError as exc:
                raise error(f"cannot read {what}: {exc.strerror or exc}", where=name) from None
            if not line:
                return
            number += 1
            total += len(line)
            if len(line) > max_line:
                raise error(f"{what} has a line that is too long", where=f"{name}:{number}",
                            found=f"more than {max_line} bytes",
                            expected=f"at most {max_line} bytes a line (docs/input-limits.md)")
            if total > max_bytes:
                raise error(f"{what} is too large", where=name,
                            found=f"more than {max_bytes} bytes",
                            expected=f"at most {max_bytes} bytes (docs/input-limits.md)")
            yield line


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
