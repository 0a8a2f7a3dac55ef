#!/usr/bin/env python
"""Primitive steps per second: flexhrl's taxi training vs Gymnasium's Taxi under tabular Q-learning.

A benchmark, not a test: it prints figures and asserts nothing about time.

    pip install -e ".[bench]"
    python bench/taxi_speed.py [--episodes 4000] [--gym-steps 600000] [--repeats 3] [--seed 0]
    python bench/taxi_speed.py --json        # only the JSON line
    python bench/taxi_speed.py --baseline /path/to/other/checkout   # this tree against another
    python bench/taxi_speed.py --engines python   # one engine only (default: python,compiled)

Each engine of flexhrl (FLEXHRL_ENGINE: the compiled loop and the pure-Python reference) runs,
interleaved with the other and with Gymnasium, and the table gets the ratio between them; where
the compiled loop is not built it says "compiled: not built" and runs the reference alone.

The two sides do different work (see bench/README.md): flexhrl runs the *interactive* taxi
(7 observed variables, a hierarchy of 9 subtasks with linear/tabular Q, a simulated passenger),
Gymnasium runs Dietterich's flat 500-state taxi.  The ratio says how expensive one flexhrl
primitive step is next to the cheapest tabular loop one can write in Python; it is not a
comparison of learning quality.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
TAXI_YAML = REPO_ROOT / "domains" / "taxi.yaml"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=4000,
                   help="flexhrl training episodes per run (default: 4000)")
    p.add_argument("--gym-steps", type=int, default=150_000,
                   help="primitive steps of the Gymnasium Q-learning loop per run; the episode "
                        "in progress is finished, so a run may take a few more (default: 150000, "
                        "a few seconds: Gymnasium's Taxi does ~15-20k steps/s on a 2-core VM)")
    p.add_argument("--repeats", type=int, default=3,
                   help="runs of each implementation; the best and the median are reported "
                        "(default: 3)")
    p.add_argument("--seed", type=int, default=0, help="seed of every run (default: 0)")
    p.add_argument("--gym-alpha", type=float, default=0.1, help="Gymnasium loop α (default: 0.1)")
    p.add_argument("--gym-gamma", type=float, default=0.99,
                   help="Gymnasium loop γ (default: 0.99)")
    p.add_argument("--gym-epsilon", type=float, default=0.1,
                   help="Gymnasium loop ε, constant (default: 0.1)")
    p.add_argument("--controls", default="strict,flexible",
                   help="comma-separated flexhrl controls to run (default: strict,flexible)")
    p.add_argument("--domain", type=Path, default=TAXI_YAML,
                   help=f"flexhrl domain file (default: {TAXI_YAML.relative_to(REPO_ROOT)})")
    p.add_argument("--engines", default="python,compiled",
                   help="flexhrl engines to run, interleaved (default: python,compiled; "
                        "compiled is left out, and said so, where it is not built)")
    p.add_argument("--json", action="store_true", help="print only the JSON line")
    p.add_argument("--baseline", type=Path, default=None,
                   help="another source tree of flexhrl (e.g. a checkout of main): its training "
                        "loop runs too, interleaved with this tree's, each run in a fresh "
                        "process, and the table gets its rows and the speed ratio")
    args = p.parse_args(argv)
    if args.episodes < 1 or args.gym_steps < 1 or args.repeats < 1:
        p.error("--episodes, --gym-steps and --repeats must be positive")
    return args


# -- the two implementations ----------------------------------------------------------------------
def make_gym_env(gymnasium):
    """Taxi-v4, or Taxi-v3 on a Gymnasium that does not have v4; returns (env, id, note)."""
    try:
        return gymnasium.make("Taxi-v4"), "Taxi-v4", None
    except gymnasium.error.Error as exc:  # NameNotFound / VersionNotFound / DeprecatedEnv
        env = gymnasium.make("Taxi-v3")
        return env, "Taxi-v3", f"Taxi-v4 is not available in this Gymnasium ({exc}); used Taxi-v3"


def run_gym(env, np, steps: int, seed: int, alpha: float, gamma: float, eps: float) -> dict:
    """The textbook tabular Q-learning loop; times the loop only (not env creation)."""
    n_s, n_a = env.observation_space.n, env.action_space.n
    Q = np.zeros((n_s, n_a))
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    total, episodes = 0, 0
    s, _ = env.reset(seed=seed)
    start = time.perf_counter()
    while total < steps:
        if episodes:
            s, _ = env.reset()
        episodes += 1
        while True:
            if rng.random() < eps:
                a = env.action_space.sample()
            else:
                a = int(np.argmax(Q[s]))
            s2, r, terminated, truncated, _ = env.step(a)
            Q[s, a] += alpha * (r + gamma * np.max(Q[s2]) * (not terminated) - Q[s, a])
            s = s2
            total += 1
            if terminated or truncated:
                break
    seconds = time.perf_counter() - start
    return {"steps": total, "seconds": seconds, "episodes": episodes}


def run_flexhrl(domain, control: str, episodes: int, seed: int, engine: str | None = None
                ) -> dict:
    """One training run; ``engine``: FLEXHRL_ENGINE for it (None: as the environment says)."""
    from flexhrl_cli.experiment.train import TrainConfig, train

    wall = time.perf_counter()
    if engine is None:
        result = train(domain, TrainConfig(control=control, episodes=episodes, seed=seed))
    else:
        from engines import check_ran, engine as using

        with using(engine):
            result = train(domain, TrainConfig(control=control, episodes=episodes, seed=seed))
        check_ran(engine, result.learner)
    wall = time.perf_counter() - wall
    return {"steps": result.primitive_steps, "seconds": result.seconds,
            "episodes": len(result.curve), "setup_seconds": wall - result.seconds,
            "success_last_100": sum(r.success for r in result.curve[-100:])
            / max(1, len(result.curve[-100:]))}


def run_flexhrl_from(source: Path, domain_path: Path, control: str, episodes: int,
                     seed: int, engine: str | None = None) -> dict:
    """``run_flexhrl`` with the flexhrl_cli package of ``source``, in a fresh interpreter."""
    import subprocess

    code = ("import json, sys; sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[2])\n"
            "import taxi_speed\n"
            "from flexhrl_cli.domain import load_domain\n"
            "import flexhrl_cli; assert flexhrl_cli.__file__.startswith(sys.argv[1]), "
            "flexhrl_cli.__file__\n"
            "engine = sys.argv[7] or None\n"
            "print(json.dumps(taxi_speed.run_flexhrl(load_domain(sys.argv[3]), sys.argv[4], "
            "int(sys.argv[5]), int(sys.argv[6]), engine)))\n")
    out = subprocess.run([sys.executable, "-c", code, str(source.resolve()),
                          str(Path(__file__).resolve().parent), str(domain_path), control,
                          str(episodes), str(seed), engine or ""], check=True,
                         capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": ""})
    return json.loads(out.stdout.strip().splitlines()[-1])


# -- reporting ------------------------------------------------------------------------------------
def summarise(runs: list[dict]) -> dict:
    rates = [r["steps"] / r["seconds"] for r in runs]
    best = max(range(len(runs)), key=lambda i: rates[i])
    return {"steps": runs[best]["steps"], "seconds_best": runs[best]["seconds"],
            "seconds_median": statistics.median(r["seconds"] for r in runs),
            "steps_per_s_best": rates[best], "steps_per_s_median": statistics.median(rates),
            "runs": [{k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.items()}
                     for r in runs]}


def machine() -> dict:
    return {"platform": platform.platform(), "machine": platform.machine(),
            "processor": platform.processor() or None,
            "python": f"{platform.python_implementation()} {platform.python_version()}",
            "cpus": os.cpu_count(),
            "cpus_usable": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
            else None}


def print_table(rows: list[dict], meta: dict) -> None:
    headers = ["implementation", "control", "steps", "s best", "s median",
               "steps/s best", "steps/s median", "ratio best", "ratio median"]
    body = [[r["implementation"], r["control"], f"{r['steps']:,}", f"{r['seconds_best']:.3f}",
             f"{r['seconds_median']:.3f}", f"{r['steps_per_s_best']:,.0f}",
             f"{r['steps_per_s_median']:,.0f}", f"{r['ratio_best']:.3f}",
             f"{r['ratio_median']:.3f}"] for r in rows]
    title = (f"taxi: primitive steps per second, best and median of {meta['repeats']} "
             f"(ratio = steps/s ÷ Gymnasium loop steps/s)")
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:
        widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(headers)]
        print(title)
        print("  ".join(h.ljust(w) if i < 2 else h.rjust(w)
                        for i, (h, w) in enumerate(zip(headers, widths))))
        print("  ".join("-" * w for w in widths))
        for b in body:
            print("  ".join(c.ljust(w) if i < 2 else c.rjust(w)
                            for i, (c, w) in enumerate(zip(b, widths))))
    else:
        table = Table(title=title)
        for i, h in enumerate(headers):
            table.add_column(h, justify="left" if i < 2 else "right", no_wrap=True)
        for b in body:
            table.add_row(*b)
        console = Console()
        console.width = max(console.width, 140)  # rich assumes 80 columns when piped
        console.print(table)
    m = meta["machine"]
    print(f"machine: {m['platform']} ({m['machine']}), {m['python']}, "
          f"{m['cpus']} CPUs ({m['cpus_usable']} usable)")
    v = meta["versions"]
    print(f"versions: flexhrl {v['flexhrl']}, numpy {v['numpy']}, gymnasium {v['gymnasium']} "
          f"({meta['gym_env']})")
    print(f"flexhrl: {meta['episodes']} episodes of {meta['domain']}, seed {meta['seed']}; "
          f"setup (build + learner) not timed: "
          + ", ".join(f"{r['implementation'][8:]} {r['control']} {r['setup_seconds']:.3f}s"
                      for r in rows if r["implementation"].startswith("flexhrl")))
    print(f"gymnasium: ≥{meta['gym_steps']:,} steps, α={meta['gym_alpha']}, "
          f"γ={meta['gym_gamma']}, ε={meta['gym_epsilon']}, seed {meta['seed']}")


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        import gymnasium
    except ImportError:
        print('bench/taxi_speed.py: gymnasium is not installed; run `pip install -e ".[bench]"` '
              '(or `pip install "gymnasium>=1.0"`)', file=sys.stderr)
        return 2
    import numpy as np

    import flexhrl_cli
    from flexhrl_cli.domain import load_domain

    controls = [c.strip() for c in args.controls.split(",") if c.strip()]
    from engines import parse, runnable

    engine_names, skipped = runnable(parse(args.engines))
    for name, why in skipped.items():
        print(f"{name}: {why}", file=sys.stderr)
    say = (lambda *a: None) if args.json else (lambda *a: print(*a, file=sys.stderr, flush=True))

    t = time.perf_counter()
    domain = load_domain(args.domain)
    load_seconds = time.perf_counter() - t
    env, gym_id, note = make_gym_env(gymnasium)
    if note:
        print(note, file=sys.stderr)

    flex_runs: dict[tuple[str, str], list[dict]] = {(e, c): [] for e in engine_names
                                                     for c in controls}
    base_runs: dict[str, list[dict]] = {c: [] for c in controls}
    gym_runs: list[dict] = []
    # Interleave the implementations so drifts of the machine (thermal, neighbours) hit them alike.
    for rep in range(args.repeats):
        for c in controls:
            # the engines' order alternates from one repeat to the next
            for e in engine_names if rep % 2 == 0 else engine_names[::-1]:
                say(f"[{rep + 1}/{args.repeats}] flexhrl {e} {c}: {args.episodes} episodes ...")
                if args.baseline is None:
                    flex_runs[e, c].append(run_flexhrl(domain, c, args.episodes, args.seed, e))
                    continue
                flex_runs[e, c].append(run_flexhrl_from(REPO_ROOT, args.domain, c,
                                                        args.episodes, args.seed, e))
            if args.baseline is not None:  # in a fresh process too, after this tree's engines
                say(f"[{rep + 1}/{args.repeats}] baseline {c}: {args.episodes} episodes ...")
                base_runs[c].append(run_flexhrl_from(args.baseline, args.domain, c,
                                                     args.episodes, args.seed))
        say(f"[{rep + 1}/{args.repeats}] gymnasium {gym_id}: {args.gym_steps:,} steps ...")
        gym_runs.append(run_gym(env, np, args.gym_steps, args.seed, args.gym_alpha,
                                args.gym_gamma, args.gym_epsilon))
    env.close()

    gym = summarise(gym_runs)
    rows = []
    baseline = ([(f"baseline {args.baseline}", c, base_runs[c]) for c in controls]
                if args.baseline is not None else [])
    mine = [(f"flexhrl {e}", c, flex_runs[e, c]) for c in controls for e in engine_names]
    for impl, control, runs in (mine + baseline
                                + [(f"gymnasium {gym_id}", "flat tabular Q", gym_runs)]):
        s = summarise(runs)
        s.update(implementation=impl, control=control,
                 ratio_best=s["steps_per_s_best"] / gym["steps_per_s_best"],
                 ratio_median=s["steps_per_s_median"] / gym["steps_per_s_median"])
        if impl.startswith(("flexhrl", "baseline")):
            s["setup_seconds"] = statistics.median(r["setup_seconds"] for r in runs)
        if impl.startswith("flexhrl") and args.baseline is not None:
            base = summarise(base_runs[control])
            s["vs_baseline_median"] = s["steps_per_s_median"] / base["steps_per_s_median"]
            # per repeat: this tree's speed over the baseline's run next to it
            s["vs_baseline_per_repeat"] = [
                (a["steps"] / a["seconds"]) / (b["steps"] / b["seconds"])
                for a, b in zip(runs, base_runs[control])]
        if impl == "flexhrl compiled" and "python" in engine_names:
            ref = flex_runs["python", control]
            s["vs_python_best"] = s["steps_per_s_best"] / summarise(ref)["steps_per_s_best"]
            s["vs_python_per_repeat"] = [  # each compiled run over the python run next to it
                (a["steps"] / a["seconds"]) / (b["steps"] / b["seconds"])
                for a, b in zip(runs, ref)]
            s["vs_python_median"] = statistics.median(s["vs_python_per_repeat"])
        rows.append(s)

    try:
        domain_name = str(Path(args.domain).resolve().relative_to(REPO_ROOT))
    except ValueError:
        domain_name = str(args.domain)
    meta = {"date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
            "machine": machine(),
            "versions": {"flexhrl": getattr(flexhrl_cli, "__version__", "?"),
                         "numpy": np.__version__, "gymnasium": gymnasium.__version__},
            "gym_env": gym_id, "gym_note": note, "domain": domain_name,
            "domain_load_seconds": round(load_seconds, 6), "episodes": args.episodes,
            "gym_steps": args.gym_steps, "gym_alpha": args.gym_alpha,
            "gym_gamma": args.gym_gamma, "gym_epsilon": args.gym_epsilon,
            "repeats": args.repeats, "seed": args.seed,
            "baseline": str(args.baseline) if args.baseline is not None else None,
            "engines": engine_names, "engines_skipped": skipped}
    if not args.json:
        print_table(rows, meta)
        for r in rows:
            if "vs_baseline_median" in r:
                print(f"{r['control']}: this tree / baseline, median steps/s "
                      f"{r['vs_baseline_median']:.3f}; per repeat "
                      + ", ".join(f"{x:.3f}" for x in r["vs_baseline_per_repeat"]))
        for r in rows:
            if "vs_python_median" in r:
                print(f"{r['control']}: compiled / python, steps/s best {r['vs_python_best']:.2f}"
                      f"; per repeat (median {r['vs_python_median']:.2f}) "
                      + ", ".join(f"{x:.2f}" for x in r["vs_python_per_repeat"]))
        for name, why in skipped.items():
            print(f"{name}: {why}")
    out = dict(meta)
    out["results"] = [{k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.items()}
                      for r in rows]
    print(json.dumps(out, ensure_ascii=False, separators=(",", ":")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
