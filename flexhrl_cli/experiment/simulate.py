"""Simulated dialogues with a frozen policy, recorded in the layout of the paper's Table III."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..engine import FlexHSMQ
from ..engine.hierarchy import KB
from ..domain.model import Domain
from ..world.world import describe_state


@dataclass
class Row:
    """One line of a Table III-style interaction."""

    subtask: str
    state: str
    action: str = ""
    utterances: list[tuple[str, str, str | None]] = field(default_factory=list)  # who, text, act
    stack: str = ""  # the stack operation of Fig. 4 before the row's turns, if any
    note: str = ""   # [terminal state], [goal state], [interrupted subtask], ...
    after: str = ""  # what the row's turns caused: a flexible transition (case 1 or 2)

    def operations(self) -> str:
        """The stack operations before the row's turns and those they caused, in order."""
        return "; ".join(p for p in (self.stack, self.after) if p)


@dataclass
class Dialogue:
    rows: list[Row]
    reward: float
    steps: int
    success: bool
    case1: int
    case2: int


class Recorder:
    """A :class:`~flexhrl_cli.engine.learner.Trace` that turns engine events into rows."""

    def __init__(self, domain: Domain, learner: FlexHSMQ) -> None:
        self.domain = domain
        self.names = [t.name for t in learner.tasks]
        self.actions = [t.actions for t in learner.tasks]
        self.variables = [tuple(domain.variables[v].name for v in t.state_vars)
                          for t in learner.tasks]
        self.rows: list[Row] = []
        self.stack: list[int] = []
        self._pending: str = ""

    def _state(self, m: int, kb: KB) -> str:
        return describe_state(self.domain, self.variables[m], kb)

    def push(self, task: int, depth: int, kb: KB, reason: str) -> None:
        op = f"push {self.names[task]}"
        if self._pending and reason != "start":  # the root's own push goes on the first row
            op, self._pending = f"{self._pending}; {op}", ""
        if reason == "invoke" and self.stack:
            parent = self.stack[-1]
            self.rows.append(Row(self.names[parent], self._state(parent, kb), self.names[task],
                                 stack=op))
        elif reason == "flexible":
            self.rows.append(Row(self.names[self.stack[-1]], self._state(self.stack[-1], kb),
                                 self.names[task], stack=op + "  (flexible, case 2)"))
        else:
            self._pending = op
        self.stack.append(task)

    def pop(self, task: int, depth: int, kb: KB, reason: str) -> None:
        note = {"goal": "[goal state]", "terminal": "[terminal state]",
                "interrupted": "[interrupted subtask]"}.get(reason, f"[{reason}]")
        self.rows.append(Row(self.names[task], self._state(task, kb), note=note,
                             stack=f"pop {self.names[task]}"))
        self.stack.pop()

    def step(self, task: int, kb_before: KB, action: int, said_system: bool,
             said: list[tuple[str, str, str | None]]) -> None:
        name = self.actions[task][action] if action >= 0 else ""
        row = Row(self.names[task], self._state(task, kb_before), name, list(said),
                  stack=self._pending)
        self._pending = ""
        if action < 0 and self.rows and not self.rows[-1].note:
            self.rows[-1].utterances.extend(said)  # the user's initiative, on the same line
            return
        self.rows.append(row)

    def flexible(self, case: int, source: int, target: int, interrupted: list[int]) -> None:
        if case == 1:
            text = (f"case 1: {self.names[target]} is on the stack; interrupt "
                    + ", ".join(self.names[i] for i in interrupted))
        elif case == 2:
            text = f"case 2: {self.names[target]} is not on the stack"
        else:
            text = "control back to the root; interrupt " + ", ".join(
                self.names[i] for i in interrupted)
        if self.rows:  # caused by the last row's turns: shown after them
            last = self.rows[-1]
            last.after = (last.after + "; " if last.after else "") + text


@dataclass(frozen=True)
class Summary:
    dialogues: int
    success_rate: float
    average_reward: float
    average_length: float
    flexible_transitions: float

    def as_dict(self) -> dict:
        return {"dialogues": self.dialogues, "success_rate": self.success_rate,
                "average_reward": self.average_reward, "average_length": self.average_length,
                "flexible_transitions_per_dialogue": self.flexible_transitions}


def run_dialogues(learner: FlexHSMQ, domain: Domain, count: int, *, record: int = 0,
                  only_flexible: bool = False) -> tuple[list[Dialogue], Summary]:
    """Run ``count`` greedy dialogues (no learning) and record up to ``record`` of them as rows
    (with ``only_flexible``, the first ones that made a flexible transition)."""
    dialogues: list[Dialogue] = []
    rewards, steps, wins, flex = [], [], [], []
    for i in range(count):
        wanted = len(dialogues) < record and (only_flexible or i < record)
        recorder = Recorder(domain, learner) if wanted else None
        ep = learner.run_episode(0.0, learn=False, trace=recorder)
        rewards.append(ep.reward)
        steps.append(ep.steps)
        wins.append(ep.success)
        flex.append(ep.case1 + ep.case2)
        if recorder is not None and (not only_flexible or ep.case1 + ep.case2):
            dialogues.append(Dialogue(recorder.rows, ep.reward, ep.steps, ep.success, ep.case1,
                                      ep.case2))
    summary = Summary(count, float(np.mean(wins)) if count else 0.0,
                      float(np.mean(rewards)) if count else 0.0,
                      float(np.mean(steps)) if count else 0.0,
                      float(np.mean(flex)) if count else 0.0)
    return dialogues, summary
