"""One clock for γ, on three levels with real rewards at the middle one, computed by hand.

Hierarchy (no YAML; every number below is written out by hand)::

    root(0) --M--> M(1) --L--> L(2)
            r_end           m_step
                            l_step (in L)

Knowledge base::

    0 P   {0,1,2}  M's progress: m_step adds 1; M reaches its goal at 2
    1 LC  {0,1,2}  L's count: l_step adds 1; L reaches its goal at 2
    2 E   {0,1}    r_end sets it; the root reaches its goal (or terminal state) at 1

The one dialogue (ε = 0, exactly one action may be chosen everywhere)::

    root: M ─ M: m_step (R^M −1)            P 0→1        step 1
              M: L (R^M +2 when L returns) ─ L: l_step, l_step (R^L −0.5 each)  steps 2, 3
              M: m_step (R^M −1)            P 1→2: M's goal   step 4
    root: r_end (R^root +1)                E 0→1: the root's goal (+10)   step 5

With γ = 0.5 and α = 1 (tabular, so an updated Q(s, a) equals its target):

* L's return to M: −0.5 + γ·(−0.5) = −0.75; M's composite action L has r = −0.75 + 2 = 1.25
  and τ = 2.
* M's return to the root, on the primitive-step clock (eq. 3): the second m_step comes after
  1 + 2 = 3 primitive steps, so −1 + γ·1.25 + γ³·(−1) = −0.5.  (Counting one discount per
  decision instead, −1 + γ·1.25 + γ²·(−1) = −0.625.)
* The root's update of M: τ = 4, so −0.5 + γ⁴·Q(P2 E0, r_end) = −0.5 + 0.0625·2 = −0.375.
* The root's discounted return: −0.5 + γ⁴·(1 + 10) = 0.1875 (per decision: −0.625 + γ·11).
* The dialogue reward, undiscounted: −1 − 0.5 − 0.5 + 2 − 1 + 1 + 10 = 10.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.engine import CONTINUE, GOAL, TERMINAL, FlexHSMQ, Hierarchy, Task

P, LC, E = 0, 1, 2
RADICES = [3, 3, 2]
ROOT, M, L = 0, 1, 2
M_STEP, L_STEP, R_END = 0, 1, 2  # primitive action ids
GAMMA, ALPHA = 0.5, 1.0
# action positions
ROOT_M, ROOT_END = 0, 1
M_L, M_MSTEP = 0, 1
ROOT_GOAL = 10.0


def _reward(table):
    return lambda a, same, outcome, kb: table[a]


def make_tasks(*, root_end: int = GOAL, m_state=(P, LC), m_decision=(P, LC),
               m_initial: frozenset[int] | None = None) -> list[Task]:
    def m_available(kb):
        if kb[P] == 1 and kb[LC] < 2:
            return (M_L,)
        return (M_MSTEP,) if kb[P] < 2 else ()

    root = Task(
        index=ROOT, name="root", state_vars=(P, E), radices=(3, 2), actions=("M", "r_end"),
        children=(M, -1), primitives=(-1, R_END),
        available=lambda kb: (ROOT_M,) if kb[P] < 2 else ((ROOT_END,) if kb[E] == 0 else ()),
        decision_vars=(P, E),
        outcome=lambda kb: root_end if kb[E] == 1 else CONTINUE,
        reward=_reward({ROOT_M: 0.0, ROOT_END: 1.0}),
        pseudo=(ROOT_GOAL, 0.0) if root_end == GOAL else (0.0, ROOT_GOAL),
        templates=((P, E),), bias=False, kind="tabular")
    m = Task(
        index=M, name="M", state_vars=m_state, radices=tuple(RADICES[v] for v in m_state),
        actions=("L", "m_step"), children=(L, -1), primitives=(-1, M_STEP),
        available=m_available, decision_vars=m_decision,
        outcome=lambda kb: GOAL if kb[P] == 2 else CONTINUE,
        reward=_reward({M_L: 2.0, M_MSTEP: -1.0}), pseudo=(0.0, 0.0),
        templates=(m_state,), bias=False, kind="tabular", initial_states=m_initial)
    leaf = Task(
        index=L, name="L", state_vars=(LC,), radices=(3,), actions=("l_step",), children=(-1,),
        primitives=(L_STEP,), available=lambda kb: (0,) if kb[LC] < 2 else (),
        decision_vars=(LC,), outcome=lambda kb: GOAL if kb[LC] == 2 else CONTINUE,
        reward=_reward({0: -0.5}), pseudo=(3.0, 0.0), templates=((LC,),), bias=False,
        kind="tabular")
    return [root, m, leaf]


class Env:
    n_vars = 3

    def reset(self, kb, u):
        kb[:] = [0, 0, 0]

    def execute(self, action, kb, u, said):
        if action == M_STEP:
            kb[P] += 1
        elif action == L_STEP:
            kb[LC] += 1
        else:
            kb[E] = 1

    def react(self, task, kb, u, said):
        pass

    def focus(self, task, kb, u):
        return task

    def on_focus(self, task, kb):
        pass

    def success(self, kb):
        return kb[E] == 1


def q(learner, m, kb, a) -> float:
    qf = learner.q[m]
    return qf.value(qf.offsets(kb), a)


def set_q(learner, m, kb, a, value) -> None:
    qf = learner.q[m]
    qf.weights[qf.offsets(kb)[0] + a] = value


def make_learner(tasks=None, *, flexible=True, max_steps=100) -> FlexHSMQ:
    learner = FlexHSMQ(Hierarchy(tasks or make_tasks(), GAMMA), Env(), flexible=flexible,
                       alpha=ALPHA, rng=np.random.default_rng(0), max_steps=max_steps,
                       kb_radices=RADICES)
    # bootstraps that are not zero, so that every γ^τ shows
    set_q(learner, ROOT, [2, 0, 0], ROOT_END, 2.0)
    set_q(learner, ROOT, [1, 0, 0], ROOT_M, 1.5)
    set_q(learner, M, [1, 0, 0], M_L, 0.8)
    set_q(learner, M, [1, 2, 0], M_MSTEP, 4.0)
    return learner


@pytest.mark.parametrize("flexible", [True, False])
def test_three_levels_by_hand(flexible):
    learner = make_learner(flexible=flexible)
    ep = learner.run_episode(0.0)
    assert (ep.steps, ep.success, ep.end) == (5, True, "goal")
    # L: l_step from LC 0 bootstraps Q_L(LC 1) = 0; from LC 1 it reaches L's goal (+3)
    assert q(learner, L, [0, 0, 0], 0) == pytest.approx(-0.5, abs=1e-12)
    assert q(learner, L, [0, 1, 0], 0) == pytest.approx(2.5, abs=1e-12)
    # M: m_step from P 0: −1 + γ·0.8; L: 1.25 + γ²·4; m_step from P 1 reaches M's goal
    assert q(learner, M, [0, 0, 0], M_MSTEP) == pytest.approx(-0.6, abs=1e-12)
    assert q(learner, M, [1, 0, 0], M_L) == pytest.approx(2.25, abs=1e-12)
    assert q(learner, M, [1, 2, 0], M_MSTEP) == pytest.approx(-1.0, abs=1e-12)
    # the root: M's return −0.5 (not −0.625) with τ = 4; r_end reaches the root's goal
    assert q(learner, ROOT, [0, 0, 0], ROOT_M) == pytest.approx(-0.375, abs=1e-12)
    assert q(learner, ROOT, [2, 0, 0], ROOT_END) == pytest.approx(11.0, abs=1e-12)
    assert ep.discounted_return == pytest.approx(0.1875, abs=1e-12)
    assert ep.reward == pytest.approx(10.0, abs=1e-12)


def test_the_root_terminal_reward_is_in_the_dialogue_reward():
    learner = make_learner(make_tasks(root_end=TERMINAL))
    ep = learner.run_episode(0.0)
    assert (ep.end, ep.success) == ("terminal", True)
    assert ep.reward == pytest.approx(10.0, abs=1e-12)  # −1 −1 +2 −1 +1 and the terminal +10
    assert ep.discounted_return == pytest.approx(0.1875, abs=1e-12)


def test_the_step_limit_is_not_an_end_state():
    # cut after M's first m_step: M and the root bootstrap from where they were left (a time
    # limit is not a terminal state of the SMDP)
    learner = make_learner(max_steps=1)
    ep = learner.run_episode(0.0)
    assert (ep.steps, ep.end) == (1, "step limit")
    assert q(learner, M, [0, 0, 0], M_MSTEP) == pytest.approx(-1.0 + GAMMA * 0.8, abs=1e-12)
    assert q(learner, ROOT, [0, 0, 0], ROOT_M) == pytest.approx(-1.0 + GAMMA * 1.5, abs=1e-12)


def test_initial_state_space_is_tested_with_the_state_key():
    # M sees P only; its decision (cache) key also holds LC and E, so the two keys differ
    # (state key of P 1 is 1; its decision key is 1·6 + LC·2 + E)
    tasks = make_tasks(m_state=(P,), m_decision=(P, LC, E), m_initial=frozenset({0, 1}))
    learner = make_learner(tasks)
    assert learner.run_episode(0.0).success
    assert learner.spaces[M].unseen == set()
    tasks = make_tasks(m_state=(P,), m_decision=(P, LC, E), m_initial=frozenset({0}))
    learner = make_learner(tasks)
    learner.run_episode(0.0)
    assert learner.spaces[M].unseen == {1}


def test_the_decision_cache_is_keyed_by_every_variable_the_preconditions_read():
    # M sees P only, but whether it may choose L depends on LC too: a cache keyed by M's state
    # alone would offer L again after L has reached its goal, and M would end with no action
    tasks = make_tasks(m_state=(P,), m_decision=(P, LC))
    learner = make_learner(tasks)
    ep = learner.run_episode(0.0)
    assert (ep.steps, ep.success, ep.end) == (5, True, "goal")
    assert ep.reward == pytest.approx(10.0, abs=1e-12)


def test_greedy_ties_go_to_the_first_choice():
    # the root's two actions look alike to an all-zero Q: the first one the subtask lists wins
    tasks = make_tasks()
    tasks[ROOT].available = lambda kb: (ROOT_M, ROOT_END) if kb[E] == 0 else ()
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), Env(), flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=100, kb_radices=RADICES)
    ep = learner.run_episode(0.0, learn=False)
    assert ep.steps == 5  # M first (4 steps), then r_end
    tasks[ROOT].available = lambda kb: (ROOT_END, ROOT_M) if kb[E] == 0 else ()
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), Env(), flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=100, kb_radices=RADICES)
    assert learner.run_episode(0.0, learn=False).steps == 1  # r_end listed first: it wins
    qf = learner.q[ROOT]
    offsets = qf.offsets([0, 0, 0])
    assert qf.greedy(offsets, (ROOT_M, ROOT_END)) == ROOT_M
    assert qf.greedy(offsets, (ROOT_END, ROOT_M)) == ROOT_END
    set_q(learner, ROOT, [0, 0, 0], ROOT_M, 0.25)
    set_q(learner, ROOT, [0, 0, 0], ROOT_END, 0.25)  # equal and not zero: still the first
    assert qf.greedy(offsets, (ROOT_END, ROOT_M)) == ROOT_END
    set_q(learner, ROOT, [0, 0, 0], ROOT_M, 0.5)
    assert qf.greedy(offsets, (ROOT_END, ROOT_M)) == ROOT_M
