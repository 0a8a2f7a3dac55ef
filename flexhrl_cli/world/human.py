"""A real person as the environment: the declared world, with the person's replies choosing it.

After a system act that expects a reply (one of its effects carries a user act label, or the
`play:` section's ``replies`` lists it), the :class:`Person` is asked, and only an understood
reply comes back (the person's side clarifies and asks again otherwise).  The act it recognises
selects the effects, generically:

* an effect labelled with another act does not apply;
* a random effect (choose, beta, uniform, copy) on a variable is decided by the person instead:
  by an assignment the act itself names (``Confirm(PlayGame=yes)`` → PlayGame = yes), by the
  values the `play:` meaning of the act gives (``Provide(Destination)`` → wantedDest = the
  stand named), by one the person's side supplies (whether an answer was right), by the
  recognition confidence for the confidence variable, or by the first value that makes an effect
  labelled with the recognised act applicable; a random effect left undecided is not drawn;
* an act that none of the system act's effects expects is the person's own initiative: the
  effects of the declared event that carries it apply (e.g. "let me ask you" in RobotAsks);
* between steps in the `play: interject` subtasks, while one of its events is open, the person
  may speak (the passenger changing their destination while the taxi drives).

Nothing random about the person is simulated: events do not fire on their own and the
``unresponsive`` rule does not apply.  G is the declared one, honoured under flexible control.
Under strict control, an initiative (or interjection) whose event would have G leave the
subtask in focus is not run: it is passed to the person as ``deferred`` (kept until the subtask
has ended and done at its next point, or declined, and said so), and the person can ask
``can_come(act)``: whether a point where ``act`` takes effect can still come
(:mod:`flexhrl_cli.world.points`).
"""

from __future__ import annotations

import inspect
import re
from typing import Callable, Collection, Mapping, Protocol, Sequence

from ..engine.hierarchy import KB
from ..domain.conditions import Condition
from ..domain.model import (BetaEffect, ChooseEffect, CopyEffect, Domain, Effect, PlayReply,
                          UniformEffect)
from .points import Points
from .compile import Compiler
from .compile import run_effects
from .declared import DeclaredWorld

Uniform = Callable[[], float]
_PARAM = re.compile(r"([A-Za-z_][\w\-]*)=([^,()]+)")


class Reply(Protocol):
    act: str                 # the recognised user act
    confidence: float        # P(act | evidence)
    assignments: Mapping[str, str]  # values the person decided (variable -> value)
    slots: Mapping[str, str]        # slot -> the value the person named


class Person(Protocol):
    def speak(self, action: str, task: str, kb: KB) -> None:
        """The system says ``action`` (rendered and shown by the person's side)."""

    def reply(self, action: str, task: str, kb: KB, allowed: Collection[str] | None,
              needs: Mapping[str, Collection[str]], expects: Collection[str] = ()) -> Reply:
        """The person's understood answer to ``action`` (one of ``allowed``, naming the slots
        ``needs`` lists for it; ``expects``: the acts its effects carry and those the
        `play: replies` give a meaning after ``action``); asks again until there is one, or
        raises to end.

        A person may also have ``take_pending(acts)`` (the reply, made earlier, that answers
        this question: then it is not asked), ``step(task)`` (called at every system act that
        expects a reply), ``can_come`` (set to :meth:`HumanWorld.can_come`), a ``deferred``
        keyword of ``reply`` and ``interject`` (given only under strict control, when some act
        would need G) and ``narrate(action, task, before, after, meant)`` (the system's own
        act told after its effects, so that what happened is said; ``meant``: the state had
        every effect with a ``p`` taken its declared branch, e.g. where a taxi that slipped
        meant to go)."""

    def interject(self, action: str, task: str, kb: KB, allowed: Collection[str],
                  needs: Mapping[str, Collection[str]]) -> Reply | None:
        """A turn between system steps: ``None`` when the person lets the system go on."""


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

    uncompiled = "a person plays the user"

    def __init__(self, domain: Domain, compiler: Compiler, task_index: dict[str, int],
                 person: Person, start: Mapping[str, str] | None = None,
                 ends: Callable[[KB], int] | None = None, flexible: bool = True) -> None:
        super().__init__(domain, compiler, task_index)
        self.flexible = flexible  # G honoured (else initiatives needing it are deferred)
        self.person = person
        self._start_values = [(compiler.index[k], compiler.values[compiler.index[k]].index(v))
                              for k, v in (start or {}).items()]
        self.compiler = compiler
        self.task_names = {m: name for name, m in task_index.items()}
        self.task = 0
        self._unresponsive = None  # a person is never simulated as stubborn
        self._spec = [a.effects for a in domain.actions]
        play = domain.play
        # what a user act means after a system act whose effects carry no act labels
        self._replies: dict[str, dict[str, PlayReply]] = {
            action: {r.act: r for r in replies} for action, replies in (play.replies if play
                                                                        else ())}
        self._expects = [any(e.act for e in effects) or a.name in self._replies
                         for a, effects in zip(domain.actions, self._spec)]
        self._confidence = None
        self._levels: tuple[tuple[str, float], ...] = ()
        if play is not None and play.confidence is not None:
            self._confidence, self._levels = play.confidence
        elif domain.models is not None and domain.models.confidence:
            self._confidence = domain.models.confidence
        self._initiative: dict[str, list] = {}
        self._events = {e.name: (e, compiler.effects(e.effects)) for e in domain.events}
        for event in domain.events:
            for spec_e in event.effects:
                if spec_e.act and spec_e.act not in self._initiative:
                    self._initiative[spec_e.act] = list(self._events[event.name])
        self._interject_in = set(play.interject_subtasks) if play else set()
        self._interjections = {r.act: r for r in (play.interjections if play else ())}
        self.last_action, self.run = "", 0  # the last system act and how often in a row
        self._ends = ends  # the root's outcome: a closing that ends it awaits no reply
        self._calls = {t.name: set(t.actions) for t in domain.subtasks}
        self._g_rules = [(set(r.sources) if r.sources is not None else None, r.target,
                        compiler.predicate(r.when)) for r in domain.transitions]
        self.points = Points(domain, compiler, [(action, act) for action, meanings in
                                                self._replies.items() for act in meanings])
        self._kb: KB | None = None  # the state at the person's turn (for can_come)
        if hasattr(person, "can_come"):
            person.can_come = self.can_come  # type: ignore[attr-defined]

    def can_come(self, act: str) -> bool:
        """Whether a point where ``act`` takes effect can still come (world.points)."""
        return self._kb is not None and self.points.can_come(act, self._kb, self.task,
                                                             self.last_action)

    def _deferred(self, acts: Collection[str], task: str, kb: KB) -> dict:
        """Under strict control, the acts whose event would need G to leave ``task`` (they
        wait for its end); ``{"deferred": ...}`` for the person's call, or nothing."""
        if self.flexible:
            return {}
        deferred = set()
        for act in acts:
            event = self._initiative.get(act) or self._events.get(
                self._interjections[act].event if act in self._interjections else "")
            if event is None:
                continue
            trial = list(kb)
            run_effects(event[1], trial, lambda: 0.0)  # each `p` as declared
            if any((sources is None or task in sources) and target != task and
                   target not in self._calls.get(task, ()) and (when is None or when(trial))
                   for sources, target, when in self._g_rules):  # not one it calls itself
                deferred.add(act)
        return {"deferred": deferred} if deferred else {}

    def reset(self, kb: KB, u: Uniform) -> None:
        super().reset(kb, u)
        for i, j in self._start_values:  # e.g. a person the robot has met before
            kb[i] = j

    def on_focus(self, task: int, kb: KB) -> None:
        self.task = task
        super().on_focus(task, kb)

    def react(self, task: int, kb: KB, u: Uniform, said: list | None) -> None:
        """Between steps, where the domain lets the person interject, they get a turn."""
        name = self.task_names.get(task, "")
        if name not in self._interject_in:
            return
        open_now = {act: r for act, r in self._interjections.items()
                    if self._event_open(self._events[r.event][0], name, kb)}
        if not open_now:
            return
        self._kb = kb
        reply = self.person.interject(self.last_action, name, kb, set(open_now),
                                      _needs(open_now.values(), self.compiler.index),
                                      **self._deferred(open_now, name, kb))
        if reply is not None:
            event, compiled = self._events[open_now[reply.act].event]
            self._run_event(event, compiled, kb, u, reply, open_now[reply.act])

    def _event_open(self, event, task: str, kb: KB) -> bool:
        if event.subtasks is not None and task not in event.subtasks:
            return False
        when = self.compiler.predicate(event.when)
        return when is None or when(kb)

    def _run_event(self, event, compiled, kb: KB, u: Uniform, reply: Reply,
                   meaning: PlayReply | None) -> None:
        decided = self._decisions(reply, meaning, kb)
        self._apply(event.effects, compiled, kb, u, reply.act, decided)

    def execute(self, action: int, kb: KB, u: Uniform, said: list | None) -> None:
        name = self.action_names[action]
        task = self.task_names.get(self.task, "")
        self.run = self.run + 1 if name == self.last_action else 1
        self.last_action = name
        if not self._expects[action]:  # the system's own doing (e.g. a move): as declared
            narrate = getattr(self.person, "narrate", None)
            if narrate is None:
                self.person.speak(name, task, kb)
                run_effects(self._actions[action], kb, u)
                return
            before, meant = list(kb), list(kb)
            run_effects(self._actions[action], meant, lambda: 0.0)  # each `p` as declared
            run_effects(self._actions[action], kb, u)
            narrate(name, task, before, kb, meant)  # what happened, e.g. a taxi that slipped
            return
        self._kb = kb
        step = getattr(self.person, "step", None)
        if step is not None:  # a turn of the person's: an old request ages
            step(*(task,) if _takes_one(step) else ())
        labels = {e.act for e in self._spec[action] if e.act}
        meanings = self._replies.get(name, {})
        if len(labels) == 1 and not meanings and self._ends is not None:
            trial = list(kb)
            self._apply(self._spec[action], self._actions[action], trial, u, next(iter(labels)),
                        {})
            if self._ends(trial):  # e.g. the robot's "Bye!": nothing the person says changes it
                self.person.speak(name, task, kb)
                kb[:] = trial
                return
        initiative = {act for act, (event, _) in self._initiative.items()
                      if act not in labels and (event.subtasks is None or task in event.subtasks)}
        allowed = None if len(labels) == 1 and not meanings else labels | set(meanings) | \
            initiative
        take = getattr(self.person, "take_pending", None)
        given = take(labels | set(meanings)) if take is not None else None
        if given:  # the person asked for this earlier: the question is not asked again
            reply: Reply = given
        else:
            self.person.speak(name, task, kb)
            reply = self.person.reply(name, task, kb, allowed,
                                      _needs(meanings.values(), self.compiler.index),
                                      expects=labels | set(meanings),
                                      **self._deferred(initiative, task, kb))
        if reply.act in initiative:
            event, compiled = self._initiative[reply.act]
            self._run_event(event, compiled, kb, u, reply, None)
            return
        act = reply.act if reply.act in labels else next(iter(labels)) if len(labels) == 1 \
            else None
        decided = self._decisions(reply, meanings.get(reply.act), kb)
        if act is None and reply.act in meanings:  # the meaning's values choose the branch
            act = self._branch(action, kb)
        self._apply(self._spec[action], self._actions[action], kb, u, act, decided)

    def _branch(self, action: int, kb: KB) -> str | None:
        """The one act label whose effects' conditions hold now ("here you go" sets
        fareHeard = right: the Confirm(yes) branch), or None."""
        held = {e.act for e, code in zip(self._spec[action], self._actions[action])
                if e.act and code.when is not None and code.when(kb)}
        return held.pop() if len(held) == 1 else None

    def _decisions(self, reply: Reply, meaning: PlayReply | None, kb: KB) -> dict[str, str]:
        """The values the person's reply gives: the act's own parameters, the play section's
        meaning of the act and what the person's side supplied (these two set at once: they
        are the person's mind, e.g. whether their answer was right), and the recognition
        confidence."""
        decided = dict(_named(reply.act))
        index, values = self.compiler.index, self.compiler.values
        given = [(var, self._resolve(text, reply, kb)) for var, text in
                 (meaning.assign if meaning else ())] + list(reply.assignments.items())
        for var, value in given:
            if value in values[index[var]]:
                decided[var] = value
                kb[index[var]] = values[index[var]].index(value)
        if self._confidence:
            decided.setdefault(self._confidence, self._confidence_value(reply.confidence))
        return decided

    def _resolve(self, text: str, reply: Reply, kb: KB) -> str | None:
        ref = re.fullmatch(r"(!?)\{(\w+)\}", text)
        if ref is None:
            return text
        name = ref.group(2)
        if name not in self.compiler.index:
            return reply.slots.get(name)
        i = self.compiler.index[name]
        value = self.compiler.values[i][kb[i]]
        if not ref.group(1):
            return value
        return next((v for v in self.compiler.values[i] if v != value), None)

    def _confidence_value(self, p: float) -> str:
        if self._levels:  # the highest level whose lowest confidence p reaches
            reached = [(low, v) for v, low in self._levels if p >= low]
            return max(reached)[1] if reached else min((low, v) for v, low in self._levels)[1]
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
                if _random(effect):
                    continue  # nothing about the person is drawn at random
            code.apply(kb, u)

    def _abduce(self, effect: Effect, target: str, later: Sequence[Effect], kb: KB,
                act: str) -> str | None:
        """The first value of ``target`` under which a later effect labelled ``act`` applies."""
        conditions: list[Condition] = [e.when for e in later
                                       if e.act == act and target in e.when.variables()]
        if not conditions:
            return None
        i = self.compiler.index[target]
        for value in _candidates(effect, self.compiler.values[i]):
            trial = list(kb)
            trial[i] = self.compiler.values[i].index(value)
            if any((p := self.compiler.predicate(c)) is None or p(trial) for c in conditions):
                return value
        return None


def _takes_one(function: Callable) -> bool:
    """Whether ``function`` takes an argument (``step(task)``; an older ``step()`` does not)."""
    try:
        return bool(inspect.signature(function).parameters)
    except (TypeError, ValueError):
        return False


def _random(effect: Effect) -> bool:
    if isinstance(effect, CopyEffect):
        return effect.p < 1.0
    return isinstance(effect, (ChooseEffect, BetaEffect, UniformEffect))


def _needs(meanings, variables: Collection[str]) -> dict[str, set[str]]:
    """act -> the slots its meaning takes values from (the person must name them)."""
    return {m.act: {t.strip("{}") for _, t in m.assign
                    if t.startswith("{") and t.strip("{}") not in variables} for m in meanings}


def _named(act: str) -> list[tuple[str, str]]:
    """``Confirm(PlayGame=yes)`` → [("PlayGame", "yes")]."""
    return [(m.group(1), m.group(2).strip()) for m in _PARAM.finditer(act)]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
