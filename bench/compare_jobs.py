#!/usr/bin/env python
"""Wall-time speed-up of `flexhrl compare --jobs 2` over `--jobs 1` on the taxi.

A benchmark, not a test: it prints figures and asserts nothing about time (target ≥ 1.8× on a
machine with at least 2 free cores). Both settings run the same (control, run) list through
``flexhrl_cli.experiment.compare.compare`` and must write byte-identical curves.

    python bench/compare_jobs.py [--runs 4] [--episodes 1000] [--controls strict,flexible]
    python bench/compare_jobs.py --json        # only the JSON line
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
TAXI_YAML = REPO_ROOT / "domains" / "taxi.yaml"
sys.path.insert(0, str(REPO_ROOT))

from flexhrl_cli.experiment.compare import compare  # noqa: E402
from flexhrl_cli.experiment.comparison import make_config  # noqa: E402


def timed(config, folder: Path, jobs: int) -> float:
    start = time.perf_counter()
    compare(config, folder, jobs=jobs)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--controls", default="strict,flexible")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print only the JSON line")
    args = parser.parse_args()
    config = make_config(TAXI_YAML, controls=args.controls.split(","), runs=args.runs,
                         episodes=args.episodes, seed=args.seed, world="declared")
    with tempfile.TemporaryDirectory() as tmp:
        one, two = Path(tmp) / "jobs1", Path(tmp) / "jobs2"
        t1 = timed(config, one, 1)
        t2 = timed(config, two, 2)
        same = all((one / "runs" / p.name).read_bytes() == p.read_bytes()
                   for p in (two / "runs").glob("*.csv"))
    result = {"bench": "compare_jobs", "domain": "taxi", "controls": list(config.controls),
              "runs": args.runs, "episodes": args.episodes, "cores": os.cpu_count(),
              "jobs1_seconds": round(t1, 3), "jobs2_seconds": round(t2, 3),
              "speedup": round(t1 / t2, 3), "identical_curves": same, "target": 1.8}
    if not args.json:
        print(f"taxi, {len(config.controls)} controls × {args.runs} runs × {args.episodes:,} "
              f"episodes ({len(config.controls) * args.runs} runs), {os.cpu_count()} cores")
        print(f"  --jobs 1: {t1:7.2f} s")
        print(f"  --jobs 2: {t2:7.2f} s")
        print(f"  speed-up: {t1 / t2:.2f}×  (target ≥ 1.8×)  identical curves: {same}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
