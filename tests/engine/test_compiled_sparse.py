"""Sparse θ in the compiled loop (_cloop_sparse.h) against the reference's defaultdict.

The quiz's flat learner is sparse by its size (test_compiled_equal.py runs it as it is). Here
every subtask of every domain is made sparse (``DENSE_LIMIT`` 0, for both engines), so that θ0,
several feature templates per subtask, composite actions, growth and switch states, a trace or
a scripted policy in between, a saved policy, batches and a world that raises all run through
the hash map: byte-identical curves, policy files, and the dict's keys in the same order.

Skipped where the extension was not built."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

from flexhrl_cli.engine import FlexHSMQ, compiled, qfunction
from flexhrl_cli.experiment.policy import load_policy, save_policy

from flexhrl_cli.domain.loader import load_domain

from .test_compiled_equal import (DOMAINS, EPISODES, episode_key, make, needs_cloop, nonzero,
                                  saved, state_of, train, tutorial_domain)
from .test_compiled_fallback import Recorder, called

pytestmark = needs_cloop
CASES = [(d, c) for d in ("taxi", "quiz", "booking", "tutorial")
         for c in ("strict", "flexible", "flat")]


@pytest.fixture
def all_sparse(monkeypatch):
    monkeypatch.setattr(qfunction, "DENSE_LIMIT", 0)


@pytest.fixture(scope="module")
def domains(tmp_path_factory):
    out = {name: load_domain(path) for name, path in DOMAINS.items()}
    out["tutorial"] = tutorial_domain(tmp_path_factory.mktemp("tutorial"))
    return out


@pytest.mark.parametrize("name,control", CASES)
def test_sparse_training_is_byte_identical(domains, all_sparse, name, control, tmp_path):
    domain = domains[name]
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, control, seed=3)
        assert all(not q.dense for q in learner.q)
        rows, keys = train(learner, domain, control, EPISODES[name] // 2)
        out.append((rows, keys, saved(learner, domain, control, tmp_path / f"{cls.__name__}"),
                    state_of(learner)))
    assert out[0] == out[1]
    assert len(out[0][3][1][0]) > 1
    if (name, control) == ("quiz", "flat"):  # greedy reads add 0.0 keys, which the file lists
        assert any(v == 0.0 for v in dict(out[0][3][1][0]).values())


@pytest.mark.parametrize("name,control", [("taxi", "flexible"), ("quiz", "strict"),
                                          ("booking", "flat"), ("quiz", "flat")])
def test_a_saved_sparse_policy_evaluates_and_trains_on_alike(domains, all_sparse, name,
                                                             control, tmp_path):
    domain = domains[name]
    trainer = make(FlexHSMQ, domain, control, seed=5)
    train(trainer, domain, control, EPISODES[name] // 2)
    policy = tmp_path / "policy.npz"
    save_policy(policy, trainer, domain, control=control, seed=5, episodes=1)
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, control, seed=11)
        train(learner, domain, control, 5)  # θ of its own first, replaced by the file's
        load_policy(policy, learner, domain)
        greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(40)]
        before = nonzero(learner)
        learner.reseed(np.random.default_rng(12))
        rows, _ = train(learner, domain, control, 40)
        out.append((greedy, before, rows, state_of(learner)))
    assert out[0] == out[1]
    # greedy runs change no weight (their reads add 0.0 keys to a defaultdict, in both)
    assert out[0][1] == nonzero(trainer)



@pytest.mark.parametrize("name,control", [("taxi", "flexible"), ("quiz", "flat")])
def test_a_reference_episode_in_between_is_seen_by_the_loop(domains, all_sparse, name,
                                                            control):
    """A trace and a scripted policy run the reference's code on the dict in place: the
    loop's map is loaded from it again before the next compiled episode."""
    domain = domains[name]
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, control, seed=21)
        rows, _ = train(learner, domain, control, 40)
        trace = Recorder()
        traced = learner.run_episode(0.3, trace=trace)
        learner.policy = lambda m, choices, kb, u: choices[u.below(len(choices))]
        scripted = [learner.run_episode(0.2) for _ in range(5)]
        learner.policy = None
        more, _ = train(learner, domain, control, 40, seed=1)
        out.append((rows, trace.events, traced, scripted, more, state_of(learner)))
    assert out[0] == out[1]


def test_a_batch_of_sparse_episodes_is_the_same_as_one_at_a_time(domains, all_sparse):
    domain = domains["quiz"]
    epsilons = list(np.linspace(1.0, 0.1, 120))
    reference = make(FlexHSMQ, domain, "flexible", seed=8)
    expected = [episode_key(reference.run_episode(e)) for e in epsilons]
    fast = make(compiled.CompiledLearner, domain, "flexible", seed=8)
    got = [fast.run_episodes(epsilons[:50]), fast.run_episodes(epsilons[50:])]
    rows = [(np.float64(b["reward"][i]).tobytes(), int(b["steps"][i]), bool(b["success"][i]),
             int(b["case1"][i]), int(b["case2"][i]),
             np.float64(b["discounted_return"][i]).tobytes(), b["end"][i])
            for b in got for i in range(len(b["end"]))]
    assert rows == expected
    assert state_of(reference) == state_of(fast)


@pytest.mark.parametrize("control", ["flexible", "flat"])
def test_when_the_world_raises_the_sparse_weights_are_kept_up_to_there(domains, all_sparse,
                                                                       control):
    taxi = domains["taxi"]
    states = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        hierarchy, world = called(taxi, control)
        learner = cls(hierarchy, world, flexible=control == "flexible", alpha=0.1,
                      rng=np.random.default_rng(2), max_steps=taxi.max_steps,
                      kb_radices=[len(v) for v in world.names])
        train(learner, taxi, control, 20)
        world.fail = 37
        with pytest.raises(KeyError, match="the world failed"):
            train(learner, taxi, control, 20)
        states.append(state_of(learner))
    assert states[0] == states[1]


def test_a_dict_with_an_index_outside_the_subtask_is_refused(domains, all_sparse):
    learner = make(compiled.CompiledLearner, domains["booking"], "flat", seed=0)
    learner.q[0].weights = defaultdict(float, {learner.q[0].size: 1.0})
    with pytest.raises(ValueError, match="a weight index outside the subtask's"):
        learner.run_episode(0.5)
