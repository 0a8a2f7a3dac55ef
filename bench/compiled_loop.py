#!/usr/bin/env python
"""Primitive steps per second of the compiled loop and of its pure-Python reference, and of
Gymnasium's Taxi textbook Q-learning loop, interleaved in one process.

A benchmark, not a test: it prints figures and asserts nothing about time.

    python bench/compiled_loop.py [--domain domains/taxi.yaml] [--episodes 4000] [--repeats 3]
    python bench/compiled_loop.py --domain domains/quiz.yaml --world learnt --gym-steps 0

Each engine trains the same seeded run the way experiment/train.py does (a curve row after each
episode); the compiled engine both one episode per call (``run_episode``) and in batches
(``run_episodes``).  All three give the same curve (checked here too: the figures are
only printed when they do).  The Gymnasium loop is bench/taxi_speed.py's.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--domain", type=Path, default=ROOT / "domains" / "taxi.yaml")
    p.add_argument("--episodes", type=int, default=4000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--controls", default="strict,flexible")
    p.add_argument("--batch", type=int, default=500, help="episodes per run_episodes call")
    p.add_argument("--gym-steps", type=int, default=100_000, help="0: no Gymnasium loop")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--world", choices=("declared", "learnt"), default="declared",
                   help="learnt: the fitted models (fitted first when missing or stale)")
    return p.parse_args(argv)


def run(domain, control: str, episodes: int, seed: int, how: str, batch: int, fitted=None):
    """(primitive steps, seconds of the loop, the curve) of one training run."""
    import numpy as np

    from flexhrl_cli.engine import FlexHSMQ
    from flexhrl_cli.engine.compiled import CompiledLearner
    from flexhrl_cli.experiment.train import CurveRow, TrainConfig, epsilon_at
    from flexhrl_cli.world.world import build, build_flat, kb_radices

    config = TrainConfig(control=control, episodes=episodes, seed=seed).resolved(domain)
    hierarchy, env, _ = (build_flat if control == "flat" else build)(
        domain, learnt=fitted is not None, fitted=fitted)
    cls = FlexHSMQ if how == "python" else CompiledLearner
    learner = cls(hierarchy, env, flexible=control == "flexible", alpha=domain.learning.alpha,
                  rng=np.random.default_rng(seed), max_steps=domain.max_steps,
                  kb_radices=kb_radices(domain))
    epsilons = [epsilon_at(e, config) for e in range(episodes)]
    curve, steps = [], 0
    start = time.perf_counter()
    if how == "batch":
        for first in range(0, episodes, batch):
            out = learner.run_episodes(epsilons[first:first + batch])
            for i in range(len(out["end"])):
                curve.append(CurveRow(
                    first + i + 1, round(float(out["reward"][i]), 6), int(out["steps"][i]),
                    int(out["success"][i]), round(epsilons[first + i], 6),
                    int(out["state_actions"][i]), int(out["unseen_states"][i]),
                    int(out["case1"][i]), int(out["case2"][i]),
                    round(float(out["discounted_return"][i]), 6),
                    int(out["outside_state_actions"][i]), int(out["switch_state_actions"][i])))
                steps += int(out["steps"][i])
    else:
        for e, eps in enumerate(epsilons):
            ep = learner.run_episode(eps)
            steps += ep.steps
            curve.append(CurveRow(e + 1, round(ep.reward, 6), ep.steps, int(ep.success),
                                  round(eps, 6), learner.state_action_size(),
                                  learner.unseen_states(), ep.case1, ep.case2,
                                  round(ep.discounted_return, 6),
                                  learner.outside_state_actions(),
                                  learner.switch_state_actions()))
    return steps, time.perf_counter() - start, curve


def main(argv=None) -> int:
    args = parse_args(argv)
    from flexhrl_cli.domain.loader import load_domain
    from flexhrl_cli.engine.compiled import available

    if not available():
        print("the compiled engine is not built (flexhrl_cli.engine._cloop)")
        return 1
    domain = load_domain(args.domain)
    fitted = None
    if args.world == "learnt":
        from flexhrl_cli.experiment.runs import ensure_models
        from flexhrl_cli.models.fit import read_fitted

        ensure_models(domain, print)
        fitted = read_fitted(domain)
    gym = None
    if args.gym_steps:
        import gymnasium
        import numpy as np
        from taxi_speed import make_gym_env, run_gym

        gym_env, gym_id, _ = make_gym_env(gymnasium)
        gym = (gym_env, np, gym_id)
    rates: dict[str, list[float]] = {}
    for rep in range(args.repeats):  # interleaved: every implementation once per round
        if gym is not None:
            g = run_gym(gym[0], gym[1], args.gym_steps, args.seed, 0.1, 0.99, 0.1)
            rates.setdefault("gymnasium", []).append(g["steps"] / g["seconds"])
        for control in args.controls.split(","):
            curves = {}
            for how in ("python", "compiled", "batch"):
                steps, seconds, curve = run(domain, control, args.episodes, args.seed, how,
                                            args.batch, fitted)
                rates.setdefault(f"{control}/{how}", []).append(steps / seconds)
                curves[how] = curve
            if not curves["python"] == curves["compiled"] == curves["batch"]:
                print(f"{control}: the engines' curves differ; no figures")
                return 1
    print(f"{args.domain.name} ({args.world} world), {args.episodes} episodes, best (median) "
          f"of {args.repeats}, primitive steps/s; the machine may be loaded")
    best = {k: max(v) for k, v in rates.items()}
    for name, values in rates.items():
        print(f"  {name:20s} {max(values):>12,.0f} ({statistics.median(values):,.0f})")
    for control in args.controls.split(","):
        ref = best[f"{control}/python"]
        line = (f"  {control}: compiled {best[f'{control}/compiled'] / ref:.1f}x, "
                f"batch {best[f'{control}/batch'] / ref:.1f}x the pure-Python engine")
        if gym is not None:
            g = best["gymnasium"]
            line += (f"; {ref / g:.1f}x, {best[f'{control}/compiled'] / g:.1f}x and "
                     f"{best[f'{control}/batch'] / g:.1f}x {gym[2]}'s textbook loop")
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
