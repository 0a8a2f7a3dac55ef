"""Tabular Q-learning over the taxi's Gymnasium environment (docs/gymnasium.md).

    pip install ".[gym]"
    python docs/examples/gym_q_learning.py [--episodes 20000] [--seed 0] [--figure out.png]
                                           [--csv out.csv]

The flat taxi pays nothing until the goal (+100), so Q starts optimistic (1.0 for every
unvisited state-action): the greedy choice then explores what it has not tried. ε-greedy over
the actions in info["action_mask"] only. After training, the greedy policy runs on new seeds.
"""

from __future__ import annotations

import argparse
import csv
import os
from collections import defaultdict

import gymnasium
import numpy as np

import flexhrl_cli.gym  # noqa: F401  (registers flexhrl/Dialogue-v0)


def write_csv(path: str, successes: list[bool]) -> None:
    """One row per training episode: its number and whether it reached the goal."""
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(["episode", "success"])
        out.writerows((k + 1, int(s)) for k, s in enumerate(successes))
    os.replace(tmp, path)


def greedy(q, state, allowed):
    values = q[state]
    return int(allowed[values[allowed].argmax()])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domain", default="domains/taxi.yaml")
    parser.add_argument("--episodes", type=int, default=20_000)
    parser.add_argument("--test", type=int, default=200, help="greedy episodes after training")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--alpha", type=float, default=0.2)
    parser.add_argument("--gamma", type=float, default=0.95)
    parser.add_argument("--initial-q", type=float, default=1.0)
    parser.add_argument("--figure", default=None, help="a PNG of the success rate while learning")
    parser.add_argument("--csv", default=None, help="the success of every training episode")
    args = parser.parse_args()

    env = gymnasium.make("flexhrl/Dialogue-v0", domain=args.domain, world="declared")
    n = env.action_space.n
    q = defaultdict(lambda: np.full(n, args.initial_q))
    masks: dict[bytes, np.ndarray] = {}  # action_mask -> the allowed actions' indices

    def allowed_in(info) -> np.ndarray:
        key = info["action_mask"].tobytes()
        if key not in masks:
            masks[key] = np.flatnonzero(info["action_mask"])
        return masks[key]

    rng = np.random.default_rng(args.seed)
    seeds = np.random.SeedSequence(args.seed).generate_state(args.episodes + args.test)
    successes = []
    for episode in range(args.episodes):
        epsilon = max(0.01, 1.0 - episode / (0.5 * args.episodes)) * 0.2
        obs, info = env.reset(seed=int(seeds[episode]))
        state, allowed, done = obs.tobytes(), allowed_in(info), False
        while not done:
            a = int(rng.choice(allowed)) if rng.random() < epsilon else greedy(q, state, allowed)
            obs, reward, terminated, truncated, info = env.step(a)
            nxt, allowed = obs.tobytes(), allowed_in(info)
            future = 0.0
            if not terminated and len(allowed):
                future = float(q[nxt][allowed].max())
            row = q[state]
            row[a] += args.alpha * (reward + args.gamma * future - row[a])
            state, done = nxt, terminated or truncated
        successes.append(info["success"])
        if (episode + 1) % max(1, args.episodes // 10) == 0:
            print(f"episode {episode + 1:>7,}: success of the last "
                  f"{args.episodes // 10:,} = {np.mean(successes[-(args.episodes // 10):]):.0%}, "
                  f"{len(q):,} states seen")
    wins, lengths = 0, []
    for k in range(args.test):
        obs, info = env.reset(seed=int(seeds[args.episodes + k]))
        state, done, steps = obs.tobytes(), False, 0
        while not done:
            a = greedy(q, state, allowed_in(info))
            obs, reward, terminated, truncated, info = env.step(a)
            state, done, steps = obs.tobytes(), terminated or truncated, steps + 1
        wins += info["success"]
        lengths.append(steps)
    print(f"greedy policy on {args.test} new episodes: {wins / args.test:.0%} reach the goal, "
          f"{np.mean(lengths):.1f} steps on average")
    if args.csv:
        write_csv(args.csv, successes)
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        window = max(1, args.episodes // 100)
        rate = np.convolve(np.asarray(successes, float), np.ones(window) / window, "valid")
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        ax.plot(np.arange(window, args.episodes + 1), rate, color="#0072B2")
        ax.axhline(wins / args.test, color="#D55E00", linestyle="--",
                   label=f"greedy after training: {wins / args.test:.0%}")
        ax.set_xlabel("Training episodes")
        ax.set_ylabel(f"Success (moving average of {window})")
        ax.set_title("taxi (declared world), flat view: tabular Q-learning in Gymnasium")
        ax.set_ylim(0, 1)
        ax.grid(True, alpha=0.3)
        ax.legend(frameon=False)
        tmp = f"{args.figure}.tmp.png"
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.replace(tmp, args.figure)


if __name__ == "__main__":
    main()
