"""How the fitted world's error shrinks with the corpus (issue 19): |fitted − source| per policy
against corpus size, from grid folders.

Reads every cell result of the grid folders given (``flexhrl grid`` output: ``cells/*.json``),
groups the policies by corpus size and control, and prints per size: the policies, their mean
and largest |fitted-world reward − source-world reward| per dialogue, how many are within 30,
and the mean signed gap; with ``--figure PNG`` it draws each policy's gap against the size (log
axis), strict and flexible apart. Cells of one size found in two folders are counted once
(the first folder's). Cells that carry corpus intervals (``budget.bootstrap``) also give how
often the interval holds the source world's reward, and the verdict's interval: each training
run's lead of flexible over strict over the same refitted worlds.

Run: python bench/corpus_size.py FOLDER [FOLDER ...] [--figure PNG]
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

BOUND = 30.0  # issue 19's per-policy bound


def policies(folders: list[Path]) -> dict[tuple[int, str], list[dict]]:
    seen: set[str] = set()
    out: dict[tuple[int, str], list[dict]] = defaultdict(list)
    for folder in folders:
        for path in sorted((folder / "cells").glob("*.json")):
            data = json.loads(path.read_text(encoding="utf-8"))
            if data["name"] in seen:
                continue
            seen.add(data["name"])
            for p in data["policies"]:
                out[(data["cell"]["size"], p["control"])].append(
                    {"gap": p["fitted"]["reward"] - p["source"]["reward"],
                     "source": p["source"]["reward"], "cell": data["name"],
                     "bootstrap": p["fitted"].get("bootstrap")})
    return out


def verdict_intervals(folders: list[Path]) -> dict[int, list[tuple[float, float, float]]]:
    """Per corpus size: for every training run's strict and flexible policy of a cell whose
    policies carry corpus intervals, (low, high) of the fitted lead flexible − strict ± 1.96 ×
    the standard deviation of the lead over the same refitted worlds, and the source's lead."""
    out: dict[int, list] = defaultdict(list)
    seen: set[str] = set()
    for folder in folders:
        for path in sorted((folder / "cells").glob("*.json")):
            data = json.loads(path.read_text(encoding="utf-8"))
            if data["name"] in seen or not all("bootstrap" in p["fitted"]
                                                 for p in data["policies"]):
                continue
            seen.add(data["name"])
            by = {(p["control"], p["run"]): p for p in data["policies"]}
            for (control, run), s in by.items():
                if control != "strict" or ("flexible", run) not in by:
                    continue
                f = by[("flexible", run)]
                lead = f["fitted"]["reward"] - s["fitted"]["reward"]
                diffs = np.subtract(f["fitted"]["bootstrap"]["replicates"],
                                    s["fitted"]["bootstrap"]["replicates"])
                half = 1.959964 * float(np.std(diffs, ddof=1))
                out[data["cell"]["size"]].append(
                    (lead - half, lead + half, f["source"]["reward"] - s["source"]["reward"]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--figure", type=Path)
    args = ap.parse_args()
    table = policies(args.folders)
    print(f"{'size':>5} {'control':>9} {'policies':>8} {'mean |gap|':>10} {'largest':>8} "
          f"{'within 30':>10} {'mean gap':>9} {'cells':>6}  corpus interval holds the source")
    for size, control in sorted(table):
        rows = table[(size, control)]
        gaps = np.array([r["gap"] for r in rows])
        boot = [r for r in rows if r["bootstrap"]]
        held = (f"{sum(r['bootstrap']['low'] <= r['source'] <= r['bootstrap']['high'] for r in boot)}"
                f" of {len(boot)}, mean half-width "
                f"{np.mean([(r['bootstrap']['high'] - r['bootstrap']['low']) / 2 for r in boot]):.1f}"
                if boot else "-")
        print(f"{size:>5} {control:>9} {len(rows):>8} {np.abs(gaps).mean():>10.1f} "
              f"{np.abs(gaps).max():>8.1f} {int((np.abs(gaps) <= BOUND).sum()):>6} of {len(rows):<3}"
              f"{gaps.mean():>+8.1f} {len({r['cell'] for r in rows}):>6}  {held}")
    leads = verdict_intervals(args.folders)
    for size in sorted(leads):
        rows = leads[size]
        print(f"{size:>5} the verdict (flexible − strict, paired by training run) in the corpus "
              f"intervals: {len(rows)} pairs, the interval excludes 0 in "
              f"{sum(lo > 0 or hi < 0 for lo, hi, _ in rows)}, holds the source's lead in "
              f"{sum(lo <= src <= hi for lo, hi, src in rows)}, mean half-width "
              f"{np.mean([(hi - lo) / 2 for lo, hi, _ in rows]):.1f}")
    if args.figure:
        import matplotlib
        import matplotlib.ticker

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        rng = np.random.default_rng(0)  # horizontal jitter only
        for control, colour, shift in (("strict", "tab:red", 0.94), ("flexible", "tab:blue", 1.06)):
            sizes = sorted(s for s, c in table if c == control)
            for size in sizes:
                gaps = [r["gap"] for r in table[(size, control)]]
                x = size * shift * np.exp(rng.uniform(-0.04, 0.04, len(gaps)))
                ax.scatter(x, gaps, s=9, alpha=0.55, color=colour,
                           label=control if size == sizes[0] else None)
            ax.plot([s * shift for s in sizes],
                    [np.mean(np.abs([r["gap"] for r in table[(s, control)]])) for s in sizes],
                    color=colour, lw=1.5, ls="--", label=f"{control}: mean |gap|")
        ax.axhspan(-BOUND, BOUND, color="0.9", zorder=0, label="within 30")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xscale("log")
        sizes = sorted({s for s, _ in table})
        ax.set_xticks(sizes, [str(s) for s in sizes])
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())  # no log minor labels
        ax.set_xlabel("dialogues in the corpus")
        ax.set_ylabel("fitted − source reward per dialogue")
        ax.set_title("Each policy's error in the fitted world, by corpus size", fontsize=11)
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=130)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
