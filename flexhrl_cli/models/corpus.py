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
  variables (the domain's observed variables, in order, then its ``models.logged`` ones),
  subtask
  and action names, every state value and the confidence value.
- The first problem found raises :class:`~flexhrl_cli.errors.SpecError` with ``where`` =
  ``"<path>:<line> <field>"`` (``"<path>:<line>:<column>"`` for a line that is not JSON).

``write_corpus`` writes the same format atomically, one object a line with the keys in the
documented order, and refuses (``SpecError``, ``where`` = the line it would have written) turns
that ``load_corpus`` would reject, so a written corpus always loads back.

No pandas or pgmpy here: the corpus is small and loading it must stay instantaneous.

This module owns writing (``dump_corpus``, ``write_corpus``) and the summary; the format's data
classes live in :mod:`.corpus_format` and the reader in :mod:`.corpus_check`, both re-exported.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Mapping

from ..writers.files import write_text_atomic
from .corpus_check import (_Checker, _choices, _DuplicateKey, _kind, _no_duplicates, _read_lines,
                           _show, load_corpus, parse_corpus)
from .corpus_format import (_NAME_FIELDS, CORPUS_FORMAT, CORPUS_VERSION, HEADER_FIELDS, NO_ACT,
                            TURN_FIELDS, Corpus, CorpusHeader, State, Turn, _as_state,
                            corpus_variables)

if TYPE_CHECKING:  # pragma: no cover - typing only
    from ..domain.model import Domain

__all__ = ["CORPUS_FORMAT", "CORPUS_VERSION", "NO_ACT", "Corpus", "CorpusHeader", "Turn",
           "corpus_summary", "corpus_variables", "dump_corpus", "load_corpus", "parse_corpus",
           "write_corpus"]

# re-exported: these lived here before the format's data and its reader got their own modules
_REEXPORTED = (_NAME_FIELDS, State, _as_state, _Checker, _choices, _DuplicateKey, _kind,
               _no_duplicates, _read_lines, _show)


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
