#!/usr/bin/env python
"""Simulated turns per second of quiz training, and compiled sampling vs pgmpy queries.

A benchmark, not a test: it prints figures and asserts nothing about time.

    python bench/quiz_speed.py [--episodes 1500] [--repeats 3] [--seed 0] [--target NAME]
    python bench/quiz_speed.py --json        # only the JSON line (progress goes to stderr)
    python bench/quiz_speed.py --engines python   # one engine (default: python,compiled)

Part 1 trains the quiz robot (domains/quiz.yaml, Cuayáhuitl et al. 2014, section 5) with
strict, flexible and flat control (``--controls``; flat: one tabular learner over every
variable, its θ sparse) in both worlds, ``declared`` (the YAML's effects, events and G
rules) and ``learnt`` (Witten-Bell user, T and G sampled from the tables ``flexhrl fit``
compiled into domains/quiz/models/compiled.npz), and reports simulated system turns per second
(``result.primitive_steps / result.seconds``; best and median of ``--repeats``) against the
project's target of 10,000 turns/s on one core.  Each engine (FLEXHRL_ENGINE: the compiled loop
and the pure-Python reference) trains every configuration, interleaved, with the ratio between
them; where the compiled loop is not built the table says "compiled: not built".

Part 2 loads the *fitted* state transition network (domains/quiz/models/transitions.bif), takes
one evidence row from the corpus (a user turn chosen with ``--seed``: the state before the
turn, the system act and the recognised user act, as ``flexhrl fit`` builds its rows) and times,
with ``timeit`` (best of ``--repeats`` runs, each ``autorange``-sized):

(a) ``network[target].sample(row, u)``: one draw from a compiled conditional;
(b) ``LearntWorld.execute``: one whole learnt-world turn (user act, speech recognition, T for
    every target), on a KB reset to the same state before each call;
(c) one pgmpy ``VariableElimination`` query and (d) one ``BeliefPropagation`` query of the same
    target given the same evidence (queries only: drawing from the factor would cost more).

The project's target is a ratio of at least 100 of a pgmpy query over a compiled draw.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import random
import statistics
import sys
import time
import timeit
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
QUIZ_YAML = REPO_ROOT / "domains" / "quiz.yaml"
TURNS_TARGET = 10_000
RATIO_TARGET = 100
WORLDS = ("declared", "learnt")
CONTROLS = ("strict", "flexible", "flat")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=1500,
                   help="training episodes per run (default: 1500)")
    p.add_argument("--repeats", type=int, default=3,
                   help="training runs of each world and control, and timeit repeats of each "
                        "call; best and median are reported (default: 3)")
    p.add_argument("--seed", type=int, default=0,
                   help="training seed of every run, and the choice of the corpus turn used as "
                        "evidence (default: 0)")
    p.add_argument("--target", default=None,
                   help="T network target to time (default: the one with the largest table)")
    p.add_argument("--engines", default="python,compiled",
                   help="flexhrl engines to train with, interleaved (default: python,compiled; "
                        "compiled is left out, and said so, where it is not built)")
    p.add_argument("--controls", default=",".join(CONTROLS),
                   help="controls to train, comma-separated (default: strict,flexible,flat)")
    p.add_argument("--json", action="store_true", help="print only the JSON line")
    args = p.parse_args(argv)
    args.controls = [c.strip() for c in args.controls.split(",") if c.strip()]
    if not args.controls or set(args.controls) - set(CONTROLS):
        p.error(f"--controls: expected some of {','.join(CONTROLS)}")
    if args.episodes < 1 or args.repeats < 1:
        p.error("--episodes and --repeats must be positive")
    return args


def machine() -> dict:
    import numpy as np

    info = {"date": _dt.date.today().isoformat(), "platform": platform.platform(),
            "machine": platform.machine(), "python": platform.python_version(),
            "implementation": platform.python_implementation(), "cpus": os.cpu_count(),
            "numpy": np.__version__}
    try:
        info["cpus_usable"] = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        pass
    try:
        from importlib.metadata import version

        info["pgmpy"] = version("pgmpy")
        info["flexhrl"] = version("flexhrl")
    except Exception:  # noqa: BLE001 - not installed as a distribution
        pass
    return info


# -- part 1: turns per second ----------------------------------------------------------------------
def bench_training(domain, args, say) -> list[dict]:
    from engines import check_ran, engine as using, parse, runnable
    from flexhrl_cli.experiment.train import TrainConfig, train

    names, skipped = runnable(parse(args.engines))
    runs: dict[tuple[str, str, str], list] = {(e, w, c): [] for w in WORLDS
                                              for c in args.controls
                                              for e in names}
    for rep in range(args.repeats):
        # interleaved, so that a drift of the machine hits every configuration alike; the
        # engines' order alternates from one repeat to the next
        for world in WORLDS:
            for control in args.controls:
                for name in names if rep % 2 == 0 else names[::-1]:
                    started = time.perf_counter()
                    with using(name):
                        r = train(domain, TrainConfig(control=control, world=world,
                                                      episodes=args.episodes, seed=args.seed))
                    check_ran(name, r.learner)
                    wall = time.perf_counter() - started
                    tail = r.curve[-100:]
                    runs[name, world, control].append({
                        "steps": r.primitive_steps, "seconds": r.seconds,
                        "setup": wall - r.seconds, "curve": r.curve_dicts(),
                        "success_last100": sum(row.success for row in tail) / max(1, len(tail))})
                    print(f"  repeat {rep + 1}/{args.repeats} {name:8} {world:8} {control:8} "
                          f"{r.primitive_steps:8,d} turns {r.seconds:7.3f} s "
                          f"{r.primitive_steps / r.seconds:9,.0f} turns/s", file=sys.stderr)
    rows = []
    for (name, world, control), rs in runs.items():
        rates = [x["steps"] / x["seconds"] for x in rs]
        rows.append({
            "engine": name, "world": world, "control": control, "episodes": args.episodes,
            "steps": [x["steps"] for x in rs],
            "seconds": [round(x["seconds"], 4) for x in rs],
            "setup_s": round(statistics.median(x["setup"] for x in rs), 4),
            "turns_per_s_best": round(max(rates)), "turns_per_s_median": round(
                statistics.median(rates)),
            "meets_target_best": max(rates) >= TURNS_TARGET,
            "meets_target_median": statistics.median(rates) >= TURNS_TARGET,
            "success_last100": round(statistics.median(x["success_last100"] for x in rs), 3)})
        if name == "compiled" and "python" in names:
            ref = runs["python", world, control]
            per = [(a["steps"] / a["seconds"]) / (b["steps"] / b["seconds"])
                   for a, b in zip(rs, ref)]  # each compiled run over the python run next to it
            rows[-1].update(vs_python_per_repeat=[round(x, 3) for x in per],
                            vs_python_median=round(statistics.median(per), 3),
                            same_curves=all(a["curve"] == b["curve"] for a, b in zip(rs, ref)))
    say(f"quiz training, {args.episodes} episodes a run, seed {args.seed}, "
        f"{args.repeats} repeat(s); target ≥ {TURNS_TARGET:,} turns/s on one core")
    say("")
    say(f"{'engine':8} {'world':8} {'control':8} {'turns':>9} {'s median':>9} {'setup s':>8} "
        f"{'turns/s best':>12} {'turns/s median':>14} {'target (median)':>15} "
        f"{'success':>7} {'× python':>8}")
    for row in rows:
        ratio = f"{row['vs_python_median']:8.2f}" if "vs_python_median" in row else ""
        say(f"{row['engine']:8} {row['world']:8} {row['control']:8} "
            f"{statistics.median(row['steps']):9,.0f} "
            f"{statistics.median(row['seconds']):9.3f} {row['setup_s']:8.3f} "
            f"{row['turns_per_s_best']:12,d} {row['turns_per_s_median']:14,d} "
            f"{'met' if row['meets_target_median'] else 'NOT met':>15} "
            f"{row['success_last100']:7.2f} {ratio}")
    say("(turns: primitive steps of a run, median of the repeats; success: share of the last 100 "
        "training episodes that succeeded, for information; × python: median over the repeats "
        "of a compiled run's turns/s over the python run's next to it)")
    for row in rows:
        if row.get("same_curves") is False:
            say(f"WARNING: {row['world']} {row['control']}: the engines' curves differ")
    for name, why in skipped.items():
        say(f"{name}: {why}")
    return rows


# -- part 2: compiled sampling vs pgmpy ------------------------------------------------------------
def best_per_call(fn, repeats: int) -> float:
    timer = timeit.Timer(fn)
    number, _ = timer.autorange()
    return min(timer.repeat(repeat=repeats, number=number)) / number


def bench_sampling(domain, args, say) -> dict:
    import numpy as np

    from flexhrl_cli.engine.randomness import RandomStream
    from flexhrl_cli.models.bayesnet import inference_engine, load_network
    from flexhrl_cli.models.corpus import NO_ACT, load_corpus
    from flexhrl_cli.models.fit import read_fitted, read_manifest
    from flexhrl_cli.world.world import build

    models = Path(domain.models.output)
    manifest = read_manifest(domain)
    states, tokens = manifest["states"], manifest["tokens"]
    started = time.perf_counter()
    net = load_network(models / manifest["parts"]["transitions"]["bif"])
    load_s = time.perf_counter() - started
    targets = list(net.targets)
    if args.target is None:
        target = max(targets, key=lambda t: (net[t].table.size, t))
    elif args.target in targets:
        target = args.target
    else:
        raise SystemExit(f"--target {args.target!r} is not one of {targets}")
    compiled = net[target]

    # one user turn of the corpus, as `flexhrl fit` turns it into a network row
    corpus = load_corpus(Path(domain.models.corpus), domain)
    turns = [t for t in corpus.turns if t.user_act != NO_ACT]
    turn = random.Random(args.seed).choice(turns)
    before = turn.before_dict()
    values = {v: before[v] for v in before if v in net.states}
    values["a_sys"], values["a_usr"] = turn.system_act, turn.recognised_act
    evidence = {v: tokens[v][states[v].index(x)] for v, x in values.items()}
    inputs = [v for v in net.states if v not in targets]
    assert sorted(evidence) == sorted(inputs), (sorted(evidence), sorted(inputs))
    row = net.encode(evidence)
    u = RandomStream(np.random.default_rng(args.seed))

    started = time.perf_counter()
    ve = inference_engine(net.model, "ve")
    engines_s = time.perf_counter() - started
    # pgmpy 1.1.2 cannot build a junction tree of a network that is not connected ("No sepset
    # found between these two edges."): the fitted T network has roots without children.  BP
    # then runs on the target's connected component, given the evidence there; the other
    # components are d-separated from the target, so the answer is the same (and pgmpy's work
    # smaller than on the whole network).
    bp_note = None
    bp_evidence = evidence
    started = time.perf_counter()
    try:
        bp = inference_engine(net.model, "bp")
    except ValueError as exc:
        import networkx as nx

        component = nx.node_connected_component(net.model.to_undirected(), target)
        dropped = sorted(v for v in net.model.nodes() if v not in component)
        sub = net.model.copy()
        sub.remove_nodes_from(dropped)
        bp = inference_engine(sub, "bp")
        bp_evidence = {v: x for v, x in evidence.items() if v in component}
        bp_note = (f"BeliefPropagation on the whole network fails ({exc}); run on the target's "
                   f"connected component, without {', '.join(dropped)}")
        print(f"note: {bp_note}", file=sys.stderr)
    bp_s_build = time.perf_counter() - started

    # the compiled table (from the BIF), the table the learnt world samples (compiled.npz) and
    # pgmpy's two answers are the same distribution
    want = np.asarray(compiled.probabilities(row))
    with np.load(models / "compiled.npz", allow_pickle=False) as data:
        npz = data[f"transitions/{target}"][compiled.index(row)]
    got_ve = np.asarray(ve.query([target], evidence=evidence, show_progress=False).values)
    got_bp = np.asarray(bp.query([target], evidence=bp_evidence).values)
    checks = {"npz": float(np.abs(want - npz).max()), "ve": float(np.abs(want - got_ve).max()),
              "bp": float(np.abs(want - got_bp).max())}
    for name, diff in checks.items():
        if diff > 1e-9:
            print(f"WARNING: {name} differs from the compiled table by {diff:.3g}",
                  file=sys.stderr)

    # one whole learnt-world turn, from the same state, with the same system act
    _, world, compiler = build(domain, learnt=True, fitted=read_fitted(domain))
    base = [0] * len(domain.variables)
    for v, x in before.items():
        base[compiler.index[v]] = compiler.values[compiler.index[v]].index(x)
    action = [a.name for a in domain.actions].index(turn.system_act)
    kb = list(base)

    def one_turn():
        kb[:] = base
        world.execute(action, kb, u, None)

    def reset_only():
        kb[:] = base

    sample_s = best_per_call(lambda: compiled.sample(row, u), args.repeats)
    turn_s = best_per_call(one_turn, args.repeats) - best_per_call(reset_only, args.repeats)
    ve_s = best_per_call(lambda: ve.query([target], evidence=evidence, show_progress=False),
                         args.repeats)
    bp_s = best_per_call(lambda: bp.query([target], evidence=bp_evidence), args.repeats)
    n = len(targets)

    result = {
        "network": "transitions.bif", "variables": len(net.states), "edges": len(net.edges),
        "targets": n, "target": target, "parents": list(compiled.parents),
        "table_shape": list(compiled.table.shape),
        "evidence_turn": f"{turn.dialogue}#{turn.turn}", "system_act": turn.system_act,
        "recognised_act": turn.recognised_act,
        "load_network_s": round(load_s, 3), "build_ve_s": round(engines_s, 3),
        "build_bp_s": round(bp_s_build, 3), "bp_note": bp_note,
        "max_abs_diff": checks,
        "us_sample": round(sample_s * 1e6, 3), "us_turn": round(turn_s * 1e6, 3),
        "us_ve_query": round(ve_s * 1e6, 1), "us_bp_query": round(bp_s * 1e6, 1),
        "ratio_ve_over_sample": round(ve_s / sample_s, 1),
        "ratio_bp_over_sample": round(bp_s / sample_s, 1),
        "ratio_ve_over_turn": round(ve_s / turn_s, 2),
        "ratio_bp_over_turn": round(bp_s / turn_s, 2),
        "ratio_ve_all_targets_over_turn": round(n * ve_s / turn_s, 1),
        "ratio_bp_all_targets_over_turn": round(n * bp_s / turn_s, 1),
        "meets_target": min(ve_s, bp_s) / sample_s >= RATIO_TARGET,
    }
    say(f"fitted T network: {len(net.states)} variables, {len(net.edges)} edges, {n} targets "
        f"(read and compiled in {load_s:.2f} s; pgmpy VE built in {engines_s:.2f} s, "
        f"BP in {bp_s_build:.2f} s)")
    if bp_note:
        say(f"note: {bp_note}")
    say(f"target {target} | {', '.join(compiled.parents)}  table {compiled.table.shape}")
    say(f"evidence: all {len(inputs)} non-targets from corpus turn {turn.dialogue}#{turn.turn} "
        f"({turn.system_act} -> heard {turn.recognised_act})")
    say(f"same distribution: max |Δ| compiled.npz {checks['npz']:.1e}, VE {checks['ve']:.1e}, "
        f"BP {checks['bp']:.1e}")
    say("")
    say(f"{'call':58} {'µs/call':>11} {'× (a)':>9} {'× (b)':>8}")
    for name, secs in [("(a) compiled draw: network[target].sample(row, u)", sample_s),
                       (f"(b) learnt-world turn: user, ASR, T for {n} targets", turn_s),
                       ("(c) pgmpy VariableElimination.query", ve_s),
                       ("(d) pgmpy BeliefPropagation.query", bp_s)]:
        say(f"{name:58} {secs * 1e6:11.3f} {secs / sample_s:9.1f} {secs / turn_s:8.2f}")
    say("")
    say(f"speed-up of a compiled draw over a pgmpy query: {ve_s / sample_s:,.0f}× (VE), "
        f"{bp_s / sample_s:,.0f}× (BP); target ≥ {RATIO_TARGET}×: "
        f"{'met' if result['meets_target'] else 'NOT met'}")
    say(f"a whole learnt-world turn vs {n} pgmpy queries (one per target): "
        f"{n * ve_s / turn_s:,.0f}× (VE), {n * bp_s / turn_s:,.0f}× (BP)")
    return result


def models_fingerprint(domain) -> str:
    """A hash of the fitted model files, to tell whether they changed during the run."""
    import hashlib

    digest = hashlib.sha256()
    for path in sorted(Path(domain.models.output).iterdir()):
        if path.is_file():
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    say = (lambda *a: None) if args.json else print
    os.chdir(REPO_ROOT)  # the domain's model paths are relative to the repository

    from flexhrl_cli.experiment.runs import ensure_models
    from flexhrl_cli.domain import load_domain

    domain = load_domain(str(QUIZ_YAML))
    reason = ensure_models(domain, progress=lambda text: print(text, file=sys.stderr))
    fingerprint = models_fingerprint(domain)
    info = machine()
    say(f"machine: {info['platform']}, {info['cpus']} CPUs"
        + (f" ({info['cpus_usable']} usable)" if "cpus_usable" in info else "")
        + f"; {info['implementation']} {info['python']}, numpy {info['numpy']}, "
          f"pgmpy {info.get('pgmpy', '?')}, flexhrl {info.get('flexhrl', '?')}")
    if reason is not None:
        say(f"models were refitted first ({reason})")
    say("")
    training = bench_training(domain, args, say)
    say("")
    sampling = bench_sampling(domain, args, say)
    changed = models_fingerprint(domain) != fingerprint
    if changed:
        print("WARNING: the fitted models changed during the run (another process refitted "
              "them?): the learnt-world figures mix model versions; rerun", file=sys.stderr)
        say("WARNING: the fitted models changed during the run; rerun")
    print(json.dumps({**info, "episodes": args.episodes, "repeats": args.repeats,
                      "seed": args.seed, "refitted": reason,
                      "models_sha256": fingerprint, "models_changed_during_run": changed,
                      "training": training,
                      "sampling": sampling}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
