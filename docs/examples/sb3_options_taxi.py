"""SB3's MaskablePPO learns the taxi's root over flexhrl's learnt subtasks (docs/gymnasium.md).

    pip install ".[gym]" torch stable-baselines3 sb3-contrib
    python docs/examples/sb3_options_taxi.py [--policy runs/taxi-flexible/policy.npz]
        [--decisions 100000] [--eval-every 5000] [--seed 0] [--csv out.csv] [--figure out.png]

flexhrl/Options-v0 gives the agent the root's decisions: ``get``, ``put``, ``where``, ``pay``,
``hello`` and ``bye``; a composite one (``get``: drive to the passenger and pick them up) runs
its child subtasks to their end under the θ of a flexhrl policy before the agent is asked again.
Without ``--policy`` the script first trains one (``flexhrl train --control flexible``, 600
dialogues); only its subtasks' θ is used, never its root's. MaskablePPO finds the env's
``action_masks()`` itself: no wrapper. Every ``--eval-every`` root decisions the greedy
(deterministic) agent runs 200 dialogues from one fixed seed, new to training; so does the flexhrl
policy's own root, through the same env on the same seeds, for comparison.
"""

from __future__ import annotations

import argparse
import csv
import os
import tempfile
import time
from pathlib import Path

import gymnasium
import numpy as np

import flexhrl_cli.gym  # noqa: F401  (registers flexhrl/Options-v0)
from flexhrl_cli.gym import OPTIONS_ID, Policy

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
LIMIT = 100  # root decisions per dialogue (flexhrl's own root takes about 7)
COLUMNS = ("algorithm", "root_decisions", "episodes", "greedy_success", "greedy_reward",
           "greedy_steps", "greedy_decisions", "seconds")


def flexhrl_policy(folder: Path, seed: int) -> Path:
    """``flexhrl train domains/taxi.yaml --control flexible --episodes 600``, in-process."""
    from flexhrl_cli.domain import load_domain
    from flexhrl_cli.experiment.runs import train_and_save

    train_and_save(load_domain(TAXI), "flexible", folder, episodes=600, seed=seed, evaluate=0,
                   world="declared")
    return folder / "policy.npz"


def greedy_run(env, act, seed: int, dialogues: int) -> tuple[float, float, float, float]:
    """(success rate, mean dialogue reward, mean primitive steps, mean root decisions) of
    ``act(obs, info)`` over ``dialogues`` from ``reset(seed=seed)``."""
    wins, rewards, steps, decisions = 0, [], [], []
    obs, info = env.reset(seed=seed)
    for k in range(dialogues):
        if k:
            obs, info = env.reset()
        done, total, n = False, 0.0, 0
        while not done:
            obs, reward, terminated, truncated, info = env.step(act(obs, info))
            done, total, n = terminated or truncated, total + reward, n + 1
        wins += info["success"]  # TimeLimit cuts an episode without is_success
        rewards.append(total)
        steps.append(info["steps"])
        decisions.append(n)
    return wins / dialogues, float(np.mean(rewards)), float(np.mean(steps)), \
        float(np.mean(decisions))


def write_csv(path: str, rows: list[dict]) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        out = csv.DictWriter(f, COLUMNS)
        out.writeheader()
        out.writerows(rows)
    os.replace(tmp, path)


def draw(path: str, curves: dict[str, list[dict]], flexhrl_success: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for (name, rows), colour in zip(curves.items(), ("#0072B2", "#009E73")):
        ax.plot([r["root_decisions"] for r in rows], [r["greedy_success"] for r in rows],
                marker="o", markersize=3, color=colour, label=LABELS[name])
    ax.axhline(flexhrl_success, color="#D55E00", linestyle="--",
               label=f"flexhrl's own root, same dialogues: {flexhrl_success:.0%}")
    ax.axhline(0.9, color="grey", linestyle=":", linewidth=1, label="90 %")
    ax.set_xlabel("Root decisions (agent steps) in training")
    ax.set_ylabel("Greedy success (200 new dialogues)")
    ax.set_title("taxi (declared world), flexhrl/Options-v0: SB3 learns the root")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(frameon=False, loc="center right")
    tmp = f"{path}.tmp.png"
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, path)


LABELS = {"ppo": "PPO, no mask (learns the preconditions)",
          "maskable": "MaskablePPO (action_masks(), no wrapper)"}


def learn(algo: str, policy: Path, args, test_seed: int) -> list[dict]:
    """One SB3 run over the root; its greedy success every ``--eval-every`` root decisions."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    def make():  # an unmasked agent may choose an action that does nothing: end at LIMIT
        env = gymnasium.make(OPTIONS_ID, domain=str(TAXI), world="declared", policy=str(policy))
        return gymnasium.wrappers.TimeLimit(env, LIMIT)

    train_env, test_env = make(), make()
    kind = MaskablePPO if algo == "maskable" else PPO
    rollout = max(64, min(1024, args.decisions))  # SB3 learns in whole rollouts
    model = kind("MlpPolicy", train_env, seed=args.seed, n_steps=rollout,
                 batch_size=min(128, rollout), gamma=0.99, ent_coef=0.01, verbose=0)
    rows: list[dict] = []
    start = time.perf_counter()

    def act(obs, info):
        masks = {"action_masks": info["action_mask"].astype(bool)} if algo == "maskable" else {}
        return int(model.predict(obs, deterministic=True, **masks)[0])

    def evaluate(decisions: int, episodes: int) -> None:
        success, reward, steps, n = greedy_run(test_env, act, test_seed, args.eval_dialogues)
        rows.append({"root_decisions": decisions, "episodes": episodes,
                     "greedy_success": round(success, 4), "greedy_reward": round(reward, 3),
                     "greedy_steps": round(steps, 2), "greedy_decisions": round(n, 2),
                     "seconds": round(time.perf_counter() - start, 1)})
        print(f"{algo:>8} {decisions:>7} root decisions, {episodes:>6} dialogues: greedy "
              f"success {success:.1%}, reward {reward:.1f}, {steps:.1f} steps, {n:.1f} "
              f"decisions", flush=True)

    class Every(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.episodes = 0

        def _on_step(self) -> bool:
            self.episodes += int(np.sum(self.locals["dones"]))
            if self.num_timesteps % args.eval_every == 0:
                evaluate(self.num_timesteps, self.episodes)
            return True

    evaluate(0, 0)
    model.learn(args.decisions, callback=Every())
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--policy", help="a flexible taxi policy.npz (default: train one)")
    parser.add_argument("--algo", choices=("ppo", "maskable", "both"), default="both")
    parser.add_argument("--decisions", type=int, default=100_000, help="root decisions")
    parser.add_argument("--eval-every", type=int, default=5_000)
    parser.add_argument("--eval-dialogues", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--csv", help="the curves: one row per evaluation")
    parser.add_argument("--figure")
    args = parser.parse_args()

    import torch

    torch.set_num_threads(1)
    start = time.perf_counter()
    test_seed = 10_000 + args.seed  # dialogues never seen in training
    with tempfile.TemporaryDirectory() as tmp:
        policy = Path(args.policy) if args.policy else flexhrl_policy(Path(tmp), args.seed)
        env = gymnasium.make(OPTIONS_ID, domain=str(TAXI), world="declared", policy=str(policy))
        reference = Policy.load(policy, env)
        flexhrl_success = greedy_run(env, reference.act, test_seed, args.eval_dialogues)[0]
        print(f"flexhrl's own root policy: {flexhrl_success:.1%} greedy success")
        algos = ("ppo", "maskable") if args.algo == "both" else (args.algo,)
        curves = {algo: learn(algo, policy, args, test_seed) for algo in algos}
    for algo, rows in curves.items():
        first = next((r["root_decisions"] for r in rows if r["greedy_success"] >= 0.9), None)
        print(f"{algo}: final greedy success {rows[-1]['greedy_success']:.1%}; first at >= 90 %"
              f" after {first} root decisions")
    print(f"{time.perf_counter() - start:.0f} s")
    if args.csv:
        write_csv(args.csv, [{"algorithm": a, **r} for a, rows in curves.items() for r in rows])
    if args.figure:
        draw(args.figure, curves, flexhrl_success)


if __name__ == "__main__":
    main()
