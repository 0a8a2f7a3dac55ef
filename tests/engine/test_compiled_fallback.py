"""What the compiled loop leaves to the reference, and says so: a traced episode or a scripted
policy runs the pure-Python code inside the same CompiledLearner and the two stay identical
after it; ``unsupported()`` names what it does not run and never raises."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from flexhrl_cli.engine import FlexHSMQ, Hierarchy
from flexhrl_cli.engine import compiled
from flexhrl_cli.world.declared import DeclaredWorld
from flexhrl_cli.world.human import HumanWorld
from flexhrl_cli.world.learnt import LearntWorld
from flexhrl_cli.world.world import build, build_flat

from .test_compiled_equal import DOMAINS, make, needs_cloop, state_of, train


class Recorder:
    """A trace (experiment/simulate's role): keeps what it is told."""

    def __init__(self) -> None:
        self.events: list[tuple] = []

    def push(self, task, depth, kb, reason):
        self.events.append(("push", task, depth, tuple(kb), reason))

    def pop(self, task, depth, kb, reason):
        self.events.append(("pop", task, depth, tuple(kb), reason))

    def step(self, task, kb_before, action, said_system, said):
        self.events.append(("step", task, tuple(kb_before), action, said_system, tuple(said)))

    def flexible(self, case, source, target, interrupted):
        self.events.append(("flexible", case, source, target, tuple(interrupted)))


@pytest.fixture(scope="module")
def taxi():
    from flexhrl_cli.domain.loader import load_domain

    return load_domain(DOMAINS["taxi"])


@needs_cloop
@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_a_traced_episode_and_a_scripted_policy_keep_the_engines_identical(taxi, control):
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, taxi, control, seed=21)
        rows, _ = train(learner, taxi, control, 60)
        trace = Recorder()
        traced = learner.run_episode(0.3, trace=trace)  # the reference's code, in both
        learner.policy = lambda m, choices, kb, u: choices[u.below(len(choices))]
        scripted = [learner.run_episode(0.2) for _ in range(5)]
        learner.policy = None
        more, _ = train(learner, taxi, control, 60, seed=1)
        greedy = [learner.run_episode(0.0, learn=False) for _ in range(10)]
        out.append((rows, trace.events, traced, scripted, more, greedy, state_of(learner)))
    assert out[0] == out[1]
    assert out[0][1]  # the trace saw the episode


@needs_cloop
def test_what_it_does_not_run_it_names(taxi):
    hierarchy, world, _ = build(taxi)
    assert compiled.unsupported(hierarchy, world) is None
    assert compiled.unsupported(hierarchy, world, trace=True) == "a trace is recorded"

    class Mine:  # an Environment of one's own
        n_vars = world.n_vars
    assert compiled.unsupported(hierarchy, Mine()) == "custom Environment"

    class Other(DeclaredWorld):  # acts otherwise, says nothing
        pass
    other = Other.__new__(Other)
    other.__dict__.update(world.__dict__)
    assert compiled.unsupported(hierarchy, other) == "Other: not compiled"
    learnt = LearntWorld.__new__(LearntWorld)  # no tables, but methods it may call
    learnt.__dict__.update(world.__dict__)
    assert compiled.unsupported(hierarchy, learnt) is None
    human = HumanWorld.__new__(HumanWorld)  # a person: neither
    human.__dict__.update(world.__dict__)
    assert compiled.unsupported(hierarchy, human) == "a person plays the user"
    tasks = list(hierarchy.tasks)
    tasks[1] = dataclasses.replace(tasks[1], available=lambda kb: (0,))
    custom = Hierarchy(tasks, hierarchy.gamma)
    assert compiled.unsupported(custom, world) == "custom hierarchy"
    with pytest.raises(ValueError, match="custom hierarchy"):
        compiled.CompiledLearner(custom, world, flexible=True, alpha=0.1,
                                 rng=np.random.default_rng(0), max_steps=10,
                                 kb_radices=[len(v) for v in world.names])


@needs_cloop
def test_the_quiz_flat_learner_is_sparse_and_compiled_up_to_64_bit_indices(monkeypatch):
    from flexhrl_cli.domain.loader import load_domain

    quiz = load_domain(DOMAINS["quiz"])
    assert compiled.unsupported(*build_flat(quiz)[:2]) is None
    assert not make(compiled.CompiledLearner, quiz, "flat", seed=0).q[0].dense
    assert compiled.unsupported(*build(quiz)[:2]) is None
    monkeypatch.setattr(compiled, "SPARSE_LIMIT", 10**12)
    assert compiled.unsupported(*build_flat(quiz)[:2]) == \
        "more weights than 64-bit indices number"


def test_without_the_extension_it_says_so_and_never_raises(taxi, monkeypatch):
    def absent():
        raise ImportError("no _cloop")
    monkeypatch.setattr(compiled, "_module", absent)
    assert compiled.available() is False
    hierarchy, world, _ = build(taxi)
    assert compiled.unsupported(hierarchy, world) == "the compiled engine is not built"
    assert compiled.unsupported(None, None) is not None  # a question, never a failure


class Called(DeclaredWorld):
    """The declared world, run through its Python methods (as the learnt world is); it raises
    at its ``fail``-th primitive step when ``fail`` is set."""

    loop_calls = True
    fail = 0

    def execute(self, action, kb, u, said):
        self.fail -= 1
        if self.fail == 0:
            raise KeyError("the world failed")
        super().execute(action, kb, u, said)


def called(domain, control: str):
    hierarchy, world, _ = (build_flat if control == "flat" else build)(domain)
    mine = Called.__new__(Called)
    mine.__dict__.update(world.__dict__)
    return hierarchy, mine


@needs_cloop
@pytest.mark.parametrize("control", ["strict", "flexible", "flat"])
def test_a_world_whose_methods_are_called_gives_the_same_run(taxi, control):
    """The C loop calling the world's Python methods (the learnt world's way), against the
    reference and against the tables."""
    out = []
    for cls, how in ((FlexHSMQ, "methods"), (compiled.CompiledLearner, "methods"),
                     (compiled.CompiledLearner, "tables")):
        hierarchy, world = called(taxi, control)
        if how == "tables":
            world = (build_flat if control == "flat" else build)(taxi)[1]
        learner = cls(hierarchy, world, flexible=control == "flexible", alpha=0.1,
                      rng=np.random.default_rng(2), max_steps=taxi.max_steps,
                      kb_radices=[len(v) for v in world.names])
        rows, keys = train(learner, taxi, control, 120)
        out.append((rows, keys, state_of(learner)))
    assert out[0] == out[1] == out[2]


@needs_cloop
@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_when_the_world_raises_the_run_stops_where_the_reference_stops(taxi, control):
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
        states.append(state_of(learner))  # θ, spaces, counters, kb, the stream's position
    assert states[0] == states[1]


class Scribbler(Called):
    """Writes a value its variable does not have: the C loop refuses it (memory safety)."""

    def execute(self, action, kb, u, said):
        super().execute(action, kb, u, said)
        kb[0] = 10_000


@needs_cloop
def test_a_world_in_python_that_writes_an_impossible_value_is_refused(taxi):
    hierarchy, world = called(taxi, "strict")
    bad = Scribbler.__new__(Scribbler)
    bad.__dict__.update(world.__dict__)
    learner = compiled.CompiledLearner(hierarchy, bad, flexible=False, alpha=0.1,
                                       rng=np.random.default_rng(0), max_steps=taxi.max_steps,
                                       kb_radices=[len(v) for v in world.names])
    with pytest.raises(ValueError, match="the world wrote value 10000 of variable 0"):
        learner.run_episode(0.5)
