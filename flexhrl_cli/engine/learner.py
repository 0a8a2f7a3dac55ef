"""HSMQ-Learning and FlexHSMQ-Learning (Algorithm 1) as one implementation with a switch.

``flexible=False`` is the baseline: strict hierarchical control (G is ignored) and static state
spaces.  ``flexible=True`` honours G with the two flexible transitions of Algorithm 1 and grows
each subtask's state space when an unseen state appears.  Both learn θ with equation (7) and SMDP
discounting γ^τ, τ being the number of primitive steps an action took.

Reading of Algorithm 1 made here (the paper leaves it open): each recursive invocation keeps its
own subtask; after a flexible transition it checks whether it is still active and, if not, ends.
The reward of a composite action is the child's discounted total (line 20) plus what the parent's
own reward function gives for the resulting transition.  A subtask's ``goal`` and ``terminal``
rewards are pseudo-rewards (Dietterich 2000): they shape its own Q but are not passed up to the
parent, which would otherwise learn to invoke children just to collect them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence

import numpy as np

from .hierarchy import CONTINUE, KB, Environment, Hierarchy, Task
from .qfunction import LinearQ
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


@dataclass
class Episode:
    """What one episode returned."""

    reward: float
    steps: int
    success: bool
    case1: int = 0
    case2: int = 0


@dataclass
class StateSpace:
    """S^m_t: the initial state space S^m_0 and the unseen states met since.

    A dynamic space (flexible control) adds them: S_{t+1} = S_t ∪ {s̄}.  A static one (strict
    control) only counts them; its size stays |S_0|.
    """

    initial: frozenset[int] | None
    size0: int
    dynamic: bool
    unseen: set[int] = field(default_factory=set)

    @property
    def added(self) -> set[int]:
        return self.unseen if self.dynamic else set()

    @property
    def size(self) -> int:
        return self.size0 + len(self.added)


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
        self._cache: list[dict[int, tuple]] = [{} for _ in self.tasks]
        self._decision_strides = [self._strides(t.decision_vars, kb_radices) for t in self.tasks]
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
        self._root_total = 0.0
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
        """Average number of actions available per decision so far."""
        return self.options / self.decisions if self.decisions else 0.0

    def unseen_states(self) -> int:
        """Distinct states met outside the initial state spaces (added to them if dynamic)."""
        return sum(len(s.unseen) for s in self.spaces)

    def _observe(self, m: int, kb: KB) -> tuple:
        """(available actions, feature offsets, state key) of subtask ``m`` in ``kb``."""
        key = 0
        for v, s in self._decision_strides[m]:
            key += kb[v] * s
        entry = self._cache[m].get(key)
        if entry is None:
            task = self.tasks[m]
            state = task.state_key(kb)
            space = self.spaces[m]
            if space.initial is not None and state not in space.initial:
                space.unseen.add(state)  # a dynamic space grows by it; a static one counts it
            entry = (task.available(kb), self.q[m].offsets(kb), state)
            cache = self._cache[m]
            if len(cache) >= CACHE_LIMIT:  # a world that keeps producing new states: bound memory
                cache.clear()
            cache[key] = entry
        return entry

    # -- acting -------------------------------------------------------------------------------
    def _choose(self, m: int, available: tuple[int, ...], offsets: tuple[int, ...]) -> int:
        if len(available) == 1:
            return available[0]
        if self.policy is not None:
            return self.policy(m, available, self.kb, self.u)
        u = self.u
        if self.epsilon > 0.0 and u() < self.epsilon:
            return available[int(u() * len(available))]
        w = self.q[m].weights
        best, best_q = available[0], -1e300
        for a in available:
            q = 0.0
            for o in offsets:
                q += w[o + a]
            if q > best_q:
                best, best_q = a, q
        return best

    def _max_q(self, m: int, available: tuple[int, ...], offsets: tuple[int, ...]) -> float:
        qf = self.q[m]
        w = qf.weights
        best = -1e300
        for a in available:
            q = 0.0
            for o in offsets:
                q += w[o + a]
            if q > best:
                best = q
        return best + (w[0] if qf.bias else 0.0)

    def _update(self, m: int, offsets: tuple[int, ...], a: int, target: float) -> None:
        qf = self.q[m]
        w = qf.weights
        q = w[0] if qf.bias else 0.0
        for o in offsets:
            q += w[o + a]
        n = len(offsets) + (1 if qf.bias else 0)
        step = self.alpha * (target - q) / n
        for o in offsets:
            w[o + a] += step
        if qf.bias:
            w[0] += step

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
        self._episode = Episode(0.0, 0, False)
        self._run(0, "start")
        self._episode.reward = self._root_total
        self._episode.steps = self.steps
        self._episode.success = self.env.success(kb)
        return self._episode

    def _run(self, m: int, reason: str) -> tuple[float, int]:
        """FLEXHSMQ(K, S) for subtask ``m``: returns (discounted total reward, primitive steps)."""
        task, env, kb, stack, u = self.tasks[m], self.env, self.kb, self.stack, self.u
        gamma, trace = self.gamma, self.trace
        depth = stack.push(m)
        if trace is not None:
            trace.push(m, depth, list(kb), reason)
        env.on_focus(m, kb)
        total, with_pseudo, discount, tau_total = 0.0, 0.0, 1.0, 0
        children, primitives = task.children, task.primitives
        composite = any(c >= 0 for c in children)
        goal_bonus, terminal_bonus = task.pseudo
        available, offsets, state = self._observe(m, kb)
        outcome = task.outcome(kb)
        while outcome == CONTINUE and stack.focus >= depth and self.steps < self.max_steps:
            choices = available
            if composite:  # a child that could not take a single action is no choice
                choices = tuple(a for a in available
                                if children[a] < 0 or self._observe(children[a], kb)[0])
            if not choices or self._decisions_left <= 0:
                break
            self._decisions_left -= 1
            self.decisions += 1
            self.options += len(choices)
            a = self._choose(m, choices, offsets)
            child = children[a]
            before = list(kb) if trace is not None else None
            said: list[str] | None = [] if trace is not None else None
            if child < 0:
                env.execute(primitives[a], kb, u, said)
                self.steps += 1
                if trace is not None:
                    trace.step(m, before, a, True, said)
                    said = []
                env.react(m, kb, u, said)
                if trace is not None and said:
                    trace.step(m, list(kb), -1, False, said)
                r, tau = 0.0, 1
            else:
                r, tau = self._run(child, "invoke")
            if self.flexible and stack.focus >= depth:  # an interrupted subtask just ends
                target = env.focus(m, kb, u)
                if target != m:
                    tau_total += tau + self._flexible_transition(m, target)
                    available, offsets, state = self._observe(m, kb)
                    outcome = task.outcome(kb)
                    continue
            nxt_available, nxt_offsets, nxt_state = self._observe(m, kb)
            nxt_outcome = task.outcome(kb)
            r += task.reward(a, nxt_state == state, nxt_outcome, kb)
            pseudo = goal_bonus if nxt_outcome == 2 else terminal_bonus if nxt_outcome else 0.0
            total += discount * r
            with_pseudo += discount * (r + pseudo)
            discount *= gamma
            tau_total += tau
            if self.learn:
                future = 0.0
                if nxt_outcome == CONTINUE and nxt_available:
                    future = self._max_q(m, nxt_available, nxt_offsets)
                self._update(m, offsets, a, r + pseudo + gamma ** tau * future)
            available, offsets, state, outcome = nxt_available, nxt_offsets, nxt_state, nxt_outcome
        if trace is not None:
            why = ("goal" if outcome == 2 else "terminal") if outcome != CONTINUE else (
                "interrupted" if stack.focus < depth else
                "no action" if not available else "step limit")
            trace.pop(m, depth, list(kb), why)
        stack.pop()
        if stack.focus >= 0:
            env.on_focus(stack.items[stack.focus], kb)
        if depth == 0:
            self._root_total = with_pseudo
        return total, tau_total

    def _flexible_transition(self, m: int, target: int) -> int:
        """Lines 9–14 of Algorithm 1: interrupt down to ``target`` or push it, then go to root.

        Returns the primitive steps the transition took (those of the pushed subtask in case 2).
        """
        stack, trace = self.stack, self.trace
        depth = stack.depth_of(target)
        if depth >= 0:  # case 1: the new subtask is on the stack: interrupt all above it
            interrupted = stack.interrupt_to(depth)
            self._episode.case1 += 1
            if trace is not None:
                trace.flexible(1, m, target, interrupted)
            return 0
        self._episode.case2 += 1  # case 2: push it, run it, then control goes back to the root
        if trace is not None:
            trace.flexible(2, m, target, [])
        _, tau = self._run(target, "flexible")
        interrupted = stack.interrupt_to(0)
        if trace is not None and interrupted:
            trace.flexible(0, target, self.tasks[0].index, interrupted)
        return tau
