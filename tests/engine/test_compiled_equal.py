"""The compiled loop (engine/compiled.py, _cloop) against its reference, the pure-Python
FlexHSMQ: for the same seed, byte-identical curve rows (every CurveRow field), policy files
(θ and grown state spaces), greedy evaluations and random streams, on every bundled domain
(the quiz with its declared world), the tutorial's domain, and every control it compiles.

Skipped where the extension was not built (a machine without a C compiler)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.domain.loader import load_domain
from flexhrl_cli.engine import FlexHSMQ
from flexhrl_cli.engine import compiled
from flexhrl_cli.experiment.policy import load_policy, policy_bytes, save_policy
from flexhrl_cli.experiment.train import CurveRow, TrainConfig, epsilon_at
from flexhrl_cli.world.world import build, build_flat, kb_radices

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = {name: ROOT / "domains" / f"{name}.yaml" for name in ("taxi", "quiz", "booking")}
EPISODES = {"taxi": 300, "quiz": 200, "booking": 200, "tutorial": 200}
# every (domain, control); the quiz's flat learner is tabular over more weights than a dense
# list holds: its θ is sparse (a defaultdict; _cloop_sparse.h in the compiled loop)
CASES = [(d, c) for d in ("taxi", "quiz", "booking", "tutorial")
         for c in ("strict", "flexible", "flat")]

needs_cloop = pytest.mark.skipif(not compiled.available(), reason="_cloop was not built")
pytestmark = needs_cloop


def tutorial_domain(folder: Path):
    """The domain of docs/domain-spec.md's tutorial, written as the tutorial says."""
    text = (ROOT / "docs" / "domain-spec.md").read_text(encoding="utf-8")
    start = text.index("## Tutorial: a new domain from scratch")
    block = re.search(r"^```yaml\n(# file: (\S+)\n.*?)^```", text[start:], re.M | re.S)
    assert block, "the tutorial has no yaml block"
    path = folder / block.group(2)
    path.write_text(block.group(1), encoding="utf-8")
    return load_domain(path)


@pytest.fixture(scope="module")
def domains(tmp_path_factory):
    out = {name: load_domain(path) for name, path in DOMAINS.items()}
    out["tutorial"] = tutorial_domain(tmp_path_factory.mktemp("tutorial"))
    return out


def make(cls, domain, control: str, seed: int):
    """A learner as experiment/train.py's make_learner makes it, of class ``cls``."""
    maker = build_flat if control == "flat" else build
    hierarchy, env, _ = maker(domain)
    return cls(hierarchy, env, flexible=control == "flexible", alpha=domain.learning.alpha,
               rng=np.random.default_rng(seed), max_steps=domain.max_steps,
               kb_radices=kb_radices(domain))


def curve_row(episode: int, eps: float, learner, ep) -> CurveRow:
    """What experiment/train.py records after each episode."""
    return CurveRow(episode + 1, round(ep.reward, 6), ep.steps, int(ep.success), round(eps, 6),
                    learner.state_action_size(), learner.unseen_states(), ep.case1, ep.case2,
                    round(ep.discounted_return, 6), learner.outside_state_actions(),
                    learner.switch_state_actions())


def episode_key(ep) -> tuple:
    """Every field of an Episode, unrounded (floats as their bytes)."""
    return (np.float64(ep.reward).tobytes(), ep.steps, ep.success, ep.case1, ep.case2,
            np.float64(ep.discounted_return).tobytes(), ep.end)


def train(learner, domain, control: str, episodes: int, seed: int = 0):
    config = TrainConfig(control=control, episodes=episodes, seed=seed).resolved(domain)
    rows, keys = [], []
    for episode in range(episodes):
        eps = epsilon_at(episode, config)
        ep = learner.run_episode(eps)
        rows.append(curve_row(episode, eps, learner, ep))
        keys.append(episode_key(ep))
    return rows, keys


def state_of(learner) -> tuple:
    """What must agree besides the curve: θ (a sparse one's keys in their order too), the
    spaces, counters, the knowledge base, and where the random stream stands (its next three
    draws; they are spent)."""
    spaces = [(sorted(s.unseen), sorted(s.switch)) for s in learner.spaces]
    sparse = [list(q.weights.items()) for q in learner.q if not q.dense]
    return (policy_bytes(learner), sparse, spaces, learner.decisions, learner.options,
            list(learner.kb), learner.branching_factor(), [learner.u() for _ in range(3)])


def saved(learner, domain, control: str, path: Path) -> bytes:
    save_policy(path, learner, domain, control=control, seed=0, episodes=1)
    return path.read_bytes()


@pytest.mark.parametrize("name,control", CASES)
def test_training_is_byte_identical(domains, name, control, tmp_path):
    domain = domains[name]
    reference = make(FlexHSMQ, domain, control, seed=3)
    fast = make(compiled.CompiledLearner, domain, control, seed=3)
    assert compiled.unsupported(*(build_flat if control == "flat" else build)(domain)[:2]) is None
    rows_ref, keys_ref = train(reference, domain, control, EPISODES[name])
    rows_fast, keys_fast = train(fast, domain, control, EPISODES[name])
    for i, (a, b) in enumerate(zip(rows_ref, rows_fast)):  # the first row that differs
        assert a == b, f"episode {i + 1}"
    assert keys_ref == keys_fast
    assert saved(reference, domain, control, tmp_path / "ref.npz") == \
        saved(fast, domain, control, tmp_path / "fast.npz")
    assert state_of(reference) == state_of(fast)
    # what is compared is not trivial: rewards vary, and flexible control makes transitions
    assert len({(r.reward, r.steps, r.unseen_states) for r in rows_ref}) > 1
    assert control != "flexible" or any(r.case1 + r.case2 for r in rows_ref)


@pytest.mark.parametrize("name,control", CASES)
def test_greedy_evaluation_and_continued_training_are_identical(domains, name, control,
                                                                tmp_path):
    """A saved policy evaluated greedily (evaluate.py's loop) and trained on (train --init)."""
    domain = domains[name]
    trainer = make(FlexHSMQ, domain, control, seed=5)
    train(trainer, domain, control, EPISODES[name] // 2)
    policy = tmp_path / "policy.npz"
    save_policy(policy, trainer, domain, control=control, seed=5, episodes=1)
    learners = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, control, seed=11)
        load_policy(policy, learner, domain)
        greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(60)]
        before = nonzero(learner)
        learner.reseed(np.random.default_rng(12))
        rows, _ = train(learner, domain, control, 60)
        learners.append((greedy, before, rows, state_of(learner)))
    assert learners[0] == learners[1]
    # greedy runs changed no weight (a sparse θ's reads add 0.0 keys, in both engines)
    assert learners[0][1] == nonzero(trainer)


def nonzero(learner) -> list[list[tuple[int, float]]]:
    """θ's nonzero weights, (index, value) by index, per subtask."""
    out = []
    for q in learner.q:
        if q.dense:
            w = np.asarray(q.weights, dtype=np.float64)
            index = np.flatnonzero(w)
            out.append(list(zip(index.tolist(), w[index].tolist())))
        else:
            out.append(sorted((k, v) for k, v in q.weights.items() if v))
    return out


@pytest.mark.parametrize("name,control", [("taxi", "flexible"), ("quiz", "strict"),
                                          ("booking", "flexible"), ("taxi", "flat")])
def test_a_batch_of_episodes_is_the_same_as_one_at_a_time(domains, name, control):
    domain = domains[name]
    n = EPISODES[name]
    config = TrainConfig(control=control, episodes=n, seed=0).resolved(domain)
    epsilons = [epsilon_at(e, config) for e in range(n)]
    reference = make(FlexHSMQ, domain, control, seed=8)
    expected = []
    for eps in epsilons:
        ep = reference.run_episode(eps)
        expected.append((ep.reward, ep.discounted_return, ep.steps, int(ep.success), ep.case1,
                         ep.case2, ep.end, reference.state_action_size(),
                         reference.unseen_states(), reference.outside_state_actions(),
                         reference.switch_state_actions()))
    fast = make(compiled.CompiledLearner, domain, control, seed=8)
    half = n // 2  # two batches, the second continuing the first
    got = [fast.run_episodes(epsilons[:half]), fast.run_episodes(np.asarray(epsilons[half:]))]
    keys = ("reward", "discounted_return", "steps", "success", "case1", "case2", "end",
            "state_actions", "unseen_states", "outside_state_actions", "switch_state_actions")
    rows = [tuple(batch[k][i] for k in keys) for batch in got for i in range(len(batch["end"]))]
    assert [tuple(np.float64(x).tobytes() if isinstance(x, float) else x for x in row)
            for row in expected] == \
        [tuple(np.float64(x).tobytes() if k in keys[:2] else x for k, x in zip(keys, row))
         for row in rows]
    assert state_of(reference) == state_of(fast)
    assert fast.run_episodes([])["end"] == []


@pytest.mark.parametrize("name,override", [("taxi", "transitions.0.probability=0.5"),
                                           ("quiz", "transitions.1.probability=0.3")])
def test_a_rule_of_g_that_holds_with_a_probability_draws_alike(name, override):
    """No bundled rule of G has a probability below 1: with one, G spends a draw."""
    domain = load_domain(DOMAINS[name], overrides=[override])
    assert any(0 < t.probability < 1 for t in domain.transitions)
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, "flexible", seed=13)
        rows, keys = train(learner, domain, "flexible", 150)
        out.append((rows, keys, state_of(learner)))
    assert out[0] == out[1]
    assert any(r.case1 + r.case2 for r in out[0][0])
