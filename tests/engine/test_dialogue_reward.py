"""The dialogue reward is one yardstick for every control (tests/data/errands.yaml).

In the errands domain every errand step costs 1, the root's goal is worth 20 and nothing else is
a real reward; the errands' goal rewards (5) are pseudo-rewards.  So whatever the control and
whatever the user's switches did to the stack, a dialogue must score exactly
20·[goal] − (primitive steps taken inside errands).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.experiment import compare as cmp, comparison
from flexhrl_cli.experiment.simulate import run_dialogues
from flexhrl_cli.experiment.train import TrainConfig, make_learner, train
from flexhrl_cli.domain import load_domain

ERRANDS = Path(__file__).resolve().parents[1] / "data" / "errands.yaml"
NO_SWITCH = ("events.0.probability=0",)


class StepLog:
    """A Trace that keeps the primitive steps: (subtask, state before, action)."""

    def __init__(self) -> None:
        self.steps: list[tuple[int, tuple[int, ...], int]] = []
        self.flexible_transitions = 0

    def push(self, task, depth, kb, reason):
        pass

    def pop(self, task, depth, kb, reason):
        pass

    def step(self, task, kb_before, action, said_system, said):
        if action >= 0:
            self.steps.append((task, tuple(kb_before), action))

    def flexible(self, case, source, target, interrupted):
        self.flexible_transitions += case in (1, 2)


def expected(ep, log: StepLog) -> float:
    errand_steps = sum(1 for task, _, _ in log.steps if task != 0)
    return 20.0 * (ep.end == "goal") - errand_steps


@pytest.mark.parametrize("control", ["strict", "flexible"])
@pytest.mark.parametrize("epsilon", [1.0, 0.1, 0.0])
def test_every_dialogue_scores_its_real_rewards(control, epsilon):
    domain = load_domain(ERRANDS)
    learner, _ = make_learner(domain, control, np.random.default_rng(11))
    switched = 0
    for _ in range(150):
        log = StepLog()
        ep = learner.run_episode(epsilon, trace=log)
        assert ep.steps == len(log.steps)
        assert ep.reward == pytest.approx(expected(ep, log), abs=1e-9)
        assert ep.success == (ep.end == "goal")
        switched += ep.case1 + ep.case2
    if control == "flexible":
        assert switched > 20  # the user's switches did move the focus, many times


def test_without_switches_strict_and_flexible_are_the_same_dialogues():
    domain = load_domain(ERRANDS, overrides=NO_SWITCH)
    runs = {}
    for control in ("strict", "flexible"):
        learner, _ = make_learner(domain, control, np.random.default_rng(4))
        out = []
        for i in range(120):
            log = StepLog()
            ep = learner.run_episode(max(0.0, 1.0 - i / 80), trace=log)
            out.append((log.steps, ep.reward, ep.discounted_return))
        runs[control] = out
    for (steps_s, r_s, d_s), (steps_f, r_f, d_f) in zip(runs["strict"], runs["flexible"]):
        assert steps_s == steps_f
        assert r_s == pytest.approx(r_f, abs=1e-9)
        assert d_s == pytest.approx(d_f, abs=1e-9)


@pytest.fixture(scope="module")
def trained():
    domain = load_domain(ERRANDS)
    return {c: train(domain, TrainConfig(control=c, seed=3)) for c in ("strict", "flexible")}


def test_trained_policies_score_the_same_for_the_same_length(trained):
    domain = load_domain(ERRANDS)
    summaries = {}
    for control, result in trained.items():
        result.learner.reseed(np.random.default_rng(8))
        _, summaries[control] = run_dialogues(result.learner, domain, 100)
    for s in summaries.values():
        assert s.success_rate == 1.0
        assert s.average_reward == pytest.approx(20.0 - (s.average_length - 1.0), abs=1e-9)
    assert summaries["flexible"].flexible_transitions > 0.2
    assert summaries["strict"].average_length == summaries["flexible"].average_length


def test_compare_finds_no_difference(tmp_path):
    config = comparison.make_config(ERRANDS, controls=("strict", "flexible"), runs=6, episodes=300,
                             seed=2, world="declared")
    summary = cmp.compare(config, tmp_path, jobs=1).summary
    strict, flexible = (summary["controls"][c]["final_reward"] for c in ("strict", "flexible"))
    test = summary["tests"][0]
    assert abs(test["mean_difference"]) <= max(strict["std"], flexible["std"], 1e-9)
    assert summary["reward_definition"].startswith("dialogue reward")
    p = test["wilcoxon"]["p"]
    assert p is None or p > 0.05
