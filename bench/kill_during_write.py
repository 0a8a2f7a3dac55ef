"""kill -9 `flexhrl train` and `flexhrl fit` at random moments; check every folder after each kill.

    python bench/kill_during_write.py --kills 20 [--seed 0] [--work /tmp/kill-test]

train: a small taxi is trained into one --out folder again and again, each run with its own
number of episodes, so that every file says which run wrote it. Half of the kills land at a
uniformly random moment of the run, half in its write phase (0-300 ms after its staging folder
appears: writing, swapping and removing the old set). After each kill the folder must hold
exactly policy.npz, curve.csv and summary.json of ONE run: the episodes in the summary, in the
policy's metadata and the curve's rows agree, and are those of the earlier set or of the killed
run.

fit: the quiz's models are fitted (max_indegree 2) from one of two small corpora, alternately,
into one folder, with kills placed the same way. After each kill the folder must be one fit's
complete set: every file the manifest lists is there with its hash, nothing else is, and the
manifest's corpus hash is one of the two corpora. Its write-phase kills land 0-20 ms after the
last table (compiled.npz) appears in the staging folder: the hashes, the manifest, the swap and
the removal of the old set take about that long.

Left-overs (staging folders of killed runs) are counted; the next run removes them, and the
figures say how many remained after a final clean run. Exit status 1 if any check failed.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
FLEXHRL = [sys.executable, "-c", "from flexhrl_cli.cli.main import app; app()"]
THREE = {"policy.npz", "curve.csv", "summary.json"}


def small_taxi(work: Path) -> Path:
    data = yaml.safe_load((ROOT / "domains" / "taxi.yaml").read_text(encoding="utf-8"))
    data["grammar"] = str((ROOT / "domains" / data["grammar"]).resolve())
    path = work / "taxi.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def train_args(domain: Path, out: Path, episodes: int) -> list[str]:
    return [*FLEXHRL, "train", str(domain), "--episodes", str(episodes), "--evaluate", "20",
            "-q", "--out", str(out)]


def train_state(out: Path) -> int | str:
    """The episodes of the one run whose set ``out`` holds, or what is wrong with it."""
    names = {p.name for p in out.iterdir()} if out.is_dir() else set()
    if names != THREE:
        return f"files {sorted(names)}"
    summary = json.loads((out / "summary.json").read_text())
    with np.load(out / "policy.npz", allow_pickle=False) as data:
        meta = json.loads(data["meta"].tobytes())
    rows = len((out / "curve.csv").read_text().splitlines()) - 1
    if not summary["episodes"] == meta["episodes"] == rows:
        return f"mixed: summary {summary['episodes']}, policy {meta['episodes']}, curve {rows}"
    return rows


def fit_args(work: Path, corpus: Path) -> list[str]:
    return [*FLEXHRL, "fit", str(ROOT / "domains" / "quiz.yaml"),
            "--set", f"models.corpus={corpus}", "--set", f"models.output={work / 'models'}",
            "--set", "models.structure.max_indegree=2"]


def fit_state(models: Path, corpora: dict[str, str]) -> str:
    """Which corpus the one complete set in ``models`` was fitted from, or what is wrong."""
    if not (models / "manifest.json").is_file():
        return "no manifest"
    manifest = json.loads((models / "manifest.json").read_text())
    listed = set(manifest["files"]) | {"manifest.json"}
    names = {p.name for p in models.iterdir()}
    if names != listed:
        return f"files {sorted(names)} but the manifest lists {sorted(listed)}"
    for name, digest in manifest["files"].items():
        if hashlib.sha256((models / name).read_bytes()).hexdigest()[:16] != digest:
            return f"mixed: {name} differs from its manifest hash"
    return corpora.get(manifest["corpus_hash"], "an unknown corpus")


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.parent.glob(f".{folder.name}.*")) + \
        sorted(p.name for p in folder.glob(".*"))


def kill_once(args: list[str], watch: Path, rng: np.random.Generator, typical: float,
              write_phase: bool, last: str = "", spread: float = 0.3) -> tuple[str, float]:
    """Start ``args``; kill -9 it at a random moment or in its write phase; say which.

    The write phase starts when ``last`` appears in the run's staging folder (the folder
    itself when ``last`` is empty); the kill lands 0 to ``spread`` seconds later: while the
    files are written, the folders exchanged or the old set removed.
    """
    started = time.monotonic()
    process = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = started + (typical * 3 + 30 if write_phase else rng.uniform(0.05, typical))
    staging = watch.parent / f".{watch.name}.staging-{process.pid}"
    while process.poll() is None and time.monotonic() < deadline:
        if write_phase and (staging / last).exists():
            time.sleep(rng.uniform(0, spread))
            break
        time.sleep(0.002 if write_phase else 0.01)
    moment = time.monotonic() - started
    if process.poll() is not None:
        return "ended on its own", moment
    process.send_signal(signal.SIGKILL)
    process.wait()
    return ("killed in the write phase" if write_phase else "killed"), moment


def run_train(work: Path, kills: int, rng: np.random.Generator) -> tuple[list[dict], list[str]]:
    domain, out = small_taxi(work), work / "train-out"
    subprocess.run(train_args(domain, out, 300), check=True, capture_output=True)
    tick = time.monotonic()
    subprocess.run(train_args(domain, out, 301), check=True, capture_output=True)
    typical = time.monotonic() - tick
    rows, problems = [], []
    for k in range(kills):
        before = train_state(out)
        episodes = 302 + k
        how, moment = kill_once(train_args(domain, out, episodes), out, rng, typical, k % 2 == 1)
        after = train_state(out)
        ok = after in (before, episodes)
        rows.append({"kill": k, "how": how, "at_s": round(moment, 2), "before": before,
                     "after": after, "left": leftovers(out), "ok": ok})
        if not ok:
            problems.append(f"train kill {k}: {after}")
    subprocess.run(train_args(domain, out, 299), check=True, capture_output=True)
    return rows, leftovers(out)


def make_corpora(work: Path) -> dict[str, str]:
    spec = importlib.util.spec_from_file_location("make_corpus",
                                                  ROOT / "domains" / "quiz" / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from flexhrl_cli.models.corpus import write_corpus
    from flexhrl_cli.models.fit import file_hash
    from flexhrl_cli.domain import load_domain

    domain = load_domain(ROOT / "domains" / "quiz.yaml")
    corpora = {}
    for name, dialogues in (("a", 8), ("b", 9)):
        header, turns = module.generate(dialogues, 3, 0.2, 0.3)
        path = work / f"corpus-{name}.jsonl"
        write_corpus(path, header, turns, domain=domain)
        corpora[file_hash(path)] = name
    return corpora


def run_fit(work: Path, kills: int, rng: np.random.Generator) -> tuple[list[dict], list[str]]:
    corpora = make_corpora(work)
    models = work / "models"
    subprocess.run(fit_args(work, work / "corpus-a.jsonl"), check=True, capture_output=True)
    tick = time.monotonic()
    subprocess.run(fit_args(work, work / "corpus-b.jsonl"), check=True, capture_output=True)
    typical = time.monotonic() - tick
    rows, problems = [], []
    for k in range(kills):
        before = fit_state(models, corpora)
        corpus = "a" if k % 4 < 2 else "b"
        how, moment = kill_once(fit_args(work, work / f"corpus-{corpus}.jsonl"), models, rng,
                                typical, k % 2 == 1, last="compiled.npz", spread=0.02)
        after = fit_state(models, corpora)
        ok = after in (before, corpus)
        rows.append({"kill": k, "how": how, "at_s": round(moment, 2), "before": before,
                     "after": after, "left": leftovers(models), "ok": ok})
        if not ok:
            problems.append(f"fit kill {k}: {after}")
    subprocess.run(fit_args(work, work / "corpus-a.jsonl"), check=True, capture_output=True)
    return rows, leftovers(models)


def report(name: str, rows: list[dict], left: list[str]) -> bool:
    for row in rows:
        print(f"{name} {row['kill']:2d}  {row['how']:<26} at {row['at_s']:6.2f} s  "
              f"{str(row['before']):>4} -> {str(row['after']):<5} {'ok' if row['ok'] else 'MIXED'}"
              f"  left: {', '.join(row['left']) or '-'}")
    killed = sum(r["how"] != "ended on its own" for r in rows)
    in_write = sum(r["how"] == "killed in the write phase" for r in rows)
    good = sum(r["ok"] for r in rows)
    print(f"{name}: {len(rows)} runs, {killed} killed ({in_write} in the write phase), "
          f"{good}/{len(rows)} folders wholly one run's set; left after the next clean run: "
          f"{', '.join(left) or 'nothing'}")
    return good == len(rows) and not left


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=20, help="kills of train and of fit each")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--work", type=Path, default=None, help="folder (default: a temporary)")
    parser.add_argument("--only", choices=("train", "fit"), default=None)
    options = parser.parse_args()
    rng = np.random.default_rng(options.seed)
    work = options.work or Path(tempfile.mkdtemp(prefix="kill-test-"))
    work.mkdir(parents=True, exist_ok=True)
    ok = True
    if options.only in (None, "train"):
        ok &= report("train", *run_train(work, options.kills, rng))
    if options.only in (None, "fit"):
        ok &= report("fit", *run_fit(work, options.kills, rng))
    if options.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
