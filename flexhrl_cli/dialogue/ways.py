"""The way on at a point where the person is stuck: what they can type to move on (the choices
by number, else the action's own `user:` examples that are understood there, 'skip' ...)."""

from __future__ import annotations

from typing import Any, Collection

#: Below this, a recognised act is not acted on: the robot asks again.
MIN_CONFIDENCE = 0.5


def ways_on(person: Any, allowed: Collection[str] | None, action: str = "", task: str = "") -> str:
    """What the person can type to move on from here: choices by number, else up to two of
    the domain's answers here that are understood here ("'Yes, let's go on'"), 'skip' ..."""
    q = person.question if not person.closed else None
    theirs = allowed is None or person.roles.get("their_answer", frozenset()) & set(allowed)
    choices = list(q.choices) if q is not None else person.their_choices if theirs else []
    ways = []
    if choices:
        ways.append("the number of a choice (" + ", ".join(
            f"{i + 1} {c}" for i, c in enumerate(choices)) + ")")
    else:
        ways += list(dict.fromkeys(
            f"'{said}'" for act, said in person._examples.get(action, ())
            if (allowed is None or act in allowed) and act not in person.roles.get("repeat", ())
            and says(person, said, act, action, task)))[:2]
    skip = person.roles.get("dont_know", frozenset())
    if allowed is None or skip & set(allowed):
        ways.append("'skip'")
    if person.roles.get("repeat"):
        ways.append("'repeat'")
    ways.append("'bye' to stop")
    return ", ".join(ways[:-1]) + " or " + ways[-1] if len(ways) > 1 else ways[0]


def says(person: Any, text: str, act: str, action: str, task: str) -> bool:
    """Whether ``text`` is understood as ``act`` after ``action`` (a way on that works)."""
    found, p = person.recogniser.recognise(text, action, task)
    return found == act and p >= MIN_CONFIDENCE
