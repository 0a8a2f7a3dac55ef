"""Single training runs read back for ``flexhrl plot``: each run folder's curve.csv (and the
label its summary.json gives), with errors a user can act on. Nothing here prints.

``compare.read_curve`` reads the same format differently on purpose: there a bad file is no
error but a run to train again.
"""

from __future__ import annotations

import csv
import math
from array import array
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from ..errors import FlexHRLError, UsageError
from ..readers import read_json, read_lines, shown
from ..readers.limits import MAX_CURVE_BYTES, MAX_CURVE_LINE, MAX_CURVE_ROWS
from .train import CURVE_COLUMNS

PLOTTED = ("episode", "reward", "state_actions")


@dataclass
class RunCurve:
    folder: Path
    label: str
    columns: dict[str, np.ndarray]


def _label(folder: Path) -> str:
    """The run's name in a figure's legend and the table: display text, so control characters
    from a folder name or a summary are shown escaped (``readers.shown``), never drawn raw."""
    return shown(_raw_label(folder), 200)


def _raw_label(folder: Path) -> str:
    path = folder / "summary.json"
    try:
        data = read_json(path, what="run summary")
    except FlexHRLError:  # a label is a nicety: an unreadable summary just goes without
        return folder.name
    if not isinstance(data, dict):
        return folder.name
    parts = [str(data[k]) for k in ("domain", "control") if data.get(k)]
    if data.get("world"):
        parts.append(f"{data['world']} world")
    seed = data.get("init_policy", {}).get("seed") if isinstance(data.get("init_policy"),
                                                                   dict) else None
    if seed is not None:
        parts.append(f"continued from seed {seed}")
    return f"{folder.name}: " + ", ".join(parts) if parts else folder.name


def read_run(folder: Path) -> RunCurve:
    """The curve of one ``flexhrl train`` run folder (or a curve.csv named directly).

    Read line by line into arrays of the plotted columns only, so memory stays a few times the
    rows (8 bytes a number), whatever the file holds besides; at most MAX_CURVE_ROWS rows."""
    folder = Path(folder)
    path = folder if folder.suffix == ".csv" else folder / "curve.csv"
    if not path.exists() and not path.is_symlink():
        raise UsageError("no learning curve here", where=str(path),
                         expected="a folder written by flexhrl train (with curve.csv)")
    lines = read_lines(path, what="learning curve", error=UsageError, max_bytes=MAX_CURVE_BYTES,
                       max_line=MAX_CURVE_LINE,
                       expected="a folder written by flexhrl train (with curve.csv)")
    texts = (_decode(raw, path, number) for number, raw in enumerate(lines, start=1))
    reader = csv.reader(texts)
    try:
        header = next(reader, None) or []
        missing = [c for c in PLOTTED if c not in header]
        if missing:
            raise UsageError("not a learning curve", where=f"{path}:1",
                             found=",".join(header)[:200],
                             expected=f"the columns {','.join(CURVE_COLUMNS)}")
        at = [header.index(c) for c in PLOTTED]
        columns = {c: array("d") for c in PLOTTED}
        for line, row in enumerate(reader, start=2):
            if line - 1 > MAX_CURVE_ROWS:
                raise UsageError("the learning curve has too many rows", where=str(path),
                                 found=f"more than {MAX_CURVE_ROWS:,}",
                                 expected=f"at most {MAX_CURVE_ROWS:,} (docs/input-limits.md)")
            for c, i in zip(PLOTTED, at):
                columns[c].append(_number(row[i] if i < len(row) else "", path, line, c))
    except csv.Error as exc:
        raise UsageError(f"cannot read the learning curve: {exc}", where=str(path)) from None
    if not len(columns["episode"]):
        raise UsageError("the learning curve is empty", where=str(path),
                         expected="one row per training dialogue")
    run_folder = path.parent
    return RunCurve(run_folder, _label(run_folder),
                    {c: np.frombuffer(v, dtype=np.float64) for c, v in columns.items()})


def _decode(raw: bytes, path: Path, number: int) -> str:
    try:
        return raw.decode("utf-8-sig" if number == 1 else "utf-8")
    except UnicodeDecodeError:
        raise UsageError("learning curve is not valid UTF-8", where=f"{path}:{number}",
                         expected="UTF-8 text") from None


def _number(text: str, path: Path, line: int, column: str) -> float:
    try:
        value = float(text) if len(text) <= 40 else math.nan
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise UsageError("not a number", where=f"{path}:{line} {column}", found=shown(text, 40),
                         expected="a finite number")
    return value


def plotted_rows(runs: list[RunCurve], window: int) -> Iterator[dict]:
    """The numbers the figure shows, one row per (run, episode), for the CSV beside it (made
    as it is written: a million rows are never held as dicts)."""
    from .summary import moving_average

    for run in runs:
        smooth = moving_average(run.columns["reward"], window)
        for i, episode in enumerate(run.columns["episode"]):
            yield {"run": run.label, "episode": int(episode),
                   "reward": float(run.columns["reward"][i]),
                   f"reward_ma{window}": round(float(smooth[i]), 6),
                   "state_actions": int(run.columns["state_actions"][i])}


def plotted_columns(window: int) -> list[str]:
    """The header of the table ``plotted_rows`` fills."""
    return ["run", "episode", "reward", f"reward_ma{window}", "state_actions"]
