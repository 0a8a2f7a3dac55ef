"""The flat baseline derived automatically from a hierarchy."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from flexhrl_cli.experiment.train import TrainConfig, make_learner, train
from flexhrl_cli.domain import load_domain
from flexhrl_cli.world.world import build_flat, flat_space

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"


def test_flat_task_covers_every_observed_variable_and_primitive_action() -> None:
    domain = load_domain(TAXI)
    hierarchy, _, _ = build_flat(domain)
    (task,) = hierarchy.tasks
    assert task.state_count * len(task.actions) == 6_000_000 == np.prod(flat_space(domain))
    assert set(task.actions) == {a.name for a in domain.actions}
    assert task.children == (-1,) * 16 and task.kind == "tabular" and not task.bias


def test_flat_learner_runs_deterministically_without_flexible_transitions() -> None:
    domain = load_domain(TAXI)
    runs = [train(domain, TrainConfig(control="flat", episodes=30, seed=4)) for _ in range(2)]
    assert [r.reward for r in runs[0].curve] == [r.reward for r in runs[1].curve]
    assert all(r.case1 == r.case2 == 0 for r in runs[0].curve)
    learner, _ = make_learner(domain, "flat", np.random.default_rng(0))
    assert not learner.flexible and [t.name for t in learner.tasks] == ["flat"]
