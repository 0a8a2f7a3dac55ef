"""Write files whole or not at all: a temporary file in the same folder, then a rename."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

from ..errors import OutputError


def write_atomic(path: Path, writer: Callable[[io.BufferedWriter], None]) -> None:
    """Call ``writer`` on a temporary binary file next to ``path``, then rename it over ``path``."""
    path = Path(path)
    try:
        _write_atomic(path, writer)
    except OSError as exc:
        raise OutputError(f"cannot write file: {exc.strerror or exc}", where=str(path),
                          expected="a writable folder (an earlier file there is left as it was)"
                          ) from None


def _write_atomic(path: Path, writer: Callable[[io.BufferedWriter], None]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make results private by accident
    try:
        with os.fdopen(fd, "wb") as handle:
            writer(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    write_atomic(path, lambda h: h.write(text.encode("utf-8")))


def write_json_atomic(path: Path, data: object) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def write_csv_atomic(path: Path, header: Sequence[str], rows: Iterable[Mapping[str, object]]) -> None:
    buffer = io.StringIO()
    out = csv.DictWriter(buffer, fieldnames=list(header), lineterminator="\n")
    out.writeheader()
    for row in rows:
        out.writerow(row)
    write_text_atomic(path, buffer.getvalue())
