"""The person's side of `flexhrl play`: what the robot says, what the person types, and what it
means (templates, the act recogniser, the question bank, slots, the profile and the session log).

A :class:`TerminalPerson` is the ``Person`` of :mod:`flexhrl_cli.world.human`.  It reads lines
through a callable (the terminal, or a pipe) and writes through another; it never decides what
the robot does.  What it knows about a domain comes from the domain's ``play:`` section: the
roles of its dialogue acts (``acts:``), the words of its slots (``slots:``) and the question bank.

It acts only on what it understood.  A reply that is empty, unintelligible, recognised with low
confidence, not one the system act allows, or an answer that names no choice gets a
clarification (the templates' ``lines: clarify``) and the robot asks again; nothing is made up.
A whole line "bye", "goodbye", "quit", "exit" or "stop" ends the conversation at any prompt.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Callable, Collection, Mapping, Sequence

from ..engine.hierarchy import KB
from ..domain.model import Domain
from .nlg import Templates
from .nlu import ActRecogniser, NO_ACT, extract_name, normalise
from .profile import Profile
from .questionnaire import Session
from .questions import Question, match_choice

Uniform = Callable[[], float]
MAX_INPUT = 2000  # characters of a typed line that are looked at
MIN_CONFIDENCE = 0.5  # below this, a recognised act is not acted on: the robot asks again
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
        self.templates = templates
        self.recogniser = recogniser
        self.questions = list(questions)
        self.profile = profile
        self.session = session
        self.read = read
        self.write = write
        self.u = u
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
        self.answered = 0  # bank questions the person answered this session, and got right
        self.right = 0
        self.last_line = ""  # what the robot said last (said again on a repeat request)

    # -- what the robot says ------------------------------------------------------------------
    def _value(self, kb: KB, name: str) -> str:
        i = self.index[name]
        value = self.domain.variables[i].values[kb[i]]
        slot = self.slots.get(self._said_as.get(name, ""))
        if slot is not None:
            return dict(slot.words).get(value, (value,))[0]
        return value

    def speak(self, action: str, task: str, kb: KB) -> None:
        variations = self.templates.variations.get(action, ())
        if self.questions and any("{question}" in v for v in variations) and self.closed:
            self._next_question()
        if self.their_question and any("{choice}" in v for v in variations):
            self._pick()  # the robot answers the person's question
        q = self.question
        values: dict[str, str] = {v.name: self._value(kb, v.name) for v in self.domain.variables}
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
        text = self.templates.say(action, values, self.u)  # is not said
        if q is not None and "{answer}" in " ".join(variations):
            self.closed = True  # the answer was said: the next question is a new one
        self.say(text, action, task)

    def say(self, text: str, act: str, task: str, again: bool = True) -> None:
        text = text[:1].upper() + text[1:]  # "the blue stand, is that right?" starts a sentence
        self.write("robot", text, act)
        self.session.add_turn("robot", text, act, task)
        if again:
            self.last_line = text

    def line(self, key: str, values: Mapping[str, str] | None = None) -> str:
        """One of the templates' own lines (``lines: clarify``, ``closing`` ...)."""
        return self.templates.line(key, {"name": self.name or "friend", **(values or {})}, self.u)

    def _next_question(self) -> None:
        fresh = self.profile.unseen(self.questions) or self.questions
        self.question = fresh[int(self.u() * len(fresh))]
        self.profile.record_asked(self.question)
        self.closed, self.named, self.tries, self.choice = False, [], 0, ""
        self.their_question, self.their_choices, self.their_answer = "", [], ""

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
              needs: Mapping[str, Collection[str]] | None = None) -> Reply:
        """The person's understood answer to ``action``; asks again until there is one.

        ``allowed``: the acts that have a meaning here (``None``: any understood act);
        ``needs``: act -> slots it must name ("to the station" names the destination).
        """
        while True:
            text = self._read()
            reply = self.understand(text, action, task, allowed, needs or {})
            if reply is not None:
                return reply
            if reply is None and self._repeat_asked:
                self.say(self.line("repeat", {"said": self.last_line}), "Repeat", task,
                         again=False)
            else:
                self.say(self.line("clarify", {"said": self.last_line}), "Clarify", task,
                         again=False)

    def interject(self, action: str, task: str, kb: KB, allowed: Collection[str],
                  needs: Mapping[str, Collection[str]]) -> Reply | None:
        """A turn between system steps: an empty line lets the system go on."""
        if not self._hinted:  # the first time, say how
            self._hinted = True
            self.say(self.line("interject"), "Interject", task, again=False)
        text = self._read()
        if not text:
            return None
        reply = self.understand(text, action, task, allowed, needs)
        if reply is None:
            self.say(self.line("clarify", {"said": ""}), "Clarify", task, again=False)
        return reply

    def understand(self, text: str, action: str, task: str, allowed: Collection[str] | None,
                   needs: Mapping[str, Collection[str]]) -> Reply | None:
        """What ``text`` means after ``action``, or ``None`` if it was not understood."""
        self._repeat_asked = False
        q = self.question if not self.closed else None
        choices = (*q.choices, *self._slot_words) if q else tuple(self._slot_words)
        names = (self.name,) if self.name else ()
        act, p = self.recogniser.recognise(text, action, task, names=names, choices=choices)
        self.session.add_turn("user", text, act, task)
        if act in self.roles.get("repeat", ()) and (allowed is None or act not in allowed):
            self._repeat_asked = True  # the domain gives it no meaning: the robot says it again
            return None
        if act == NO_ACT or p < MIN_CONFIDENCE or (allowed is not None and act not in allowed):
            return None
        reply = Reply(act, p, slots=self._slots(text))
        if any(s not in reply.slots for s in needs.get(act, ())):
            return None
        if not self._robot_side(act, text, reply) or not self._person_side(act, text):
            return None
        return reply

    def _robot_side(self, act: str, text: str, reply: Reply) -> bool:
        """The person's name, answer or "don't know" to the robot's question; False when the
        name or the answer cannot be placed (the act is then not understood)."""
        if act in self.roles.get("name", ()):
            name = extract_name(text)
            if not name:
                return False
            self.name = name
        if act in self.roles.get("answer", ()) and self.question is not None and \
                self.answer_variable and not self.closed:
            chosen = _match(self.question, text)
            if chosen is None:  # an answer the robot cannot place: it is not judged
                return False
            right = chosen == self.question.answer
            self.choice = self.question.choices[chosen]
            self.named.append(chosen)
            reply.assignments[self.answer_variable] = "yes" if right else "no"
            self.profile.record_answer(self.question, right)
            self.answered += len(self.named) == 1  # questions answered, and answered right
            self.right += int(right)
            self.tries += not right
            self.closed = right
        if act in self.roles.get("dont_know", ()):
            self.tries += 1
        return True

    def _person_side(self, act: str, text: str) -> bool:
        """The person's own question, its choices, their answer to it, a ruled-out choice, a
        role switch; False when which of their choices is right is not clear."""
        if act in self.roles.get("question", ()):
            self.their_question, self.their_choices = _their_question(text), _choices(text)
            self.ruled_out, self.choice, self.closed, self.their_answer = set(), "", True, ""
        if act in self.roles.get("answers", ()):
            self.their_choices = _choices(text) or self.their_choices
        if act in self.roles.get("their_answer", ()):
            named = [c for c in self.their_choices if normalise(c) and
                     f" {normalise(c)} " in f" {normalise(text)} "]
            if len(named) != 1 and self.their_choices:
                return False  # which of their choices is right is not clear: ask again
            self.their_answer = named[0] if named else text
        if act in self.roles.get("wrong", ()) and self.choice:
            self.ruled_out.add(self.choice)
        if act in self.roles.get("switch", ()):
            self.profile.record_role_switch()
        return True

    _repeat_asked = False
    _hinted = False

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


_FILLERS = re.compile(r"^(?:(?:hmm+|um+|uh+|er+|well|so|ok(?:ay)?|i think|i guess|maybe|"
                      r"perhaps|it'?s|it is|is it)[\s,.!?]+)+", re.I)


def _match(question: Question, text: str) -> int | None:
    """``match_choice``, also after fillers ("hmm, number two") and in any one phrase."""
    for candidate in (text, _FILLERS.sub("", text.strip()),
                      *re.split(r"[,;.!?]|\bplease\b", text)):
        candidate = _FILLERS.sub("", candidate.strip()).strip()
        if candidate:
            chosen = match_choice(question, candidate)
            if chosen is not None:
                return chosen
    return None


def _display(name: str) -> str:
    return name.title() if name.islower() else name


def _their_question(text: str) -> str:
    """The question of "What is ...? 1 Paris, 2 Rome or 3 Madrid": up to its question mark."""
    head, mark, _ = text.partition("?")
    return head + mark if mark else text


def _choices(text: str) -> list[str]:
    """Choices read out by a person: "1 condensation, 2 ice, 3 steam" or "ice, steam or fog"
    (after the question, when the text holds one)."""
    if "?" in text.rstrip("? "):
        text = text.rsplit("?", 1)[1]
    parts = re.split(r"\s*(?:\b\d+[.)]?\s+|,|;|\bor\b)\s*", text)
    parts = [p.strip(" .?!:") for p in parts if p and p.strip(" .?!:")]
    if parts and re.search(r"choices?|options?", parts[0], re.I):
        parts = parts[1:]
    return [p for p in parts if len(p) <= 80][:6] if len(parts) >= 2 else []
