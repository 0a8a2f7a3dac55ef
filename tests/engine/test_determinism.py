"""A run is a pure function of its seed: same seed, same weights and episodes; another seed,
different ones (taxi domain, strict and flexible control)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.engine import FlexHSMQ
from flexhrl_cli.domain.loader import load_domain
from flexhrl_cli.world.world import build, kb_radices

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
EPISODES = 200


@pytest.fixture(scope="module")
def domain():
    return load_domain(TAXI)


def train(domain, seed: int, flexible: bool):
    hierarchy, world, _ = build(domain)
    learner = FlexHSMQ(hierarchy, world, flexible=flexible, alpha=domain.learning.alpha,
                       rng=np.random.default_rng(seed), max_steps=domain.max_steps,
                       kb_radices=kb_radices(domain))
    episodes = [learner.run_episode(0.5) for _ in range(EPISODES)]
    weights = [list(q.weights) for q in learner.q]
    return learner, weights, episodes


@pytest.fixture(scope="module")
def runs(domain):
    return {(seed, flexible): train(domain, seed, flexible)
            for flexible in (False, True) for seed in (7, 8)}


@pytest.mark.parametrize("flexible", [False, True])
def test_same_seed_same_run(domain, runs, flexible):
    _, weights, episodes = runs[(7, flexible)]
    learner2, weights2, episodes2 = train(domain, 7, flexible)
    assert all(q.dense for q in learner2.q)
    assert weights2 == weights  # exactly, not approximately
    assert [e.reward for e in episodes2] == [e.reward for e in episodes]
    assert [e.steps for e in episodes2] == [e.steps for e in episodes]
    assert [(e.success, e.case1, e.case2) for e in episodes2] == \
        [(e.success, e.case1, e.case2) for e in episodes]


@pytest.mark.parametrize("flexible", [False, True])
def test_other_seed_other_run(runs, flexible):
    _, weights, episodes = runs[(7, flexible)]
    _, weights8, episodes8 = runs[(8, flexible)]
    assert weights8 != weights
    assert [e.reward for e in episodes8] != [e.reward for e in episodes]
    assert [e.steps for e in episodes8] != [e.steps for e in episodes]


def test_runs_learn_something(runs):
    for (seed, flexible), (_, weights, episodes) in runs.items():
        assert any(w != 0.0 for ws in weights for w in ws), (seed, flexible)
        assert sum(e.steps for e in episodes) > 0


def test_strict_and_flexible_differ(runs):
    # the taxi's passenger changes their mind: only flexible control makes case-2 transitions
    _, _, strict = runs[(7, False)]
    _, _, flexible = runs[(7, True)]
    assert sum(e.case1 + e.case2 for e in strict) == 0
    assert sum(e.case2 for e in flexible) > 0
