#!/usr/bin/env python
"""Wall time of `flexhrl compare` under each engine, interleaved, and the check that they agree.

A benchmark, not a test: it prints figures and asserts nothing about time.

    python bench/compare_engines.py                       # quiz and taxi, --runs 10, twice
    python bench/compare_engines.py --domains quiz --rounds 3 --runs 10 --jobs 2
    python bench/compare_engines.py --json                # only the JSON line

Each round runs `flexhrl compare DOMAIN --runs N` once with FLEXHRL_ENGINE=python and once with
FLEXHRL_ENGINE=auto, the compiled loop wherever it runs the case (`flexhrl info` says which
control and world it leaves to the reference, if any), the order alternating from one round
to the next, each in a fresh process and folder, and times the whole command as a user would
see it (reading the domain, fitting no model: the learnt world's models are fitted before the
first timed run).  Then
it checks that every run's compare.json, runs/*.csv and summary.json are byte for byte the same
under both engines.  Where the compiled loop is not built it says "compiled: not built" and
times the reference alone.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DOMAINS = {"quiz": REPO_ROOT / "domains" / "quiz.yaml", "taxi": REPO_ROOT / "domains" / "taxi.yaml"}
COMPARED = ("compare.json", "summary.json")  # plus runs/*.csv; the figures are drawn from these


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", default="quiz,taxi", help="bundled domains (default: quiz,taxi)")
    p.add_argument("--runs", type=int, default=10, help="--runs of compare (default: 10)")
    p.add_argument("--jobs", type=int, default=None, help="--jobs of compare (default: its own)")
    p.add_argument("--episodes", type=int, default=None,
                   help="--episodes of compare (default: the domain's learning.episodes)")
    p.add_argument("--rounds", type=int, default=2,
                   help="rounds, each one run per engine (default: 2)")
    p.add_argument("--json", action="store_true", help="print only the JSON line")
    args = p.parse_args(argv)
    unknown = [d for d in args.domains.split(",") if d not in DOMAINS]
    if unknown or args.runs < 1 or args.rounds < 1:
        p.error(f"--domains from {', '.join(DOMAINS)}; --runs and --rounds positive")
    return args


def flexhrl() -> str:
    """The flexhrl command of this interpreter's environment."""
    return str(Path(sys.executable).parent / "flexhrl")


def run_compare(domain: Path, out: Path, args, engine: str) -> float:
    command = [flexhrl(), "compare", str(domain), "--runs", str(args.runs), "--out", str(out)]
    command += ["--jobs", str(args.jobs)] if args.jobs else []
    command += ["--episodes", str(args.episodes)] if args.episodes else []
    start = time.perf_counter()
    done = subprocess.run(command, cwd=REPO_ROOT, capture_output=True, text=True,
                          env={**os.environ, "FLEXHRL_ENGINE": engine})
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} (FLEXHRL_ENGINE={engine}) failed:\n"
                         f"{done.stderr.strip()[-2000:]}")
    return seconds


def outputs(folder: Path) -> dict[str, bytes]:
    files = [folder / name for name in COMPARED] + sorted((folder / "runs").glob("*.csv"))
    return {str(f.relative_to(folder)): f.read_bytes() for f in files}


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    say = (lambda *a: None) if args.json else (lambda *a: print(*a, flush=True))
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from engines import runnable

    names, skipped = runnable(["python", "compiled"])
    names = ["auto" if n == "compiled" else n for n in names]  # compiled wherever it runs
    for name, why in skipped.items():
        say(f"{name}: {why}")
    subprocess.run([flexhrl(), "fit", str(DOMAINS["quiz"])], cwd=REPO_ROOT, check=False,
                   capture_output=True)  # refit now if stale, so that no timed run fits
    results = []
    with tempfile.TemporaryDirectory(prefix="compare-engines-") as tmp:
        for name in args.domains.split(","):
            times: dict[str, list[float]] = {e: [] for e in names}
            first: dict[str, dict[str, bytes]] = {}
            same = True
            for r in range(args.rounds):
                for engine in names if r % 2 == 0 else names[::-1]:
                    out = Path(tmp) / f"{name}-{engine}-{r}"
                    seconds = run_compare(DOMAINS[name], out, args, engine)
                    times[engine].append(seconds)
                    say(f"  round {r + 1}/{args.rounds} {name} {engine:8} {seconds:7.2f} s")
                    got = outputs(out)
                    first.setdefault("any", got)
                    same = same and got == first["any"]
            info = subprocess.run([flexhrl(), "info", str(DOMAINS[name])], cwd=REPO_ROOT,
                                  capture_output=True, text=True,
                                  env={**os.environ, "FLEXHRL_ENGINE": "auto"})
            engine_line = (info.stdout.strip().splitlines() or [""])[-1]
            say(f"{name}: {engine_line} (flexhrl info, FLEXHRL_ENGINE=auto)")
            row = {"domain": name, "runs": args.runs, "jobs": args.jobs, "rounds": args.rounds,
                   "engine_line": engine_line,
                   "seconds": {e: [round(t, 3) for t in ts] for e, ts in times.items()},
                   "identical_outputs": same, "files_compared": len(first["any"])}
            if "auto" in times and "python" in times:
                row["python_over_auto_per_round"] = [
                    round(p / c, 2) for p, c in zip(times["python"], times["auto"])]
            results.append(row)
            say(f"{name}: " + "; ".join(
                f"{e} {', '.join(f'{t:.2f}' for t in ts)} s (median {statistics.median(ts):.2f})"
                for e, ts in times.items())
                + (f"; python/auto per round {row['python_over_auto_per_round']}"
                   if "python_over_auto_per_round" in row else "")
                + f"; outputs {'identical' if same else 'DIFFER'} "
                  f"({len(first['any'])} files: compare.json, summary.json, runs/*.csv)")
    print(json.dumps({"cpus": os.cpu_count(), "skipped": skipped, "results": results}))
    return 0 if all(r["identical_outputs"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
