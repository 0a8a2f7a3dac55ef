"""What the engine knows of a domain: tasks (SMDPs) and an environment, nothing domain-specific.

The ``world`` room builds these from a validated spec; the engine only runs them.  The knowledge
base K is a ``list[int]`` of value indices, one per variable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence

KB = list[int]

CONTINUE, TERMINAL, GOAL = 0, 1, 2


@dataclass
class Task:
    """One subtask M^(i,j): its state variables, actions, end conditions and reward R^m."""

    index: int
    name: str
    state_vars: tuple[int, ...]          # KB indices of the variables the subtask sees
    radices: tuple[int, ...]             # number of values of each of them
    actions: tuple[str, ...]             # action names, for display
    children: tuple[int, ...]            # per action: child task index, or -1 if primitive
    primitives: tuple[int, ...]          # per action: primitive action id, or -1 if composite
    available: Callable[[KB], tuple[int, ...]]  # action positions whose preconditions hold
    decision_vars: tuple[int, ...]       # KB indices ``available`` depends on (cache key)
    outcome: Callable[[KB], int]         # CONTINUE, TERMINAL or GOAL
    reward: Callable[[int, bool, int, KB], float]  # (action, same state?, outcome, kb) -> r
    pseudo: tuple[float, float]          # (goal, terminal) pseudo-rewards: own updates only
    templates: tuple[tuple[int, ...], ...]  # feature templates as KB indices (see qfunction)
    bias: bool                           # linear FA has θ0; tabular has not
    kind: str = "linear"
    initial_states: frozenset[int] | None = None  # state keys of S^m before growth; None: all
    state_strides: tuple[int, ...] = field(default=())

    def __post_init__(self) -> None:
        strides, acc = [], 1
        for r in reversed(self.radices):
            strides.append(acc)
            acc *= r
        self.state_strides = tuple(reversed(strides))

    @property
    def state_count(self) -> int:
        """|S^m| of the full product of the subtask's variables."""
        n = 1
        for r in self.radices:
            n *= r
        return n

    def state_key(self, kb: KB) -> int:
        """The subtask's state as one integer (mixed radix over its variables)."""
        key = 0
        for v, s in zip(self.state_vars, self.state_strides):
            key += kb[v] * s
        return key


class Environment(Protocol):
    """The world the learner acts in (simulated user, effects of actions, G)."""

    n_vars: int

    def reset(self, kb: KB, u: Callable[[], float]) -> None:
        """Write the start state of an episode into ``kb``."""

    def execute(self, action: int, kb: KB, u: Callable[[], float],
                said: list[str] | None) -> None:
        """Apply primitive action ``action``; append utterances to ``said`` when tracing."""

    def react(self, task: int, kb: KB, u: Callable[[], float], said: list[str] | None) -> None:
        """The user's own initiative after a primitive step while ``task`` is in focus."""

    def focus(self, task: int, kb: KB, u: Callable[[], float]) -> int:
        """G: the subtask in focus after an action of ``task`` (``task`` itself if unchanged)."""

    def success(self, kb: KB) -> bool:
        """Did the episode achieve what the domain calls success?"""

    def on_focus(self, task: int, kb: KB) -> None:
        """The subtask in focus changed to ``task`` (e.g. to record it in the knowledge base)."""

    # Optional: ``focus_slot(task) -> (kb index, value)``, what ``on_focus(task)`` writes
    # ((-1, -1): nothing), without side effects.  The learner writes it while it looks at whether a
    # child could act, so that the child's preconditions see the knowledge base as the child
    # will once it holds control (a precondition may name the subtask in focus).


@dataclass(frozen=True)
class Hierarchy:
    """The tasks of a domain, the root first, with γ."""

    tasks: Sequence[Task]
    gamma: float
