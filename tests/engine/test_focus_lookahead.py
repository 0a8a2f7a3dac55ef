"""Whether a child could act is judged as the child will see the knowledge base once it holds
control: with the focus variable naming it (``Environment.focus_slot``), since its
preconditions may name the subtask in focus.  Looked at with the parent's focus, such a child
seems unable to act, and a parent whose only way on is that child is stranded ("no action")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.engine.learner import GOAL_STATE, NO_ACTION, FlexHSMQ
from flexhrl_cli.world.world import build, kb_radices

DOMAIN = """\
name: resume
discount: 1.0
focus_variable: where
focus_values: {root: none}
variables:
  where: [none, child]
  asked: [no, yes]
  done: [no, yes]
episode: {max_steps: 20}
actions:
  ask: {precondition: "where == child and asked == no", effects: [{set: {asked: yes}}]}
  finish: {precondition: "asked == yes", effects: [{set: {done: yes}}]}
subtasks:
  root:
    variables: [asked, done]
    actions: [child, finish]
    goal: "done == yes"
    rewards: {step: -1, goal: 10}
  child:
    variables: [where, asked]
    actions: [ask]
    goal: "asked == yes"
    rewards: {step: -1}
"""


@pytest.fixture
def world(tmp_path: Path):
    path = tmp_path / "resume.yaml"
    path.write_text(DOMAIN, encoding="utf-8")
    domain = load_domain(path)
    hierarchy, env, _ = build(domain)
    return domain, hierarchy, env


def learner(world, flexible: bool) -> FlexHSMQ:
    domain, hierarchy, env = world
    return FlexHSMQ(hierarchy, env, flexible=flexible, alpha=0.1, rng=np.random.default_rng(0),
                    max_steps=domain.max_steps, kb_radices=kb_radices(domain))


def test_the_declared_world_tells_what_on_focus_writes(world):
    _, _, env = world
    kb = [0, 0, 0]
    for m in (0, 1):
        var, value = env.focus_slot(m)
        env.on_focus(m, kb)
        assert (var, value) == (0, m) and kb[0] == m


@pytest.mark.parametrize("flexible", [True, False])
def test_a_child_whose_precondition_names_the_focus_is_chosen(world, flexible):
    agent = learner(world, flexible)
    episode = agent.run_episode(0.0, learn=False)
    assert episode.end == GOAL_STATE
    assert agent.kb == [0, 1, 1]  # back at the root, asked and done
    assert episode.steps == 2


def test_looking_leaves_the_knowledge_base_as_it_was(world):
    agent = learner(world, True)
    agent.kb[:] = [0, 0, 0]
    assert agent._choices(0, (0,)) == (0,)
    assert agent.kb == [0, 0, 0]


def test_without_a_focus_slot_the_child_is_looked_at_as_the_knowledge_base_is(world):
    domain, hierarchy, env = world

    class NoSlot:  # an environment that does not offer focus_slot (it is optional)
        n_vars = env.n_vars

        def __getattr__(self, name):
            if name == "focus_slot":
                raise AttributeError(name)
            return getattr(env, name)

    agent = FlexHSMQ(hierarchy, NoSlot(), flexible=True, alpha=0.1,
                     rng=np.random.default_rng(0), max_steps=domain.max_steps,
                     kb_radices=kb_radices(domain))
    assert agent.run_episode(0.0, learn=False).end == NO_ACTION
