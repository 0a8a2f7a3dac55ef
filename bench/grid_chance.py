"""How much of issue 19's bound is missed by the corpus's chance, and how much by a bias: from
several finished grid folders of one user model (draws, ``flexhrl grid ... --seed S``).

Per design (follow, never-following share, size, error rate) and control, over every corpus of
that design in every folder (each draw's corpus seeds are other corpora):

* bias: the mean over the corpora of their policies' mean gap (fitted − source reward), with
  its standard error over the corpora (corpora treated as independent);
* spread: the standard deviation of the policies' gaps about the design's mean gap (corpus
  and training seed together), and which world it comes from: the standard deviation over the
  corpora of their policies' mean reward in the fitted world and in the source world;
* within: the policies whose |gap| is at most ``--bound`` (30), and how many a Normal gap with
  the design's bias and spread would put within (``expected``), and how many it would with
  the same spread and no bias (``unbiased``): the count an estimator without bias, as
  variable from corpus to corpus, could hope for.

Run: python bench/grid_chance.py DIR [DIR ...] [--min-size N] [--bound X]
Figures only: nothing is written. An analysis after the figures; it decides nothing.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

_spec = importlib.util.spec_from_file_location(
    "grid_rule", Path(__file__).resolve().parent / "grid_rule.py")
_rule = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_rule)

DESIGN = ("follow", "strict_every", "size", "error_rate")
CONTROLS = ("strict", "flexible")


def _normal_within(mean: float, sd: float, bound: float) -> float:
    """P(|X| <= bound) for X ~ Normal(mean, sd); sd 0: whether |mean| <= bound."""
    if sd == 0.0:
        return float(abs(mean) <= bound)
    def cdf(x: float) -> float:
        return 0.5 * (1.0 + math.erf((x - mean) / (sd * math.sqrt(2.0))))
    return cdf(bound) - cdf(-bound)


def _sd(xs: list[float]) -> float:
    """The sample standard deviation (n - 1); NaN under two values."""
    if len(xs) < 2:
        return math.nan
    m = sum(xs) / len(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def decompose(folders: list[Path], min_size: int = 60, bound: float = 30.0) -> dict:
    """{design: {control: figures}} and the totals per control (see the module's text)."""
    corpora: dict[tuple, dict[str, list[list[float]]]] = {}
    worlds: dict[tuple, dict[str, list[tuple[float, float]]]] = {}
    for folder in folders:
        for data in _rule.read_cells(folder, min_size).values():
            design = tuple(data["cell"][k] for k in DESIGN)
            per = corpora.setdefault(design, {c: [] for c in CONTROLS})
            rew = worlds.setdefault(design, {c: [] for c in CONTROLS})
            for c in CONTROLS:
                mine = [p for p in data["policies"] if p["control"] == c]
                if mine:
                    per[c].append([p["fitted"]["reward"] - p["source"]["reward"] for p in mine])
                    rew[c].append((sum(p["fitted"]["reward"] for p in mine) / len(mine),
                                   sum(p["source"]["reward"] for p in mine) / len(mine)))
    out: dict = {"designs": {}, "totals": {}}
    for design in sorted(corpora):
        out["designs"][design] = {}
        for c in CONTROLS:
            runs = corpora[design][c]
            if not runs:
                continue
            means = [sum(g) / len(g) for g in runs]
            gaps = [x for g in runs for x in g]
            bias = sum(means) / len(means)
            se = (math.sqrt(sum((m - bias) ** 2 for m in means) / (len(means) - 1))
                  / math.sqrt(len(means))) if len(means) > 1 else math.nan
            centre = sum(gaps) / len(gaps)
            spread = (math.sqrt(sum((x - centre) ** 2 for x in gaps) / (len(gaps) - 1))
                      if len(gaps) > 1 else 0.0)
            fig = {"corpora": len(runs), "policies": len(gaps), "bias": bias, "se": se,
                   "spread": spread, "fitted_sd": _sd([f for f, _ in worlds[design][c]]),
                   "source_sd": _sd([r for _, r in worlds[design][c]]), "within": sum(abs(x) <= bound for x in gaps),
                   "expected": len(gaps) * _normal_within(bias, spread, bound),
                   "unbiased": len(gaps) * _normal_within(0.0, spread, bound)}
            out["designs"][design][c] = fig
            tot = out["totals"].setdefault(c, {"policies": 0, "within": 0, "expected": 0.0,
                                               "unbiased": 0.0})
            for k in tot:
                tot[k] += fig[k]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--min-size", type=int, default=60)
    ap.add_argument("--bound", type=float, default=30.0)
    args = ap.parse_args(argv)
    d = decompose(args.folders, args.min_size, args.bound)
    print(f"{len(args.folders)} folder(s); per design and control: bias (mean gap, se over "
          f"corpora), spread (sd of the gaps; sd over corpora of the fitted and the source "
          f"world's mean reward), within {args.bound:g}: seen / expected / "
          f"expected without bias")
    for design, per in d["designs"].items():
        text = [f"follow {design[0]:g}, every {design[1]}, n {design[2]}"]
        for c, f in per.items():
            text.append(f"{c} {f['bias']:+6.1f} (se {f['se']:4.1f}, {f['corpora']} corpora) "
                        f"sd {f['spread']:5.1f} (fitted {f['fitted_sd']:4.1f}, source "
                        f"{f['source_sd']:4.1f}) within {f['within']}/{f['policies']} / "
                        f"{f['expected']:.1f} / {f['unbiased']:.1f}")
        print(" | ".join(text))
    for c, t in d["totals"].items():
        print(f"{c}: within {t['within']} of {t['policies']}; expected from each design's bias "
              f"and spread {t['expected']:.1f}; without the bias, the same spread "
              f"{t['unbiased']:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
