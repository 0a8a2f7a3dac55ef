"""Single training runs read back for ``flexhrl plot``: each run folder's curve.csv (and the
label its summary.json gives), with errors a user can act on. Nothing here prints.

``compare.read_curve`` reads the same format differently on purpose: there a bad file is no
error but a run to train again.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FlexHRLError, UsageError
from ..readers import read_json, read_text
from .train import CURVE_COLUMNS

MAX_CURVE_BYTES = 256 * 2**20  # a million-dialogue curve is about 60 MB

PLOTTED = ("episode", "reward", "state_actions")


@dataclass
class RunCurve:
    folder: Path
    label: str
    columns: dict[str, np.ndarray]


def _label(folder: Path) -> str:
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
    """The curve of one ``flexhrl train`` run folder (or a curve.csv named directly)."""
    folder = Path(folder)
    path = folder if folder.suffix == ".csv" else folder / "curve.csv"
    if not path.is_file():
        raise UsageError("no learning curve here", where=str(path),
                         expected="a folder written by flexhrl train (with curve.csv)")
    text = read_text(path, what="learning curve", error=UsageError, max_bytes=MAX_CURVE_BYTES)
    try:
        with io.StringIO(text, newline="") as handle:
            reader = csv.DictReader(handle)
            missing = [c for c in PLOTTED if c not in (reader.fieldnames or ())]
            if missing:
                raise UsageError("not a learning curve", where=f"{path}:1",
                                 found=",".join(reader.fieldnames or ()),
                                 expected=f"the columns {','.join(CURVE_COLUMNS)}")
            rows = list(reader)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise UsageError(f"cannot read the learning curve: {exc}", where=str(path)) from None
    columns: dict[str, list[float]] = {c: [] for c in PLOTTED}
    for line, row in enumerate(rows, start=2):
        for c in PLOTTED:
            try:
                value = float(row[c])
                if not math.isfinite(value):
                    raise ValueError(value)
                columns[c].append(value)
            except (TypeError, ValueError):
                raise UsageError("not a number", where=f"{path}:{line} {c}", found=row[c],
                                 expected="a finite number") from None
    if not rows:
        raise UsageError("the learning curve is empty", where=str(path),
                         expected="one row per training dialogue")
    run_folder = path.parent
    return RunCurve(run_folder, _label(run_folder),
                    {c: np.asarray(v) for c, v in columns.items()})


def plotted_rows(runs: list[RunCurve], window: int) -> list[dict]:
    """The numbers the figure shows, one row per (run, episode): for the CSV beside it."""
    from .summary import moving_average

    out = []
    for run in runs:
        smooth = moving_average(run.columns["reward"], window)
        for i, episode in enumerate(run.columns["episode"]):
            out.append({"run": run.label, "episode": int(episode),
                        "reward": run.columns["reward"][i],
                        f"reward_ma{window}": round(float(smooth[i]), 6),
                        "state_actions": int(run.columns["state_actions"][i])})
    return out
