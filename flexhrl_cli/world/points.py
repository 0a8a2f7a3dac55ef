"""Where a person's request can still take effect (issue 21, "understood means done").

A request understood where it cannot take effect (a `later` act, or under strict control an act
that would need the subtask in focus to end) is done at the next point where it can be, or the
system says why not.  The *points* of an act are the system acts that take it: those whose
effects are labelled with it, whose `play: replies` give it a meaning, or that are named after
it (an act with the same ``Var=value`` parameters counts too: ``SwitchRole(Asker=user)`` and
``Provide(Asker=user)``).  Whether one of them can still come is decided on the declared
domain, generically, by a relaxed reachability: from the values the variables have now, every
system act whose precondition some combination of the values reached so far satisfies, in a
subtask that can run (the root, the one in focus, or one whose precondition can so hold, called
by one that can run), adds every value its effects may give; until nothing changes.  The
person's own initiative (events) is not counted: a point must come from the system's acts.

The relaxation only ever adds values, so it may find a point that the real dialogue never
reaches (then the kept request ages out), but when it finds none, none can come: the system
says so at once ("We are already there ...") instead of promising.
"""

from __future__ import annotations

import itertools
import re
from typing import Collection, Sequence

from ..domain.model import (ChooseEffect, Domain, Effect, SetEffect, UniformEffect)

_PARAM = re.compile(r"([A-Za-z_][\w\-]*)=([^,()]+)")


def params(act: str) -> frozenset[tuple[str, str]]:
    """``SwitchRole(Asker=user)`` -> {("Asker", "user")}."""
    return frozenset(_PARAM.findall(act))


def same_request(a: str, b: str) -> bool:
    """Whether act ``b`` answers a request ``a``: the same act, or the same parameters."""
    want = params(a)
    return a == b or bool(want) and params(b) == want


class Points:
    """The system acts where each person's act takes effect, and whether one can still come."""

    def __init__(self, domain: Domain, compiler, replies: Collection[tuple[str, str]] = ()
                 ) -> None:
        self.compiler = compiler
        self.actions = list(domain.actions)
        self._takes: list[set[str]] = [{e.act for e in a.effects if e.act} | {a.name}
                                       for a in self.actions]
        position = {a.name: i for i, a in enumerate(self.actions)}
        for action, act in replies:  # (system action, user act) of the `play: replies`
            if action in position:
                self._takes[position[action]].add(act)
        self._gives = [self._values(a.effects) for a in self.actions]
        self._pre = [compiler.predicate(a.precondition) for a in self.actions]
        self._pre_vars = [sorted(compiler.index[v] for v in a.precondition.variables())
                          for a in self.actions]
        self.subtasks = list(domain.subtasks)
        names = {s.name: i for i, s in enumerate(self.subtasks)}
        self._task_pre = [compiler.predicate(s.precondition) for s in self.subtasks]
        self._task_vars = [sorted(compiler.index[v] for v in s.precondition.variables())
                           for s in self.subtasks]
        self._children = [[names[c] for c in s.actions if c in names] for s in self.subtasks]
        self._own = [[position[c] for c in s.actions if c in position] for s in self.subtasks]

    def points(self, act: str) -> list[int]:
        """The system acts (by position) where ``act`` takes effect."""
        return [i for i, takes in enumerate(self._takes)
                if any(same_request(act, t) for t in takes)]

    def can_come(self, act: str, kb: Sequence[int], focus: int, now: str = "") -> bool:
        """Whether a point of ``act`` other than ``now`` (the system act said last) can still
        come, from ``kb`` with subtask ``focus`` running (see the module docstring)."""
        wanted = {i for i in self.points(act) if self.actions[i].name != now}
        return bool(wanted) and bool(wanted & self.reachable(kb, focus, now))

    def reachable(self, kb: Sequence[int], focus: int, now: str = "") -> set[int]:
        """The system acts (by position) that can still be taken, relaxed; ``now``, the system
        act said last, is under way: its effects count as given."""
        reached = [{v} for v in kb]
        for i, values in (g for a, g in zip(self.actions, self._gives) if a.name == now
                          for g in g):
            reached[i] |= values
        running, taken = {0, focus}, set()
        changed = True
        while changed:
            changed = False
            for t in sorted(running):
                for child in self._children[t]:
                    if child not in running and self._holds(self._task_pre[child],
                                                            self._task_vars[child], kb, reached):
                        running.add(child)
                        changed = True
            for t in sorted(running):
                for a in self._own[t]:
                    if a in taken or not self._holds(self._pre[a], self._pre_vars[a], kb,
                                                     reached):
                        continue
                    taken.add(a)
                    for i, values in self._gives[a]:
                        if not values <= reached[i]:
                            reached[i] |= values
                            changed = True
        return taken

    @staticmethod
    def _holds(predicate, variables: list[int], kb: Sequence[int], reached) -> bool:
        if predicate is None:
            return True
        trial = list(kb)
        for combination in itertools.product(*(sorted(reached[i]) for i in variables)):
            for i, v in zip(variables, combination):
                trial[i] = v
            if predicate(trial):
                return True
        return False

    def _values(self, effects: Sequence[Effect]) -> list[tuple[int, set[int]]]:
        """(variable, the value indices an effect may give it), for every effect."""
        index, values = self.compiler.index, self.compiler.values
        given: list[tuple[int, set[int]]] = []

        def add(name: str, options: Collection[str] | None) -> None:
            i = index[name]
            known = {values[i].index(v) for v in options or () if v in values[i]}
            given.append((i, known or set(range(len(values[i])))))  # unknown: any value

        for effect in effects:
            if isinstance(effect, SetEffect):
                for name, value in effect.assignments:
                    add(name, [value])
            elif isinstance(effect, ChooseEffect):
                add(effect.target, [v for v, _ in effect.distribution])
            elif isinstance(effect, UniformEffect):
                for name, options in effect.assignments:
                    add(name, options)
            else:  # copy, move, beta: any value of the target (relaxed)
                add(effect.target, None)
        return given
