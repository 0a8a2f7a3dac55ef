"""A word-level model beside the recogniser's network: do the words support an act against
"None" (issue 21, "never a wrong label")?

The network of ``nlu.py`` (the paper's) sees fourteen binary features and the context, so words
that say "this is something else" ("the traffic is terrible", "can you dance") are invisible
to it: where no detector fires, the context alone makes them an act.  ``WordModel`` is a
multinomial naive Bayes over the normalised words (``detectors.words_of``): one class per act,
trained on the texts of the domain's labelled utterances, and ``"None"``, trained on their
``None`` texts and on the domain's off-topic replies (``play: off_topic``, a YAML list of
strings; ``load_off_topic``).

- A word of the training vocabulary has, in class c, the additive estimate
  ``(n_c(w) + alpha) / (N_c + alpha V)`` (``ALPHA`` = 0.1), times ``1 - u_c``.
- A word outside the vocabulary has the probability ``u_c``: the share of class c's training
  words that occur in no other training utterance (add-one: ``(h_c + 1) / (N_c + 2)``).  A
  class said in many ways (names, answers, off-topic talk) meets new words often; a class
  said in few ("yes", "here you go") seldom.
- ``support(text, act)`` is ``L(words | act) / (L(words | act) + L(words | None))``: the
  likelihoods, with no class prior, so the number of off-topic lines does not weigh.

The recogniser takes an act only where this support is at least the domain's bar
(``play: word_support``; docs/domain-spec.md, "Everyday replies").
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

from ..errors import SpecError
from ..readers import SpecLoader, read_yaml
from .detectors import words_of

NO_ACT = "None"
#: At most this many off-topic lines are read (a bounded file).
MAX_LINES = 5000
#: The additive smoothing of a known word (docs/domain-spec.md, "Everyday replies": candidate
#: C, 0.1 against add-one's 1)
ALPHA = 0.1


def load_off_topic(path: str | Path) -> tuple[str, ...]:
    """Read an off-topic file, a non-empty YAML list of strings; ``SpecError`` naming the
    file, line and item otherwise."""
    data, source = read_yaml(Path(path), what="off-topic replies", loader=SpecLoader)

    def fail(message: str, at: tuple, found: object) -> NoReturn:
        raise SpecError(message, where=source.where(at), found=found,
                        expected="a list of strings (what people say off the topic)")

    if not isinstance(data, list) or not data:
        fail("an off-topic file is a non-empty list of strings", (), type(data).__name__)
    if len(data) > MAX_LINES:
        fail(f"at most {MAX_LINES} lines", (), len(data))
    for i, item in enumerate(data):
        if not isinstance(item, str) or not item.strip():
            fail("every item must be a non-empty string", (i,), item)
    return tuple(data)


@dataclass(frozen=True)
class WordModel:
    """Word counts per class; ``log_p`` and ``log_unknown`` are derived from them."""

    counts: Mapping[str, Mapping[str, int]]   # class -> word -> count
    novel: Mapping[str, int]                  # class -> its words that are in one utterance
    alpha: float = ALPHA                      # the additive smoothing of known words
    log_p: dict[str, dict[str, float]] = field(init=False, repr=False, compare=False)
    log_unknown: dict[str, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        vocabulary = {w for c in self.counts.values() for w in c}
        size = len(vocabulary)
        log_p: dict[str, dict[str, float]] = {}
        log_unknown: dict[str, float] = {}
        for cls, words in self.counts.items():
            total = sum(words.values())
            unknown = (self.novel.get(cls, 0) + 1) / (total + 2)
            known = math.log(1.0 - unknown)
            log_p[cls] = {w: known + math.log((words.get(w, 0) + self.alpha) /
                                              (total + self.alpha * size))
                          for w in vocabulary}
            log_unknown[cls] = math.log(unknown)
        object.__setattr__(self, "log_p", log_p)
        object.__setattr__(self, "log_unknown", log_unknown)

    @classmethod
    def fit(cls, examples: Iterable[tuple[str, str]], off_topic: Sequence[str] = (),
            alpha: float = ALPHA) -> WordModel:
        """Learn from ``(text, act)`` pairs and off-topic texts (class ``"None"``)."""
        docs = [(act, words_of(text)) for text, act in examples]
        docs += [(NO_ACT, words_of(text)) for text in off_topic]
        frequency = Counter(w for _, ws in docs for w in set(ws))
        counts: dict[str, Counter[str]] = {NO_ACT: Counter()}
        novel: Counter[str] = Counter()
        for act, ws in docs:
            counts.setdefault(act, Counter()).update(ws)
            novel[act] += sum(frequency[w] == 1 for w in ws)
        return cls({a: dict(c) for a, c in counts.items()}, dict(novel), alpha)

    def log_likelihood(self, words: Sequence[str], cls: str) -> float:
        """log P(words | cls); a class never trained on has every word unknown to it."""
        table = self.log_p.get(cls)
        if table is None:  # no training words: the add-one estimates with N_c = 0
            vocabulary = len(self.log_p.get(NO_ACT, ())) or 1
            return sum(math.log(0.5) - (math.log(vocabulary) if w in self.log_p.get(
                NO_ACT, {}) else 0.0) for w in words)
        unknown = self.log_unknown[cls]
        return sum(table.get(w, unknown) for w in words)

    def support(self, text: str, act: str) -> float:
        """How far the words support ``act`` against "None", in [0, 1] (0.5: no words)."""
        words = words_of(text)
        a = self.log_likelihood(words, act)
        b = self.log_likelihood(words, NO_ACT)
        return 1.0 / (1.0 + math.exp(max(-700.0, min(700.0, b - a))))

    # ------------------------------------------------------------------------- files

    def to_json(self) -> dict[str, Any]:
        return {"counts": {c: dict(sorted(w.items())) for c, w in sorted(self.counts.items())},
                "novel": dict(sorted(self.novel.items())), "alpha": self.alpha}

    @classmethod
    def from_json(cls, data: Any) -> WordModel:
        """What ``to_json`` gave; ``ValueError`` if it is not that shape."""
        if not isinstance(data, dict) or not isinstance(data.get("counts"), dict):
            raise ValueError("the word model must be {counts, novel}")
        counts = {}
        for c, words in data["counts"].items():
            if not isinstance(words, dict) or not all(
                    isinstance(n, int) and n >= 0 for n in words.values()):
                raise ValueError(f"the word counts of {c!r} must be whole numbers")
            counts[str(c)] = {str(w): int(n) for w, n in words.items()}
        novel = data.get("novel", {})
        if not isinstance(novel, dict) or not all(isinstance(n, int) for n in novel.values()):
            raise ValueError("novel must map classes to whole numbers")
        alpha = data.get("alpha", ALPHA)
        if not isinstance(alpha, (int, float)) or not alpha > 0:
            raise ValueError("alpha must be a positive number")
        return cls(counts, {str(c): int(n) for c, n in novel.items()}, float(alpha))


__all__ = ["ALPHA", "MAX_LINES", "WordModel", "load_off_topic"]
