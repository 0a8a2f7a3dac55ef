"""Whole conversations typed into `flexhrl play` on standard input (issue 10), continued: the
taxi, and what the world does with a reply (split from test_play_stdin.py)."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.questions import load_questions  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402

from flexhrl_cli.dialogue.profile import Profile  # noqa: E402

from .test_play_stdin import (ASKS, MOVES, OWN_LINES, QUIZ, TAXI, Person, quiz,  # noqa: F401
                              quiz_answers, robot, run, taxi, typed)

# -- 7. the taxi ------------------------------------------------------------------------------
PLACES = ["the red stand", "the green stand", "the blue stand", "the yellow stand"]


def passenger(change_at: int = 2):
    """Greets, names a stand other than where they wait, and changes their mind on the
    ``change_at``-th turn they get while the taxi drives with them; then pays."""
    state = {"turns": 0, "went": [], "hello": ""}

    def destination(p):
        choice = next(x for x in PLACES if x not in state["hello"] and x not in state["went"])
        state["went"].append(choice)
        return f"to {choice} please"

    def greet(p):
        state["hello"] = p.text
        return "hello"

    def drive(p):
        state["turns"] += 1
        if state["turns"] == change_at:
            choice = next(x for x in PLACES if x not in state["hello"] and x not in
                          state["went"])
            state["went"].append(choice)
            return f"actually, take me to {choice} instead"
        return ""

    answers = {"hello": greet, "askDestination": destination,
               "rejectDestination": destination, "confirmDestination": "yes",
               "askPayment": "here you go", "rejectPayment": "here you go",
               "confirmPayment": "yes", "Interject": drive}
    answers.update({m: drive for m in MOVES})
    return Person(answers, last=None), state


def test_the_taxi_end_to_end_with_a_change_of_destination_under_flexible_control(taxi,
                                                                                  tmp_path):
    person, state = passenger()
    result, output, saved = typed(taxi, "flexible", tmp_path, person, domain_file=TAXI,
                                  user="Kofi")
    assert result.ended == "goodbye"
    log = saved["log"]
    change = next(i for i, t in enumerate(log) if t["act"] == "ChangeDestination")
    after = [t["act"] for t in robot(log[change + 1:]) if t["act"] not in OWN_LINES]
    assert after[0] == "confirmDestination"  # G: the taxi attends to the new place at once
    new_place = state["went"][1]
    assert new_place in log[change + 1]["text"] or new_place in " ".join(
        t["text"] for t in log[change + 1:change + 4])
    out = next(t for t in log if t["act"] == "putdown")
    assert new_place in out["text"]  # and lets the passenger out there
    assert "TAXI:" in output and "lets you out" in output
    assert [t["act"] for t in robot(log) if t["act"] not in OWN_LINES][-1] == "bye"


def test_the_taxi_under_strict_control_drives_on_after_a_change(taxi, tmp_path):
    person, state = passenger()
    result, _, saved = typed(taxi, "strict", tmp_path, person, domain_file=TAXI, user="Kofi")
    log = saved["log"]
    change = next(i for i, t in enumerate(log) if t["act"] == "ChangeDestination")
    after = [t["act"] for t in robot(log[change + 1:]) if t["act"] not in OWN_LINES]
    assert after[0] in MOVES | {"putdown"}  # G is ignored: the subtask goes on


def test_taxi_gibberish_gets_a_clarification_and_nothing_is_drawn(taxi, tmp_path):
    person, _ = passenger()
    person.answers["askDestination"] = ["asdf qwerty", "to the blue stand please",
                                        "to the red stand please"]
    result = run(taxi, "flexible", tmp_path, person)
    log = result.session.log
    at = next(i for i, t in enumerate(log) if t.text == "asdf qwerty")
    assert log[at + 1].act == "Clarify"


def test_a_right_answer_after_the_question_is_said_again_is_judged_right(quiz, tmp_path):
    bank = load_questions(quiz[0].play.questions)

    def right(p):
        return next(q.correct for q in bank if q.text in p.text)

    person = Person(quiz_answers(**{ASKS: "what was the question again?",
                                    "Provide(Question,Again)": right}), stop_after=16)
    result = run(quiz, "flexible", tmp_path, person)
    acts = [t.act for t in result.session.log]
    again = acts.index("Provide(Question,Again)")
    judged = next(a for a in acts[again:] if a.startswith("Feedback"))
    assert judged == "Feedback(CorrectAnswer)"


@pytest.mark.parametrize("act", ["Provide(IDontKnow)", "Provide(Answer)", "Request(Repeat)"])
def test_nothing_about_the_person_is_drawn_at_random(act):
    """The world applies a reply to the robot's question without a single random draw."""
    from dataclasses import dataclass, field

    from flexhrl_cli.world.human import HumanWorld
    from flexhrl_cli.world.world import build

    @dataclass
    class Said:
        act: str
        confidence: float = 0.9
        assignments: dict = field(default_factory=dict)
        slots: dict = field(default_factory=dict)

    class Scripted:
        def speak(self, action, task, kb):
            pass

        def reply(self, action, task, kb, allowed, needs, expects=()):
            return Said(act, assignments={"knows": "yes"} if act == "Provide(Answer)" else {})

    domain = load_domain(QUIZ)
    _, _, compiler = build(domain)
    tasks = {s.name: i for i, s in enumerate(domain.subtasks)}
    world = HumanWorld(domain, compiler, tasks, Scripted())
    kb = [0] * len(domain.variables)
    world.reset(kb, lambda: 0.5)
    world.on_focus(tasks["RobotAsks"], kb)

    def no_draw():
        raise AssertionError("a random draw")

    names = [a.name for a in domain.actions]
    world.execute(names.index(ASKS), kb, no_draw, None)


def _terminal(domain, recogniser, lines=()):
    """A TerminalPerson on the quiz, reading ``lines``; what it writes is in ``.said``."""
    import numpy as np

    from flexhrl_cli.dialogue.conversation import TerminalPerson
    from flexhrl_cli.dialogue.nlg import Templates
    from flexhrl_cli.dialogue.questionnaire import Session

    rng = np.random.default_rng(0)
    said: list[tuple[str, str]] = []
    todo = list(lines)
    person = TerminalPerson(domain, Templates.load(domain.play.templates, domain), recogniser,
                            load_questions(domain.play.questions), Profile("x"),
                            Session.new("x", "flexible"), lambda: todo.pop(0) if todo else None,
                            lambda who, text, act: said.append((act, text)),
                            lambda: float(rng.random()))
    return person, said


def test_no_choice_is_made_up_when_none_was_named(quiz):
    domain, _, recogniser = quiz
    person, said = _terminal(domain, recogniser)
    kb = [0] * len(domain.variables)
    for action in ("Confirm(Answer)", "Provide(Answer)", "Provide(Answer,Guess)"):
        person.speak(action, "UserAsks", kb)  # no answer given, no choices read out
    unsure = set(person.templates.lines["unsure"])
    assert all(text in unsure for _, text in said), said


def test_hints_come_from_the_question_and_never_call_the_answer_wrong(quiz):
    domain, _, recogniser = quiz
    person, said = _terminal(domain, recogniser, ["number one"])
    kb = [0] * len(domain.variables)
    person.speak(ASKS, "RobotAsks", kb)
    q = person.question
    person.reply(ASKS, "RobotAsks", kb, None, {})
    for _ in range(30):
        person.speak("Provide(Hint)", "RobotAsks", kb)
    hints = [text for act, text in said if act == "Provide(Hint)"]
    named = {c for text in hints for c in q.choices if c in text}
    assert named and q.correct not in named and q.choices[0] not in named
