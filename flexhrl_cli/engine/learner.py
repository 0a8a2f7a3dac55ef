"""HSMQ-Learning and FlexHSMQ-Learning (Algorithm 1) as one implementation with a switch.

``flexible=False`` is the baseline: strict hierarchical control (G is ignored) and static state
spaces.  ``flexible=True`` honours G with the two flexible transitions of Algorithm 1 and grows
each subtask's state space when it acts in an unseen state.  Both learn θ with equation (7) and
SMDP discounting γ^τ, τ being the number of primitive steps an action took.

How the paper's open points are read here is in docs/architecture.md ("Algorithm 1 as read
here"); in short:

* every action gets one update when it ends, the action that triggered a flexible transition and
  the composite actions of interrupted subtasks included; the target bootstraps from the state
  the subtask was left in, over the actions that may actually be chosen there;
* a case-2 subtask's return (line 13's r) and its primitive steps belong to the triggering
  action's reward and τ;
* one clock for γ, the primitive step (eq. 3): a subtask's return discounts each action's
  reward by γ^(primitive steps before it), as the target discounts the bootstrap by γ^τ; so
  the return passed up and the case-2 return added to r (by γ^τ of the triggering action);
* greedy ties go to the first of the choices in the subtask's action order;
* a greedy run with learning off (``learn=False``) changes nothing that is kept: no update,
  no growth, no branching count;
* a subtask that loses control ends, whatever else happened in the same step; the target of a
  case-1 jump keeps control (a pending case 2 does not send it to the root);
* the focus is announced (``Environment.on_focus``) to the subtask that gets control, at the
  moment it gets it, and never to one that is being interrupted;
* ``Episode.reward`` is the dialogue reward: every R^m given for every action at every level,
  once and undiscounted, plus the root's goal or terminal reward.  The other subtasks' goal and
  terminal rewards are pseudo-rewards (Dietterich 2000): they shape the subtask's own Q only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence

import numpy as np

from .hierarchy import CONTINUE, GOAL, KB, TERMINAL, Environment, Hierarchy, Task
from .qfunction import LinearQ, smdp_target
from .randomness import RandomStream
from .stack import SubtaskStack


CACHE_LIMIT = 200_000  # decision states remembered per subtask


class Trace(Protocol):
    """Receives what happens in an episode (used by ``simulate``; ``None`` while training)."""

    def push(self, task: int, depth: int, kb: KB, reason: str) -> None: ...
    def pop(self, task: int, depth: int, kb: KB, reason: str) -> None: ...
    def step(self, task: int, kb_before: KB, action: int, said_system: bool,
             said: list[str]) -> None: ...
    def flexible(self, case: int, source: int, target: int, interrupted: list[int]) -> None: ...


# Why a subtask's loop ended: its trace label, and ``Episode.end`` for the root.
GOAL_STATE, TERMINAL_STATE, INTERRUPTED = "goal", "terminal", "interrupted"
NO_ACTION, STEP_LIMIT, DECISION_LIMIT = "no action", "step limit", "decision limit"
ENDS = (GOAL_STATE, TERMINAL_STATE, INTERRUPTED, NO_ACTION, STEP_LIMIT, DECISION_LIMIT)

REWARD_DEFINITION = (
    "dialogue reward: the sum, undiscounted, of every reward the subtasks' reward functions "
    "(every reward but goal and terminal: step, same_state, rules, ...) gave for every action "
    "taken at every level, each counted once "
    "(primitive actions; composite actions when their child returned; actions that triggered a "
    "flexible transition), plus the root's own goal or terminal reward; the other subtasks' goal "
    "and terminal rewards are pseudo-rewards and are not counted. discounted_return is the "
    "learner's discounted return of the root, pseudo-rewards included")


@dataclass
class Episode:
    """What one episode returned.

    ``reward`` is the dialogue reward (``REWARD_DEFINITION``); ``discounted_return`` the root's
    discounted total of Algorithm 1 with its own pseudo-rewards, what the learner optimises.
    """

    reward: float
    steps: int
    success: bool
    case1: int = 0
    case2: int = 0
    discounted_return: float = 0.0
    end: str = ""


@dataclass
class StateSpace:
    """S^m_t: the initial state space S^m_0 and the unseen states acted in since.

    A dynamic space (flexible control) adds them: S_{t+1} = S_t ∪ {s̄}.  A static one (strict
    control) only counts them; its size stays |S_0|.  A state counts once the subtask chose an
    action in it, not when it was only looked at (e.g. to know whether a child could act).
    """

    initial: frozenset[int] | None
    size0: int
    dynamic: bool
    unseen: set[int] = field(default_factory=set)
    # switch states: the unseen states whose first visit in the run was a landing, the first
    # decision of the subtask that a flexible transition gave control to (a subset of unseen)
    switch: set[int] = field(default_factory=set)

    @property
    def added(self) -> set[int]:
        return self.unseen if self.dynamic else set()

    @property
    def size(self) -> int:
        return self.size0 + len(self.added)


def _end_reason(interrupted: bool, outcome: int, out_of_steps: bool, choices: tuple) -> str:
    """Why a subtask's loop (line 4) stopped, the first of these that holds."""
    if interrupted:  # losing control comes first, whatever else holds
        return INTERRUPTED
    if outcome != CONTINUE:
        return GOAL_STATE if outcome == GOAL else TERMINAL_STATE
    if out_of_steps:
        return STEP_LIMIT
    if not choices:
        return NO_ACTION
    return DECISION_LIMIT  # the only condition of line 4 left


class FlexHSMQ:
    """A hierarchy of linear Q-functions learnt with (Flex)HSMQ-Learning."""

    def __init__(self, hierarchy: Hierarchy, env: Environment, *, flexible: bool, alpha: float,
                 rng: np.random.Generator, max_steps: int, kb_radices: Sequence[int]) -> None:
        self.tasks: Sequence[Task] = hierarchy.tasks
        self.gamma = hierarchy.gamma
        self.env = env
        self.flexible = flexible
        self.alpha = alpha
        self.u = RandomStream(rng)
        self.max_steps = max_steps
        # composite actions and flexible transitions take no primitive step: bound them too,
        # so that a hierarchy that keeps invoking children that do nothing still ends
        self.max_decisions = 10 * max_steps
        self.q = [LinearQ(t, kb_radices) for t in self.tasks]
        self.spaces = [StateSpace(t.initial_states,
                                  t.state_count if t.initial_states is None
                                  else len(t.initial_states), flexible) for t in self.tasks]
        self._composite = [any(c >= 0 for c in t.children) for t in self.tasks]
        self._cache: list[dict[int, tuple]] = [{} for _ in self.tasks]
        self._decision_strides = [self._strides(t.decision_vars, kb_radices) for t in self.tasks]
        slot = getattr(env, "focus_slot", None)  # optional (Environment): no focus variable
        self._focus_slots = [slot(m) if slot is not None else (-1, -1)
                             for m in range(len(self.tasks))]
        self._focus_free = all(var < 0 for var, _ in self._focus_slots)
        self.epsilon = 0.0
        self.learn = True
        self.trace: Trace | None = None
        # a scripted policy (e.g. a Wizard of Oz) replacing ε-greedy: (m, available, kb, u) -> a
        self.policy: Callable[[int, tuple[int, ...], KB, RandomStream], int] | None = None
        self.kb: KB = [0] * env.n_vars
        self.stack = SubtaskStack()
        self.steps = 0
        self._decisions_left = 0
        self._episode = Episode(0.0, 0, False)
        self._holder = -1  # the subtask last announced to the environment as holding control
        # a landing: the subtask a flexible transition gave control to, and the number of the
        # decision it lands with (the next one made: the subtasks interrupted on the way make
        # none); looked at only when a state outside S_0 is met for the first time
        self._landing, self._landing_decision = -1, -1
        self.decisions = 0  # choices made, and the actions available at them (branching)
        self.options = 0

    @staticmethod
    def _strides(variables: Sequence[int], radices: Sequence[int]):
        out, acc = [], 1
        for v in reversed(variables):
            out.append((v, acc))
            acc *= radices[v]
        return tuple(reversed(out))

    def reseed(self, rng: np.random.Generator) -> None:
        """Draw from ``rng`` from now on (e.g. a separate stream for evaluation)."""
        self.u = RandomStream(rng)

    # -- bookkeeping --------------------------------------------------------------------------
    def state_action_size(self) -> int:
        """Σ_m |S^m_t| × |A^m|: the size of the hierarchy's (growing) state-action space."""
        return sum(s.size * len(t.actions) for s, t in zip(self.spaces, self.tasks))

    def branching_factor(self) -> float:
        """Average number of actions that could be chosen per decision so far."""
        return self.options / self.decisions if self.decisions else 0.0

    def unseen_states(self) -> int:
        """Distinct states acted in outside the initial state spaces (added to them if dynamic).

        Counted the same way under both controls: a static space counts them without adding."""
        return sum(len(s.unseen) for s in self.spaces)

    def outside_state_actions(self) -> int:
        """Σ_m |unseen states of m| × |A^m|, under either control (``unseen_states``)."""
        return sum(len(s.unseen) * len(t.actions) for s, t in zip(self.spaces, self.tasks))

    def switch_state_actions(self) -> int:
        """Σ_m |switch states of m| × |A^m|: what flexible transitions added (``StateSpace``).

        Zero under strict control and whenever no flexible transition took place."""
        return sum(len(s.switch) * len(t.actions) for s, t in zip(self.spaces, self.tasks))

    def _observe(self, m: int, kb: KB) -> tuple:
        """(available actions, feature offsets, state key, outside S^m_0?) of ``m`` in ``kb``."""
        key = 0
        for v, s in self._decision_strides[m]:
            key += kb[v] * s
        entry = self._cache[m].get(key)
        if entry is None:
            task = self.tasks[m]
            state = task.state_key(kb)
            initial = self.spaces[m].initial
            entry = (task.available(kb), self.q[m].offsets(kb), state,
                     initial is not None and state not in initial)
            cache = self._cache[m]
            if len(cache) >= CACHE_LIMIT:  # a world that keeps producing new states: bound memory
                cache.clear()
            cache[key] = entry
        return entry

    def _choices(self, m: int, available: tuple[int, ...]) -> tuple[int, ...]:
        """The actions that may be chosen: the available ones, less the children that could not
        take a single action.  ε-greedy and the bootstrap max both range over these.  (A subtask
        without composite actions chooses among its available actions; ``_run`` skips the call.)
        """
        children = self.tasks[m].children
        if self._focus_free:  # no focus variable: the child sees the knowledge base as it is
            kb = self.kb
            return tuple(a for a in available
                         if children[a] < 0 or self._observe(children[a], kb)[0])
        return tuple(a for a in available if children[a] < 0 or self._can_act(children[a]))

    def _can_act(self, c: int) -> bool:
        """Could child ``c`` take an action, seeing the knowledge base as it will once it holds
        control (its focus value written, as ``_announce`` will)?"""
        kb = self.kb
        var, value = self._focus_slots[c]
        if var < 0 or kb[var] == value:
            return bool(self._observe(c, kb)[0])
        held, kb[var] = kb[var], value
        try:
            return bool(self._observe(c, kb)[0])
        finally:
            kb[var] = held

    def _announce(self, m: int) -> None:
        """Tell the environment that ``m`` holds control now (the focus variable)."""
        self._holder = m
        self.env.on_focus(m, self.kb)

    # -- episodes -----------------------------------------------------------------------------
    def run_episode(self, epsilon: float, *, learn: bool = True,
                    trace: Trace | None = None) -> Episode:
        """Run one dialogue from the root until it ends or ``max_steps`` primitive steps."""
        self.epsilon, self.learn, self.trace = epsilon, learn, trace
        kb = self.kb
        for i in range(len(kb)):
            kb[i] = 0
        self.env.reset(kb, self.u)
        self.stack = SubtaskStack()
        self.steps = 0
        self._decisions_left = self.max_decisions
        self._holder = -1
        self._landing = -1
        episode = self._episode = Episode(0.0, 0, False)
        self._run(0, "start")
        episode.steps = self.steps
        episode.success = self.env.success(kb)
        return episode

    def _run(self, m: int, reason: str) -> tuple[float, int, str]:
        """FLEXHSMQ(K, S) for subtask ``m``.

        Returns (discounted total of R^m and the children's rewards, without pseudo-rewards;
        primitive steps τ; why the loop ended).
        """
        stack, trace = self.stack, self.trace
        depth = stack.push(m)
        if trace is not None:
            trace.push(m, depth, list(self.kb), reason)
        self._announce(m)
        total, with_pseudo, tau_total, outcome, choices = self._loop(m, depth)
        why = _end_reason(stack.focus < depth, outcome, self.steps >= self.max_steps, choices)
        if trace is not None:
            trace.pop(m, depth, list(self.kb), why)
        stack.pop()  # line 30; whoever gets control next is announced when it does
        if depth == 0:
            self._end_episode(why, with_pseudo, outcome, self.tasks[m].pseudo)
        return total, tau_total, why

    def _loop(self, m: int, depth: int) -> tuple[float, float, int, int, tuple[int, ...]]:
        """Lines 4-29 for ``m`` at stack ``depth``; (total, total with pseudo-rewards, τ, the
        last outcome, the last choices).  The training loop: everything it reads is a local."""
        task, env, kb, stack, u = self.tasks[m], self.env, self.kb, self.stack, self.u
        gamma, trace, qf, episode = self.gamma, self.trace, self.q[m], self._episode
        epsilon, composite, unseen = self.epsilon, self._composite[m], self.spaces[m].unseen
        # pseudo-rewards by outcome (CONTINUE, TERMINAL, GOAL); task.pseudo is (goal, terminal)
        children, primitives, pseudo_of = task.children, task.primitives, (0.0,) + task.pseudo[::-1]
        learn, switch = self.learn, self.spaces[m].switch
        total, with_pseudo, discount, tau_total = 0.0, 0.0, 1.0, 0
        offsets, state, outside, outcome, choices = self._look(m)
        while (stack.focus >= depth and outcome == CONTINUE  # line 4 (_end_reason names why not)
               and self.steps < self.max_steps and choices and self._decisions_left > 0):
            self._decisions_left -= 1
            if learn:  # a greedy run with learning off changes nothing that is kept
                self.decisions += 1
                self.options += len(choices)
                if outside and state not in unseen:
                    unseen.add(state)  # a dynamic space grows by it; a static one counts it
                    if self._landing == m and self.decisions == self._landing_decision:
                        switch.add(state)
            if len(choices) == 1:  # line 5: ε-greedy over the choices (or a scripted policy)
                a = choices[0]
            elif self.policy is not None:
                a = self.policy(m, choices, kb, u)
            elif epsilon > 0.0 and u() < epsilon:
                a = choices[int(u() * len(choices))]
            else:
                a = qf.greedy(offsets, choices)
            child, r, tau = children[a], 0.0, 1
            if child >= 0:  # lines 18-20 (composite): the child's discounted total
                r, tau, _ = self._run(child, "invoke")
                if stack.focus == depth and self._holder != m:
                    self._announce(m)  # control came back to m
            elif trace is None:  # line 7 (primitive)
                env.execute(primitives[a], kb, u, None)
                self.steps += 1
                env.react(m, kb, u, None)
            else:
                self._traced_step(m, a)
            nxt_available, nxt_offsets, nxt_state, nxt_outside = self._observe(m, kb)
            nxt_outcome = task.outcome(kb)
            own = task.reward(a, nxt_state == state, nxt_outcome, kb)  # line 16: R^m
            episode.reward += own
            r += own
            if self.flexible and stack.focus == depth:  # line 8: only m holds control asks G
                target = env.focus(m, kb, u)
                if target != m:  # lines 9-14: the transition is part of the action a
                    r, tau = self._flexible_transition(m, target, r, tau)
                    nxt_available, nxt_offsets, nxt_state, nxt_outside = self._observe(m, kb)
                    nxt_outcome = task.outcome(kb)
            pseudo = pseudo_of[nxt_outcome]
            total += discount * r  # line 22
            with_pseudo += discount * (r + pseudo)
            discount *= gamma if tau == 1 else gamma ** tau  # line 23, by primitive steps (eq. 3)
            tau_total += tau
            nxt_choices = (() if nxt_outcome != CONTINUE else
                           self._choices(m, nxt_available) if composite else nxt_available)
            if self.learn:  # line 25, equation (7), from where m was left
                future = qf.best(nxt_offsets, nxt_choices) if nxt_choices else 0.0
                qf.update(offsets, a, self.alpha, smdp_target(r + pseudo, gamma, tau, future))
            offsets, state, outside = nxt_offsets, nxt_state, nxt_outside
            outcome, choices = nxt_outcome, nxt_choices
        return total, with_pseudo, tau_total, outcome, choices

    def _look(self, m: int) -> tuple:
        """``_observe`` of ``m`` with its outcome and its choices (none once it has ended)."""
        available, offsets, state, outside = self._observe(m, self.kb)
        outcome = self.tasks[m].outcome(self.kb)
        choices = (() if outcome != CONTINUE else
                   self._choices(m, available) if self._composite[m] else available)
        return offsets, state, outside, outcome, choices

    def _traced_step(self, m: int, a: int) -> None:
        """Line 7 with a trace (``simulate``): the primitive step, and what was said in it."""
        kb, env, u, trace = self.kb, self.env, self.u, self.trace
        before, said = list(kb), []
        env.execute(self.tasks[m].primitives[a], kb, u, said)
        self.steps += 1
        trace.step(m, before, a, True, said)
        said = []
        env.react(m, kb, u, said)
        if said:
            trace.step(m, list(kb), -1, False, said)

    def _end_episode(self, why: str, with_pseudo: float, outcome: int,
                     pseudo: tuple[float, float]) -> None:
        """The root's loop ended: so did the episode."""
        episode = self._episode
        episode.end = why
        episode.discounted_return = with_pseudo
        if outcome == GOAL:  # the root's own goal and terminal rewards are real rewards
            episode.reward += pseudo[0]
        elif outcome == TERMINAL:
            episode.reward += pseudo[1]

    def _flexible_transition(self, m: int, target: int, r: float, tau: int) -> tuple[float, int]:
        """Lines 9–14 of Algorithm 1: interrupt down to ``target``, or push it and then give
        control to the root.  The transition is part of the action that triggered it: returns
        that action's reward ``r`` and primitive steps ``tau`` with the pushed subtask's (case 2)
        added.
        """
        stack, trace = self.stack, self.trace
        depth = stack.depth_of(target)
        if depth >= 0:  # case 1: the new subtask is on the stack: interrupt all above it
            interrupted = stack.interrupt_to(depth)
            self._episode.case1 += 1
            if trace is not None:
                trace.flexible(1, m, target, interrupted)
            self._announce(target)
            self._landing, self._landing_decision = target, self.decisions + 1
            return r, tau
        self._episode.case2 += 1  # case 2: push it, run it, then control goes to the root
        if trace is not None:
            trace.flexible(2, m, target, [])
        self._landing, self._landing_decision = target, self.decisions + 1
        r_flex, tau_flex, why = self._run(target, "flexible")
        r += self.gamma ** tau * r_flex  # line 13's r; it began τ primitive steps after a did
        tau += tau_flex
        if why != INTERRUPTED:  # a case-1 jump out of the pushed subtask keeps its target
            interrupted = stack.interrupt_to(0)
            if trace is not None and interrupted:
                trace.flexible(0, target, self.tasks[0].index, interrupted)
            self._announce(0)
            self._landing, self._landing_decision = 0, self.decisions + 1
        return r, tau
