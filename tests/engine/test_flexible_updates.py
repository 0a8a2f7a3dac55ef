"""Algorithm 1's edge cases at the level of the weights, on tiny hand-made hierarchies.

Each scenario below is one scripted, deterministic episode.  Its expected updates are written
out by hand, in the order they happen, as (subtask, state, action, r, τ, next state, next
choices): r is the action's reward with the subtask's own pseudo-reward, τ its primitive steps,
and the target bootstraps from the next state over the actions that may be chosen there
(none: the subtask reached its goal or terminal state).  ``expected_weights`` applies them with
the library's pure functions (equations 3 and 7) to the same initial weights, and the learner's
weights must match to 1e-12.  The initial weights are distinct random numbers, so every
bootstrap, every τ and every reward shows in the result.

Hierarchy (the one of test_algorithm1.py, with rewards, a focus variable and tabular Q)::

    root(0) --A--> A(1) --B--> B(2)
            --C--> C(3)

Knowledge base::

    0 A_DONE  {0,1}      A is terminal at 1 (a_step)
    1 B_COUNT {0,1,2}    B reaches its goal at 2 (b_step adds 1)
    2 C_DONE  {0,1}      C reaches its goal at 1 (c_step)
    3 SIGNAL  {0..3}     what the user asked for: 1 "go to A", 2 "go to C", 3 "go to root"
    4 FOCUS   {0..3}     the subtask holding control (set by Environment.on_focus)

The user speaks once, right after B's first b_step; in "case2-then-case1" they speak again right
after C's c_step, asking for A.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.engine import (CONTINUE, GOAL, TERMINAL, FlexHSMQ, Hierarchy, Task,
                                linear_td_update, smdp_target, td_error)

from . import test_algorithm1 as algorithm1

A_DONE, B_COUNT, C_DONE, SIGNAL, FOCUS = range(5)  # the first four as in test_algorithm1
RADICES = [2, 3, 2, 4, 4]
ROOT, A, B, C = range(4)
B_STEP, A_STEP, C_STEP, R_ACK = range(4)  # primitive action ids
assert (A_DONE, B_COUNT, C_DONE, SIGNAL, B_STEP, A_STEP, C_STEP, R_ACK) == (
    algorithm1.A_DONE, algorithm1.B_COUNT, algorithm1.C_DONE, algorithm1.SIGNAL,
    algorithm1.B_STEP, algorithm1.A_STEP, algorithm1.C_STEP, algorithm1.R_ACK)
ALPHA, GAMMA = 0.5, 0.9
# action positions
R_A, R_C, R_RACK = 0, 1, 2
A_B, A_ASTEP = 0, 1

# R^m of every action (composite ones included) and the pseudo-rewards (goal, terminal)
ROOT_R = {R_A: 0.5, R_C: 0.25, R_RACK: -1.0}
A_R = {A_B: -0.5, A_ASTEP: -1.0}
B_R, C_R = -1.0, -2.0
ROOT_GOAL, A_TERMINAL, B_GOAL, C_GOAL = 10.0, 3.0, 5.0, 4.0


def _root_available(kb):
    if kb[SIGNAL] == 3:
        return (R_RACK,)
    out = []
    if kb[A_DONE] == 0:
        out.append(R_A)
    if kb[C_DONE] == 0 and kb[A_DONE] == 1:
        out.append(R_C)
    return tuple(out)


def _a_available(kb):
    out = []
    if kb[B_COUNT] < 2 and kb[SIGNAL] == 0:
        out.append(A_B)
    if kb[B_COUNT] == 2 or kb[SIGNAL] == 1:
        out.append(A_ASTEP)
    return tuple(out)


def _tabular(index, name, state_vars, actions, children, primitives, available, outcome,
             reward, pseudo):
    return Task(index=index, name=name, state_vars=state_vars,
                radices=tuple(RADICES[v] for v in state_vars), actions=actions,
                children=children, primitives=primitives, available=available,
                decision_vars=tuple(sorted(set(state_vars) | {A_DONE, B_COUNT, C_DONE, SIGNAL})),
                outcome=outcome, reward=lambda a, same, outcome, kb: reward[a], pseudo=pseudo,
                templates=(state_vars,), bias=False, kind="tabular")


def make_tasks() -> list[Task]:
    return [
        _tabular(ROOT, "root", (A_DONE, C_DONE, SIGNAL), ("A", "C", "r_ack"), (A, C, -1),
                 (-1, -1, R_ACK), _root_available,
                 lambda kb: GOAL if kb[A_DONE] == 1 and kb[C_DONE] == 1 else CONTINUE, ROOT_R,
                 (ROOT_GOAL, 0.0)),
        _tabular(A, "A", (A_DONE, B_COUNT, SIGNAL, FOCUS), ("B", "a_step"), (B, -1),
                 (-1, A_STEP), _a_available,
                 lambda kb: TERMINAL if kb[A_DONE] == 1 else CONTINUE, A_R, (0.0, A_TERMINAL)),
        _tabular(B, "B", (B_COUNT, FOCUS), ("b_step",), (-1,), (B_STEP,),
                 lambda kb: (0,) if kb[B_COUNT] < 2 else (),
                 lambda kb: GOAL if kb[B_COUNT] == 2 else CONTINUE, {0: B_R}, (B_GOAL, 0.0)),
        _tabular(C, "C", (C_DONE, SIGNAL), ("c_step",), (-1,), (C_STEP,),
                 lambda kb: (0,) if kb[C_DONE] == 0 else (),
                 lambda kb: GOAL if kb[C_DONE] == 1 else CONTINUE, {0: C_R}, (C_GOAL, 0.0)),
    ]


SIGNALS = {"none": (0, 0), "case1": (1, 0), "case2": (2, 0), "root": (3, 0),
           "case2-then-case1": (2, 1)}


class ScriptedEnv(algorithm1.ScriptedEnv):
    """test_algorithm1's scripted world, with a second user turn (in C) and the focus variable."""

    n_vars = 5

    def __init__(self, scenario: str) -> None:
        super().__init__("none")
        self.in_b, self.in_c = SIGNALS[scenario]
        self.spoken_b = self.spoken_c = False
        self.announced: list[int] = []

    def reset(self, kb, u):
        super().reset(kb, u)
        self.spoken_b = self.spoken_c = False
        self.announced = []

    def react(self, task, kb, u, said):
        if task == B and self.in_b and not self.spoken_b and kb[B_COUNT] == 1:
            self.spoken_b, kb[SIGNAL] = True, self.in_b
        elif task == C and self.in_c and not self.spoken_c:
            self.spoken_c, kb[SIGNAL] = True, self.in_c

    def on_focus(self, task, kb):
        self.announced.append(task)
        kb[FOCUS] = task


def initial_weights(tasks) -> list[list[float]]:
    rng = np.random.default_rng(20140101)
    out = []
    for t in tasks:
        n = t.state_count * len(t.actions)
        out.append([round(float(x), 3) for x in rng.uniform(-2.0, 2.0, n)])
    return out


def make_learner(scenario: str, flexible: bool = True) -> tuple[FlexHSMQ, ScriptedEnv]:
    env = ScriptedEnv(scenario)
    tasks = make_tasks()
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), env, flexible=flexible, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=100, kb_radices=RADICES)
    for q, w in zip(learner.q, initial_weights(tasks)):
        q.weights[:] = w
    return learner, env


def kb(a_done=0, b_count=0, c_done=0, signal=0, focus=0) -> list[int]:
    return [a_done, b_count, c_done, signal, focus]


def expected_weights(updates) -> list[list[float]]:
    """The updates applied by hand with equations (3) and (7) to the initial weights."""
    tasks = make_tasks()
    w = initial_weights(tasks)

    def index(m, k, a):  # tabular: (mixed-radix state key) × |A| + a
        return tasks[m].state_key(k) * len(tasks[m].actions) + a

    for m, k, a, r, tau, nxt, choices in updates:
        future = max(w[m][index(m, nxt, b)] for b in choices) if choices else 0.0
        i = index(m, k, a)
        linear_td_update(w[m], [i], ALPHA, td_error(smdp_target(r, GAMMA, tau, future), w[m][i]))
    return w


def check(learner, updates):
    want = expected_weights(updates)
    for m in range(4):
        assert learner.q[m].weights == pytest.approx(want[m], abs=1e-12), learner.tasks[m].name


# -- case 1: B's user asks for A (on the stack): B is interrupted, A keeps control ---------------
CASE1 = [
    # B's b_step triggered the jump: updated, from where B was left (B_COUNT 1, FOCUS names A)
    (B, kb(focus=B), 0, B_R, 1, kb(b_count=1, focus=A), (0,)),
    # A's composite B: B's return plus A's own reward, bootstrapped over a_step (B is not
    # available while SIGNAL is set)
    (A, kb(focus=A), A_B, B_R + A_R[A_B], 1, kb(b_count=1, signal=1, focus=A), (A_ASTEP,)),
    (A, kb(b_count=1, signal=1, focus=A), A_ASTEP, A_R[A_ASTEP] + A_TERMINAL, 1, None, ()),
    # the root's A: A's discounted total (line 22) and τ = 2
    (ROOT, kb(), R_A, B_R + A_R[A_B] + GAMMA * A_R[A_ASTEP] + ROOT_R[R_A], 2, kb(a_done=1),
     (R_C,)),
    (C, kb(a_done=1, b_count=1, focus=C), 0, C_R + C_GOAL, 1, None, ()),
    (ROOT, kb(a_done=1, b_count=1), R_C, C_R + ROOT_R[R_C] + ROOT_GOAL, 1, None, ()),
]
CASE1_REWARD = B_R + A_R[A_B] + A_R[A_ASTEP] + ROOT_R[R_A] + C_R + ROOT_R[R_C] + ROOT_GOAL
CASE1_ANNOUNCED = [ROOT, A, B, A, ROOT, C, ROOT]


# -- case 2: B's user asks for C (not on the stack): C runs, then the root gets control --------
CASE2 = [
    (C, kb(b_count=1, signal=2, focus=C), 0, C_R + C_GOAL, 1, None, ()),
    # the triggering b_step: its own reward plus C's return (line 13's r) one step later, so
    # discounted by γ; τ = 1 + 1, from
    # where B was left; FOCUS already names the root, which holds control
    (B, kb(focus=B), 0, B_R + GAMMA * C_R, 2, kb(b_count=1, c_done=1, focus=ROOT), (0,)),
    # A, interrupted in between, still updates its composite B, with τ = 2
    (A, kb(focus=A), A_B, B_R + GAMMA * C_R + A_R[A_B], 2, kb(b_count=1, c_done=1, focus=ROOT),
     (A_B,)),
    (ROOT, kb(), R_A, B_R + GAMMA * C_R + A_R[A_B] + ROOT_R[R_A], 2, kb(b_count=1, c_done=1),
     (R_A,)),
    # the root invokes A again; A resumes B where it was left
    (B, kb(b_count=1, c_done=1, focus=B), 0, B_R + B_GOAL, 1, None, ()),
    (A, kb(b_count=1, c_done=1, focus=A), A_B, B_R + A_R[A_B], 1,
     kb(b_count=2, c_done=1, focus=A), (A_ASTEP,)),
    (A, kb(b_count=2, c_done=1, focus=A), A_ASTEP, A_R[A_ASTEP] + A_TERMINAL, 1, None, ()),
    (ROOT, kb(b_count=1, c_done=1), R_A,
     B_R + A_R[A_B] + GAMMA * A_R[A_ASTEP] + ROOT_R[R_A] + ROOT_GOAL, 2, None, ()),
]
CASE2_REWARD = (B_R + C_R + A_R[A_B] + ROOT_R[R_A]
                + B_R + A_R[A_B] + A_R[A_ASTEP] + ROOT_R[R_A] + ROOT_GOAL)
# the root is announced once C has finished, never A or B, which are being interrupted
CASE2_ANNOUNCED = [ROOT, A, B, C, ROOT, A, B, A, ROOT]


# -- case 2 followed by case 1: in C, the user asks for A (on the stack) -------------------------
CASE2_THEN_1 = [
    # C reached its goal in the same step, but it lost control: its update still sees the goal
    (C, kb(b_count=1, signal=2, focus=C), 0, C_R + C_GOAL, 1, None, ()),
    (B, kb(focus=B), 0, B_R + GAMMA * C_R, 2, kb(b_count=1, c_done=1, signal=1, focus=A), (0,)),
    # A keeps control (the pending case 2 does not send it to the root)
    (A, kb(focus=A), A_B, B_R + GAMMA * C_R + A_R[A_B], 2,
     kb(b_count=1, c_done=1, signal=1, focus=A),
     (A_ASTEP,)),
    (A, kb(b_count=1, c_done=1, signal=1, focus=A), A_ASTEP, A_R[A_ASTEP] + A_TERMINAL, 1, None,
     ()),
    # A's composite B took τ = 2 steps: a_step's reward is γ² later (one clock, eq. 3)
    (ROOT, kb(), R_A,
     B_R + GAMMA * C_R + A_R[A_B] + GAMMA ** 2 * A_R[A_ASTEP] + ROOT_R[R_A] + ROOT_GOAL, 3, None,
     ()),
]
CASE2_THEN_1_REWARD = B_R + C_R + A_R[A_B] + A_R[A_ASTEP] + ROOT_R[R_A] + ROOT_GOAL
CASE2_THEN_1_ANNOUNCED = [ROOT, A, B, C, A, ROOT]


def test_case2_then_case1_trace():
    learner, _ = make_learner("case2-then-case1")
    rec = Recorder()
    learner.run_episode(0.0, learn=False, trace=rec)
    assert rec.events == [
        ("push", ROOT, "start"), ("push", A, "invoke"), ("push", B, "invoke"),
        ("step", B, 0), ("flexible", 2, B, C, ()), ("push", C, "flexible"), ("step", C, 0),
        ("flexible", 1, C, A, (C, B)), ("pop", C, "interrupted"), ("pop", B, "interrupted"),
        ("step", A, A_ASTEP), ("pop", A, "terminal"), ("pop", ROOT, "goal")]


# -- strict control: the same hierarchy, G ignored ---------------------------------------------
STRICT = [
    (B, kb(focus=B), 0, B_R, 1, kb(b_count=1, signal=2, focus=B), (0,)),
    (B, kb(b_count=1, signal=2, focus=B), 0, B_R + B_GOAL, 1, None, ()),
    (A, kb(focus=A), A_B, B_R + GAMMA * B_R + A_R[A_B], 2, kb(b_count=2, signal=2, focus=A),
     (A_ASTEP,)),
    (A, kb(b_count=2, signal=2, focus=A), A_ASTEP, A_R[A_ASTEP] + A_TERMINAL, 1, None, ()),
    # B took τ = 2 steps, so A's a_step comes γ² later in A's return (one clock, eq. 3)
    (ROOT, kb(), R_A, B_R + GAMMA * B_R + A_R[A_B] + GAMMA ** 2 * A_R[A_ASTEP] + ROOT_R[R_A], 3,
     kb(a_done=1), (R_C,)),
    (C, kb(a_done=1, b_count=2, focus=C), 0, C_R + C_GOAL, 1, None, ()),
    (ROOT, kb(a_done=1), R_C, C_R + ROOT_R[R_C] + ROOT_GOAL, 1, None, ()),
]
STRICT_REWARD = 2 * B_R + A_R[A_B] + A_R[A_ASTEP] + ROOT_R[R_A] + C_R + ROOT_R[R_C] + ROOT_GOAL


@pytest.mark.parametrize("scenario, flexible, updates, counts, reward, announced", [
    ("case1", True, CASE1, (1, 0, 3), CASE1_REWARD, CASE1_ANNOUNCED),
    ("case2", True, CASE2, (0, 1, 4), CASE2_REWARD, CASE2_ANNOUNCED),
    ("case2-then-case1", True, CASE2_THEN_1, (1, 1, 3), CASE2_THEN_1_REWARD,
     CASE2_THEN_1_ANNOUNCED),
    ("case2", False, STRICT, (0, 0, 4), STRICT_REWARD, CASE1_ANNOUNCED),
], ids=["case1", "case2", "case2-then-case1", "strict"])
def test_weights_by_hand(scenario, flexible, updates, counts, reward, announced):
    learner, env = make_learner(scenario, flexible)
    ep = learner.run_episode(0.0)
    assert (ep.case1, ep.case2, ep.steps, ep.success, ep.end) == (*counts, True, "goal")
    check(learner, updates)
    assert ep.reward == pytest.approx(reward, abs=1e-12)
    assert env.announced == announced


def test_dialogue_rewards_by_hand():
    assert (CASE1_REWARD, CASE2_REWARD, CASE2_THEN_1_REWARD, STRICT_REWARD) == (
        6.25, 5.0, 6.0, 5.25)


def test_learner_return_is_discounted_root_total():
    learner, _ = make_learner("case2", flexible=False)
    ep = learner.run_episode(0.0, learn=False)
    r_a = B_R + GAMMA * B_R + A_R[A_B] + GAMMA ** 2 * A_R[A_ASTEP] + ROOT_R[R_A]
    assert ep.discounted_return == pytest.approx(r_a + GAMMA ** 3 * (C_R + ROOT_R[R_C] + ROOT_GOAL),
                                                 abs=1e-12)


class Recorder:
    def __init__(self):
        self.events = []

    def push(self, task, depth, kb, reason):
        self.events.append(("push", task, reason))

    def pop(self, task, depth, kb, reason):
        self.events.append(("pop", task, reason))

    def step(self, task, kb_before, action, said_system, said):
        if action >= 0:
            self.events.append(("step", task, action))

    def flexible(self, case, source, target, interrupted):
        self.events.append(("flexible", case, source, target, tuple(interrupted)))


# -- the actions that may be chosen: a child that cannot act is no choice ------------------------
P = 0  # one variable, progress {0, 1, 2}
FILTER_RADICES = [3]


class StepEnv:
    n_vars = 1

    def __init__(self) -> None:
        self.pushed: list[int] = []

    def reset(self, kb, u):
        pass

    def execute(self, action, kb, u, said):
        kb[P] = min(kb[P] + 1, 2)

    def react(self, task, kb, u, said):
        pass

    def focus(self, task, kb, u):
        return task

    def on_focus(self, task, kb):
        self.pushed.append(task)

    def success(self, kb):
        return kb[P] == 2


def filter_tasks(root_initial=frozenset({0}), dead_initial=frozenset()):
    """root: a dead composite D (its child never has an action) and the primitive p."""
    root = Task(index=0, name="root", state_vars=(P,), radices=(3,), actions=("D", "p"),
                children=(1, -1), primitives=(-1, 0), available=lambda kb: (0, 1),
                decision_vars=(P,), outcome=lambda kb: GOAL if kb[P] == 2 else CONTINUE,
                reward=lambda a, same, outcome, kb: -1.0, pseudo=(6.0, 0.0),
                templates=((P,),), bias=False, kind="tabular", initial_states=root_initial)
    dead = Task(index=1, name="D", state_vars=(P,), radices=(3,), actions=("d",),
                children=(-1,), primitives=(0,), available=lambda kb: (), decision_vars=(P,),
                outcome=lambda kb: CONTINUE, reward=lambda a, same, outcome, kb: 0.0,
                pseudo=(0.0, 0.0), templates=((P,),), bias=False, kind="tabular",
                initial_states=dead_initial)
    return [root, dead]


def filter_learner(**kw):
    env = StepEnv()
    learner = FlexHSMQ(Hierarchy(filter_tasks(**kw), GAMMA), env, flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(5), max_steps=20, kb_radices=FILTER_RADICES)
    # D looks best everywhere: only the filter keeps the learner from it
    learner.q[0].weights[:] = [5.0, 0.5, 4.0, 0.25, 3.0, 1.0]
    return learner, env


def test_bootstrap_and_greedy_range_over_the_actions_that_may_be_chosen():
    learner, env = filter_learner()
    ep = learner.run_episode(0.0)
    assert ep.success and ep.steps == 2 and ep.end == "goal"
    assert env.pushed == [0]  # D was never run
    w = [5.0, 0.5, 4.0, 0.25, 3.0, 1.0]
    # p at P=0: -1 + γ max over {p} at P=1 (Q(1, D) = 4 would be the unfiltered max)
    linear_td_update(w, [1], ALPHA, td_error(smdp_target(-1.0, GAMMA, 1, 0.25), 0.5))
    linear_td_update(w, [3], ALPHA, td_error(-1.0 + 6.0, 0.25))
    assert learner.q[0].weights == pytest.approx(w, abs=1e-12)
    assert learner.branching_factor() == 1.0
    assert ep.reward == pytest.approx(-2.0 + 6.0, abs=1e-12)


def test_exploration_never_picks_a_child_that_cannot_act():
    learner, env = filter_learner()
    for _ in range(30):
        ep = learner.run_episode(1.0)
        assert ep.success and ep.steps == 2
    assert set(env.pushed) == {0}
    assert learner.branching_factor() == 1.0


def test_growth_counts_the_states_acted_in():
    # the root acts in P = 1 (outside its initial {0}); D is looked at in P = 0 and 1 to know
    # whether it could act, but never acts: it does not grow
    learner, _ = filter_learner()
    learner.run_episode(0.0)
    assert learner.spaces[0].added == {1}
    assert learner.spaces[1].unseen == set()
    assert learner.unseen_states() == 1


# -- why a subtask ended -----------------------------------------------------------------------
def test_end_labels():
    learner, _ = filter_learner()
    assert learner.run_episode(0.0, learn=False).end == "goal"
    learner.max_steps = 1
    assert learner.run_episode(0.0, learn=False).end == "step limit"
    # the root with only the dead child: no action it may choose
    tasks = filter_tasks()
    tasks[0].available = lambda kb: (0,)
    stuck = FlexHSMQ(Hierarchy(tasks, GAMMA), StepEnv(), flexible=True, alpha=ALPHA,
                     rng=np.random.default_rng(0), max_steps=20, kb_radices=FILTER_RADICES)
    ep = stuck.run_episode(0.0)
    assert (ep.end, ep.steps, ep.success) == ("no action", 0, False)
    # a child that can act but is already at its end takes no step: the decision budget ends it
    tasks = filter_tasks()
    tasks[0].available = lambda kb: (0,)
    tasks[1].available = lambda kb: (0,)
    tasks[1].outcome = lambda kb: TERMINAL
    idle = FlexHSMQ(Hierarchy(tasks, GAMMA), StepEnv(), flexible=True, alpha=ALPHA,
                    rng=np.random.default_rng(0), max_steps=20, kb_radices=FILTER_RADICES)
    rec = Recorder()
    ep = idle.run_episode(0.0, trace=rec)
    assert (ep.end, ep.steps) == ("decision limit", 0)
    assert ("pop", 1, "terminal") in rec.events and rec.events[-1] == ("pop", 0, "decision limit")
    assert idle.decisions == 10 * 20


def test_case1_to_the_root_interrupts_both_and_the_root_acts():
    learner, env = make_learner("root")
    rec = Recorder()
    ep = learner.run_episode(0.0, learn=False, trace=rec)
    assert (ep.case1, ep.case2, ep.success, ep.end) == (1, 0, True, "goal")
    assert rec.events[:7] == [
        ("push", ROOT, "start"), ("push", A, "invoke"), ("push", B, "invoke"), ("step", B, 0),
        ("flexible", 1, B, ROOT, (B, A)), ("pop", B, "interrupted"), ("pop", A, "interrupted")]
    assert rec.events[7] == ("step", ROOT, R_RACK)
    assert env.announced[:4] == [ROOT, A, B, ROOT]


# -- switch states: first acted in at a landing (the first decision after a transition) --------
def test_a_case1_target_lands_once():
    # "root": B's user asks for the root (case 1); the root acts in SIGNAL 3 once it has control
    # (a landing), then, later, in A_DONE 1 (an ordinary decision); both lie outside its S_0
    tasks = make_tasks()
    tasks[ROOT].initial_states = frozenset({tasks[ROOT].state_key(kb())})
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), ScriptedEnv("root"), flexible=True, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=100, kb_radices=RADICES)
    ep = learner.run_episode(0.0)
    assert (ep.case1, ep.success) == (1, True)
    landing, later = tasks[ROOT].state_key(kb(signal=3)), tasks[ROOT].state_key(kb(a_done=1))
    assert learner.spaces[ROOT].unseen == {landing, later}
    assert learner.spaces[ROOT].switch == {landing}
    assert learner.switch_state_actions() == len(tasks[ROOT].actions)
    assert learner.outside_state_actions() == 2 * len(tasks[ROOT].actions)


def test_the_root_lands_after_a_case2():
    # "case2": once C has ended, the root holds control in C_DONE 1, a state it never met
    tasks = make_tasks()
    tasks[ROOT].initial_states = frozenset({tasks[ROOT].state_key(kb())})
    learner = FlexHSMQ(Hierarchy(tasks, GAMMA), ScriptedEnv("case2"), flexible=True,
                       alpha=ALPHA, rng=np.random.default_rng(0), max_steps=100,
                       kb_radices=RADICES)
    assert learner.run_episode(0.0).case2 == 1
    landing = tasks[ROOT].state_key(kb(c_done=1))
    assert learner.spaces[ROOT].unseen == learner.spaces[ROOT].switch == {landing}
