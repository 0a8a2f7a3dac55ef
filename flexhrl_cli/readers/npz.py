"""Read ``.npz`` arrays without pickle, checking every header before any array is allocated.

``np.load`` allocates each array from its header's shape before reading the data, so a 5 MB
file can ask for 10 GB. Here every member's header is read first: the dtype must be plain
(no objects), the declared sizes must add up to at most MAX_NPZ_BYTES and agree with the
member's stored size. Only then are the arrays read; floating arrays must be finite.
"""

from __future__ import annotations

import os
import zipfile
import zlib
from typing import BinaryIO

import numpy as np

from ..errors import FlexHRLError, PolicyFileError
from .limits import MAX_NPZ_BYTES, MAX_NPZ_ENTRIES
from .text import open_regular


_ZIP_SLACK = 2**20  # the archive's own bytes beyond its arrays


def _what_it_is(handle: BinaryIO) -> str:
    """What a file that is not an archive seems to be, in words."""
    sample = handle.read(512)
    if not sample:
        return "the file is empty"
    try:
        text = sample.decode("utf-8")
    except UnicodeDecodeError:
        return "it holds other binary data, not an .npz archive"
    return "it is text, not an .npz archive" if text.isprintable() or "\n" in text \
        else "it holds other data, not an .npz archive"


class _Bad(Exception):
    def __init__(self, message: str, **details) -> None:
        super().__init__(message)
        self.message, self.details = message, details


def read_npz(path: str | os.PathLike, *, what: str = "array file",
             error: type[FlexHRLError] = PolicyFileError, expected: str = "an .npz file",
             max_bytes: int = MAX_NPZ_BYTES, finite: bool = True) -> dict[str, np.ndarray]:
    """Every array in ``path`` by name; any problem is one ``error`` naming the file."""
    name = str(path)
    if os.path.isdir(path) and os.path.isfile(os.path.join(path, "policy.npz")):
        raise error(f"{what} is a folder", where=name,
                    expected=f"the file inside it: {os.path.join(name, 'policy.npz')}")
    if not os.path.lexists(path):
        raise error(f"{what} not found", where=name, expected=expected)
    handle = open_regular(path, what=what, error=error, expected=expected,
                          max_bytes=max_bytes + _ZIP_SLACK)
    with handle:
        head = handle.read(4)
        handle.seek(0)
        if head[:2] != b"PK":
            raise error(f"not a {what}: {_what_it_is(handle)}", where=name, expected=expected)
        try:
            with zipfile.ZipFile(handle) as archive:
                headers = _headers(archive, max_bytes)
                arrays = {key: _array(archive, info) for key, info in headers.items()}
        except _Bad as bad:
            raise error(f"{what} {bad.message}", where=name, **bad.details) from None
        except (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError, KeyError,
                NotImplementedError, RuntimeError):
            raise error(f"{what} is damaged: a truncated or corrupt .npz archive", where=name,
                        expected=expected) from None
    if finite:
        for key, array in arrays.items():
            if array.dtype.kind in "fc" and not np.all(np.isfinite(array)):
                raise error(f"{what} holds a value that is not finite", where=f"{name} {key}",
                            expected="finite numbers (no NaN or infinity)")
    return arrays


def _headers(archive: zipfile.ZipFile, max_bytes: int) -> dict[str, zipfile.ZipInfo]:
    infos = archive.infolist()
    if len(infos) > MAX_NPZ_ENTRIES:
        raise _Bad("has too many arrays", found=len(infos), expected=f"at most {MAX_NPZ_ENTRIES}")
    total, out = 0, {}
    for info in infos:
        if not info.filename.endswith(".npy"):
            raise _Bad("holds a member that is not an array", found=info.filename,
                       expected="only .npy members")
        with archive.open(info) as handle:
            shape, dtype, offset = _header(handle)
        if dtype.hasobject:
            raise _Bad("holds an object array (pickle)", found=info.filename,
                       expected="plain numbers only")
        size = int(np.prod(shape, dtype=object)) * dtype.itemsize
        total += size
        if total > max_bytes:
            raise _Bad("declares arrays too large", found=f"{total} bytes",
                       expected=f"at most {max_bytes} bytes in all (docs/input-limits.md)")
        if info.file_size != offset + size:
            raise _Bad("has an array whose data does not match its header",
                       found=f"{info.filename}: {info.file_size - offset} bytes",
                       expected=f"{size} bytes for {dtype}{list(shape)}")
        out[info.filename[:-4]] = info
    return out


def _header(handle: BinaryIO) -> tuple[tuple[int, ...], np.dtype, int]:
    version = np.lib.format.read_magic(handle)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(handle)
    elif version == (2, 0):
        shape, _, dtype = np.lib.format.read_array_header_2_0(handle)
    else:
        raise _Bad("has an array of an unknown .npy version", found=str(version),
                   expected="version 1.0 or 2.0")
    return tuple(shape), dtype, handle.tell()


def _array(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    with archive.open(info) as handle:
        return np.lib.format.read_array(handle, allow_pickle=False)
