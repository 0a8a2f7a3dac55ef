"""Example dialogues: the corpus the user simulator and the transition networks are fitted to.

Cuayáhuitl et al. (2014), section 5, learn the quiz robot's state and subtask transition
functions and its user simulator from 21 Wizard-of-Oz dialogues (about 900 user turns).  Those
dialogues are not public, so flexhrl ships a synthetic corpus in their role; this module reads
and writes the one file format both kinds of corpus share (reference: ``docs/corpus-format.md``).

The format is JSON Lines, UTF-8: line 1 is a header object, every later line one *turn* (one
system action, what the user said back and the observed state before and after it).  Checks:

- ``load_corpus(path)`` checks the structure: the header, every field's presence and type, that
  ``before``/``after`` have exactly the header's variables, that turn numbers count 1, 2, 3, ...
  within a dialogue, that a dialogue's turns are contiguous and that ``confidence`` is set
  exactly when the user said something.
- ``load_corpus(path, domain)`` also checks the names against a domain: the header's domain and
  variables (the domain's observed variables, in order, then its ``models.logged`` ones), subtask and action names, every state
  value and the confidence value.
- The first problem found raises :class:`~flexhrl_cli.errors.SpecError` with ``where`` =
  ``"<path>:<line> <field>"`` (``"<path>:<line>:<column>"`` for a line that is not JSON).

``write_corpus`` writes the same format atomically, one object a line with the keys in the
documented order, and refuses (``SpecError``, ``where`` = the line it would have written) turns
that ``load_corpus`` would reject, so a written corpus always loads back.

No pandas or pgmpy here: the corpus is small and loading it must stay instantaneous.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Iterator, Mapping, NoReturn

from ..errors import SpecError
from ..readers import parse_json
from ..writers.files import write_text_atomic

if TYPE_CHECKING:  # pragma: no cover - typing only
    from ..domain.model import Domain

__all__ = ["CORPUS_FORMAT", "CORPUS_VERSION", "NO_ACT", "Corpus", "CorpusHeader", "Turn",
           "corpus_summary", "corpus_variables", "dump_corpus", "load_corpus", "parse_corpus", "write_corpus"]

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


# --------------------------------------------------------------------------------------------
# the data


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


# --------------------------------------------------------------------------------------------
# reading


class _DuplicateKey(Exception):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__  # pragma: no cover - json gives nothing else


def _show(value: Any) -> Any:
    """What ``found`` shows: strings as they are, short JSON for the rest."""
    if isinstance(value, str):
        return value if len(value) <= 60 else value[:57] + "..."
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= 60 else text[:57] + "..."


def _choices(values: Iterable[str], limit: int = 8) -> str:
    values = list(values)
    shown = ", ".join(values[:limit])
    return f"one of {shown}" + (f", ... ({len(values)} in all)" if len(values) > limit else "")


class _Checker:
    """Checks a corpus line by line; raises SpecError on the first problem."""

    def __init__(self, source: str, domain: Domain | None, confidence_variable: str) -> None:
        self.source = source
        self.domain = domain
        self.header: CorpusHeader | None = None
        self.turns: list[Turn] = []
        self.seen: set[str] = set()
        self.current: str | None = None
        self.last_turn = 0
        self.lineno = 0
        if domain is not None:
            self.subtasks = tuple(s.name for s in domain.subtasks)
            self.actions = tuple(a.name for a in domain.actions)
            self.values = {v: domain.variable(v).values for v in corpus_variables(domain)}
            conf = [v for v in domain.variables if v.name == confidence_variable]
            self.confidence_values: tuple[str, ...] | None = conf[0].values if conf else None

    # -- errors

    def fail(self, message: str, fieldname: str = "", *, found: Any = None,
             expected: str | None = None, column: int | None = None) -> NoReturn:
        where = f"{self.source}:{self.lineno}"
        if column is not None:
            where += f":{column}"
        if fieldname:
            where += f" {fieldname}"
        raise SpecError(message, where=where, found=found, expected=expected)

    # -- one line

    def line(self, raw: bytes) -> None:
        self.lineno += 1
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            self.fail("line is not valid UTF-8", found=f"byte 0x{raw[exc.start]:02x} at "
                      f"column {exc.start + 1}", expected="a UTF-8 text file")
        if not text.strip():
            self.fail("blank line", expected="one JSON object on every line (no blank lines "
                      "except a final newline)")
        try:
            obj = parse_json(text.rstrip("\r\n"), self.source, what="line", first_line=self.lineno,
                             object_pairs_hook=_no_duplicates)  # bounded: docs/input-limits.md
        except _DuplicateKey as exc:
            self.fail("field appears twice", exc.key, found=exc.key,
                      expected="every field once")
        if not isinstance(obj, dict):
            self.fail("line is not a JSON object", found=_kind(obj), expected="a JSON object")
        if self.header is None:
            self.header = self.header_line(obj)
        else:
            self.turns.append(self.turn_line(obj))

    def fields(self, obj: dict[str, Any], names: tuple[str, ...], what: str) -> None:
        for name in names:
            if name not in obj:
                self.fail(f"{what} has no '{name}'", name,
                          expected=f"the fields {', '.join(names)}")
        for name in obj:
            if name not in names:
                self.fail(f"unknown {what} field '{name}'", name, found=name,
                          expected=f"only the fields {', '.join(names)}")

    def typed(self, obj: dict[str, Any], name: str, kinds: tuple[type, ...], expected: str,
              *, nonempty: bool = False) -> Any:
        value = obj[name]
        ok = isinstance(value, kinds) and not (isinstance(value, bool) and bool not in kinds)
        if not ok:
            self.fail(f"'{name}' must be {expected}", name, found=_kind(value),
                      expected=expected)
        if nonempty and value == "":
            self.fail(f"'{name}' is empty", name, found="", expected="a non-empty string")
        return value

    # -- the header

    def header_line(self, obj: dict[str, Any]) -> CorpusHeader:
        if "format" not in obj:
            self.fail("line 1 is not a corpus header", "format",
                      found="a turn" if "dialogue" in obj else _show(sorted(obj)),
                      expected=f'a header line {{"format": "{CORPUS_FORMAT}", "version": '
                               f'{CORPUS_VERSION}, ...}}')
        if obj["format"] != CORPUS_FORMAT:
            self.fail("not a flexhrl corpus", "format", found=_show(obj["format"]),
                      expected=f"'{CORPUS_FORMAT}'")
        if "version" not in obj:
            self.fail("header has no 'version'", "version", expected=str(CORPUS_VERSION))
        version = obj["version"]
        if isinstance(version, bool) or version != CORPUS_VERSION:
            self.fail("corpus format version not supported", "version", found=_show(version),
                      expected=f"version {CORPUS_VERSION}")
        self.fields(obj, HEADER_FIELDS, "header")
        domain = self.typed(obj, "domain", (str,), "a string", nonempty=True)
        synthetic = self.typed(obj, "synthetic", (bool,), "true or false")
        description = self.typed(obj, "description", (str,), "a string")
        generator = self.typed(obj, "generator", (str,), "a string")
        seed = obj["seed"]
        if seed is not None:
            seed = self.typed(obj, "seed", (int,), "an integer or null")
        variables = self.typed(obj, "variables", (list,), "a list of variable names")
        for i, name in enumerate(variables):
            if not isinstance(name, str) or not name:
                self.fail("a variable name must be a non-empty string", f"variables[{i}]",
                          found=_show(name), expected="a non-empty string")
            if name in variables[:i]:
                self.fail(f"variable '{name}' is listed twice", f"variables[{i}]", found=name,
                          expected="every variable once")
        if self.domain is not None:
            if domain != self.domain.name:
                self.fail("corpus of another domain", "domain", found=domain,
                          expected=f"'{self.domain.name}'")
            wanted = list(corpus_variables(self.domain))
            if variables != wanted:
                extra = [v for v in variables if v not in wanted]
                missing = [v for v in wanted if v not in variables]
                detail = (f"unknown or hidden variable '{extra[0]}'" if extra else
                          f"missing variable '{missing[0]}'" if missing else
                          "variables in another order")
                self.fail(f"header variables are not the domain's observed and logged variables: "
                          f"{detail}", "variables", found=_show(variables),
                          expected=_show(wanted))
        return CorpusHeader(domain=domain, synthetic=synthetic, description=description,
                            generator=generator, seed=seed, variables=tuple(variables))

    # -- a turn

    def state(self, obj: dict[str, Any], name: str) -> State:
        assert self.header is not None
        value = self.typed(obj, name, (dict,), "an object of variable values")
        variables = self.header.variables
        for var in variables:
            if var not in value:
                self.fail(f"'{name}' has no value for '{var}'", f"{name}.{var}",
                          expected="a value for every header variable")
        for var in value:
            if var not in variables:
                self.fail(f"'{name}' has a variable the header does not list", f"{name}.{var}",
                          found=var, expected=_choices(variables))
        for var in variables:
            v = value[var]
            if not isinstance(v, str):
                self.fail("a state value must be a string", f"{name}.{var}", found=_kind(v),
                          expected="a string")
            if self.domain is not None and v not in self.values[var]:
                self.fail(f"'{v}' is not a value of '{var}'", f"{name}.{var}", found=v,
                          expected=_choices(self.values[var]))
        return tuple((var, value[var]) for var in variables)

    def turn_line(self, obj: dict[str, Any]) -> Turn:
        if "format" in obj and "dialogue" not in obj:
            self.fail("a second header", "format", expected="turn lines after line 1")
        self.fields(obj, TURN_FIELDS, "turn")
        for name in TURN_FIELDS:
            if name == "turn":
                self.typed(obj, name, (int,), "an integer")
            elif name == "confidence":
                if obj[name] is not None:
                    self.typed(obj, name, (str,), "a string or null")
            elif name not in ("before", "after"):
                self.typed(obj, name, (str,), "a string", nonempty=name in _NAME_FIELDS)
        dialogue, number = obj["dialogue"], obj["turn"]
        if dialogue != self.current:
            if dialogue in self.seen:
                self.fail(f"dialogue '{dialogue}' reappears after another dialogue began",
                          "dialogue", found=dialogue,
                          expected="the turns of a dialogue on consecutive lines, unique ids")
            if number != 1:
                self.fail(f"dialogue '{dialogue}' does not start at turn 1", "turn",
                          found=number, expected="1")
            self.seen.add(dialogue)
            self.current = dialogue
        elif number != self.last_turn + 1:
            self.fail(f"turn numbers of dialogue '{dialogue}' are not consecutive", "turn",
                      found=number, expected=str(self.last_turn + 1))
        self.last_turn = number
        user_act, confidence = obj["user_act"], obj["confidence"]
        if user_act == NO_ACT:
            if obj["recognised_act"] != NO_ACT:
                self.fail("a recognised act although the user said nothing", "recognised_act",
                          found=obj["recognised_act"], expected='"None" when user_act is "None"')
            if confidence is not None:
                self.fail("a confidence although the user said nothing", "confidence",
                          found=confidence, expected='null when user_act is "None"')
        elif confidence is None:
            self.fail("no confidence for a user act", "confidence", found="null",
                      expected='a confidence value when user_act is not "None"')
        if self.domain is not None:
            for name in ("subtask", "next_subtask"):
                if obj[name] not in self.subtasks:
                    self.fail(f"unknown subtask '{obj[name]}'", name, found=obj[name],
                              expected=_choices(self.subtasks))
            if obj["system_act"] not in self.actions:
                what = ("a subtask, not a primitive action" if obj["system_act"] in self.subtasks
                        else "unknown primitive action")
                self.fail(f"{what} '{obj['system_act']}'", "system_act",
                          found=obj["system_act"], expected=_choices(self.actions))
            if (confidence is not None and self.confidence_values is not None
                    and confidence not in self.confidence_values):
                self.fail(f"'{confidence}' is not a confidence value", "confidence",
                          found=confidence, expected=_choices(self.confidence_values, 11))
        before = self.state(obj, "before")
        after = self.state(obj, "after")
        return Turn(dialogue=dialogue, turn=number, subtask=obj["subtask"],
                    system_act=obj["system_act"], system_text=obj["system_text"],
                    user_act=user_act, user_text=obj["user_text"],
                    recognised_act=obj["recognised_act"], confidence=confidence,
                    before=before, after=after, next_subtask=obj["next_subtask"])

    def finish(self) -> Corpus:
        if self.header is None:
            self.lineno = 1
            self.fail("empty corpus file", expected="a header line and turn lines")
        return Corpus(header=self.header, turns=tuple(self.turns), source=self.source)


def parse_corpus(lines: Iterable[bytes | str], source: str = "<corpus>",
                 domain: Domain | None = None, *,
                 confidence_variable: str = "ConfScore") -> Corpus:
    """Check and parse corpus lines (bytes or str, with or without their newline)."""
    checker = _Checker(source, domain, confidence_variable)
    for raw in lines:
        checker.line(raw.encode("utf-8") if isinstance(raw, str) else raw)
    return checker.finish()


def _read_lines(path: Path, source: str) -> Iterator[bytes]:
    try:
        handle = open(path, "rb")
    except FileNotFoundError:
        raise SpecError("corpus file not found", where=source,
                        expected="a JSON Lines corpus file (docs/corpus-format.md)") from None
    except OSError as exc:
        raise SpecError(f"cannot read corpus file: {exc.strerror or exc}", where=source) from None
    with handle:
        try:
            yield from handle
        except OSError as exc:
            raise SpecError(f"cannot read corpus file: {exc.strerror or exc}",
                            where=source) from None


def load_corpus(path: str | Path, domain: Domain | None = None, *,
                confidence_variable: str = "ConfScore") -> Corpus:
    """Read and check a corpus file; with ``domain``, also check its names and values.

    ``confidence_variable`` names the domain variable whose values ``confidence`` must take
    (checked only when the domain has such a variable).  The first problem raises
    :class:`SpecError` with ``where`` = ``"<path>:<line> <field>"``.
    """
    source = str(path)
    return parse_corpus(_read_lines(Path(path), source), source, domain,
                        confidence_variable=confidence_variable)


# --------------------------------------------------------------------------------------------
# writing


def _ordered(obj: Mapping[str, Any], names: Iterable[str]) -> dict[str, Any]:
    """``obj`` with ``names`` first, in that order, and any other keys after them."""
    names = list(names)
    out = {k: obj[k] for k in names if k in obj}
    out.update((k, v) for k, v in obj.items() if k not in out)
    return out


def dump_corpus(header: CorpusHeader | Mapping[str, Any],
                turns: Iterable[Turn | Mapping[str, Any]]) -> str:
    """The file text of a corpus, keys in the documented order (no checks).

    ``header`` and the turns may be the dataclasses or plain JSON-like mappings (as a
    generator builds them); mappings are written with their keys put in the documented order
    and ``before``/``after`` in the header's variable order.
    """
    head = header.to_json() if isinstance(header, CorpusHeader) else _ordered(header,
                                                                              HEADER_FIELDS)
    variables = head.get("variables")
    variables = [v for v in variables if isinstance(v, str)] if isinstance(variables, list) else []
    lines = [json.dumps(head, ensure_ascii=False)]
    for turn in turns:
        obj = turn.to_json() if isinstance(turn, Turn) else _ordered(turn, TURN_FIELDS)
        for name in ("before", "after"):
            if isinstance(obj.get(name), Mapping):
                obj[name] = _ordered(obj[name], variables)
        lines.append(json.dumps(obj, ensure_ascii=False))
    return "\n".join(lines) + "\n"


def write_corpus(path: str | Path, header: CorpusHeader | Mapping[str, Any],
                 turns: Iterable[Turn | Mapping[str, Any]], *,
                 domain: Domain | None = None, confidence_variable: str = "ConfScore") -> Corpus:
    """Write a corpus file atomically and return what a ``load_corpus`` of it gives.

    ``header`` and ``turns`` are :class:`CorpusHeader`/:class:`Turn` or plain mappings with the
    documented fields (see :func:`dump_corpus`).
    The text is checked exactly as ``load_corpus`` would check it (against ``domain`` when
    given) before anything is written; a problem raises :class:`SpecError` naming the line
    the file would have had, and leaves any earlier file untouched.
    """
    text = dump_corpus(header, turns)
    corpus = parse_corpus(text.split("\n")[:-1], str(path), domain,  # not splitlines(): U+2028
                          confidence_variable=confidence_variable)
    write_text_atomic(Path(path), text)
    return corpus


# --------------------------------------------------------------------------------------------
# summary


def corpus_summary(corpus: Corpus) -> dict[str, Any]:
    """Counts a report prints about a corpus.

    ``user_turns`` counts turns with a user act other than ``"None"``; ``user_acts`` is the
    number of distinct user acts (``"None"`` included when it occurs, as in
    ``Corpus.user_acts``); ``top_user_acts`` maps the 10 most frequent user acts of the user
    turns to their counts, most frequent first (ties by name).
    """
    lengths = [len(ts) for ts in corpus.by_dialogue().values()]
    counts = Counter(t.user_act for t in corpus.user_turns)
    top = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:10]
    return {
        "domain": corpus.header.domain,
        "synthetic": corpus.header.synthetic,
        "dialogues": len(lengths),
        "turns": len(corpus.turns),
        "user_turns": len(corpus.user_turns),
        "mean_turns_per_dialogue": sum(lengths) / len(lengths) if lengths else 0.0,
        "min_turns_per_dialogue": min(lengths, default=0),
        "max_turns_per_dialogue": max(lengths, default=0),
        "system_acts": len(corpus.system_acts),
        "user_acts": len(corpus.user_acts),
        "top_user_acts": dict(top),
    }

