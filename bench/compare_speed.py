#!/usr/bin/env python
"""Issue 25's figure: wall time of `flexhrl compare domains/quiz.yaml --runs 10`, compiled
against pure Python, interleaved, every output file compared byte for byte.

A benchmark, not a test: it prints figures and asserts nothing about time.

    python bench/compare_speed.py                        # compiled, python, compiled, python
    python bench/compare_speed.py --engines compiled --rounds 5
    python bench/compare_speed.py --engines compiled --baseline /tmp/main-tree
    python bench/compare_speed.py --runs 3 --jobs 1      # any other compare setting

Each round runs the command once per engine (FLEXHRL_ENGINE=compiled, python), alternating
which goes first, each in a fresh process and output folder, and times it as a user sees it
(start-up, reading the domain and models, training, the summary and both figures).
``--baseline TREE`` adds the same command run from another source tree (another checkout,
its extension built in place: ``python setup.py build_ext --inplace``) through PYTHONPATH,
interleaved too: before/after figures on one machine in one go.  The domain file and the
fitted models are this tree's for every run, so outputs are comparable.  Every output folder
(compare.json, summary.json, runs/*.csv, reward.png, state_actions.png) must be byte for byte
the first one's (the `diff -r` of the issue); the load average is printed before each run,
since the machine may be shared.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DOMAIN = REPO_ROOT / "domains" / "quiz.yaml"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domain", type=Path, default=DOMAIN, help="domain (default: the quiz)")
    p.add_argument("--engines", default="compiled,python",
                   help="FLEXHRL_ENGINE values, comma-separated (default: compiled,python)")
    p.add_argument("--baseline", type=Path, default=None,
                   help="another source tree, run with FLEXHRL_ENGINE=compiled as 'baseline'")
    p.add_argument("--rounds", type=int, default=2, help="rounds (default: 2)")
    p.add_argument("--runs", type=int, default=10, help="--runs of compare (default: 10)")
    p.add_argument("--jobs", type=int, default=None, help="--jobs of compare (default: its own)")
    p.add_argument("--keep", type=Path, default=None,
                   help="keep the output folders here (default: a temporary folder)")
    args = p.parse_args(argv)
    if args.rounds < 1 or args.runs < 1:
        p.error("--rounds and --runs are positive")
    return args


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def environment(variant: str, args) -> dict[str, str]:
    env = dict(os.environ)
    if variant == "baseline":
        env["FLEXHRL_ENGINE"] = "compiled"
        env["PYTHONPATH"] = os.pathsep.join([str(args.baseline.resolve())] +
                                            ([env["PYTHONPATH"]] if env.get("PYTHONPATH")
                                             else []))
    else:
        env["FLEXHRL_ENGINE"] = variant
    return env


def tree(variant: str, args, where: Path) -> str:
    """The flexhrl_cli a variant's runs import (said once, before the timed runs)."""
    done = subprocess.run([sys.executable, "-c", "import flexhrl_cli; print(flexhrl_cli.__file__)"],
                          cwd=where, capture_output=True, text=True, env=environment(variant, args))
    return done.stdout.strip() or done.stderr.strip()[-200:]


def run(variant: str, args, out: Path) -> tuple[float, float]:
    """One timed compare, (wall, CPU seconds of it and its workers); ``variant`` an engine
    name or 'baseline'."""
    env = environment(variant, args)
    # from the output's folder: `python -c` puts the working folder first on sys.path, and
    # that must hold no flexhrl_cli (the tree is the installed one, or PYTHONPATH's)
    command = [sys.executable, "-c", "from flexhrl_cli.cli.main import run; run()", "compare",
               str(args.domain.resolve()), "--runs", str(args.runs), "--out", str(out)]
    command += ["--jobs", str(args.jobs)] if args.jobs else []
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, cwd=out.parent, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{variant}: {' '.join(command)} failed:\n{done.stderr[-2000:]}")
    return seconds, (after.ru_utime - used.ru_utime) + (after.ru_stime - used.ru_stime)


def differences(a: Path, b: Path) -> list[str]:
    """The files that differ or are missing between two output folders (recursive)."""
    out: list[str] = []

    def walk(c: filecmp.dircmp, where: str) -> None:
        out.extend(f"{where}{n}" for n in c.left_only + c.right_only + c.funny_files)
        _, mismatch, errors = filecmp.cmpfiles(c.left, c.right, c.common_files, shallow=False)
        out.extend(f"{where}{n}" for n in mismatch + errors)
        for name, sub in c.subdirs.items():
            walk(sub, f"{where}{name}/")
    walk(filecmp.dircmp(a, b), "")
    return sorted(out)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    variants = [e.strip() for e in args.engines.split(",") if e.strip()]
    if args.baseline is not None:
        variants.append("baseline")
    subprocess.run([sys.executable, "-c", "from flexhrl_cli.cli.main import run; run()", "fit",
                    str(args.domain)], cwd=REPO_ROOT, capture_output=True, check=False)
    times: dict[str, list[float]] = {v: [] for v in variants}
    cpu: dict[str, list[float]] = {v: [] for v in variants}
    same, first = True, None
    with tempfile.TemporaryDirectory(prefix="compare-speed-") as tmp:
        root = (args.keep or Path(tmp)).resolve()
        root.mkdir(parents=True, exist_ok=True)
        for variant in variants:
            print(f"{variant}: {tree(variant, args, root)}", flush=True)
        for r in range(args.rounds):
            for variant in variants if r % 2 == 0 else variants[::-1]:
                out = root / f"{variant}-{r}"
                before = load()
                seconds, spent = run(variant, args, out)
                times[variant].append(seconds)
                cpu[variant].append(spent)
                if first is None:
                    first, diff = out, []
                else:
                    diff = differences(first, out)
                same = same and not diff
                print(f"round {r + 1}/{args.rounds} {variant:9} {seconds:7.2f} s wall, "
                      f"{spent:6.2f} s CPU  load before "
                      f"{before}, after {load()}  "
                      + ("identical to the first" if not diff else f"DIFFERS: {diff[:5]}"),
                      flush=True)
    for variant, ts in times.items():
        print(f"{variant:9} median {statistics.median(ts):7.2f} s wall "
              f"({', '.join(f'{t:.2f}' for t in ts)}), CPU median "
              f"{statistics.median(cpu[variant]):.2f} s")
    print(json.dumps({"cpus": os.cpu_count(), "runs": args.runs, "jobs": args.jobs,
                      "seconds": {v: [round(t, 3) for t in ts] for v, ts in times.items()},
                      "cpu_seconds": {v: [round(t, 3) for t in ts] for v, ts in cpu.items()},
                      "identical_outputs": same}))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
