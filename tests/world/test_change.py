"""T as joint changes (world/change.py): Witten-Bell backoff by hand, sampling, saving."""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.engine.randomness import RandomStream
from flexhrl_cli.world.change import LEVELS, ChangeModel, JointSampler, NetworkSampler, change_of

# inputs: x0, x1, x2 (x2 never changes: it is only read); targets: x0, x1
TARGETS = [0, 1]
TURNS = [
    # a, h, before, after
    (0, 1, (0, 0, 0), (1, 1, 0)),   # act 0 heard 1: both change together
    (0, 1, (0, 0, 0), (1, 1, 0)),
    (0, 1, (0, 0, 0), (0, 0, 0)),   # ... or nothing
    (0, 2, (0, 0, 1), (2, 0, 1)),   # act 0 heard 2, another state: only x0
    (1, 1, (1, 1, 0), (1, 0, 0)),   # act 1: x1 back to 0
]


@pytest.fixture
def model():
    return ChangeModel.fit(TURNS, n_system=2, target_inputs=TARGETS, depends={1: [2]})


def test_changes_and_relevant_variables(model):
    assert change_of((0, 0), (1, 1)) == (1, 1) and change_of((1, 2), (1, 0)) == (-1, 0)
    assert model.changes == [(1, 1), (-1, -1), (2, -1), (-1, 0)]
    # act 0 changes x0 and x1; x1's next value depends on x2: R(0) = {x0, x1, x2}
    assert model.relevant == ((0, 1, 2), (1, 2))


def test_witten_bell_mixture_by_hand(model):
    # exact context (0, 1, (0,0,0)): counts {change0: 2, change1: 1}, c = 3, T = 2, λ = 3/5.
    # level 2 (a, h, R-values) is the same context here: λ = 3/5 again, same counts; level 3
    # (a, R-values): the same turns, λ = 3/5; level 4 (a=0, h=1): the same three turns, λ = 3/5;
    # level 5 (a=0): four turns {c0: 2, c1: 1, c2: 1}, T = 3, λ = 4/7.
    mixture, left = model.mixture(0, 1, (0, 0, 0))
    l1 = 3 / 5
    rest = 1.0
    p0 = p1 = p2 = 0.0
    for lam, counts in ((l1, (2, 1, 0)), (l1, (2, 1, 0)), (l1, (2, 1, 0)), (l1, (2, 1, 0)),
                        (4 / 7, (2, 1, 1))):
        total = sum(counts)
        p0 += rest * lam * counts[0] / total
        p1 += rest * lam * counts[1] / total
        p2 += rest * lam * counts[2] / total
        rest *= 1 - lam
    assert mixture[0] == pytest.approx(p0) and mixture[1] == pytest.approx(p1)
    assert mixture[2] == pytest.approx(p2)
    assert left == pytest.approx(rest)
    assert sum(mixture.values()) + left == pytest.approx(1.0)


def test_an_unseen_state_backs_off_to_what_the_act_does(model):
    # act 1 heard 1 in a state never seen: only levels 4 and 5 know act 1 (one turn, λ = 1/2)
    mixture, left = model.mixture(1, 1, (2, 1, 1))
    assert mixture == {3: pytest.approx(0.5 + 0.5 * 0.5)} and left == pytest.approx(0.25)
    # an act never seen at all leaves everything to the network
    assert model.mixture(1, 0, (0, 0, 0))[1] == pytest.approx(0.5)
    empty = ChangeModel.fit(TURNS[:1], n_system=3, target_inputs=TARGETS)
    assert empty.mixture(2, 0, (0, 0, 0)) == ({}, 1.0)


def test_arrays_round_trip(model):
    back = ChangeModel.from_arrays(model.arrays(3))
    assert back.changes == model.changes and back.relevant == model.relevant
    assert back.levels == model.levels
    assert len(model.levels) == len(LEVELS)


def test_sampler_frequencies_match_the_mixture(model):
    """JointSampler draws each change with the mixture's probability, network included."""
    # the network: one table per target, no parents; x0 -> 0 always, x1 -> 1 always
    network = NetworkSampler([0, 1], [((), [[1.0, 1.0, 1.0]]), ((), [[0.0, 1.0]])])
    sampler = JointSampler(model, [0, 1, 2], network)
    u = RandomStream(np.random.default_rng(5))
    n = 40_000
    counts: dict[tuple, int] = {}
    for _ in range(n):
        kb = [0, 0, 0]
        sampler.step(kb, 0, 1, 0, u)
        counts[tuple(kb)] = counts.get(tuple(kb), 0) + 1
    mixture, left = model.mixture(0, 1, (0, 0, 0))
    expected = {model.apply(k, (0, 0, 0)): p for k, p in mixture.items()}
    expected[(0, 1, 0)] = expected.get((0, 1, 0), 0.0) + left   # the network's draw
    assert set(counts) <= set(expected)
    for state, p in expected.items():
        assert counts.get(state, 0) / n == pytest.approx(p, abs=0.01), state


def test_network_sampler_reads_earlier_draws():
    """A target whose parent is an earlier target reads the value drawn in the same step."""
    # t0 ~ uniform over {0, 1}; t1 = t0 (its table: row t0 -> certainty)
    network = NetworkSampler([0, 1], [((), [[0.5, 1.0]]),
                                      (((4, 0, 1),), [[1.0, 1.0], [0.0, 1.0]])])
    u = RandomStream(np.random.default_rng(1))
    draws = [tuple(network.draw([0, 0], 0, 0, 0, u)) for _ in range(2000)]
    assert set(draws) == {(0, 0), (1, 1)}
