"""Algorithm 1 (FlexHSMQ) on a tiny hand-made hierarchy with scripted 0/1 dynamics.

Hierarchy (no YAML)::

    root(0) --A--> A(1) --B--> B(2)
            --C--> C(3)

Knowledge base K (integer variables)::

    0 A_DONE  {0,1}       A is terminal when 1 (set by primitive a_step)
    1 B_COUNT {0,1,2}     B reaches its goal at 2 (primitive b_step adds 1)
    2 C_DONE  {0,1}       C reaches its goal at 1 (primitive c_step)
    3 SIGNAL  {0,1,2,3}   what the scripted user asked for: 0 nothing, 1 "go to A",
                          2 "go to C", 3 "go to root"

Preconditions make exactly one action available in every state, so the run is a pure function of
the script (no random draws at all).  The scripted user speaks once, right after B's first
``b_step`` (``react``), setting SIGNAL; G sends the focus to the named subtask; the primitive of
the named subtask clears SIGNAL.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.engine import CONTINUE, GOAL, TERMINAL, FlexHSMQ, Hierarchy, Task

A_DONE, B_COUNT, C_DONE, SIGNAL = 0, 1, 2, 3
RADICES = [2, 3, 2, 4]
ROOT, A, B, C = 0, 1, 2, 3
B_STEP, A_STEP, C_STEP, R_ACK = 0, 1, 2, 3  # primitive action ids
SIGNAL_OF = {"none": 0, "case1": 1, "case2": 2, "root": 3}
TARGET_OF = {1: A, 2: C, 3: ROOT}


def _zero(a, same, outcome, kb):
    return 0.0


def _root_available(kb):
    if kb[SIGNAL] == 3:
        return (2,)  # r_ack
    out = []
    if kb[A_DONE] == 0:
        out.append(0)
    if kb[C_DONE] == 0 and kb[A_DONE] == 1:
        out.append(1)
    return tuple(out)


def _a_available(kb):
    out = []
    if kb[B_COUNT] < 2 and kb[SIGNAL] == 0:
        out.append(0)
    if kb[B_COUNT] == 2 or kb[SIGNAL] == 1:
        out.append(1)
    return tuple(out)


def make_tasks(a_initial: frozenset[int] | None = None) -> list[Task]:
    root = Task(
        index=ROOT, name="root", state_vars=(A_DONE, C_DONE, SIGNAL), radices=(2, 2, 4),
        actions=("A", "C", "r_ack"), children=(A, C, -1), primitives=(-1, -1, R_ACK),
        available=_root_available, decision_vars=(A_DONE, C_DONE, SIGNAL),
        outcome=lambda kb: GOAL if kb[A_DONE] == 1 and kb[C_DONE] == 1 else CONTINUE,
        reward=_zero, pseudo=(0.0, 0.0), templates=((A_DONE, C_DONE, SIGNAL),), bias=False,
        kind="tabular")
    a = Task(
        index=A, name="A", state_vars=(A_DONE, B_COUNT, SIGNAL), radices=(2, 3, 4),
        actions=("B", "a_step"), children=(B, -1), primitives=(-1, A_STEP),
        available=_a_available, decision_vars=(A_DONE, B_COUNT, SIGNAL),
        outcome=lambda kb: TERMINAL if kb[A_DONE] == 1 else CONTINUE,
        reward=_zero, pseudo=(0.0, 0.0), templates=((A_DONE,), (B_COUNT,), (SIGNAL,)),
        bias=True, initial_states=a_initial)
    b = Task(
        index=B, name="B", state_vars=(B_COUNT,), radices=(3,), actions=("b_step",),
        children=(-1,), primitives=(B_STEP,),
        available=lambda kb: (0,) if kb[B_COUNT] < 2 else (), decision_vars=(B_COUNT,),
        outcome=lambda kb: GOAL if kb[B_COUNT] == 2 else CONTINUE,
        reward=_zero, pseudo=(0.0, 0.0), templates=((B_COUNT,),), bias=True)
    c = Task(
        index=C, name="C", state_vars=(C_DONE,), radices=(2,), actions=("c_step",),
        children=(-1,), primitives=(C_STEP,),
        available=lambda kb: (0,) if kb[C_DONE] == 0 else (), decision_vars=(C_DONE,),
        outcome=lambda kb: GOAL if kb[C_DONE] == 1 else CONTINUE,
        reward=_zero, pseudo=(0.0, 0.0), templates=((C_DONE,),), bias=True)
    return [root, a, b, c]


class ScriptedEnv:
    """Deterministic world: effects of the four primitives, one scripted user turn, G."""

    n_vars = 4

    def __init__(self, scenario: str = "none") -> None:
        self.signal = SIGNAL_OF[scenario]
        self.spoken = False
        self.focus_calls: list[int] = []

    def reset(self, kb, u):
        self.spoken = False
        for i in range(len(kb)):
            kb[i] = 0

    def execute(self, action, kb, u, said):
        if said is not None:
            said.append(("system", f"p{action}"))
        if action == B_STEP:
            kb[B_COUNT] = min(kb[B_COUNT] + 1, 2)
        elif action == A_STEP:
            kb[A_DONE], kb[SIGNAL] = 1, 0
        elif action == C_STEP:
            kb[C_DONE], kb[SIGNAL] = 1, 0
        elif action == R_ACK:
            kb[SIGNAL] = 0

    def react(self, task, kb, u, said):
        if self.signal and task == B and not self.spoken and kb[B_COUNT] == 1:
            self.spoken = True
            kb[SIGNAL] = self.signal
            if said is not None:
                said.append(("user", f"signal {self.signal}"))

    def focus(self, task, kb, u):
        self.focus_calls.append(task)
        target = TARGET_OF.get(kb[SIGNAL], task)
        return task if target == task else target

    def on_focus(self, task, kb):
        pass

    def success(self, kb):
        return kb[A_DONE] == 1 and kb[C_DONE] == 1


class Recorder:
    """A Trace that records every event as a plain tuple."""

    def __init__(self) -> None:
        self.events: list[tuple] = []
        self.kbs: list[list[int]] = []

    def push(self, task, depth, kb, reason):
        self.events.append(("push", task, depth, reason))
        self.kbs.append(list(kb))

    def pop(self, task, depth, kb, reason):
        self.events.append(("pop", task, depth, reason))
        self.kbs.append(list(kb))

    def step(self, task, kb_before, action, said_system, said):
        self.events.append(("step", task, action, said_system, tuple(said)))
        self.kbs.append(list(kb_before))

    def flexible(self, case, source, target, interrupted):
        self.events.append(("flexible", case, source, target, tuple(interrupted)))
        self.kbs.append([])


def make_learner(scenario="none", *, flexible=True, a_initial=None, seed=0):
    env = ScriptedEnv(scenario)
    learner = FlexHSMQ(Hierarchy(make_tasks(a_initial), 0.9), env, flexible=flexible, alpha=0.1,
                       rng=np.random.default_rng(seed), max_steps=100, kb_radices=RADICES)
    return learner, env


def run(scenario="none", *, flexible=True, a_initial=None, learn=True):
    learner, env = make_learner(scenario, flexible=flexible, a_initial=a_initial)
    rec = Recorder()
    ep = learner.run_episode(0.0, learn=learn, trace=rec)
    return learner, env, rec, ep


def sys_step(task, pos, prim):
    return ("step", task, pos, True, (("system", f"p{prim}"),))


def user_step(signal):
    return ("step", B, -1, False, (("user", f"signal {signal}"),))


REGULAR = [
    ("push", ROOT, 0, "start"),
    ("push", A, 1, "invoke"),
    ("push", B, 2, "invoke"),
    sys_step(B, 0, B_STEP),
    sys_step(B, 0, B_STEP),
    ("pop", B, 2, "goal"),
    sys_step(A, 1, A_STEP),
    ("pop", A, 1, "terminal"),
    ("push", C, 1, "invoke"),
    sys_step(C, 0, C_STEP),
    ("pop", C, 1, "goal"),
    ("pop", ROOT, 0, "goal"),
]

CASE1 = [  # G^B names A, which is on the stack: B is interrupted, A continues
    ("push", ROOT, 0, "start"),
    ("push", A, 1, "invoke"),
    ("push", B, 2, "invoke"),
    sys_step(B, 0, B_STEP),
    user_step(1),
    ("flexible", 1, B, A, (B,)),
    ("pop", B, 2, "interrupted"),
    sys_step(A, 1, A_STEP),       # the target continues where it was
    ("pop", A, 1, "terminal"),
    ("push", C, 1, "invoke"),
    sys_step(C, 0, C_STEP),
    ("pop", C, 1, "goal"),
    ("pop", ROOT, 0, "goal"),
]

CASE2 = [  # G^B names C, not on the stack: push and run C, then back to the root
    ("push", ROOT, 0, "start"),
    ("push", A, 1, "invoke"),
    ("push", B, 2, "invoke"),
    sys_step(B, 0, B_STEP),
    user_step(2),
    ("flexible", 2, B, C, ()),
    ("push", C, 3, "flexible"),   # pushed on top of the current stack
    sys_step(C, 0, C_STEP),
    ("pop", C, 3, "goal"),
    ("flexible", 0, C, ROOT, (B, A)),  # control goes back to the root: B and A interrupted
    ("pop", B, 2, "interrupted"),
    ("pop", A, 1, "interrupted"),
    ("push", A, 1, "invoke"),     # the root continues from the current K: A is not done yet
    ("push", B, 2, "invoke"),
    sys_step(B, 0, B_STEP),
    ("pop", B, 2, "goal"),
    sys_step(A, 1, A_STEP),
    ("pop", A, 1, "terminal"),
    ("pop", ROOT, 0, "goal"),
]

CASE1_TO_ROOT = [  # G^B names the root: B and A are both interrupted by ONE transition
    ("push", ROOT, 0, "start"),
    ("push", A, 1, "invoke"),
    ("push", B, 2, "invoke"),
    sys_step(B, 0, B_STEP),
    user_step(3),
    ("flexible", 1, B, ROOT, (B, A)),
    ("pop", B, 2, "interrupted"),
    ("pop", A, 1, "interrupted"),
    sys_step(ROOT, 2, R_ACK),
    ("push", A, 1, "invoke"),
    ("push", B, 2, "invoke"),
    sys_step(B, 0, B_STEP),
    ("pop", B, 2, "goal"),
    sys_step(A, 1, A_STEP),
    ("pop", A, 1, "terminal"),
    ("push", C, 1, "invoke"),
    sys_step(C, 0, C_STEP),
    ("pop", C, 1, "goal"),
    ("pop", ROOT, 0, "goal"),
]


# -- (a) regular subtask transitions -----------------------------------------------------------
@pytest.mark.parametrize("flexible", [True, False])
def test_regular_transitions(flexible):
    learner, env, rec, ep = run("none", flexible=flexible)
    assert rec.events == REGULAR
    assert (ep.steps, ep.success, ep.case1, ep.case2) == (4, True, 0, 0)
    assert len(learner.stack) == 0


def test_regular_control_returns_to_parent_in_the_childs_end_state():
    _, _, rec, _ = run("none")
    # B pops at its goal, and A's next step starts from that K
    i = rec.events.index(("pop", B, 2, "goal"))
    assert rec.kbs[i] == [0, 2, 0, 0]
    assert rec.events[i + 1][:2] == ("step", A)
    assert rec.kbs[i + 1] == [0, 2, 0, 0]
    # the root's goal state at the end
    assert rec.kbs[-1] == [1, 2, 1, 0]


def test_g_is_queried_by_the_subtask_that_acted():
    _, env, _, _ = run("none", flexible=True)
    # B after each b_step, A after B returned and after a_step, root after A, C after c_step,
    # root after C
    assert env.focus_calls == [B, B, A, A, ROOT, C, ROOT]


# -- (b) flexible case 1 -----------------------------------------------------------------------
def test_case1_interrupts_above_target_and_target_continues():
    learner, _, rec, ep = run("case1")
    assert rec.events == CASE1
    assert (ep.case1, ep.case2) == (1, 0)
    assert ep.steps == 3 and ep.success
    # A continued in the state the user left (B_COUNT = 1, SIGNAL = 1)
    i = rec.events.index(sys_step(A, 1, A_STEP))
    assert rec.kbs[i] == [0, 1, 0, 1]
    assert len(learner.stack) == 0


def test_case1_to_root_is_one_transition():
    _, _, rec, ep = run("root")
    assert rec.events == CASE1_TO_ROOT
    assert (ep.case1, ep.case2) == (1, 0)


def test_case1_to_root_interrupts_every_subtask_above_root():
    # both pop as interrupted, the root acts next, and the episode succeeds
    _, _, rec, ep = run("root")
    pops = [e for e in rec.events if e[0] == "pop" and e[3] == "interrupted"]
    assert pops == [("pop", B, 2, "interrupted"), ("pop", A, 1, "interrupted")]
    i = rec.events.index(("pop", A, 1, "interrupted"))
    assert rec.events[i + 1] == sys_step(ROOT, 2, R_ACK)
    assert rec.events[-1] == ("pop", ROOT, 0, "goal")
    assert ep.success and ep.case2 == 0 and ep.case1 >= 1


# -- (c) flexible case 2 -----------------------------------------------------------------------
def test_case2_pushes_target_runs_it_then_returns_to_root():
    learner, _, rec, ep = run("case2")
    assert rec.events == CASE2
    assert (ep.case1, ep.case2) == (0, 1)
    assert ep.steps == 4 and ep.success
    assert len(learner.stack) == 0
    # C ran from the K the user left, and the root resumed after it in C's end state
    assert rec.kbs[rec.events.index(("push", C, 3, "flexible"))] == [0, 1, 0, 2]
    assert rec.kbs[rec.events.index(("pop", A, 1, "interrupted"))] == [0, 1, 1, 0]


# -- (d) strict control ignores G --------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["case1", "case2", "root"])
def test_strict_never_makes_a_flexible_transition(scenario):
    learner, env, rec, ep = run(scenario, flexible=False)
    assert env.focus_calls == []
    assert not [e for e in rec.events if e[0] == "flexible"]
    assert not [e for e in rec.events if e[0] == "pop" and e[3] == "interrupted"]
    assert (ep.case1, ep.case2) == (0, 0)
    # the user still spoke, but the hierarchy ran exactly as without them (A's a_step clears
    # whatever SIGNAL the user set)
    expected = list(REGULAR)
    expected.insert(4, user_step(SIGNAL_OF[scenario]))
    assert rec.events == expected


# -- (e) episode counters ----------------------------------------------------------------------
def test_counters_are_per_episode():
    for scenario, counts in (("none", (0, 0)), ("case1", (1, 0)), ("case2", (0, 1))):
        learner, _ = make_learner(scenario)
        for _ in range(3):
            ep = learner.run_episode(0.0)
            assert (ep.case1, ep.case2) == counts, scenario
            assert ep.success


def test_counters_without_trace_match_traced_run():
    for scenario in ("none", "case1", "case2"):
        learner, _ = make_learner(scenario)
        plain = learner.run_episode(0.0, learn=False)
        _, _, rec, traced = run(scenario, learn=False)
        assert (plain.case1, plain.case2, plain.steps) == (traced.case1, traced.case2,
                                                           traced.steps)
        assert traced.case1 == sum(1 for e in rec.events if e[:2] == ("flexible", 1))
        assert traced.case2 == sum(1 for e in rec.events if e[:2] == ("flexible", 2))


# -- (f) dynamic state space -------------------------------------------------------------------
def _a_key(a_done, b_count, signal):
    return a_done * 12 + b_count * 4 + signal  # strides of radices (2, 3, 4)


A_INITIAL = frozenset(_a_key(x, y, 0) for x in range(2) for y in range(3))  # SIGNAL == 0 only


def test_state_key_is_mixed_radix():
    a = make_tasks()[A]
    assert a.state_strides == (12, 4, 1)
    assert a.state_key([1, 2, 0, 3]) == _a_key(1, 2, 3) == 23


def test_dynamic_state_space_grows_with_unseen_state():
    learner, _ = make_learner("case1", a_initial=A_INITIAL)
    space = learner.spaces[A]
    assert space.initial == A_INITIAL
    assert space.size0 == 6 and space.size == 6 and space.added == set()
    # root 16 states x 3 actions, A 6 x 2, B 3 x 1, C 2 x 1
    assert learner.state_action_size() == 48 + 12 + 3 + 2
    assert learner.unseen_states() == 0
    learner.run_episode(0.0)
    # A took control back in (A_DONE=0, B_COUNT=1, SIGNAL=1), outside its initial states
    assert space.added == {_a_key(0, 1, 1)}
    assert space.size == 7
    assert learner.state_action_size() == 48 + 12 + 3 + 2 + len(learner.tasks[A].actions)
    assert learner.unseen_states() == 1
    # meeting it again does not grow the space twice
    learner.run_episode(0.0)
    assert space.added == {_a_key(0, 1, 1)}
    assert learner.state_action_size() == 67


def test_no_growth_when_every_state_is_initial():
    learner, _ = make_learner("case1", a_initial=None)
    before = learner.state_action_size()
    assert before == 48 + 2 * 24 + 3 + 2
    learner.run_episode(0.0)
    assert learner.spaces[A].added == set()
    assert learner.state_action_size() == before


def test_no_growth_without_unseen_states():
    learner, _ = make_learner("none", a_initial=A_INITIAL)
    learner.run_episode(0.0)
    assert learner.spaces[A].added == set()
    assert learner.state_action_size() == 65


def test_strict_state_space_is_static():
    learner, _ = make_learner("case1", flexible=False, a_initial=A_INITIAL)
    before = learner.state_action_size()
    learner.run_episode(0.0)
    assert learner.state_action_size() == before
