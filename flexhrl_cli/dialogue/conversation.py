"""The person's side of `flexhrl play`: what the robot says, what the person types, and what it
means (templates, the act recogniser, the question bank, slots, the profile and the session log).

A :class:`TerminalPerson` is the ``Person`` of :mod:`flexhrl_cli.world.human`.  It reads lines
through a callable (the terminal, or a pipe) and writes through another; it never decides what
the robot does.  What it knows about a domain comes from the domain's ``play:`` section: the
roles of its dialogue acts (``acts:``), the words of its slots (``slots:``) and the question bank.

It acts only on what it understood.  A reply that is empty, unintelligible, recognised with low
confidence, not one the system act allows, or an answer that names no choice gets a
clarification (the templates' ``lines: clarify``) and the robot asks again; nothing is made up.
Where only an acknowledgement is expected, Enter and any understood act let the robot go on, and
a request the words alone say is logged as that request and kept for its point.
A whole line "bye", "goodbye", "quit", "exit" or "stop" ends the conversation at any prompt.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from typing import Callable, Collection, Mapping, Sequence

from ..engine.hierarchy import KB
from ..domain.model import Domain
from .nlg import Templates
from .nlu import ActRecogniser, NO_ACT, normalise
from .people import known_name
from .sides import person_side, robot_side
from .ways import MIN_CONFIDENCE, ways_on  # noqa: F401 (MIN_CONFIDENCE: for callers)
from .profile import Profile
from .questionnaire import Session
from .questions import Question
from .understanding import corrected

Uniform = Callable[[], float]
MAX_INPUT = 2000  # characters of a typed line that are looked at
#: Not understood this many times in a row at one point: the robot offers a way on.
WAY_ON_AFTER = 2
#: Empty or not-understood lines in a row after which the conversation ends (and is saved).
MAX_LOST_LINES = 20
#: A request understood where it cannot take effect waits at most this many robot steps.
PENDING_STEPS = 8
#: A whole line of one of these ends the conversation at any prompt (docs/domain-spec.md).
END_WORDS = frozenset({"bye", "goodbye", "good bye", "bye bye", "quit", "exit", "stop"})


class EndOfConversation(Exception):
    """The person ended: said goodbye ("asked"), closed the input, or interrupted (Ctrl-C)."""

    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why  # "asked", "end of input" or "interrupted"


@dataclass
class Reply:
    act: str
    confidence: float
    assignments: dict[str, str] = field(default_factory=dict)  # variable -> value
    slots: dict[str, str] = field(default_factory=dict)        # slot -> value named


def is_end(text: str) -> bool:
    """Whether a typed line asks to end the conversation ("bye", "Goodbye!", "quit" ...)."""
    return normalise(text) in END_WORDS


class TerminalPerson:
    """A person at a terminal, seen through the templates, the recogniser and the play data."""

    def __init__(self, domain: Domain, templates: Templates, recogniser: ActRecogniser,
                 questions: Sequence[Question], profile: Profile, session: Session,
                 read: Callable[[], str | None], write: Callable[[str, str, str], None],
                 u: Uniform) -> None:
        assert domain.play is not None
        play = domain.play
        self.domain = domain
        self.templates, self.recogniser = templates, recogniser
        self.questions = list(questions)
        self.profile = profile
        self.session = session
        self.read, self.write, self.u = read, write, u
        self.answer_variable = play.answer_variable
        self.roles = {role: frozenset(acts) for role, acts in play.acts}
        self.slots = {s.name: s for s in play.slots}
        self._said_as = {v: s.name for s in play.slots for v in s.variables}  # variable -> slot
        self._slot_words = [w for s in play.slots for _, ws in s.words for w in ws]
        self.index = {v.name: i for i, v in enumerate(domain.variables)}
        self.name = _display(profile.name) if profile.returning else ""
        self.question: Question | None = None  # the bank question the robot asked
        self.closed = True                     # ... and whether it is settled
        self.named: list[int] = []             # choices the person named for it
        self.tries = 0                         # wrong answers and "I don't know"s for it
        self.their_question = ""               # the question the person asked
        self.their_choices: list[str] = []
        self.their_answer = ""                 # the right answer to it, as they said it
        self.ruled_out: set[str] = set()       # the robot's picks the person said were wrong
        self.choice = ""  # the choice last named: the person's answer or the robot's pick
        self.answered = 0  # bank questions settled this session (answered, or given up on)
        self.right = 0
        self.last_line = ""  # what the robot said last (said again on a repeat request)
        self.lost = 0  # lines in a row the robot could not use
        self.pending, self.pending_steps = "", 0  # a request to be done at its point
        self.pending_slots: dict[str, str] = {}
        self._later_acts = self.roles.get("later", frozenset())
        self._anywhere = self.roles.get("anywhere", frozenset())  # understood at any point
        self._alone = 2.0 if play.words_alone is None else play.words_alone  # none: never
        self._system_acts = frozenset(a.name for a in domain.actions)
        self._labels = {a.name: {e.act for e in a.effects if e.act} for a in domain.actions}
        self._examples = {a.name: [(e.act, e.user.rstrip(".!?")) for e in a.effects if e.act
                                   and e.user and not set("{[") & set(e.user)]
                          for a in domain.actions}  # what a person may say after each act
        # who the person is: ``lookup(name)`` reads a known person's profile (play sets it);
        # a returning person's profile replaces ``profile`` (``before``: as it was read)
        self.lookup: Callable[[str], Profile] | None = None
        self.namesake: Callable[[str], str] = lambda name: name
        self.before: Profile | None = None
        self.checked = ""  # the name last looked up
        self.profile_problem = ""  # why a profile could not be read (then it is left alone)
        self.welcome = profile.returning  # greet as returning
        self.filed_as = ""  # a namesake's own name for filing

    # -- what the robot says ------------------------------------------------------------------
    def _value(self, kb: KB, name: str) -> str:
        i = self.index[name]
        value = self.domain.variables[i].values[kb[i]]
        slot = self.slots.get(self._said_as.get(name, ""))
        if slot is not None:
            return dict(slot.words).get(value, (value,))[0]
        return value

    def narrate(self, action: str, task: str, before: KB, after: KB,
                meant: KB | None = None) -> None:
        """The robot's own act, told once done: ``{Var}`` as it was, ``{now_Var}`` as it is,
        only when it went otherwise ``{meant_Var}`` as meant ("[meant to head west from 6,1 to
        5,1, but slipped: now at 7,1]"), only when it changed nothing ``{still_Var}``."""
        self.speak(action, task, before, now=after, still=list(after) == list(before),
                   meant=meant if meant is not None and list(meant) != list(after) else None)

    def speak(self, action: str, task: str, kb: KB, now: KB | None = None,
              meant: KB | None = None, still: bool = False) -> None:
        if self._announce:  # a request kept at a go-on point, not done at once: "will do"
            self._announce = False
            self.say(self.line("later", {"said": ""}), "Later", task, again=False)
        variations = self.templates.variations.get(action, ())
        asks = bool(self.questions) and any("{question}" in v for v in variations)
        again = asks and not self.closed and action == self._asked_by  # the same question
        if asks and self.closed:
            self._next_question()
            self._asked_by = action
        if self.their_question and any("{choice}" in v for v in variations):
            self._pick()  # the robot answers the person's question
        q = self.question
        values: dict[str, str] = {v.name: self._value(kb, v.name) for v in self.domain.variables}
        for prefix, state in (("now_", now), ("meant_", meant), ("still_", now if still else None)):
            if state is not None:
                values.update({prefix + v.name: self._value(state, v.name)
                               for v in self.domain.variables})
        values.update({"name": self.name, "choice": self.choice,
                       "score": f"{self.right} out of {self.answered}" if self.answered else ""})
        if self.their_question:  # the person's own question, choices and answer
            values.update({"question": self.their_question, "answer": self.their_answer,
                           "choices": ", ".join(self.their_choices)})
        elif q is not None:
            values.update({"question": q.text, "answer": q.correct,
                           "choices": ", ".join(f"{i + 1} {c}" for i, c in
                                                enumerate(q.choices))})
            wrong = [c for i, c in enumerate(q.choices) if i != q.answer and i not in self.named]
            if wrong:
                values["wrong"] = wrong[int(self.u() * len(wrong))]
        values = {k: v for k, v in values.items() if v}  # a variation needing a missing one
        state = {v.name: v.values[kb[i]] for i, v in enumerate(self.domain.variables)}
        text = self.templates.say(action, values, self.u, state)  # is not said
        if self.welcome and action in self.roles.get("meet", ()):  # met before: not "nice to
            text = self.line("welcome_back")                          # meet you"
        if again and not self.their_question:  # not as a new one ("Try this one: ...")
            text = self.templates.line("ask_again", values, self.u)
        if q is not None and "{answer}" in " ".join(variations):
            self.answered += not self.closed and not self.named  # given up on: it counts too
            self.closed = True  # the answer was said: the next question is a new one
        self.say(text, action, task)
        if asks and q is not None and not self.their_question:  # said again: as the same one
            self.last_line = self.line("ask_again", values)

    def said_run(self, text: str) -> int:
        """How many times in a row the robot's last lines were ``text``."""
        text = text[:1].upper() + text[1:]
        run = 0
        for turn in reversed(self.session.log):
            if turn.speaker != "robot":
                continue
            if turn.text != text:
                break
            run += 1
        return run

    def say(self, text: str, act: str, task: str, again: bool = True) -> None:
        text = text[:1].upper() + text[1:]  # "the blue stand, is that right?" starts a sentence
        self.write("robot", text, act)
        self.session.add_turn("robot", text, act, task)
        if again:
            self.last_line = text

    def line(self, key: str, values: Mapping[str, str] | None = None, after: str = "") -> str:
        """One of the templates' own lines (``lines: clarify``, ``closing`` ...)."""
        return self.templates.line(key, {"name": self.name or "friend", **(values or {})}, self.u,
                                   after)

    def _next_question(self) -> None:
        fresh = self.profile.unseen(self.questions) or self.questions
        draw = int(self.u() * len(fresh)) + self._spread()
        self.question = fresh[draw % len(fresh)]
        self.profile.record_asked(self.question)
        self.closed, self.named, self.tries, self.choice = False, [], 0, ""
        self.their_question, self.their_choices, self.their_answer = "", [], ""

    def _spread(self) -> int:
        """Where this person starts in the bank: new players do not all get the same first
        question (from their name, else from the guests' count; reproducible either way)."""
        if not self.name:
            return self.guest_spread
        return int(hashlib.sha256(" ".join(self.name.split()).casefold().encode()).hexdigest()[:8],
                   16)

    guest_spread = 0

    def _pick(self) -> None:
        """The robot's answer to the person's question: a choice they read out, never one they
        said was wrong, and the same one while it stands."""
        left = [c for c in self.their_choices if c not in self.ruled_out]
        if self.choice in left:
            return
        self.choice = left[int(self.u() * len(left))] if left else ""

    # -- what the person says -----------------------------------------------------------------
    def _read(self) -> str:
        try:
            line = self.read()
        except KeyboardInterrupt:
            raise EndOfConversation("interrupted") from None
        if line is None:
            raise EndOfConversation("end of input")
        text = line.strip()[:MAX_INPUT]
        if is_end(text):
            self.session.add_turn("user", text, "End", "")
            raise EndOfConversation("asked")
        return text

    def reply(self, action: str, task: str, kb: KB, allowed: Collection[str] | None = None,
              needs: Mapping[str, Collection[str]] | None = None,
              expects: Collection[str] = (), deferred: Collection[str] = ()) -> Reply:
        """The person's understood answer to ``action``; asks again until there is one.

        ``allowed``: the acts that have a meaning here (``None``: any understood act);
        ``needs``: act -> slots it must name ("to the station" names the destination);
        ``expects``: the acts the system act's effects carry (an empty line is the
        ``acknowledge`` act where that is the one expected); ``deferred``: acts that can take
        effect only once the subtask in focus ends (strict control).  After ``WAY_ON_AFTER``
        clarifications the robot offers a way on; after ``MAX_LOST_LINES`` lines in a row that
        it could not use, the conversation ends (and is saved).
        """
        failures = 0
        go_on = self._acknowledged(expects)
        while True:
            text = self._read()
            if not text and go_on:
                self.session.add_turn("user", text, go_on, task)  # Enter: "go on"
                self.lost = 0
                return Reply(go_on, 1.0)
            reply = self.understand(text, action, task, allowed, needs or {}, expects, deferred)
            if reply is not None:
                self.lost = 0
                self._announce = self._kept  # said unless the next point does it at once
                if self._not_now and reply.act == go_on:
                    self.say(self.line("not_now", {"said": ""}), "NotNow", task, again=False)
                if self._later:  # kept, or not possible at all: said before the robot goes on
                    self._tell_later({"said": ""}, task)
                if reply.act in self.roles.get("name", ()) and self.name:
                    self._known_name(task)
                return reply
            if self._repeat_asked:
                self.say(self.line("repeat", {"said": self.last_line}), "Repeat", task,
                         again=False)
                continue
            self.lost += 1  # (also a request said over and over: the conversation ends)
            if self.lost >= MAX_LOST_LINES:
                raise EndOfConversation("nothing understood")
            way = "go_on" if go_on else "way_on"
            if self._later:  # understood: done later, or why not (never "not understood")
                kinds, self._later = [self._later, way], ""
            else:
                failures += 1
                kinds = [way, "clarify"] if failures > WAY_ON_AFTER else ["clarify", way]
            for kind in kinds:  # never one line four times in a row: then the other kind
                text = self.line(kind, {"said": self.last_line,
                                        "options": self._ways_on(allowed, action, task)},
                                 self._later_act if kind in _LATER else action)
                if self.said_run(text) < 3:
                    break
            self.say(text, _OWN[kind], task, again=False)

    def _acknowledged(self, expects: Collection[str]) -> str:
        """The act a point expecting only acknowledgements expects, else "": Enter is it there,
        and any understood act is taken for it (docs/domain-spec.md, "go-on points")."""
        ack = self.roles.get("acknowledge", frozenset())
        return min(expects) if expects and set(expects) <= ack else ""

    def _ways_on(self, allowed: Collection[str] | None, action: str = "", task: str = "") -> str:
        return ways_on(self, allowed, action, task)

    def interject(self, action: str, task: str, kb: KB, allowed: Collection[str],
                  needs: Mapping[str, Collection[str]],
                  deferred: Collection[str] = ()) -> Reply | None:
        """A turn between system steps: an empty line lets the system go on; an act of
        ``deferred`` is kept or declined, and said so (strict control)."""
        if not self._hinted:  # the first time, say how
            self._hinted = True
            self.say(self.line("interject"), "Interject", task, again=False)
        text = self._read()
        if not text:
            return None
        reply = self.understand(text, action, task, allowed, needs, (), deferred)
        if self._later:
            self._tell_later({"said": ""}, task)
        elif reply is None:
            self.say(self.line("clarify", {"said": ""}), "Clarify", task, again=False)
        return reply

    def understand(self, text: str, action: str, task: str, allowed: Collection[str] | None,
                   needs: Mapping[str, Collection[str]],
                   expects: Collection[str] = (), deferred: Collection[str] = ()) -> Reply | None:
        """What ``text`` means after ``action``, or ``None`` if it was not understood.

        The turn is logged with the act only when it was understood ("None" otherwise); a
        self-correction ("actually X", "no wait, X") means what follows it.  A request that
        cannot take effect here but names a later step of the robot's is kept (``pending``)
        and done at the next point where it can; the robot says so (``lines: later``), or, when
        no such point can come, why not (``lines: cannot``).  Under strict control an act that
        would need the subtask in focus to end (``deferred``) is kept until it has ended
        (``lines: not_yet``), or declined the same way.
        """
        self._repeat_asked, self._later, self._kept, self._not_now = False, "", False, False
        meant = corrected(text)
        reply, act = self._meaning(meant, action, task, allowed, needs, expects, deferred)
        self.session.add_turn("user", text, act if reply is not None or self._repeat_asked
                              or self._later else NO_ACT, task)  # understood, if kept
        return reply

    def _meaning(self, text: str, action: str, task: str, allowed: Collection[str] | None,
                 needs: Mapping[str, Collection[str]], expects: Collection[str],
                 deferred: Collection[str] = ()) -> tuple[Reply | None, str]:
        q = self.question if not self.closed else None
        choices = (*q.choices, *self._slot_words) if q else tuple(self._slot_words)
        names = (self.name,) if self.name else ()
        act, p = self.recogniser.recognise(text, action, task, names=names, choices=choices)
        go_on = self._acknowledged(expects)
        if go_on and act in expects:  # the context expects only "go on": what do the words say?
            alone, p_alone = self.recogniser.recognise(text, names=names, choices=choices)
            if alone in self._later_acts | self.roles.get("repeat", frozenset()) and \
                    p_alone >= MIN_CONFIDENCE or alone not in (*expects, NO_ACT) and \
                    p_alone >= self._alone:  # a request (kept), "say that again", another act
                act, p, self._not_now = alone, p_alone, True
        if (act == NO_ACT or p < MIN_CONFIDENCE) and self._anywhere:  # said at any point?
            alone, p_alone = self.recogniser.recognise(text, names=names, choices=choices)
            if alone in self._anywhere and p_alone >= MIN_CONFIDENCE:
                act, p = alone, p_alone  # the words alone say it; the context never saw it here
        if act in self.roles.get("repeat", ()) and (allowed is None or act not in allowed):
            self._repeat_asked = True  # the domain gives it no meaning: the robot says it again
            return None, act
        if act == NO_ACT or p < MIN_CONFIDENCE:
            return None, act
        if act in deferred:  # strict: only once the subtask in focus has ended, if ever
            self._keep(act, text, "not_yet", held=task)
            return None, act
        later = act in self._later_acts and act != action
        taken = bool(go_on) and allowed is not None and act not in allowed
        if taken:  # understood where only "go on" is expected: it is that (a request is kept)
            allowed = None
        if allowed is not None and act not in allowed:
            if later:  # understood, but it can only be done later: it is, and the robot says so
                self._keep(act, text, "later")
            elif act in self._anywhere:  # understood, and nothing can do it here: why not
                self._later, self._later_act = "cannot", act
            return None, act
        reply = Reply(act, p, slots=self._slots(text))
        if any(s not in reply.slots for s in needs.get(act, ())):
            return None, act
        if not self._robot_side(act, text, reply) or not self._person_side(act, text):
            return None, act
        # kept for later: what this point took without its meaning (any act where one was
        # expected), a request for a system act of its name ("let me ask you" at "Another
        # round?"), or the rest of a correction ("No, the red one": the place, for the re-ask)
        later = later and (act in self._system_acts or allowed is None and act not in expects
                           or act not in self._labels[action])  # a `replies:` meaning here
        if later and taken and not self.can_come(act):  # kept for no point: why not
            later, self._later = False, "cannot"
            self._later_act = act
        rest = act.split("+", 1)[1] if "+" in act else ""
        if later or rest in self._later_acts:
            self.pending, self.pending_steps = act if later else rest, PENDING_STEPS
            self.pending_slots, self.pending_held = dict(reply.slots), ""
        if taken:  # a `not_now` act the words alone say, of no use here nor kept: why not
            reply.act, self._kept = go_on, later
            self._not_now = self._not_now and not later and act in self.roles.get("not_now", ())
        return reply, act

    def take_pending(self, acts: Collection[str], choosing: bool = False) -> Reply | None:
        """The reply to one of ``acts`` that the person gave earlier: the act they asked for
        (the same act, or one with the same ``Var=value`` parameters: "SwitchRole(Asker=user)"
        answers "Provide(Asker=user)"), with the slots they named; it is then done, but a
        request named after a system act that a reply point took as it is (not ``choosing``
        the system act) is kept for that act ("let me ask you", kept while the strict robot
        finished its round: yes to "Another round?", and the robot switches)."""
        want = _params(self.pending)
        for act in sorted(acts):
            if self.pending and (act == self.pending or (want and _params(act) == want)):
                keep = not choosing and act == self.pending and act in self._system_acts
                slots, waited = dict(self.pending_slots), self._waited == self.pending
                if waited and f"taken {self.pending}" in self.templates.lines:  # "As you asked"
                    self.say(self.line("taken", {"said": ""}, self.pending), "Later", "",
                             again=False)
                self._waited = ""
                if not keep:
                    self.pending = ""
                self._announce = False
                return Reply(act, 1.0, slots=slots)
        return None

    def _keep(self, act: str, text: str, kind: str, held: str = "") -> None:
        """Keep ``act`` for its next point (``held``: not before subtask ``held`` has ended),
        if one can come; the robot then says ``kind`` ("later", "not_yet"), else "cannot"."""
        self._later, self._later_act = kind, act
        if not self.can_come(act):
            self._later = "cannot"
            return
        self.pending, self.pending_steps, self.pending_held = act, PENDING_STEPS, held
        self.pending_slots, self._waited = self._slots(text), act if held else ""

    def _tell_later(self, values: Mapping[str, str], task: str) -> None:
        """The robot says that the request will be done later, or why it cannot be (the
        templates' ``"LINE ACT"`` for the person's act, else the line)."""
        kind, self._later = self._later, ""
        self.say(self.line(kind, values, self._later_act), _OWN[kind], task, again=False)

    def step(self, task: str = "") -> None:
        """A robot step passed: an old request that never found its point is dropped (one
        held for the end of a subtask ages only once another subtask is in focus)."""
        if self.pending and self.pending_held:  # its wait starts once that subtask ended
            if task != self.pending_held:
                self.pending_held, self.pending_steps = "", PENDING_STEPS
            return
        if self.pending:
            self.pending_steps -= 1
            if self.pending_steps <= 0:
                self.pending = ""

    def _robot_side(self, act: str, text: str, reply: Reply) -> bool:
        return robot_side(self, act, text, reply)

    def _person_side(self, act: str, text: str) -> bool:
        return person_side(self, act, text)

    # -- who the person is --------------------------------------------------------------------
    def _known_name(self, task: str) -> None:
        known_name(self, task)

    _repeat_asked = _kept = _announce = _hinted = _not_now = False
    # the line a kept request gets and for which act; the subtask it waits for; what waited
    _later = _later_act = pending_held = _waited = ""
    can_come: Callable[[str], bool] = staticmethod(lambda act: True)  # the world sets it
    _asked_by = ""  # the act that said the bank question in play (said again: lines ask_again)

    def _slots(self, text: str) -> dict[str, str]:
        """slot -> the value whose words ``text`` names (only when exactly one is named)."""
        norm = " " + normalise(text) + " "
        found = {}
        for slot in self.slots.values():
            hits = {value for value, words in slot.words
                    if any(f" {normalise(w)} " in norm for w in words)}
            if len(hits) == 1:
                found[slot.name] = hits.pop()
        return found


_LATER = ("later", "not_yet", "cannot")  # lines about a kept request: "LINE ACT" is per act
_OWN = {"later": "Later", "not_yet": "Later", "cannot": "NotNow", "way_on": "WayOn",
        "go_on": "WayOn", "clarify": "Clarify"}


def _params(act: str) -> frozenset[tuple[str, str]]:
    return frozenset(re.findall(r"([A-Za-z_][\w\-]*)=([^,()]+)", act))


def _display(name: str) -> str:
    return name.title() if name.islower() else name
