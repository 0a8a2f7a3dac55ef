"""Reading and checking a corpus file, line by line (the corpus format's reader).

:func:`load_corpus` and :func:`parse_corpus` check the structure (header, fields, types, turn
numbering, contiguous dialogues, ``confidence`` set exactly when the user spoke) and, given a
domain, its names and values; the first problem raises :class:`~flexhrl_cli.errors.SpecError`
with ``where`` = ``"<path>:<line> <field>"``.  What each check is: :mod:`.corpus`'s docstring.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Iterator, NoReturn

from ..errors import SpecError
from ..readers import parse_json
from .corpus_format import (CORPUS_FORMAT, CORPUS_VERSION, HEADER_FIELDS, NO_ACT, TURN_FIELDS,
                            _NAME_FIELDS, Corpus, CorpusHeader, State, Turn, corpus_variables,
                            user_acts)

if TYPE_CHECKING:  # pragma: no cover - typing only
    from ..domain.model import Domain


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


# JSON's kinds, bool before int (a bool is an int in Python)
_KINDS = ((bool, "a boolean"), (int, "an integer"), (float, "a number"), (str, "a string"),
          (list, "a list"), (dict, "an object"))


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    for kind, name in _KINDS:
        if isinstance(value, kind):
            return name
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
        corpus = Corpus(header=self.header, turns=tuple(self.turns), source=self.source)
        if self.domain is not None:
            self.known_user_acts(corpus)
        return corpus

    def known_user_acts(self, corpus: Corpus) -> None:
        """Acts the domain does not declare are kept (people say more than a domain models),
        but a corpus none of whose user acts the domain knows fits nothing: it is refused."""
        known = set(user_acts(self.domain)) - {NO_ACT}
        said = [act for act in corpus.user_acts if act != NO_ACT]
        if said and not known.intersection(said):
            self.lineno = next(i for i, t in enumerate(corpus.turns, start=2)
                               if t.user_act != NO_ACT)
            self.fail("none of the corpus's user acts is known to the domain", "user_act",
                      found=", ".join(said[:5]) + (", ..." if len(said) > 5 else ""),
                      expected="at least one act the domain declares, e.g. "
                               + ", ".join(sorted(known)[:8]))


def parse_corpus(lines: Iterable[bytes | str], source: str = "<corpus>",
                 domain: Domain | None = None, *,
                 confidence_variable: str = "ConfScore") -> Corpus:
    """Check and parse corpus lines (bytes or str, with or without their newline)."""
    checker = _Checker(source, domain, confidence_variable)
    for raw in lines:
        checker.line(raw.encode("utf-8") if isinstance(raw, str) else raw)
    return checker.finish()


def _read_lines(path: Path, source: str) -> Iterator[bytes]:
    """The corpus's lines through the bounded reader: a regular file of at most
    MAX_CORPUS_BYTES (docs/input-limits.md)."""
    from ..readers import read_lines
    from ..readers.limits import MAX_CORPUS_BYTES

    return read_lines(path, what="corpus file", error=SpecError, max_bytes=MAX_CORPUS_BYTES,
                      expected="a JSON Lines corpus file (docs/corpus-format.md)")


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
