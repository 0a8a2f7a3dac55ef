"""The corpus format's data: the header, a turn, a whole corpus, and the fields each line has.

:class:`CorpusHeader`, :class:`Turn` and :class:`Corpus` are what :mod:`.corpus_check` parses a
corpus file into and what :func:`~.corpus.write_corpus` writes (reference:
``docs/corpus-format.md``); the constants name the header's format and version and the
documented field order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping

if TYPE_CHECKING:  # pragma: no cover - typing only
    from ..domain.model import Domain

#: The header's ``format`` and ``version``.
CORPUS_FORMAT = "flexhrl-corpus"

CORPUS_VERSION = 1

#: The user act of a turn in which the user said nothing.
NO_ACT = "None"

HEADER_FIELDS = ("format", "version", "domain", "synthetic", "description", "generator", "seed",
                 "variables")

TURN_FIELDS = ("dialogue", "turn", "subtask", "system_act", "system_text", "user_act",
               "user_text", "recognised_act", "confidence", "before", "after", "next_subtask")

# Turn fields that are names and so must not be empty (the two texts may be).
_NAME_FIELDS = ("dialogue", "subtask", "system_act", "user_act", "recognised_act",
                "next_subtask")


def corpus_variables(domain: Domain) -> tuple[str, ...]:
    """The variables a corpus of ``domain`` records: the observed ones in declaration order,
    then the hidden ones the system keeps and logs (``models.logged``, in that order)."""
    logged = domain.models.logged if domain.models is not None else ()
    return tuple(v.name for v in domain.observed_variables) + tuple(logged)

State = tuple[tuple[str, str], ...]


def _as_state(value: Any) -> Any:
    """A mapping becomes a ``((variable, value), ...)`` tuple in the mapping's order."""
    if isinstance(value, Mapping):
        return tuple((k, v) for k, v in value.items())
    if isinstance(value, list):
        return tuple(tuple(pair) if isinstance(pair, list) else pair for pair in value)
    return value


@dataclass(frozen=True)
class CorpusHeader:
    """Line 1 of a corpus file (``format`` and ``version`` are the module constants)."""

    domain: str
    synthetic: bool
    description: str
    generator: str
    seed: int | None
    variables: tuple[str, ...]

    def __post_init__(self) -> None:
        if isinstance(self.variables, list):
            object.__setattr__(self, "variables", tuple(self.variables))

    def to_json(self) -> dict[str, Any]:
        """The header line's object, keys in the documented order."""
        return {"format": CORPUS_FORMAT, "version": CORPUS_VERSION, "domain": self.domain,
                "synthetic": self.synthetic, "description": self.description,
                "generator": self.generator, "seed": self.seed,
                "variables": list(self.variables)}


@dataclass(frozen=True)
class Turn:
    """One system action and the user's reply, with the observed state before and after.

    ``before``/``after`` are ``((variable, value), ...)`` in the header's variable order; a
    mapping given to the constructor is converted (in its own order).  ``confidence`` is
    ``None`` exactly when ``user_act`` is ``"None"`` (the user said nothing).
    """

    dialogue: str
    turn: int
    subtask: str
    system_act: str
    system_text: str
    user_act: str
    user_text: str
    recognised_act: str
    confidence: str | None
    before: State
    after: State
    next_subtask: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "before", _as_state(self.before))
        object.__setattr__(self, "after", _as_state(self.after))

    @property
    def has_user_act(self) -> bool:
        return self.user_act != NO_ACT

    def before_dict(self) -> dict[str, str]:
        return dict(self.before)

    def after_dict(self) -> dict[str, str]:
        return dict(self.after)

    def to_json(self) -> dict[str, Any]:
        """The turn line's object, keys in the documented order."""
        return {"dialogue": self.dialogue, "turn": self.turn, "subtask": self.subtask,
                "system_act": self.system_act, "system_text": self.system_text,
                "user_act": self.user_act, "user_text": self.user_text,
                "recognised_act": self.recognised_act, "confidence": self.confidence,
                "before": dict(self.before), "after": dict(self.after),
                "next_subtask": self.next_subtask}


@dataclass(frozen=True)
class Corpus:
    """A whole corpus: its header and its turns in file order (dialogues contiguous)."""

    header: CorpusHeader
    turns: tuple[Turn, ...]
    source: str = ""  # where it was read from ("" when built in memory)

    @property
    def dialogue_ids(self) -> tuple[str, ...]:
        """The dialogue ids in the order they appear."""
        return tuple(dict.fromkeys(t.dialogue for t in self.turns))

    @property
    def dialogues(self) -> int:
        """The number of dialogues."""
        return len(self.dialogue_ids)

    @property
    def user_turns(self) -> tuple[Turn, ...]:
        """The turns in which the user said something (``user_act != "None"``)."""
        return tuple(t for t in self.turns if t.user_act != NO_ACT)

    @property
    def user_acts(self) -> tuple[str, ...]:
        """The sorted vocabulary of user acts, ``"None"`` included when it occurs."""
        return tuple(sorted({t.user_act for t in self.turns}))

    @property
    def system_acts(self) -> tuple[str, ...]:
        """The sorted vocabulary of system acts."""
        return tuple(sorted({t.system_act for t in self.turns}))

    def by_dialogue(self) -> dict[str, tuple[Turn, ...]]:
        """Dialogue id -> its turns, in file order."""
        groups: dict[str, list[Turn]] = {}
        for t in self.turns:
            groups.setdefault(t.dialogue, []).append(t)
        return {k: tuple(v) for k, v in groups.items()}


def user_acts(domain: Domain) -> tuple[str, ...]:
    """Every user dialogue act the domain declares, plus ``None`` (nothing said)."""
    acts: dict[str, None] = {}
    effects = [e for a in domain.actions for e in a.effects]
    effects += [e for ev in domain.events for e in ev.effects]
    for effect in effects:
        if effect.act:
            acts[effect.act] = None
    if domain.unresponsive_act:
        acts[domain.unresponsive_act] = None
    return (NO_ACT,) + tuple(sorted(acts))
