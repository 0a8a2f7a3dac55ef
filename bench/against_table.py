"""`flexhrl evaluate --against --bootstrap` checked against the world a corpus came from.

Each FOLDER holds, for one corpus, what a user's run and its check wrote:

    flexhrl fit domains/quiz.yaml SETS
    flexhrl train domains/quiz.yaml --control strict --seed 0 --evaluate 0 --out FOLDER/strict SETS
    flexhrl train domains/quiz.yaml --control flexible --seed 0 --evaluate 0 --out FOLDER/flexible SETS
    flexhrl evaluate domains/quiz.yaml --policy FOLDER/flexible/policy.npz \\
        --against FOLDER/strict/policy.npz --bootstrap 20 --dialogues 3000 --json SETS \\
        > FOLDER/against.json
    flexhrl fidelity domains/quiz.yaml --policy FOLDER/flexible/policy.npz \\
        --policy FOLDER/strict/policy.npz --population POPULATION --dialogues 3000 \\
        --json FOLDER/fidelity.json SETS

(SETS: `--set models.corpus=CORPUS --set models.output=FOLDER/models`; POPULATION: the
population file the corpus was made from.) Per folder it prints the fitted world's lead of
flexible over strict, the interval the verdict is judged by (the dialogues' and the corpus's
chance), the verdict, the source world's lead ("corpus's world" in fidelity.json) and whether
the interval holds it (docs/grid.md, "`evaluate --against` on the grid's corpora").

    python bench/against_table.py FOLDER [FOLDER ...]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def row(folder: Path) -> dict:
    """One corpus's figures from its against.json and fidelity.json."""
    against = json.loads((folder / "against.json").read_text(encoding="utf-8"))
    fidelity = json.loads((folder / "fidelity.json").read_text(encoding="utf-8"))
    source = {}
    for r in fidelity["rows"]:
        source[Path(r["policy"]).resolve()] = r["worlds"]["corpus's world"]["average_reward"]
    first = source[Path(against["policy"]).resolve()]
    second = source[Path(against["against"]["policy"]).resolve()]
    lead = against["lead"]
    judged = lead["judged"]
    return {"corpus": folder.name, "fitted": lead["mean"],
            "corpus_sd": lead.get("corpus_interval", {}).get("sd"),
            "low": judged["low"], "high": judged["high"], "verdict": lead["verdict"],
            "source": first - second,
            "holds": judged["low"] <= first - second <= judged["high"],
            "agrees": (lead["mean"] > 0) == (first - second > 0)}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path)
    args = parser.parse_args(argv)
    rows = [row(f) for f in args.folders]
    print(f"{'corpus':<12} {'fitted lead':>11} {'corpus sd':>9} {'judged interval':>20} "
          f"{'verdict':>9} {'source lead':>11} {'holds':>5} {'agrees':>6}")
    for r in rows:
        sd = f"{r['corpus_sd']:.1f}" if r["corpus_sd"] is not None else "-"
        print(f"{r['corpus']:<12} {r['fitted']:>+11.1f} {sd:>9} "
              f"{'[' + format(r['low'], '.1f') + ', ' + format(r['high'], '.1f') + ']':>20} "
              f"{r['verdict']:>9} {r['source']:>+11.1f} {str(r['holds']):>5} "
              f"{str(r['agrees']):>6}")
    print(f"the interval holds the source's lead for {sum(r['holds'] for r in rows)} of "
          f"{len(rows)}; the verdict is settled for {sum(r['verdict'] != 'unsettled' for r in rows)}"
          f"; the fitted lead has the source's sign for {sum(r['agrees'] for r in rows)}; a "
          f"settled verdict names the worse policy for "
          f"{sum(r['verdict'] == ('against' if r['source'] > 0 else 'policy') for r in rows)}")


if __name__ == "__main__":
    main()
