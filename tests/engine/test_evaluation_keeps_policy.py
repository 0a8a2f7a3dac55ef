"""A greedy run with learning off changes nothing that is kept: no update, no growth of S^m, no
branching count.  So ``train --evaluate N`` writes the same policy.npz whatever N is."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment.runs import train_and_save
from flexhrl_cli.experiment.train import TrainConfig, train

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"


def test_policy_file_is_byte_identical_for_any_evaluate(tmp_path: Path) -> None:
    domain = load_domain(QUIZ)
    files = {}
    for evaluate in (0, 200):
        folder = tmp_path / f"e{evaluate}"
        report = train_and_save(domain, "flexible", folder, episodes=150, seed=1,
                                evaluate=evaluate, world="declared")
        files[evaluate] = (folder / "policy.npz").read_bytes()
        if evaluate:
            assert report.evaluation is not None and report.evaluation.dialogues == 200
        # summary.json's |S×A| is the one at the end of training, whatever came after
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        last = report.result.curve[-1]
        assert summary["state_actions"]["final"] == last.state_actions
        assert summary["state_actions"]["switch_state_actions"] == last.switch_state_actions
        assert summary["state_actions"]["outside_state_actions"] == last.outside_state_actions
    assert files[0] == files[200]


def test_greedy_dialogues_add_no_state_and_no_choice() -> None:
    domain = load_domain(QUIZ)
    result = train(domain, TrainConfig(control="flexible", episodes=150, seed=1))
    learner = result.learner
    before = ([set(s.unseen) for s in learner.spaces], [set(s.switch) for s in learner.spaces],
              learner.state_action_size(), learner.decisions, learner.options,
              [list(q.weights) for q in learner.q])
    learner.reseed(np.random.default_rng(7))
    for _ in range(200):
        learner.run_episode(0.0, learn=False)
    after = ([set(s.unseen) for s in learner.spaces], [set(s.switch) for s in learner.spaces],
             learner.state_action_size(), learner.decisions, learner.options,
             [list(q.weights) for q in learner.q])
    assert after == before
    # while learning, the same greedy dialogues do act in states outside S_0 not seen yet (so
    # the test above could fail): 150 episodes leave much of the quiz unvisited
    learner.reseed(np.random.default_rng(7))
    for _ in range(200):
        learner.run_episode(0.0)
    assert learner.state_action_size() > before[2]
