"""The person's side of `flexhrl play`: what the robot says, what the person types, and what it
means (templates, the act recogniser, the question bank, the profile and the session log).

A :class:`TerminalPerson` is the ``Person`` of :mod:`flexhrl_cli.world.human`.  It reads lines
through a callable (the terminal, or a pipe) and writes through another; it never decides what
the robot does.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Callable, Sequence

from ..engine.hierarchy import KB
from ..spec.model import Domain
from .nlg import Templates
from .nlu import ActRecogniser, extract_name
from .profile import Profile
from .questionnaire import Session
from .questions import Question, match_choice

Uniform = Callable[[], float]
MAX_INPUT = 2000  # characters of a typed line that are looked at
ANSWER_ACTS = ("Provide(Answer)",)
NAME_ACTS = ("Provide(Name)", "Confirm(no)+Provide(Name)")
SWITCH_ACTS = ("SwitchRole(Asker=user)", "SwitchRole(Asker=robot)")


class EndOfConversation(Exception):
    """The person closed the input (end of file) or interrupted (Ctrl-C)."""

    def __init__(self, interrupted: bool) -> None:
        super().__init__("interrupted" if interrupted else "end of input")
        self.interrupted = interrupted


@dataclass
class Reply:
    act: str
    confidence: float
    assignments: dict[str, str] = field(default_factory=dict)


class TerminalPerson:
    """A person at a terminal, seen through the templates, the recogniser and the bank."""

    def __init__(self, domain: Domain, templates: Templates, recogniser: ActRecogniser,
                 questions: Sequence[Question], profile: Profile, session: Session,
                 read: Callable[[], str | None], write: Callable[[str, str, str], None],
                 u: Uniform) -> None:
        self.domain = domain
        self.templates = templates
        self.recogniser = recogniser
        self.questions = list(questions)
        self.profile = profile
        self.session = session
        self.read = read
        self.write = write
        self.u = u
        self.answer_variable = domain.play.answer_variable if domain.play else None
        self.index = {v.name: i for i, v in enumerate(domain.variables)}
        self.name = _display(profile.name) if profile.returning else ""
        self.question: Question | None = None  # the bank question the robot asked
        self.their_question = ""               # the question the person asked
        self.their_choices: list[str] = []
        self._last_action = ""
        self.answered = 0  # bank questions the person answered this session, and right
        self.right = 0
        self.choice = ""  # the last choice named: the person's answer or the robot's pick

    # -- what the robot says ------------------------------------------------------------------
    def _value(self, kb: KB, name: str) -> str:
        i = self.index.get(name)
        return self.domain.variables[i].values[kb[i]] if i is not None else ""

    def speak(self, action: str, task: str, kb: KB) -> None:
        variations = self.templates.variations.get(action, ())
        if any("{question}" in v for v in variations):
            self._next_question()
        if task != "RobotAsks" and any("{choice}" in v for v in variations) and \
                self.their_choices and action != self._last_action:
            self.choice = self.their_choices[int(self.u() * len(self.their_choices))]
        self._last_action = action
        q = self.question
        values = {
            "name": self.name or "friend",
            "question": q.text if q else "",
            "choices": ", ".join(f"{i + 1} {c}" for i, c in enumerate(q.choices)) if q else "",
            "answer": q.correct if q else "",
            "choice": self.choice or "number two",
            "right": self._value(kb, "right"), "asked": self._value(kb, "asked"),
            "rounds": self._value(kb, "rounds"),
            "score": f"{self._value(kb, 'right')} out of {self._value(kb, 'asked')}",
        }
        text = self.templates.say(action, values, self.u)
        self.write("robot", text, action)
        self.session.add_turn("robot", text, action, task)

    def _next_question(self) -> None:
        fresh = self.profile.unseen(self.questions) or self.questions
        self.question = fresh[int(self.u() * len(fresh))]
        self.profile.record_asked(self.question)

    # -- what the person says -----------------------------------------------------------------
    def reply(self, action: str, task: str, kb: KB) -> Reply:
        try:
            line = self.read()
        except KeyboardInterrupt:
            raise EndOfConversation(True) from None
        if line is None:
            raise EndOfConversation(False)
        text = line.strip()[:MAX_INPUT]
        choices = self.question.choices if self.question else ()
        act, p = self.recogniser.recognise(text, action, task, names=(self.name,) if self.name
                                           else (), choices=choices)
        self.session.add_turn("user", text, act, task)
        reply = Reply(act, p)
        if act in NAME_ACTS:
            name = extract_name(text)
            if name:
                self.name = name
        if act in ANSWER_ACTS and self.question is not None and self.answer_variable:
            chosen = _match(self.question, text)
            if chosen is None:  # an answer the robot cannot place: it is not judged
                return Reply("None", p)
            right = chosen == self.question.answer
            self.choice = self.question.choices[chosen]
            reply.assignments[self.answer_variable] = "yes" if right else "no"
            self.profile.record_answer(self.question, right)
            self.answered += 1
            self.right += int(right)
        if act in ("Provide(Question)", "Provide(Question+Answers)"):
            self.their_question = text
            self.their_choices = _choices(text)
        if act == "Provide(Answers)":
            self.their_choices = _choices(text) or self.their_choices
        if act in SWITCH_ACTS:
            self.profile.record_role_switch()
        return reply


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


def _choices(text: str) -> list[str]:
    """Choices read out by a person: "1 condensation, 2 ice, 3 steam" or "ice, steam or fog"."""
    parts = re.split(r"\s*(?:\b\d+[.)]?\s+|,|;|\bor\b)\s*", text)
    parts = [p.strip(" .?!:") for p in parts if p and p.strip(" .?!:")]
    if parts and re.search(r"choices?|options?", parts[0], re.I):
        parts = parts[1:]
    return [p for p in parts if len(p) <= 80][:6] if len(parts) >= 2 else []
