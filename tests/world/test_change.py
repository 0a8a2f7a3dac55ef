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


# -- the order of the levels: what the user said comes before the state ---------------------

def test_a_change_seen_after_the_same_user_act_comes_before_one_seen_in_the_same_state():
    # x0 is the target; x1 is only read (R(0) = {x0, x1}).  After act 0, heard 1 once in state
    # (0, 0): x0 := 1 (change X).  Heard 2 three times in state (0, 1): x0 := 2 (change Y).
    turns = [(0, 1, (0, 0), (1, 0))] + [(0, 2, (0, 1), (2, 1))] * 3
    model = ChangeModel.fit(turns, n_system=1, target_inputs=[0], depends={0: [1]})
    x, y = model.changes.index((1,)), model.changes.index((2,))
    # heard 1 in state (0, 1): levels 1 and 2 never saw it; level 3 (a, h) = {X: 1}, λ = 1/2;
    # level 4 (a, R-values (0, 1)) = {Y: 3}, λ = 3/4; level 5 (a) = {X: 1, Y: 3}, λ = 4/6
    mixture, left = model.mixture(0, 1, (0, 1))
    assert mixture[x] == pytest.approx(1 / 2 + 1 / 2 * 1 / 4 * (4 / 6) * (1 / 4))
    assert mixture[y] == pytest.approx(1 / 2 * (3 / 4 + 1 / 4 * (4 / 6) * (3 / 4)))
    assert left == pytest.approx(1 / 2 * 1 / 4 * 2 / 6)


# -- counters move by steps ------------------------------------------------------------------

COUNTER_TURNS = [
    (0, 0, (0, 0), (1, 0)), (0, 0, (1, 0), (2, 0)),   # act 0: the counter x0 one more
    (1, 0, (2, 0), (0, 0)), (1, 0, (1, 0), (0, 0)),   # act 1: the counter back to 0
    (2, 0, (0, 1), (0, 2)), (2, 0, (0, 2), (0, 3)),   # act 2: x1 (not a counter) 1->2, 2->3
]


@pytest.fixture
def counting():
    return ChangeModel.fit(COUNTER_TURNS, n_system=3, target_inputs=[0, 1], sizes=[4, 4],
                           counters=[True, False])


def test_a_counter_that_goes_one_up_is_kept_as_a_step_and_a_reset_as_a_value(counting):
    from flexhrl_cli.world.change import SHIFT
    assert (SHIFT + 1, -1) in counting.changes          # act 0: one step up, both turns
    assert (1, -1) not in counting.changes and (2, -1) not in counting.changes
    assert (0, -1) in counting.changes                  # act 1: back to 0 from anywhere
    # x1's values are not 0, 1, 2, ... as a counter's: its changes stay values
    assert (-1, 2) in counting.changes and (-1, 3) in counting.changes
    up = counting.changes.index((SHIFT + 1, -1))
    assert counting.apply(up, (2, 1)) == (3, 1)         # from where it is, not where seen
    assert counting.apply(up, (3, 1)) == (3, 1)         # and never past its last value
    back = ChangeModel.from_arrays(counting.arrays(2))
    assert back.changes == counting.changes and back.tops == (3, 3)


def test_the_sampler_moves_a_counter_from_its_current_value(counting):
    sampler = JointSampler(counting, [0, 1], None)
    kb = [2, 0]                                         # a state act 0 was never seen in
    sampler.step(kb, 0, 0, 0, lambda: 0.0)              # the first outcome: the step
    assert kb == [3, 0]
    sampler.step(kb, 0, 0, 0, lambda: 0.0)
    assert kb == [3, 0]


def test_a_step_or_value_out_of_range_in_the_arrays_is_refused(counting):
    from flexhrl_cli.world.change import SHIFT
    arrays = counting.arrays(2)
    arrays["change/changes"] = arrays["change/changes"].copy()
    arrays["change/changes"][0, 0] = SHIFT + 9
    with pytest.raises(ValueError, match="out of range"):
        ChangeModel.from_arrays(arrays)


def test_only_the_integers_in_order_make_a_counter():
    from flexhrl_cli.models.fit import is_counter
    assert is_counter(["0", "1", "2", "3"])
    assert not is_counter(["1", "2", "3"]) and not is_counter(["0", "2"])
    assert not is_counter(["null", "no", "yes"]) and not is_counter(["0"])


# -- a turn where the act did something sets what the act sets --------------------------------

def test_an_act_that_did_something_sets_its_targets_even_where_they_kept_their_value():
    # targets x0 (a score given), x1 (the game over) and x2 (only user act 2 changes it).
    # Act 0 after user act 1: in state (0, 0, 0) it sets x0 and x1; in (0, 1, 0), where the game
    # was already over, only x0 changes, but the act set x1 := 1 all the same.  Once after user
    # act 1 the act did nothing (the user was not listening): that turn is no change at all.
    turns = [(0, 1, (0, 0, 0), (1, 1, 0)), (0, 1, (0, 1, 0), (1, 1, 0)),
             (0, 1, (0, 0, 0), (0, 0, 0)), (0, 2, (0, 0, 0), (0, 0, 1))]
    model = ChangeModel.fit(turns, n_system=1, target_inputs=[0, 1, 2])
    assert (1, 1, -1) in model.changes          # x1 set, though it kept its value there
    assert (1, -1, -1) not in model.changes     # never "x1 left as it was" after user act 1
    assert (-1, -1, -1) in model.changes        # the act that did nothing changes nothing
    assert (-1, -1, 1) in model.changes         # x2 only where user act 2 changed it
    assert len(model.changes) == 3
