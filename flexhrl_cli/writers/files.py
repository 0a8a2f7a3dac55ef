"""Write files whole or not at all, and sets of files as one set.

* one file: a temporary file in the same folder, then a rename (``write_atomic``);
* a set (the models ``fit`` writes, the three results of ``train --out``): the new set is built
  in a staging folder next to its target, then the two folder names are exchanged in one
  ``renameat2(RENAME_EXCHANGE)`` and the old set is removed (``replace_folder``). Where the
  exchange is not available, the old folder is first renamed aside; a kill between the two
  renames is repaired by the next run, which puts the old set back (``staging_folder``).

SIGINT and SIGTERM are held while a set is swapped, and ``WRITTEN`` records what this process
put in place, so that an interrupted command can say truthfully what was written.
"""

from __future__ import annotations

import contextlib
import csv
import ctypes
import glob
import io
import json
import operator
import os
import re
import shutil
import signal
import tempfile
from pathlib import Path
from typing import Callable, Iterable, Iterator, Mapping, Sequence

from ..errors import OutputError

Writer = Callable[[io.BufferedWriter], None]
WRITTEN: list[str] = []  # files and sets this process has put in place, in order
STAGING, ASIDE = ".staging-", ".old-"
_TEMPORARY = re.compile(r"^\..+\.(\d+)-[^.]*\.tmp$")  # .NAME.PID-RANDOM.tmp


def write_atomic(path: Path, writer: Writer) -> None:
    """Call ``writer`` on a temporary binary file next to ``path``, then rename it over ``path``."""
    path = Path(path)
    try:
        _write_atomic(path, writer)
    except OSError as exc:
        raise OutputError(f"cannot write file: {exc.strerror or exc}", where=str(path),
                          expected="a writable folder (an earlier file there is left as it was)"
                          ) from None
    if STAGING not in path.parent.name:  # files of a set count once the set is in place
        WRITTEN.append(str(path))


def _write_atomic(path: Path, writer: Writer) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}-", suffix=".tmp",
                               dir=path.parent)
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


def text_writer(text: str) -> Writer:
    return lambda handle: handle.write(text.encode("utf-8"))


def json_writer(data: object, where: str | None = None) -> Writer:
    try:
        text = json.dumps(data, indent=2, sort_keys=False, allow_nan=False)
    except ValueError as exc:  # NaN or infinity: not JSON, and never a result worth keeping
        raise OutputError(f"refusing to write a number that is not finite: {exc}", where=where,
                          expected="finite numbers") from None
    return text_writer(text + "\n")


def csv_writer(header: Sequence[str], rows: Iterable[Mapping[str, object]]) -> Writer:
    buffer = io.StringIO()
    names = list(header)
    rows = list(rows)
    fields = set(names)
    if len(names) > 1 and len(fields) == len(names) and all(r.keys() == fields for r in rows):
        # each row has exactly the header's fields: csv.DictWriter's lines, written in C
        out = csv.writer(buffer, lineterminator="\n")
        out.writerow(names)
        out.writerows(map(operator.itemgetter(*names), rows))
    else:
        dict_out = csv.DictWriter(buffer, fieldnames=names, lineterminator="\n")
        dict_out.writeheader()
        for row in rows:
            dict_out.writerow(row)
    return text_writer(buffer.getvalue())


def write_text_atomic(path: Path, text: str) -> None:
    write_atomic(path, text_writer(text))


def write_json_atomic(path: Path, data: object) -> None:
    write_atomic(path, json_writer(data, str(path)))


def write_csv_atomic(path: Path, header: Sequence[str],
                     rows: Iterable[Mapping[str, object]]) -> None:
    write_atomic(path, csv_writer(header, rows))


# ------------------------------------------------------------------------------- sets of files

def staging_folder(target: Path) -> Path:
    """A new empty folder next to ``target`` to build its next set in.

    Left-overs of earlier runs that were killed are dealt with first: their staging folders are
    removed, and a set renamed aside while ``target`` is missing is put back.
    """
    target = Path(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tidy(target)
        staging = target.parent / f".{target.name}{STAGING}{os.getpid()}"
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir()
    except OSError as exc:
        raise OutputError(f"cannot prepare the folder: {exc.strerror or exc}", where=str(target),
                          expected="a writable folder") from None
    return staging


def tidy(target: Path) -> None:
    """Remove what killed runs left next to ``target`` (never what a live run is building)."""
    target = Path(target)
    if not target.parent.is_dir():
        return
    for left in sorted(target.parent.glob(f".{glob.escape(target.name)}.*-*")):
        kind, _, pid = left.name[len(target.name) + 1:].rpartition("-")
        if kind + "-" not in (STAGING, ASIDE) or not pid.isdigit() or _alive_other(int(pid)):
            continue
        if kind + "-" == ASIDE and not target.exists():
            os.rename(left, target)  # killed between the two renames: the old set comes back
        else:
            shutil.rmtree(left, ignore_errors=True)
    for left in target.glob(".*.tmp") if target.is_dir() else ():
        match = _TEMPORARY.match(left.name)
        if match and not _alive_other(int(match.group(1))):
            left.unlink(missing_ok=True)


def replace_folder(staging: Path, target: Path) -> None:
    """Put the set built in ``staging`` in place of ``target`` as one set."""
    staging, target = Path(staging), Path(target)
    try:
        with hold_signals():
            if not target.exists():
                os.rename(staging, target)
            elif _exchange(staging, target):
                shutil.rmtree(staging)  # the old set, under the staging name now
            else:
                aside = target.parent / f".{target.name}{ASIDE}{os.getpid()}"
                os.rename(target, aside)
                os.rename(staging, target)
                shutil.rmtree(aside)
            _sync_folder(target.parent)
            WRITTEN.append(str(target))
    except OSError as exc:
        raise OutputError(f"cannot put the new files in place: {exc.strerror or exc}",
                          where=str(target), expected="a writable folder") from None


def write_set(folder: Path, writers: Mapping[str, Writer]) -> list[Path]:
    """Write the files ``writers`` names into ``folder`` so that they are replaced as a set.

    A folder that holds nothing but such a set (or nothing) is swapped whole. A folder that
    holds other files too (``--out .``) gets each file replaced whole, one after another.
    """
    folder = Path(folder)
    tidy(folder)
    others = [p for p in folder.iterdir() if p.name not in writers] if folder.is_dir() else []
    if others or folder.resolve() == Path.cwd().resolve():
        for name, writer in writers.items():
            write_atomic(folder / name, writer)
        return [folder / name for name in writers]
    staging = staging_folder(folder)
    try:
        for name, writer in writers.items():
            write_atomic(staging / name, writer)
        replace_folder(staging, folder)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return [folder / name for name in writers]


@contextlib.contextmanager
def hold_signals() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done (they are then delivered)."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):  # no pthread_sigmask on this platform
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


_RENAME_EXCHANGE, _AT_FDCWD = 2, -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two names in one system call (Linux renameat2); False where it is not available."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    done = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return done == 0


def _sync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _alive_other(pid: int) -> bool:
    """Whether another live process has this pid (its files are its own business)."""
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
