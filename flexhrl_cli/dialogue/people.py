"""Who the person at `flexhrl play` is: a typed name that has a profile gets one question that
tells a returning person (greeted as such, their profile kept) from a namesake (filed apart)."""

from __future__ import annotations

import copy
from typing import Any

from ..errors import FlexHRLError
from .nlu import NO_ACT, detect_features


def known_name(person: Any, task: str) -> None:  # a conversation.TerminalPerson (no circle)
    """A name typed that has a profile: one question tells a returning person from a
    namesake; a returning person's profile is then the one kept (and greeted)."""
    if person.lookup is None or person.welcome or person.name == person.checked:
        return
    person.checked = person.name
    try:
        known = person.lookup(person.name)
    except FlexHRLError as exc:  # unreadable: play on, and say where the session goes
        person.profile_problem = exc.line()
        return
    if not known.returning:
        return
    said = ""
    for _ in range(2):
        person.say(person.line("same_person", {"name": person.name}), "Request(SamePerson)",
                 task, again=False)
        text = person._read()
        feats = detect_features(text)
        said = "yes" if feats["hasYes"] and not feats["hasNo"] else \
            "no" if feats["hasNo"] and not feats["hasYes"] else ""
        person.session.add_turn("user", text, f"Confirm({said})" if said else NO_ACT, task)
        if said:
            break
    if said == "yes":
        person.before = copy.deepcopy(known)
        known.start_session()
        person.profile, person.welcome = known, True
    else:  # another person of that name: filed apart
        person.filed_as = person.namesake(person.name)
        person.say(person.line("namesake", {"name": person.name, "filed": person.filed_as}),
                 "Inform(Namesake)", task, again=False)
