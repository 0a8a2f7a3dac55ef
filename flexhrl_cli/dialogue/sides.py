"""What the person's understood act tells the conversation: on the robot's side (their name,
their answer to the bank question, "I don't know"), and on their own (their question, its
choices, its right answer, a pick of the robot's ruled out, a role switch)."""

from __future__ import annotations

from typing import Any

from .nlu import extract_name
from .understanding import choices_of, match, their_choice, their_question


def robot_side(person: Any, act: str, text: str, reply: Any) -> bool:
    """The person's name, answer or "don't know" to the robot's question; False when the
    name or the answer cannot be placed (the act is then not understood)."""
    if act in person.roles.get("name", ()):
        name = extract_name(text)
        if not name:
            return False
        person.name = name
    if act in person.roles.get("answer", ()) and person.question is not None and \
            person.answer_variable and not person.closed:
        chosen = match(person.question, text)
        if chosen is None:  # an answer the robot cannot place: it is not judged
            return False
        right = chosen == person.question.answer
        person.choice = person.question.choices[chosen]
        person.named.append(chosen)
        reply.assignments[person.answer_variable] = "yes" if right else "no"
        person.profile.record_answer(person.question, right)
        person.answered += len(person.named) == 1  # questions answered, and answered right
        person.right += int(right)
        person.tries += not right
        person.closed = right
    if act in person.roles.get("dont_know", ()):
        person.tries += 1
    return True


def person_side(person: Any, act: str, text: str) -> bool:
    """The person's own question, its choices, their answer to it, a ruled-out choice, a
    role switch; False when which of their choices is right is not clear."""
    if act in person.roles.get("question", ()):
        person.their_question, person.their_choices = their_question(text), choices_of(text)
        person.ruled_out, person.choice, person.closed, person.their_answer = set(), "", True, ""
    if act in person.roles.get("answers", ()):
        person.their_choices = choices_of(text) or person.their_choices
    if act in person.roles.get("their_answer", ()):
        chosen = their_choice(person.their_choices, text)
        if chosen is None and person.their_choices:
            return False  # which of their choices is right is not clear: ask again
        person.their_answer = person.their_choices[chosen] if chosen is not None else text
    if act in person.roles.get("wrong", ()) and person.choice:
        person.ruled_out.add(person.choice)
    if act in person.roles.get("switch", ()):
        person.profile.record_role_switch()
    return True
