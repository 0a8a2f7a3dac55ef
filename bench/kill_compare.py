"""kill -9 `flexhrl compare --out` at random moments; check the folder after each kill.

    python bench/kill_compare.py --kills 20 [--seed 0] [--work /tmp/kill-compare]

A small taxi is compared (strict and flexible, 2 runs each, one worker) into one --out folder
again and again, each time with its own number of episodes, so that every summary says which
start wrote it. Half of the kills land at a uniformly random moment of a start, half in its
last phase (0-1.5 s after the first figure appears: the figures, then summary.json).

After each kill the results of the folder (summary.json, reward.png, state_actions.png) must be
one of:
* old: the complete set of the earlier finished start (the kill came before anything was
  replaced);
* new: the complete set of the killed start (the kill came after summary.json was written);
* none: no summary.json: the comparison is incomplete and `--resume` completes it (its
  compare.json and runs/*.csv are the --resume state). Old figures may remain until then.
A summary.json without both figures, or with figures older than the start that wrote it, or
of another start than compare.json, is a failure. After the last kill, `--resume` must make the
folder complete. Exit status 1 if any check failed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FLEXHRL = [sys.executable, "-c", "from flexhrl_cli.cli.main import app; app()"]
FIGURES = ("reward.png", "state_actions.png")


def compare_args(out: Path, episodes: int) -> list[str]:
    return [*FLEXHRL, "compare", str(ROOT / "domains" / "taxi.yaml"), "--controls",
            "strict,flexible", "--runs", "2", "--episodes", str(episodes), "--jobs", "1",
            "--world", "declared", "--out", str(out)]


def state(out: Path, old: int | None) -> str:
    """old, new or none; or what is wrong with the folder."""
    summary_path = out / "summary.json"
    if not summary_path.exists():
        return "none"
    try:
        summary = json.loads(summary_path.read_text())
        config = json.loads((out / "compare.json").read_text())
    except (OSError, ValueError) as exc:
        return f"unreadable: {exc}"
    episodes = summary["config"]["episodes"]
    for name in FIGURES:
        path = out / name
        if not path.is_file():
            return f"summary of {episodes} without {name}"
        if not path.read_bytes().endswith(b"IEND\xaeB`\x82"):
            return f"{name} is not a complete PNG"
        written = path.stat().st_mtime_ns
        if not (out / "compare.json").stat().st_mtime_ns <= written \
                <= summary_path.stat().st_mtime_ns:
            return f"{name} not written between compare.json and summary.json"
    if config["episodes"] != episodes:
        return f"summary of {episodes} in a comparison of {config['episodes']}"
    return "old" if episodes == old else "new"


def wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--work", type=Path, default=None)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    work = args.work or Path(tempfile.mkdtemp(prefix="kill-compare-"))
    out = work / "cmp"
    shutil.rmtree(out, ignore_errors=True)
    started = time.monotonic()
    subprocess.run(compare_args(out, 30), check=True, capture_output=True)
    duration = time.monotonic() - started
    old: int | None = 30
    outcomes: Counter[str] = Counter()
    failures: list[str] = []
    for trial in range(args.kills):
        episodes = 31 + trial
        process = subprocess.Popen(compare_args(out, episodes), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        late = trial % 2 == 1
        if late:
            drawn = wait_for(lambda: any((out / f).exists() for f in FIGURES)
                             and (out / "compare.json").exists() and json.loads(
                                 (out / "compare.json").read_text())["episodes"] == episodes
                             and not (out / "summary.json").exists(), 2 * duration + 30)
            time.sleep(float(rng.uniform(0, 1.5)) if drawn else 0)
        else:
            time.sleep(float(rng.uniform(0, duration * 1.2)))
        finished = process.poll() is not None
        if not finished:
            os.kill(process.pid, signal.SIGKILL)
        process.wait()
        found = state(out, old)
        kind = ("late" if late else "random") + (", after it ended" if finished else "")
        outcomes[f"{found} ({kind})"] += 1
        if found not in ("old", "new", "none"):
            failures.append(f"trial {trial}: {found}")
        if found == "new":
            old = episodes
        print(f"kill {trial + 1:2d} ({kind}): {found}", flush=True)
    resumed = subprocess.run([*FLEXHRL, "compare", "--resume", str(out), "--jobs", "1"],
                             capture_output=True, text=True)
    final = state(out, None)
    if resumed.returncode != 0 or final != "new":
        failures.append(f"--resume after the last kill: exit {resumed.returncode}, {final}")
    print(f"\n{args.kills} kills (a clean start takes {duration:.1f} s here):")
    for key, count in sorted(outcomes.items()):
        print(f"  {count:2d} {key}")
    print(f"--resume after the last kill: {'complete' if final == 'new' else final}")
    print("FAILED:\n  " + "\n  ".join(failures) if failures else "all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
