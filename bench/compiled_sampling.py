#!/usr/bin/env python
"""One sample from a compiled conditional table vs one pgmpy query on the same network.

A benchmark, not a test: it prints figures and asserts nothing about time.

    python bench/compiled_sampling.py [--features 7] [--actions 16] [--values 5] [--rows 2000]
                                      [--repeats 5] [--seed 0] [--json]

It learns a state transition network over {f_i, f'_i, a} (Cuayáhuitl et al. 2014, section 5.1)
from synthetic data shaped like the taxi's (7 features, 16 actions by default): f'_i depends on
f_i, a and f_{i+1}.  Then, for one target f'_0 and one evidence row (every f_i and a), it times
with ``timeit`` (best of ``--repeats`` runs, each ``autorange``-sized):

- ``compiled.sample(row, u)``: the mixed-radix index, one ``RandomStream`` draw and a ``bisect``
  (what the training loop does), plus ``compiled.probabilities(row)`` for reference;
- ``VariableElimination.query([target], evidence, show_progress=False)`` on the pgmpy model;
- ``BeliefPropagation.query([target], evidence)`` on the same model.

The pgmpy figures are *queries only* (they return a factor; drawing a sample from it would
cost more), so the ratios favour pgmpy.  The project's target is a ratio of at least 100.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
import timeit

import numpy as np


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--features", type=int, default=7, help="state variables f_i (default: 7)")
    p.add_argument("--actions", type=int, default=16, help="values of a (default: 16)")
    p.add_argument("--values", type=int, default=5, help="values of each f_i (default: 5)")
    p.add_argument("--rows", type=int, default=2000, help="training rows (default: 2000)")
    p.add_argument("--repeats", type=int, default=5, help="timeit repeats (default: 5)")
    p.add_argument("--seed", type=int, default=0, help="data and sampling seed (default: 0)")
    p.add_argument("--json", action="store_true", help="print only the JSON line")
    return p.parse_args(argv)


def make_data(features: int, actions: int, values: int, rows: int, seed: int):
    rng = np.random.default_rng(seed)
    f = rng.integers(values, size=(features, rows))
    a = rng.integers(actions, size=rows)
    states = {f"f{i}": [f"v{k}" for k in range(values)] for i in range(features)}
    states["a"] = [f"a{k}" for k in range(actions)]
    nxt = {}
    for i in range(features):
        # f'_i: f_i moved by the action (a % 3 - 1), stuck when f_{i+1} is 0, 15 % noise
        moved = np.clip(f[i] + (a % 3) - 1, 0, values - 1)
        stuck = f[(i + 1) % features] == 0
        exact = np.where(stuck, f[i], moved)
        nxt[f"n{i}"] = np.where(rng.random(rows) < 0.85, exact, rng.integers(values, size=rows))
        states[f"n{i}"] = list(states[f"f{i}"])
    data = []
    for r in range(rows):
        row = {f"f{i}": f"v{f[i, r]}" for i in range(features)}
        row["a"] = f"a{a[r]}"
        row.update({k: f"v{v[r]}" for k, v in nxt.items()})
        data.append(row)
    return data, states, list(nxt)


def best_per_call(fn, repeats: int) -> float:
    timer = timeit.Timer(fn)
    number, _ = timer.autorange()
    return min(timer.repeat(repeat=repeats, number=number)) / number


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    say = (lambda *a: None) if args.json else print

    started = time.perf_counter()
    from flexhrl_cli.engine.randomness import RandomStream
    from flexhrl_cli.models.bayesnet import fit_network, inference_engine

    data, states, targets = make_data(args.features, args.actions, args.values, args.rows,
                                      args.seed)
    net = fit_network(data, states, targets)
    setup = time.perf_counter() - started
    target = targets[0]
    compiled = net[target]
    inputs = [v for v in states if v not in targets]
    evidence = {v: data[0][v] for v in inputs}
    row = net.encode(evidence)
    u = RandomStream(np.random.default_rng(args.seed))
    ve = inference_engine(net.model, "ve")
    bp = inference_engine(net.model, "bp")

    # the three answer the same question
    want = compiled.probabilities(row)
    got_ve = ve.query([target], evidence=evidence, show_progress=False).values
    got_bp = bp.query([target], evidence=evidence).values
    assert np.allclose(want, got_ve, atol=1e-9) and np.allclose(want, got_bp, atol=1e-9)

    sample_s = best_per_call(lambda: compiled.sample(row, u), args.repeats)
    probs_s = best_per_call(lambda: compiled.probabilities(row), args.repeats)
    ve_s = best_per_call(lambda: ve.query([target], evidence=evidence, show_progress=False),
                         args.repeats)
    bp_s = best_per_call(lambda: bp.query([target], evidence=evidence), args.repeats)

    import pgmpy

    result = {
        "date": time.strftime("%Y-%m-%d"),
        "python": platform.python_version(), "numpy": np.__version__,
        "pgmpy": pgmpy.__version__, "machine": f"{platform.system()} {platform.machine()}",
        "variables": len(states), "rows": args.rows, "edges": len(net.edges),
        "target": target, "parents": list(compiled.parents),
        "table_shape": list(compiled.table.shape),
        "fit_structure_s": round(net.structure_seconds, 3),
        "fit_parameters_s": round(net.parameter_seconds, 3),
        "setup_s_incl_import": round(setup, 3),
        "us_sample": round(sample_s * 1e6, 3), "us_probabilities": round(probs_s * 1e6, 3),
        "us_ve_query": round(ve_s * 1e6, 1), "us_bp_query": round(bp_s * 1e6, 1),
        "ratio_ve_over_sample": round(ve_s / sample_s, 1),
        "ratio_bp_over_sample": round(bp_s / sample_s, 1),
    }
    say(f"network: {len(states)} variables, {len(net.edges)} edges, learnt from {args.rows} rows "
        f"(hill climbing {net.structure_seconds:.2f} s, parameters {net.parameter_seconds:.2f} s)")
    say(f"target {target} | {', '.join(compiled.parents)}  table {compiled.table.shape}; "
        f"evidence: all {len(inputs)} non-targets")
    say("")
    say(f"{'call':46} {'µs/call':>10} {'× sample':>9}")
    for name, secs in [("CompiledConditional.sample(row, u)", sample_s),
                       ("CompiledConditional.probabilities(row)", probs_s),
                       ("pgmpy VariableElimination.query", ve_s),
                       ("pgmpy BeliefPropagation.query", bp_s)]:
        say(f"{name:46} {secs * 1e6:10.3f} {secs / sample_s:9.1f}")
    say("")
    ok = min(ve_s, bp_s) / sample_s >= 100
    say(f"speed-up of a compiled sample over a pgmpy query: {ve_s / sample_s:.0f}× (VE), "
        f"{bp_s / sample_s:.0f}× (BP); target ≥ 100×: {'met' if ok else 'NOT met'}")
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
