"""The figures of docs/user-model-selection.md's rule (steps 2 and 3, with the noise clause)
from finished grid folders (``flexhrl grid ... --out DIR``).

Per folder, over its cells of at least ``--min-size`` dialogues (60: the rule's half), each
cell one corpus seed of one design and user model:

* step 2: the cells whose fitted-world verdict (the winner of the paired differences flexible −
  strict, ``experiment.grid_table.verdict``) is the source world's;
* step 3: the mean over the cells' policies of |fitted-world reward − source-world reward|;
* issue 19's bound: the policies within ``--bound`` (30) of their source-world reward, per
  control, the cells with every policy within it, and each control's mean gap.

With ``--against DEFAULT`` each other folder is compared with the default's, cell by cell
(the same cells, matched by their design and corpus seed, whatever the user model): the mean
of the per-cell differences of mean |gap| (candidate minus default), their standard deviation,
standard error and range, and the noise clause's verdict: the candidate beats the default only
when it is lower by more than twice the standard error.

Run: python bench/grid_rule.py DIR [DIR ...] [--against DIR] [--min-size N] [--bound X]
Figures only: nothing is written.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from flexhrl_cli.experiment.grid_table import verdict  # noqa: E402

KEY = ("follow", "strict_every", "size", "error_rate", "corpus_seed")  # a cell, bar the model


def read_cells(folder: Path, min_size: int = 60) -> dict[tuple, dict]:
    """The folder's cell files of at least ``min_size`` dialogues, by :data:`KEY`."""
    out = {}
    for path in sorted((Path(folder) / "cells").glob("*.json")):
        data = json.loads(path.read_text(encoding="utf-8"))
        cell = data["cell"]
        if cell["size"] >= min_size:
            key = tuple(cell[k] for k in KEY)
            if key in out:
                raise SystemExit(f"{folder}: two user models share the cell {key}: give one "
                                 f"folder per user model")
            out[key] = data
    return out


def _gaps(data: dict) -> list[tuple[str, float]]:
    return [(p["control"], p["fitted"]["reward"] - p["source"]["reward"])
            for p in data["policies"]]


def _winner(data: dict, world: str) -> str:
    by = {c: [p[world]["reward"] for p in data["policies"] if p["control"] == c]
          for c in ("strict", "flexible")}
    return verdict(by["strict"], by["flexible"])["winner"]


def figures(cells: dict[tuple, dict], bound: float = 30.0) -> dict:
    """Steps 2 and 3 and the bound's counts over ``cells`` (:func:`read_cells`)."""
    gaps = [g for data in cells.values() for g in _gaps(data)]
    per = {c: [x for k, x in gaps if k == c] for c in ("strict", "flexible")}
    return {
        "cells": len(cells),
        "agree": sum(_winner(d, "fitted") == _winner(d, "source") for d in cells.values()),
        "mean_abs_gap": sum(abs(x) for _, x in gaps) / len(gaps) if gaps else math.nan,
        "within": sum(abs(x) <= bound for _, x in gaps), "policies": len(gaps),
        **{f"{c}_within": sum(abs(x) <= bound for x in xs) for c, xs in per.items()},
        **{f"{c}_policies": len(xs) for c, xs in per.items()},
        "cells_all_within": sum(all(abs(x) <= bound for _, x in _gaps(d))
                                for d in cells.values()),
        **{f"{c}_mean_gap": sum(xs) / len(xs) if xs else math.nan for c, xs in per.items()},
    }


def paired(default: dict[tuple, dict], candidate: dict[tuple, dict]) -> dict:
    """Per cell the candidate's mean |gap| minus the default's, over the cells both have; the
    differences' mean, standard deviation, standard error and range, and the noise clause."""
    keys = sorted(set(default) & set(candidate))
    if len(keys) < 2:
        raise SystemExit("fewer than two cells in common: nothing to pair")

    def mean_abs(data):
        gaps = _gaps(data)
        return sum(abs(x) for _, x in gaps) / len(gaps)
    diffs = [mean_abs(candidate[k]) - mean_abs(default[k]) for k in keys]
    mean = sum(diffs) / len(diffs)
    sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (len(diffs) - 1))
    se = sd / math.sqrt(len(diffs))
    return {"cells": len(keys), "mean": mean, "sd": sd, "se": se, "min": min(diffs),
            "max": max(diffs), "beats_default": mean < -2 * se}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--against", type=Path, default=None, help="the default's grid folder")
    ap.add_argument("--min-size", type=int, default=60)
    ap.add_argument("--bound", type=float, default=30.0)
    args = ap.parse_args(argv)
    default = read_cells(args.against, args.min_size) if args.against else None
    for folder in ([args.against] if args.against else []) + list(args.folders):
        cells = read_cells(folder, args.min_size)
        f = figures(cells, args.bound)
        print(f"{folder}: {f['agree']} of {f['cells']} cells agree; mean |fitted − source| "
              f"{f['mean_abs_gap']:.3f}; within {args.bound:g}: {f['within']} of "
              f"{f['policies']} (strict {f['strict_within']} of {f['strict_policies']}, "
              f"flexible {f['flexible_within']} of {f['flexible_policies']}); cells all within:"
              f" {f['cells_all_within']} of {f['cells']}; mean gap strict "
              f"{f['strict_mean_gap']:+.1f}, flexible {f['flexible_mean_gap']:+.1f}")
        if default is not None and folder != args.against:
            p = paired(default, cells)
            print(f"  against {args.against}: per-cell difference {p['mean']:+.3f} (sd "
                  f"{p['sd']:.2f}, se {p['se']:.2f}, {p['min']:+.1f} to {p['max']:+.1f}, "
                  f"{p['cells']} cells): "
                  + ("beats the default (lower by more than 2 se)" if p["beats_default"]
                     else "does not beat the default"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
