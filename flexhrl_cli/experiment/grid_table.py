"""A grid's table: one row per corpus design and user model, over corpus seeds and runs.

A row gathers the cells that differ only in their corpus seed. Its samples are the policies
trained in the fitted world, one per (corpus seed, training run) and control. Per control and
world it gives the mean dialogue reward with a 95 % Student t interval over those samples; per
world the verdict: the paired differences flexible − strict (same corpus seed and training
seed), their mean and interval, and the winner (the sign of the mean: ``flexible``,
``strict``, or ``tie`` at exactly 0). The two worlds agree when their winners are the same;
``agree_seeds`` counts the corpus seeds on which they do. ``gap_*`` is a control's fitted-world
mean minus its source-world mean. The off-support share is the fitted world's steps off the
corpus's support over all its steps (``LearntWorld.support_tally``), or empty where the world
does not count them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..writers.files import write_csv_atomic, write_json_atomic
from .evaluate import t_interval
from .grid_spec import AXES, GridSpec

TABLE_JSON, TABLE_CSV = "table.json", "table.csv"
WORLDS = ("source", "fitted")
DESIGN = tuple(a for a in AXES if a != "corpus_seed")

__all__ = ["COLUMNS", "TABLE_CSV", "TABLE_JSON", "rows", "verdict", "write_tables"]


def _interval(values) -> dict:
    mean, low, high = t_interval(list(values))
    return {"mean": round(mean, 4), "low": round(low, 4), "high": round(high, 4)}


def winner(mean: float) -> str:
    return "flexible" if mean > 0 else "strict" if mean < 0 else "tie"


def verdict(strict: list[float], flexible: list[float]) -> dict:
    """Which control wins in one world, and by how much (paired differences)."""
    diff = [f - s for s, f in zip(strict, flexible)]
    gap = _interval(diff)
    return {"winner": winner(float(np.mean(diff))), "gap": gap}


def _samples(cells: list[dict], world: str, control: str) -> list[float]:
    return [p[world]["reward"] for c in cells for p in c["policies"] if p["control"] == control]


def _row(design: dict, cells: list[dict]) -> dict:
    row: dict = {**design, "never_following_share": _share(design["strict_every"]),
                 "corpus_seeds": len(cells), "samples": sum(len(c["policies"]) for c in cells)
                 // 2}
    for world in WORLDS:
        for control in ("strict", "flexible"):
            row[f"{control}_{world}"] = _interval(_samples(cells, world, control))
            row[f"{control}_{world}_success"] = round(float(np.mean(
                [p[world]["success"] for c in cells for p in c["policies"]
                 if p["control"] == control])), 4)
        row[f"verdict_{world}"] = verdict(_samples(cells, world, "strict"),
                                          _samples(cells, world, "flexible"))
    row["agree"] = row["verdict_source"]["winner"] == row["verdict_fitted"]["winner"]
    row["agree_seeds"] = sum(
        verdict(_samples([c], "source", "strict"), _samples([c], "source", "flexible"))["winner"]
        == verdict(_samples([c], "fitted", "strict"), _samples([c], "fitted", "flexible")
                   )["winner"] for c in cells)
    for control in ("strict", "flexible"):
        row[f"gap_{control}"] = round(row[f"{control}_fitted"]["mean"]
                                      - row[f"{control}_source"]["mean"], 4)
    supports = [p["support"] for c in cells for p in c["policies"]]
    if supports and all(s is not None for s in supports):
        steps = sum(s["steps"] for s in supports)
        row["off_support_share"] = round(sum(s["off_support"] for s in supports) / steps, 4) \
            if steps else 0.0
    else:
        row["off_support_share"] = None  # this fitted world does not count its support
    if all("bootstrap" in p["fitted"] for c in cells for p in c["policies"]):
        row["corpus_interval"] = {control: _coverage(
            [p for c in cells for p in c["policies"] if p["control"] == control])
            for control in ("strict", "flexible")}
    return row


def _coverage(policies: list[dict]) -> dict:
    """How many policies' source-world reward lies inside their corpus interval, and the
    intervals' mean half-width (``experiment.bootstrap``)."""
    inside = sum(p["fitted"]["bootstrap"]["low"] <= p["source"]["reward"]
                 <= p["fitted"]["bootstrap"]["high"] for p in policies)
    half = float(np.mean([(p["fitted"]["bootstrap"]["high"] - p["fitted"]["bootstrap"]["low"])
                          / 2 for p in policies]))
    return {"covered": int(inside), "policies": len(policies), "half_width": round(half, 4)}


def _share(every: int) -> str:
    return "0" if every == 0 else f"1/{every}"


def rows(spec: GridSpec, results: list[dict]) -> list[dict]:
    """One row per design, in the order of the grid's cells."""
    groups: dict[tuple, list[dict]] = {}
    for data in results:
        key = tuple(data["cell"][a] for a in DESIGN)
        groups.setdefault(key, []).append(data)
    return [_row(dict(zip(DESIGN, key)), cells) for key, cells in groups.items()]


COLUMNS = (*DESIGN, "never_following_share", "corpus_seeds", "samples",
           *(f"{c}_{w}_{s}" for w in WORLDS for c in ("strict", "flexible")
             for s in ("mean", "low", "high", "success")),
           *(f"{w}_{s}" for w in WORLDS for s in ("winner", "gap", "gap_low", "gap_high")),
           "agree", "agree_seeds", "gap_strict", "gap_flexible", "off_support_share")


BOOTSTRAP_COLUMNS = tuple(f"{k}_{c}" for k in ("covered", "half_width")
                          for c in ("strict", "flexible"))  # with budget.bootstrap only


def flat(row: dict) -> dict:
    """A row as the CSV's columns."""
    out = {k: row[k] for k in (*DESIGN, "never_following_share", "corpus_seeds", "samples")}
    for world in WORLDS:
        for control in ("strict", "flexible"):
            for stat in ("mean", "low", "high"):
                out[f"{control}_{world}_{stat}"] = row[f"{control}_{world}"][stat]
            out[f"{control}_{world}_success"] = row[f"{control}_{world}_success"]
        v = row[f"verdict_{world}"]
        out.update({f"{world}_winner": v["winner"], f"{world}_gap": v["gap"]["mean"],
                    f"{world}_gap_low": v["gap"]["low"], f"{world}_gap_high": v["gap"]["high"]})
    out.update({k: row[k] for k in ("agree", "agree_seeds", "gap_strict", "gap_flexible")})
    out["off_support_share"] = "" if row["off_support_share"] is None \
        else row["off_support_share"]
    for control, figures in row.get("corpus_interval", {}).items():
        out[f"covered_{control}"] = figures["covered"]
        out[f"half_width_{control}"] = figures["half_width"]
    return out


def write_tables(folder: Path, spec: GridSpec, table: list[dict]) -> list[Path]:
    """table.json (the grid and every row) and table.csv (one line per row)."""
    folder = Path(folder)
    data = {k: v for k, v in spec.as_dict().items() if k != "source"}
    write_json_atomic(folder / TABLE_JSON, {"grid": data, "rows": table,
                                            "reward": "the dialogue reward, mean over greedy "
                                                      "dialogues, per policy"})
    columns = (*COLUMNS, *BOOTSTRAP_COLUMNS) if spec.budget.bootstrap else COLUMNS
    write_csv_atomic(folder / TABLE_CSV, columns, [flat(r) for r in table])
    return [folder / TABLE_JSON, folder / TABLE_CSV]
