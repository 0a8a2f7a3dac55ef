"""A real person as the environment: the declared world, with the person's replies choosing it.

After a system act that expects a reply (one of its effects carries a user act label), the
:class:`Person` is asked; the act it recognises selects the effects, generically:

* an effect labelled with another act does not apply;
* a random effect (choose, beta, uniform, copy) on a variable is decided by the person instead:
  by an assignment the act itself names (``Confirm(PlayGame=yes)`` → PlayGame = yes), by one the
  person supplies (e.g. whether an answer was right), by the recognition confidence for the
  confidence variable, or by the value that makes the effects labelled with the recognised act
  applicable (``Provide(Name)`` after Salutation(Greet) → UserName = filled);
* an act that none of the system act's effects expects is the person's own initiative: the
  effects of the declared event that carries it apply (e.g. "let me ask you" in RobotAsks).

Nothing random about the person is simulated: events do not fire on their own and the
``unresponsive`` rule does not apply.  G is the declared one, honoured under flexible control.
"""

from __future__ import annotations

import re
from typing import Callable, Mapping, Protocol, Sequence

from ..engine.hierarchy import KB
from ..spec.conditions import Condition
from ..spec.model import (BetaEffect, ChooseEffect, CopyEffect, Domain, Effect, UniformEffect)
from .compile import Compiler
from .world import DeclaredWorld

Uniform = Callable[[], float]
_PARAM = re.compile(r"([A-Za-z_][\w\-]*)=([^,()]+)")


class Reply(Protocol):
    act: str                 # the recognised user act ("None" when nothing was understood)
    confidence: float        # P(act | evidence)
    assignments: Mapping[str, str]  # values the person decided (variable -> value)


class Person(Protocol):
    def speak(self, action: str, task: str, kb: KB) -> None:
        """The system says ``action`` (rendered and shown by the person's side)."""

    def reply(self, action: str, task: str, kb: KB) -> Reply:
        """The person's answer to ``action``; raises to end the conversation."""


def _target(effect: Effect) -> str | None:
    if isinstance(effect, (ChooseEffect, BetaEffect, CopyEffect)):
        return effect.target
    if isinstance(effect, UniformEffect) and len(effect.assignments) == 1:
        return effect.assignments[0][0]
    return None


def _candidates(effect: Effect, values: Sequence[str]) -> Sequence[str]:
    if isinstance(effect, ChooseEffect):
        return [v for v, _ in effect.distribution]
    if isinstance(effect, UniformEffect):
        return effect.assignments[0][1]
    return values


class HumanWorld(DeclaredWorld):
    """The declared world with a person choosing the replies (see the module docstring)."""

    def __init__(self, domain: Domain, compiler: Compiler, task_index: dict[str, int],
                 person: Person, start: Mapping[str, str] | None = None) -> None:
        super().__init__(domain, compiler, task_index)
        self.person = person
        self._start_values = [(compiler.index[k], compiler.values[compiler.index[k]].index(v))
                              for k, v in (start or {}).items()]
        self.compiler = compiler
        self.task_names = {m: name for name, m in task_index.items()}
        self.task = 0
        self._unresponsive = None  # a person is never simulated as stubborn
        self._spec = [a.effects for a in domain.actions]
        self._expects = [any(e.act for e in effects) for effects in self._spec]
        # what only the person's answers may set (never drawn at random while playing)
        self._decided_only = {domain.play.answer_variable} if domain.play and \
            domain.play.answer_variable else set()
        self._confidence = None
        if domain.models is not None and domain.models.confidence:
            self._confidence = domain.models.confidence
        self._initiative: dict[str, list] = {}
        for event in domain.events:
            compiled = compiler.effects(event.effects)
            for spec_e in event.effects:
                if spec_e.act and spec_e.act not in self._initiative:
                    self._initiative[spec_e.act] = [event, compiled]

    def reset(self, kb: KB, u: Uniform) -> None:
        super().reset(kb, u)
        for i, j in self._start_values:  # e.g. a person the robot has met before
            kb[i] = j

    def on_focus(self, task: int, kb: KB) -> None:
        self.task = task
        super().on_focus(task, kb)

    def react(self, task: int, kb: KB, u: Uniform, said: list | None) -> None:
        return None  # the person's initiative comes with their replies

    def execute(self, action: int, kb: KB, u: Uniform, said: list | None) -> None:
        name = self.action_names[action]
        task = self.task_names.get(self.task, "")
        self.person.speak(name, task, kb)
        if not self._expects[action]:
            self._apply(self._spec[action], self._actions[action], kb, u, None, {})
            return
        reply = self.person.reply(name, task, kb)
        decided = dict(_named(reply.act))
        decided.update(reply.assignments)
        if self._confidence and reply.act != "None":
            decided.setdefault(self._confidence, self._confidence_value(reply.confidence))
        labels = {e.act for e in self._spec[action] if e.act}
        if reply.act not in labels and reply.act in self._initiative:
            event, compiled = self._initiative[reply.act]
            if event.subtasks is None or task in event.subtasks:
                self._apply(event.effects, compiled, kb, u, reply.act, decided)
                return
        act = reply.act if reply.act in labels else None
        if act is None and len(labels) == 1 and reply.act != "None":
            act = next(iter(labels))  # only one way to answer: any reply counts as it
        self._apply(self._spec[action], self._actions[action], kb, u, act, decided)

    def _confidence_value(self, p: float) -> str:
        values = self.domain.variable(self._confidence).values
        numeric = [(float(v), v) for v in values if _is_number(v)]
        return min(numeric, key=lambda x: abs(x[0] - p))[1] if numeric else values[0]

    def _apply(self, spec: Sequence[Effect], compiled, kb: KB, u: Uniform, act: str | None,
               decided: Mapping[str, str]) -> None:
        index, values = self.compiler.index, self.compiler.values
        for position, (effect, code) in enumerate(zip(spec, compiled)):
            if effect.act is not None and effect.act != act:
                continue
            if code.when is not None and not code.when(kb):
                continue
            target = _target(effect)
            if target is not None:
                value = decided.get(target)
                if value is None and act is not None:
                    value = self._abduce(effect, target, spec[position + 1:], kb, act)
                if value is not None and value in values[index[target]]:
                    kb[index[target]] = values[index[target]].index(value)
                    continue
                if target in self._decided_only:
                    continue
            code.apply(kb, u)

    def _abduce(self, effect: Effect, target: str, later: Sequence[Effect], kb: KB,
                act: str) -> str | None:
        """The value of ``target`` under which a later effect labelled ``act`` applies."""
        conditions: list[Condition] = [e.when for e in later
                                       if e.act == act and target in e.when.variables()]
        if not conditions:
            return None
        i = self.compiler.index[target]
        for value in _candidates(effect, self.compiler.values[i]):
            trial = list(kb)
            trial[i] = self.compiler.values[i].index(value)
            if all((p := self.compiler.predicate(c)) is None or p(trial) for c in conditions):
                return value
        return None


def _named(act: str) -> list[tuple[str, str]]:
    """``Confirm(PlayGame=yes)`` → [("PlayGame", "yes")]."""
    return [(m.group(1), m.group(2).strip()) for m in _PARAM.finditer(act)]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
