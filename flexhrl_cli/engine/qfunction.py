"""Linear function approximation of Q, equations (5)–(7) of the paper.

Q_θ(s, a) = θ0 + Σ_i θ_i φ_i(s, a) with binary features φ_i(s, a) = 1 iff a feature template's
variables take one particular joint value in s and the action is a.  A template of one variable
gives the paper's (variable = value, action) features; one template over all of a subtask's
variables (and no θ0) is tabular Q.  The maths is in small pure functions named as in the paper.
"""

from __future__ import annotations

from collections import defaultdict
from typing import MutableSequence, Sequence

from .hierarchy import KB, Task

DENSE_LIMIT = 8_000_000  # weights per subtask kept in a list; above this, a sparse dict


def smdp_target(r: float, gamma: float, tau: int, next_value: float) -> float:
    """r + γ^τ max_a' Q(s', a'): the target of equations (3) and (7)."""
    return r + gamma ** tau * next_value


def td_error(target: float, q: float) -> float:
    """Target − OldEstimate, equation (2)."""
    return target - q


def linear_td_update(theta: MutableSequence[float], active: Sequence[int], alpha: float,
                     delta: float) -> None:
    """θ_i ← θ_i + α δ φ_i(s, a) for the active (φ_i = 1) features, equation (7).

    ``alpha`` is divided by the number of active features so that Q(s, a) itself moves by α δ,
    as it does in tabular Q-learning, whatever the number of templates.
    """
    step = alpha * delta / len(active)
    for i in active:
        theta[i] += step


class LinearQ:
    """θ of one subtask: one block of |joint values| × |A| weights per feature template."""

    def __init__(self, task: Task, radices_of_kb: Sequence[int]) -> None:
        self.n_actions = len(task.actions)
        self.bias = task.bias
        self.templates: list[tuple[tuple[int, ...], tuple[int, ...], int]] = []
        base = 1 if self.bias else 0  # θ0 is weights[0] when present
        for variables in task.templates:
            strides, acc = [], 1
            for v in reversed(variables):
                strides.append(acc)
                acc *= radices_of_kb[v]
            self.templates.append((variables, tuple(reversed(strides)), base))
            base += acc * self.n_actions
        self.size = base
        self.weights: MutableSequence[float] = (
            [0.0] * base if base <= DENSE_LIMIT else defaultdict(float))

    @property
    def dense(self) -> bool:
        return isinstance(self.weights, list)

    def offsets(self, kb: KB) -> tuple[int, ...]:
        """Index of the first weight (action 0) of each active feature in state ``kb``."""
        out = []
        n = self.n_actions
        for variables, strides, base in self.templates:
            joint = 0
            for v, s in zip(variables, strides):
                joint += kb[v] * s
            out.append(base + joint * n)
        return tuple(out)

    def value(self, offsets: Sequence[int], action: int) -> float:
        """Q_θ(s, a), equation (5)."""
        w = self.weights
        q = w[0] if self.bias else 0.0
        for o in offsets:
            q += w[o + action]
        return q

    def best(self, offsets: Sequence[int], actions: Sequence[int]) -> float:
        """max_a Q_θ(s, a) over ``actions`` (non-empty): the bootstrap of equation (3)."""
        w = self.weights
        best = -1e300
        for a in actions:
            q = 0.0  # Q(s, a) without θ0, inlined from ``value``: this loop is the hot one
            for o in offsets:
                q += w[o + a]
            if q > best:
                best = q
        return best + (w[0] if self.bias else 0.0)

    def greedy(self, offsets: Sequence[int], actions: Sequence[int]) -> int:
        """argmax_a Q_θ(s, a) over ``actions`` (non-empty); the first one on a tie."""
        w = self.weights
        best, best_q = actions[0], -1e300
        for a in actions:
            q = 0.0  # θ0 is the same for every action
            for o in offsets:
                q += w[o + a]
            if q > best_q:
                best, best_q = a, q
        return best

    def update(self, offsets: Sequence[int], action: int, alpha: float, target: float) -> None:
        """Equation (7) towards ``target``: the same as ``linear_td_update(self.weights,
        self.active(offsets, action), alpha, td_error(target, self.value(offsets, action)))``,
        done in place because building the active list on every update is slow
        (tests/engine/test_td_update.py ties the two together)."""
        w = self.weights
        q = w[0] if self.bias else 0.0  # Q(s, a), inlined from ``value``
        for o in offsets:
            q += w[o + action]
        step = alpha * td_error(target, q) / (len(offsets) + (1 if self.bias else 0))
        for o in offsets:
            w[o + action] += step
        if self.bias:
            w[0] += step

    def active(self, offsets: Sequence[int], action: int) -> list[int]:
        """Indices of the features φ_i(s, a) = 1 (θ0 included)."""
        idx = [o + action for o in offsets]
        return [0] + idx if self.bias else idx
