"""Pieces of the simulated user of Cuayáhuitl et al. (2014), section 5.1.

The paper's user simulation: user dialogue acts are sampled from bigram models
``P(a_usr | a_sys)`` with Witten-Bell discounting; the values of user responses are distorted by
an equally distributed speech recognition error rate of 20%; recognition confidence scores come
from Beta(6, 2) for good recognition and Beta(2, 6) for bad recognition.

Everything here samples from precompiled tables with *one* uniform draw ``u()`` per sample
(``u`` is the run's :class:`~flexhrl_cli.engine.randomness.RandomStream` or any callable that
returns a float in [0, 1)), so that a run stays a pure function of its seed and draws stay cheap
in the training loop.

* :class:`WittenBellBigram` — interpolated Witten-Bell bigram ``P(event | context)``.
* :class:`ContextUser` — the user model with memory (``world/stateuser.py`` adds the user
  model that sees the state, and ``load_user_model``, which reads any of the three).

Speech recognition (noise, Beta confidences, :class:`Recognition`) lives in :mod:`.recognition`
and the one-draw tables in :mod:`.draw`; both are re-exported here.
"""

from __future__ import annotations

from bisect import bisect_right
from numbers import Integral, Real
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .draw import Uniform, _cumulative
from .recognition import (BetaConfidence, Recognition, RecognitionTable, _check_rate,
                          _numeric_values, _positive_integer, confidence_bins,
                          confidence_value_indices, recognise, regularised_incomplete_beta)

# re-exported: these lived here before recognition got its own module
_REEXPORTED = (_check_rate, _numeric_values, _positive_integer, regularised_incomplete_beta)

__all__ = [
    "WittenBellBigram",
    "recognise",
    "RecognitionTable",
    "BetaConfidence",
    "confidence_bins",
    "confidence_value_indices",
    "Recognition",
    "ContextUser",
]


def _vocabulary(names: Sequence[str], what: str) -> tuple[str, ...]:
    names = tuple(names)
    if not all(isinstance(n, str) for n in names):
        raise ValueError(f"{what} must be strings")
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"duplicate {what}: {', '.join(duplicates)}")
    return names


# ---------------------------------------------------------------------------------------------
# Witten-Bell bigram
# ---------------------------------------------------------------------------------------------


def interpolate(row: Mapping[int, int], base: Sequence[float]) -> tuple[float, ...]:
    """Witten-Bell: (c(w) + T · base(w)) / (c + T) over the events, from one context's counts
    ``row`` (event index -> count) and the distribution ``base`` it backs off to."""
    total, types = sum(row.values()), len(row)
    return tuple((row.get(w, 0) + types * b) / (total + types) for w, b in enumerate(base))


def count_value(c: Any, what: str, weighted: bool = False) -> int | float:
    """A saved count: a whole number >= 0, or with ``weighted`` (the latent user model's
    responsibility-weighted counts, world/latentuser.py) any finite real >= 0; ValueError
    naming ``what`` otherwise."""
    if isinstance(c, bool) or not isinstance(c, Real) or not c >= 0 or c == float("inf") \
            or (not weighted and not isinstance(c, Integral)):
        raise ValueError(f"bad count for {what}: {c!r}")
    return int(c) if isinstance(c, Integral) else float(c)


def _number(c: Any) -> int | float:
    """A count as the models keep it: an int, or a float when it is a weighted count."""
    return float(c) if isinstance(c, float) else int(c)


def check_header(data: Mapping[str, Any], format_: str, version: int,
                 missing_format_ok: bool = False) -> None:
    """A user model file's ``format`` and ``version``, or one ``ValueError`` naming them."""
    found = data.get("format", format_ if missing_format_ok else None)
    if found != format_:
        raise ValueError(f"not a {format_} document: format={data.get('format')!r}")
    if data.get("version") != version:
        raise ValueError(f"unsupported version {data.get('version')!r} (expected {version})")


class WittenBellBigram:
    """Bigram ``P(event | context)`` with interpolated Witten-Bell discounting.

    With ``c(h, w)`` the count of event ``w`` after context ``h``, ``c(h) = Σ_w c(h, w)`` and
    ``T(h)`` the number of distinct events seen after ``h``::

        P_WB(w | h) = (c(h, w) + T(h) · P_uni(w)) / (c(h) + T(h))       if c(h) > 0
        P_WB(w | h) = P_uni(w)                                           if h never seen

    and the unigram is itself Witten-Bell-interpolated with the uniform distribution over the
    declared event vocabulary (``N`` tokens, ``T`` distinct types seen, ``V`` declared events)::

        P_uni(w) = (c(w) + T / V) / (N + T)        (P_uni(w) = 1 / V when there is no data)

    So every declared (context, event) pair has strictly positive probability, including events
    never seen in the data, and each row sums to 1.

    Build with :meth:`fit`; sample with :meth:`sample` (one uniform draw, bisect on the
    precompiled :attr:`cumulative` row).
    """

    FORMAT = "flexhrl-witten-bell-bigram"
    VERSION = 1

    def __init__(self, contexts: Sequence[str], events: Sequence[str],
                 counts: Sequence[Sequence[int]]) -> None:
        """Direct constructor from a dense count matrix ``counts[context][event]``.

        Prefer :meth:`fit` (from pairs) or :meth:`from_dict` (from saved JSON).
        """
        self.contexts = _vocabulary(contexts, "contexts")
        self.events = _vocabulary(events, "events")
        if not self.events:
            raise ValueError("the event vocabulary must not be empty")
        rows = [tuple(_number(c) for c in row) for row in counts]
        if len(rows) != len(self.contexts) or any(len(r) != len(self.events) for r in rows):
            raise ValueError(f"counts must have shape ({len(self.contexts)}, {len(self.events)})")
        if any(c < 0 for r in rows for c in r):
            raise ValueError("counts must be non-negative")
        self.counts: tuple[tuple[int, ...], ...] = tuple(rows)
        self._context_index = {name: i for i, name in enumerate(self.contexts)}
        self._event_index = {name: i for i, name in enumerate(self.events)}

        v = len(self.events)
        unigram_counts = [sum(r[j] for r in rows) for j in range(v)]
        n = sum(unigram_counts)
        t = sum(1 for c in unigram_counts if c > 0)
        if n == 0:
            unigram = [1.0 / v] * v
        else:
            unigram = [(c + t / v) / (n + t) for c in unigram_counts]
        self.unigram: tuple[float, ...] = tuple(unigram)

        table = []
        for row in rows:
            ch = sum(row)
            th = sum(1 for c in row if c > 0)
            if ch == 0:
                table.append(tuple(unigram))
            else:
                table.append(tuple((c + th * pu) / (ch + th) for c, pu in zip(row, unigram)))
        self._table: tuple[tuple[float, ...], ...] = tuple(table)
        #: Per context index, the running sums of its row (last bound exactly 1.0).
        self.cumulative: tuple[tuple[float, ...], ...] = tuple(_cumulative(r) for r in table)
        self._last = v - 1
        self._evidence = tuple(sum(r) for r in rows)  # c(a), the support's count

    # -- building ---------------------------------------------------------------------------

    @classmethod
    def fit(cls, pairs: Iterable[tuple[str, str]], contexts: Sequence[str],
            events: Sequence[str]) -> "WittenBellBigram":
        """Count ``(context, event)`` pairs over the declared vocabularies.

        Raises ``ValueError`` naming any context or event in ``pairs`` that is not declared.
        """
        contexts = _vocabulary(contexts, "contexts")
        events = _vocabulary(events, "events")
        ci = {name: i for i, name in enumerate(contexts)}
        ei = {name: i for i, name in enumerate(events)}
        counts = [[0] * len(events) for _ in contexts]
        unknown_contexts: set[str] = set()
        unknown_events: set[str] = set()
        for pair in pairs:
            context, event = pair
            i = ci.get(context)
            j = ei.get(event)
            if i is None:
                unknown_contexts.add(str(context))
            if j is None:
                unknown_events.add(str(event))
            if i is not None and j is not None:
                counts[i][j] += 1
        if unknown_contexts or unknown_events:
            parts = []
            if unknown_contexts:
                parts.append("unknown contexts: " + ", ".join(sorted(unknown_contexts)))
            if unknown_events:
                parts.append("unknown events: " + ", ".join(sorted(unknown_events)))
            raise ValueError("; ".join(parts))
        return cls(contexts, events, counts)

    # -- querying ---------------------------------------------------------------------------

    def probability(self, event: str, context: str) -> float:
        """``P_WB(event | context)``; ``ValueError`` for undeclared names."""
        i = self._context_index.get(context)
        j = self._event_index.get(event)
        if i is None:
            raise ValueError(f"unknown context: {context}")
        if j is None:
            raise ValueError(f"unknown event: {event}")
        return self._table[i][j]

    def unigram_probability(self, event: str) -> float:
        """The back-off ``P_uni(event)``."""
        j = self._event_index.get(event)
        if j is None:
            raise ValueError(f"unknown event: {event}")
        return self.unigram[j]

    def table(self) -> np.ndarray:
        """The full ``(len(contexts), len(events))`` matrix of probabilities; rows sum to 1."""
        return np.array(self._table, dtype=float).reshape(len(self.contexts), len(self.events))

    def context_index(self, context: str) -> int:
        return self._context_index[context]

    def event_index(self, event: str) -> int:
        return self._event_index[event]

    def sample(self, context_index: int, u: Uniform, _bisect=bisect_right) -> int:
        """One event index drawn from ``P(· | contexts[context_index])`` with one ``u()``."""
        j = _bisect(self.cumulative[context_index], u())
        return j if j <= self._last else self._last

    def probabilities(self, a: int, m: int = 0) -> tuple[float, ...]:
        """P(· | contexts[a]); ``m`` (the user's memory) is ignored: a bigram has none."""
        return self._table[a]

    def draw(self, a: int, m: int, u: Uniform) -> int:
        """:meth:`sample`, with the signature of :meth:`ContextUser.draw` (``m`` ignored)."""
        return self.sample(a, u)

    def evidence(self, a: int, m: int = 0, kb: Sequence[int] = ()) -> int:
        """The corpus turns of the context this model draws from after ``a``: c(a)."""
        return self._evidence[a]

    # -- saving -----------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description: the raw counts and the vocabularies.

        Layout (``version`` 1)::

            {"format": "flexhrl-witten-bell-bigram", "version": 1,
             "contexts": [...], "events": [...],            # declared vocabularies, in order
             "counts": {context: {event: count, ...}, ...}}  # non-zero counts only

        Probabilities are not stored; they are recomputed from the counts on load.
        """
        counts = {
            c: {e: n for e, n in zip(self.events, row) if n}
            for c, row in zip(self.contexts, self.counts) if any(row)
        }
        return {"format": self.FORMAT, "version": self.VERSION,
                "contexts": list(self.contexts), "events": list(self.events), "counts": counts}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], weighted: bool = False) -> "WittenBellBigram":
        """Inverse of :meth:`to_dict`; ``ValueError`` on a wrong format/version or bad names
        (``weighted``: real counts allowed, see :func:`count_value`)."""
        check_header(data, cls.FORMAT, cls.VERSION, missing_format_ok=True)
        contexts = _vocabulary(data["contexts"], "contexts")
        events = _vocabulary(data["events"], "events")
        ci = {name: i for i, name in enumerate(contexts)}
        ei = {name: i for i, name in enumerate(events)}
        counts = [[0] * len(events) for _ in contexts]
        unknown: set[str] = set()
        for context, row in data.get("counts", {}).items():
            if context not in ci:
                unknown.add(f"context {context}")
                continue
            for event, n in row.items():
                if event not in ei:
                    unknown.add(f"event {event}")
                    continue
                counts[ci[context]][ei[event]] = count_value(n, f"({context}, {event})",
                                                             weighted)
        if unknown:
            raise ValueError("unknown names in counts: " + ", ".join(sorted(unknown)))
        return cls(contexts, events, counts)

    def __repr__(self) -> str:
        return (f"WittenBellBigram({len(self.contexts)} contexts, {len(self.events)} events, "
                f"{sum(map(sum, self.counts))} pairs)")


class ContextUser:
    """User acts with memory: P(a_usr | a_sys, the user's previous act), Witten-Bell backoff.

    With ``c(a, m, w)`` the count of user act ``w`` after system act ``a`` when the user's last
    spoken act was ``m`` (``None`` before they said anything; silent turns do not change it, nor
    do the ``repeats``: acts that say again what was said, such as insisting on a request),
    ``c(a, m) = Σ_w c(a, m, w)`` and ``T(a, m)`` the number of distinct acts seen there::

        P(w | a, m) = (c(a, m, w) + T(a, m) · P_bigram(w | a)) / (c(a, m) + T(a, m))

    and ``P_bigram(w | a)`` for a context never seen: the paper's Witten-Bell bigram
    (:class:`WittenBellBigram`), which the model contains and backs off to.
    """

    FORMAT = "flexhrl-witten-bell-context"
    VERSION = 1

    def __init__(self, bigram: WittenBellBigram,
                 counts: Mapping[tuple[int, int], Mapping[int, int]],
                 repeats: Iterable[int] = ()) -> None:
        self.bigram = bigram
        self.events = bigram.events
        self.repeats = frozenset(int(j) for j in repeats)  # event indices kept out of memory
        n = len(self.events)
        self.counts = {k: {w: _number(c) for w, c in row.items() if c}
                       for k, row in counts.items() if any(row.values())}
        self._rows: dict[int, tuple[float, ...]] = {}
        self._probabilities: dict[int, tuple[float, ...]] = {}
        for (a, m), row in self.counts.items():
            p = interpolate(row, self.bigram._table[a])
            self._probabilities[a * n + m] = p
            self._rows[a * n + m] = _cumulative(p)
        self._n = n
        self._last = n - 1
        self._evidence = {a * n + m: sum(row.values()) for (a, m), row in self.counts.items()}

    @classmethod
    def fit(cls, triples: Iterable[tuple[str, str, str]], contexts: Sequence[str],
            events: Sequence[str], repeats: Iterable[str] = ()) -> "ContextUser":
        """From (system act, previous user act, user act) triples; ``repeats`` are the acts
        the memory (the triples' middle) skips."""
        triples = list(triples)
        bigram = WittenBellBigram.fit(((a, w) for a, _, w in triples), contexts, events)
        counts: dict[tuple[int, int], dict[int, int]] = {}
        for a, m, w in triples:
            key = (bigram.context_index(a), bigram.event_index(m))
            row = counts.setdefault(key, {})
            j = bigram.event_index(w)
            row[j] = row.get(j, 0) + 1
        return cls(bigram, counts, [bigram.event_index(w) for w in repeats])

    def probabilities(self, a: int, m: int) -> tuple[float, ...]:
        """P(· | contexts[a], events[m]) as a tuple over the events."""
        row = self._probabilities.get(a * self._n + m)
        return row if row is not None else self.bigram._table[a]

    def draw(self, a: int, m: int, u: Uniform, _bisect=bisect_right) -> int:
        """One user act index after system act ``a`` with memory ``m``, one draw of ``u``."""
        row = self._rows.get(a * self._n + m)
        if row is None:
            row = self.bigram.cumulative[a]
        j = _bisect(row, u())
        return j if j <= self._last else self._last

    def evidence(self, a: int, m: int, kb: Sequence[int] = ()) -> int:
        """The corpus turns of the context (a, m) this model draws from: c(a, m), 0 for a
        context it never saw (where it backs off to the bigram)."""
        return self._evidence.get(a * self._n + m, 0)

    def to_dict(self) -> dict[str, Any]:
        contexts, events = self.bigram.contexts, self.events
        counts: dict[str, dict[str, dict[str, int]]] = {}
        for (a, m), row in sorted(self.counts.items()):
            counts.setdefault(contexts[a], {})[events[m]] = {events[w]: c
                                                            for w, c in sorted(row.items())}
        return {"format": self.FORMAT, "version": self.VERSION, "bigram": self.bigram.to_dict(),
                "counts": counts, "repeats": [events[j] for j in sorted(self.repeats)]}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], weighted: bool = False) -> "ContextUser":
        check_header(data, cls.FORMAT, cls.VERSION)
        bigram = WittenBellBigram.from_dict(data["bigram"], weighted)
        counts: dict[tuple[int, int], dict[int, int]] = {}
        try:
            for a, by_memory in data.get("counts", {}).items():
                for m, row in by_memory.items():
                    key = (bigram.context_index(a), bigram.event_index(m))
                    for w, c in row.items():
                        counts.setdefault(key, {})[bigram.event_index(w)] = count_value(
                            c, f"({a}, {m}, {w})", weighted)
        except KeyError as exc:
            raise ValueError(f"unknown name in counts: {exc.args[0]}") from None
        raw = data.get("repeats", [])
        if not isinstance(raw, list) or not all(isinstance(w, str) for w in raw):
            raise ValueError(f"repeats: a list of user act names expected, found {raw!r}")
        unknown = [w for w in raw if w not in bigram.events]
        if unknown:
            raise ValueError(f"repeats: unknown user act {unknown[0]!r}")
        return cls(bigram, counts, [bigram.event_index(w) for w in raw])
