"""A case-2 transition on a tiny hand-made hierarchy: what the triggering action is worth, how
its subtask ends, and where control goes when the pushed subtask ends.

Hierarchy (no YAML)::

    root(0) --A--> A(1): a_step, a_done
    C(2): c_step          (never invoked by anyone: only G pushes it)

Knowledge base::

    0 A_DONE   {0,1}  A's goal (a_done sets it; in "completes", so does c_step)
    1 STEPPED  {0,1}  a_step sets it; a_done may be chosen once it is set
    2 C_DONE   {0,1}  c_step sets it: C's goal, or its terminal state ("terminal")
    3 ASK      {0,1}  the user asks for C, right in a_step; c_step clears it

G sends A to C when ASK is set (until A's goal): case 2 (C is not on the stack).  Rewards:
a_step −1 while C has not run and −9 after (so the time R^m is computed at shows), a_done −1,
c_step −2; A's goal is worth 5 to A (a pseudo-reward), C's end 4 to C, the root's goal 10.
γ = 0.5, α = 1, Q starts at 0: an updated Q(s, a) equals its target.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.engine import CONTINUE, GOAL, TERMINAL, FlexHSMQ, Hierarchy, Task

from .test_flexible_updates import Recorder

A_DONE, STEPPED, C_DONE, ASK = range(4)
RADICES = [2, 2, 2, 2]
ROOT, A, C = range(3)
A_STEP, A_FINISH, C_STEP = range(3)  # primitive ids (= A's action positions for the first two)
GAMMA, ALPHA = 0.5, 1.0


def make_tasks(c_end: str) -> list[Task]:
    def a_available(kb):
        if kb[A_DONE]:
            return ()
        return (1,) if kb[STEPPED] else (0,)

    c_outcome = TERMINAL if c_end == "terminal" else GOAL
    root = Task(
        index=ROOT, name="root", state_vars=(A_DONE,), radices=(2,), actions=("A",),
        children=(A,), primitives=(-1,), available=lambda kb: () if kb[A_DONE] else (0,),
        decision_vars=(A_DONE,), outcome=lambda kb: GOAL if kb[A_DONE] else CONTINUE,
        reward=lambda a, same, outcome, kb: 0.0, pseudo=(10.0, 0.0), templates=((A_DONE,),),
        bias=False, kind="tabular")
    a = Task(
        index=A, name="A", state_vars=(A_DONE, STEPPED, C_DONE), radices=(2, 2, 2),
        actions=("a_step", "a_done"), children=(-1, -1), primitives=(A_STEP, A_FINISH),
        available=a_available, decision_vars=(A_DONE, STEPPED, C_DONE),
        outcome=lambda kb: GOAL if kb[A_DONE] else CONTINUE,
        reward=lambda act, same, outcome, kb: (-9.0 if kb[C_DONE] else -1.0) if act == 0 else -1.0,
        pseudo=(5.0, 0.0), templates=((A_DONE, STEPPED, C_DONE),), bias=False, kind="tabular")
    c = Task(
        index=C, name="C", state_vars=(C_DONE,), radices=(2,), actions=("c_step",),
        children=(-1,), primitives=(C_STEP,),
        available=(lambda kb: ()) if c_end == "no action" else (
            lambda kb: () if kb[C_DONE] else (0,)),
        decision_vars=(C_DONE,), outcome=lambda kb: c_outcome if kb[C_DONE] else CONTINUE,
        reward=lambda act, same, outcome, kb: -2.0, pseudo=(4.0, 4.0), templates=((C_DONE,),),
        bias=False, kind="tabular")
    return [root, a, c]


class Env:
    n_vars = 4

    def __init__(self, c_completes_a: bool = False) -> None:
        self.c_completes_a = c_completes_a
        self.announced: list[int] = []

    def reset(self, kb, u):
        kb[:] = [0, 0, 0, 0]
        self.announced = []

    def execute(self, action, kb, u, said):
        if action == A_STEP:
            kb[STEPPED], kb[ASK] = 1, 1
        elif action == A_FINISH:
            kb[A_DONE] = 1
        else:
            kb[C_DONE], kb[ASK] = 1, 0
            if self.c_completes_a:
                kb[A_DONE] = 1

    def react(self, task, kb, u, said):
        pass

    def focus(self, task, kb, u):
        return C if task == A and kb[ASK] and not kb[A_DONE] else task

    def on_focus(self, task, kb):
        self.announced.append(task)

    def success(self, kb):
        return kb[A_DONE] == 1


def make_learner(c_end: str = "goal", c_completes_a: bool = False) -> tuple[FlexHSMQ, Env]:
    env = Env(c_completes_a)
    learner = FlexHSMQ(Hierarchy(make_tasks(c_end), GAMMA), env, flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=50, kb_radices=RADICES)
    return learner, env


def q(learner, m, kb, a) -> float:
    qf = learner.q[m]
    return qf.value(qf.offsets(kb), a)


@pytest.mark.parametrize("c_end", ["goal", "terminal", "no action"])
def test_control_goes_to_the_root_however_the_pushed_subtask_ends(c_end):
    learner, env = make_learner(c_end)
    rec = Recorder()
    ep = learner.run_episode(0.0, learn=False, trace=rec)
    c_steps = [] if c_end == "no action" else [("step", C, 0)]  # action positions
    c_why = {"goal": "goal", "terminal": "terminal", "no action": "no action"}[c_end]
    assert rec.events == [
        ("push", ROOT, "start"), ("push", A, "invoke"), ("step", A, A_STEP),
        ("flexible", 2, A, C, ()), ("push", C, "flexible"), *c_steps, ("pop", C, c_why),
        ("flexible", 0, C, ROOT, (A,)), ("pop", A, "interrupted"),
        ("push", A, "invoke"), ("step", A, A_FINISH), ("pop", A, "goal"), ("pop", ROOT, "goal")]
    assert env.announced == [ROOT, A, C, ROOT, A, ROOT]
    assert (ep.case1, ep.case2, ep.success) == (0, 1, True)


def test_reward_of_the_triggering_action_is_computed_before_the_transition():
    # a_step's R^A is −1: C had not run when a_step ended; C's return follows one step later
    learner, _ = make_learner()
    ep = learner.run_episode(0.0)
    assert q(learner, A, [0, 0, 0, 0], 0) == pytest.approx(-1.0 + GAMMA * -2.0, abs=1e-12)
    # the second a_done from where A was left: −1 and A's goal
    assert q(learner, A, [0, 1, 1, 0], 1) == pytest.approx(-1.0 + 5.0, abs=1e-12)
    assert ep.reward == pytest.approx(-1.0 - 2.0 - 1.0 + 10.0, abs=1e-12)


def test_the_subtask_end_is_looked_at_again_after_the_transition():
    # c_step reaches A's goal too: a_step's update sees A's goal (its pseudo-reward 5, no
    # bootstrap), not the state before the transition; then the root has reached its goal
    learner, _ = make_learner(c_completes_a=True)
    learner.q[A].weights[:] = [7.0] * len(learner.q[A].weights)  # a bootstrap would show
    ep = learner.run_episode(0.0)
    assert q(learner, A, [0, 0, 0, 0], 0) == pytest.approx(-1.0 + GAMMA * -2.0 + 5.0, abs=1e-12)
    assert (ep.steps, ep.end, ep.success) == (2, "goal", True)
    assert ep.reward == pytest.approx(-1.0 - 2.0 + 10.0, abs=1e-12)
    # the root's A: A's return (−1, then C's −2 one step later), τ = 2, the root's goal
    assert q(learner, ROOT, [0, 0, 0, 0], 0) == pytest.approx(-2.0 + 10.0, abs=1e-12)


def test_switch_states_are_the_landings_outside_the_initial_spaces():
    # the root acts in A_DONE = 0 only (its initial space: all); A's initial space: its start
    tasks = make_tasks("goal")
    tasks[A].initial_states = frozenset({0})
    env = Env()
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), env, flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=50, kb_radices=RADICES)
    learner.run_episode(0.0)
    # A acts outside {0} once, in (STEPPED 1, C_DONE 1), when the root has just given it
    # control again: that is not a landing (the root got control by the transition, A did not)
    assert learner.spaces[A].unseen == {tasks[A].state_key([0, 1, 1, 0])}
    assert learner.spaces[A].switch == set()
    assert learner.switch_state_actions() == 0
    # C's first state is a landing: outside C's initial space, it is a switch state
    tasks[C].initial_states = frozenset()
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), Env(), flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=50, kb_radices=RADICES)
    learner.run_episode(0.0)
    assert learner.spaces[C].switch == learner.spaces[C].unseen == {0}
    assert learner.switch_state_actions() == 1
    assert learner.outside_state_actions() == 2 + 1  # A's one state × 2 actions, C's × 1
    # a landing in a state met before without a switch adds no switch state: the root, with
    # no initial space, meets A_DONE 0 at the start, and lands in it again after C
    tasks[ROOT].initial_states = frozenset()
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), Env(), flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=50, kb_radices=RADICES)
    learner.run_episode(0.0)
    assert learner.spaces[ROOT].unseen == {0} and learner.spaces[ROOT].switch == set()
    # strict control: G is never asked, no landing, no switch state
    strict = FlexHSMQ(Hierarchy(tasks, GAMMA), Env(), flexible=False, alpha=ALPHA,
                      rng=np.random.default_rng(0), max_steps=50, kb_radices=RADICES)
    strict.run_episode(0.0)
    assert strict.switch_state_actions() == 0
