"""The world a corpus was made in: its people and its wizard (``flexhrl-population`` files).

A synthetic corpus is made in the declared world, but not in the YAML's world as it stands: its
people differ (some rarely take the initiative, some switch roles often) and its wizard follows
a request only now and then, or never.  The fitted world models *that* world, so `flexhrl
fidelity --population FILE` compares it with the declared world run the same way.  The file
(docs/corpus-format.md, "The world a corpus was made in")::

    format: flexhrl-population
    version: 1
    people:                  # --set overrides per kind of person, taken in turn by dialogue
      follower: ["events.0.probability=0.005"]
      average: []
    wizard:
      follow: 0.5            # every G rule's probability: how often a request is met
      strict_every: 3        # every 3rd dialogue the wizard never meets one (0: none)
    set: []                  # overrides for every dialogue (optional)

Dialogue n (from 0) has person ``n mod |people|`` and is strict when
``n mod strict_every = strict_every − 1``: the schedule of ``domains/quiz/make_corpus.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from ..domain.model import Domain
from ..errors import FlexHRLError, SpecError
from ..readers import read_yaml, shown

FORMAT = "flexhrl-population"
VERSION = 1

__all__ = ["Population", "read_population"]


@dataclass(frozen=True)
class Population:
    """Who the corpus's people were and how its wizard treated their requests."""

    source: str
    people: tuple[tuple[str, tuple[str, ...]], ...]
    follow: float
    strict_every: int
    common: tuple[str, ...] = ()
    places: tuple[tuple[tuple, str], ...] = ()  # (key path, "file:line key.path") of entries

    def schedule(self, n: int) -> tuple[str, str]:
        """(person, control) of dialogue ``n`` (from 0)."""
        person = self.people[n % len(self.people)][0]
        strict = self.strict_every > 0 and n % self.strict_every == self.strict_every - 1
        return person, "strict" if strict else "flexible"

    def overrides(self, person: str, domain: Domain) -> list[str]:
        """The ``--set`` overrides of one person's dialogues, the wizard's follow included."""
        own = dict(self.people)[person]
        follows = [f"transitions.{i}.probability={self.follow}"
                   for i in range(len(domain.transitions))]
        return [*own, *follows, *self.common]

    def world(self, person: str, domain: Domain, overrides: Sequence[str] = ()) -> Domain:
        """``domain`` as ``person`` meets it; an override that does not apply is one line
        naming the population file and the entry, not only the domain."""
        from ..domain import load_domain

        own = [*overrides, *self.overrides(person, domain)]
        try:
            return load_domain(domain.source, overrides=own)
        except FlexHRLError as exc:
            entries = [(("people", person, i), item) for i, item in
                       enumerate(dict(self.people)[person])]
            entries += [(("set", i), item) for i, item in enumerate(self.common)]
            key, item = next(((k, v) for k, v in entries if v in (exc.where or "")
                              or _fails(domain, v)), (("people", person), None))
            places = dict(self.places)
            where = places.get(key) or places.get(key[:2]) or self.source
            raise SpecError(f"population override does not apply to domain '{domain.name}': "
                            f"{exc.message}", where=where, found=item,
                            expected=exc.expected) from None


def _fails(domain: Domain, override: str) -> bool:
    from ..domain import load_domain

    try:
        load_domain(domain.source, overrides=[override])
    except FlexHRLError:
        return True
    return False


def read_population(path: str | Path) -> Population:
    """Read and check a population file; every problem is one line with file:line key path."""
    data, source = read_yaml(path, what="population file")

    def fail(key: tuple, found: object, expected: str) -> SpecError:
        return SpecError("population file is malformed", where=source.where(key),
                         found=shown(repr(found), 80), expected=expected)

    if not isinstance(data, dict):
        raise fail((), type(data).__name__, "a mapping with format, version, people and wizard")
    unknown = sorted(set(data) - {"format", "version", "people", "wizard", "set"})
    if unknown:
        raise fail((unknown[0],), unknown[0], "one of format, version, people, wizard, set")
    if data.get("format") != FORMAT:
        raise fail(("format",), data.get("format"), f"'{FORMAT}'")
    if data.get("version") != VERSION:
        raise fail(("version",), data.get("version"), f"{VERSION}")
    people = data.get("people")
    if not isinstance(people, dict) or not people:
        raise fail(("people",), people, "a mapping of person names to lists of KEY=VALUE")
    for name, overrides in people.items():
        _check_overrides(overrides, ("people", name), fail)
    wizard = data.get("wizard")
    if not isinstance(wizard, dict) or set(wizard) != {"follow", "strict_every"}:
        raise fail(("wizard",), wizard, "a mapping with follow and strict_every")
    follow, every = wizard["follow"], wizard["strict_every"]
    if isinstance(follow, bool) or not isinstance(follow, (int, float)) or not 0 <= follow <= 1:
        raise fail(("wizard", "follow"), follow, "a probability between 0 and 1")
    if isinstance(every, bool) or not isinstance(every, int) or every < 0:
        raise fail(("wizard", "strict_every"), every, "a whole number, 0 or more")
    common = data.get("set", [])
    _check_overrides(common, ("set",), fail)
    keys = [("people", k) for k in people] + [("people", k, i) for k, v in people.items()
                                               for i in range(len(v))]
    keys += [("set", i) for i in range(len(common))]
    return Population(str(path), tuple((str(k), tuple(v)) for k, v in people.items()),
                      float(follow), every, tuple(common),
                      places=tuple((key, source.where(key)) for key in keys))


def _check_overrides(overrides: object, key: tuple, fail) -> None:
    if not isinstance(overrides, list):
        raise fail(key, overrides, "a list of KEY=VALUE overrides")
    for i, item in enumerate(overrides):
        if not isinstance(item, str) or "=" not in item:
            raise fail((*key, i), item, "KEY=VALUE, as for --set")
