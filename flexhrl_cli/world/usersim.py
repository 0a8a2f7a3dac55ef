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
* :func:`recognise` / :class:`RecognitionTable` — speech recognition noise on a value index.
* :class:`BetaConfidence` — Beta(α, β) confidence scores discretised to ConfScore's bins;
  :func:`confidence_bins` / :func:`confidence_value_indices` relate bins to Table IV's values.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from numbers import Integral
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

Uniform = Callable[[], float]

__all__ = [
    "WittenBellBigram",
    "recognise",
    "RecognitionTable",
    "BetaConfidence",
    "confidence_bins",
    "confidence_value_indices",
    "Recognition",
    "ContextUser",
    "load_user_model",
]


def _cumulative(probabilities: Sequence[float]) -> tuple[float, ...]:
    """Running sums of ``probabilities`` with the last bound forced to exactly 1.0.

    Forcing the last bound guards against rounding: ``bisect_right(cum, r)`` for any
    ``r`` in [0, 1) then always lands on a valid index.
    """
    total = 0.0
    out = []
    for p in probabilities:
        total += p
        out.append(total)
    if out:
        out[-1] = 1.0
    return tuple(out)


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
        rows = [tuple(int(c) for c in row) for row in counts]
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
    def from_dict(cls, data: Mapping[str, Any]) -> "WittenBellBigram":
        """Inverse of :meth:`to_dict`; ``ValueError`` on a wrong format/version or bad names."""
        if data.get("format", cls.FORMAT) != cls.FORMAT:
            raise ValueError(f"not a {cls.FORMAT} document: format={data.get('format')!r}")
        if data.get("version") != cls.VERSION:
            raise ValueError(f"unsupported version {data.get('version')!r} "
                             f"(expected {cls.VERSION})")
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
                if not isinstance(n, Integral) or isinstance(n, bool) or n < 0:
                    raise ValueError(f"bad count for ({context}, {event}): {n!r}")
                counts[ci[context]][ei[event]] = int(n)
        if unknown:
            raise ValueError("unknown names in counts: " + ", ".join(sorted(unknown)))
        return cls(contexts, events, counts)

    def __repr__(self) -> str:
        return (f"WittenBellBigram({len(self.contexts)} contexts, {len(self.events)} events, "
                f"{sum(map(sum, self.counts))} pairs)")


# ---------------------------------------------------------------------------------------------
# Speech recognition noise
# ---------------------------------------------------------------------------------------------


def _check_rate(error_rate: float) -> float:
    error_rate = float(error_rate)
    if not 0.0 <= error_rate <= 1.0:
        raise ValueError(f"error_rate must be in [0, 1], got {error_rate}")
    return error_rate


def recognise(correct: int, n_values: int, error_rate: float, u: Uniform) -> int:
    """The recognised value index for a user who said value ``correct`` (of ``n_values``).

    With probability ``1 - error_rate`` the correct value; otherwise a uniformly random *other*
    value (an equally distributed recognition error). One draw of ``u``: ``r = u()``;
    ``r >= error_rate`` means correct, else ``r / error_rate`` picks the wrong value.
    With a single value there is nothing to confuse it with, so it is always returned.
    """
    if not 0 <= correct < n_values:
        raise ValueError(f"correct value {correct} out of range 0..{n_values - 1}")
    error_rate = _check_rate(error_rate)
    r = u()
    if r >= error_rate or n_values == 1:
        return correct
    k = int(r / error_rate * (n_values - 1))
    if k >= n_values - 1:
        k = n_values - 2
    return k if k < correct else k + 1


class RecognitionTable:
    """Precompiled :func:`recognise` for ``n_values`` values, optionally restricted.

    ``allowed`` (default: all of ``0..n_values-1``) is the set of values the user can say and
    the recogniser can confuse them with — e.g. a variable's values without ``null``. An error
    replaces ``correct`` by a uniformly random other allowed value. ``sample(correct, u)`` uses
    one draw; ``correct`` must be allowed (``ValueError`` otherwise).
    """

    def __init__(self, n_values: int, error_rate: float,
                 allowed: Sequence[int] | None = None) -> None:
        if n_values < 1:
            raise ValueError("n_values must be at least 1")
        self.n_values = int(n_values)
        self.error_rate = _check_rate(error_rate)
        values = tuple(range(n_values)) if allowed is None else tuple(int(a) for a in allowed)
        if not values:
            raise ValueError("allowed must not be empty")
        bad = [a for a in values if not 0 <= a < n_values]
        if bad:
            raise ValueError(f"allowed values out of range 0..{n_values - 1}: {bad}")
        if len(set(values)) != len(values):
            raise ValueError("allowed values must be distinct")
        self.allowed = values
        # per correct value: (others, scale, last index) with scale = len(others) / error_rate
        self._rows: dict[int, tuple[tuple[int, ...], float, int]] = {}
        for c in values:
            others = tuple(a for a in values if a != c)
            scale = len(others) / self.error_rate if self.error_rate > 0 and others else 0.0
            self._rows[c] = (others, scale, len(others) - 1)

    def sample(self, correct: int, u: Uniform) -> int:
        """The recognised value for ``correct``: one draw of ``u``."""
        r = u()
        try:
            others, scale, last = self._rows[correct]
        except KeyError:
            raise ValueError(f"value {correct} is not allowed") from None
        if r >= self.error_rate or last < 0:
            return correct
        k = int(r * scale)
        return others[k if k <= last else last]


# ---------------------------------------------------------------------------------------------
# Confidence scores
# ---------------------------------------------------------------------------------------------


def _positive_integer(x: Any, name: str) -> int:
    if isinstance(x, bool):
        raise ValueError(f"{name} must be a positive integer, got {x!r}")
    if isinstance(x, Integral):
        value = int(x)
    elif isinstance(x, float) and x.is_integer():
        value = int(x)
    else:
        raise ValueError(f"{name} must be a positive integer (only integer Beta parameters "
                         f"are supported), got {x!r}")
    if value < 1:
        raise ValueError(f"{name} must be a positive integer, got {x!r}")
    return value


def regularised_incomplete_beta(x: float, a: int, b: int) -> float:
    """``I_x(a, b)``, the Beta(a, b) CDF at ``x``, for positive integers ``a``, ``b``.

    For integers it is a binomial tail:
    ``I_x(a, b) = Σ_{j=a}^{a+b-1} C(a+b-1, j) x^j (1-x)^(a+b-1-j)``.
    """
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    n = a + b - 1
    return math.fsum(math.comb(n, j) * x ** j * (1.0 - x) ** (n - j) for j in range(a, n + 1))


class BetaConfidence:
    """Confidence scores from Beta(α, β), discretised into bins; integer α, β only.

    ``bins`` is either a number of equal-width bins (default 10) or the sequence of increasing
    upper bin edges, ending at 1.0 (e.g. ``confidence_bins(table_iv["ConfScore"])``). Bin ``i``
    is the half-open interval ``(edge[i-1], edge[i]]`` with ``edge[-1] = 0``; with the default
    ten bins: x ∈ (0, 0.1] → bin 0 (ConfScore "0.1"), (0.1, 0.2] → bin 1 ("0.2"), …,
    (0.9, 1.0] → bin 9 ("1.0"). Probabilities are exact (from the Beta CDF), not sampled.

    Good recognition: ``BetaConfidence(6, 2)``; bad recognition: ``BetaConfidence(2, 6)``.
    """

    def __init__(self, alpha: int, beta: int, bins: int | Sequence[float] = 10) -> None:
        self.alpha = _positive_integer(alpha, "alpha")
        self.beta = _positive_integer(beta, "beta")
        if isinstance(bins, Integral) and not isinstance(bins, bool):
            if bins < 1:
                raise ValueError("bins must be at least 1")
            edges = tuple(k / int(bins) for k in range(1, int(bins) + 1))
        else:
            edges = tuple(float(e) for e in bins)  # type: ignore[union-attr]
            if not edges:
                raise ValueError("bins must not be empty")
            if any(not (0.0 < e <= 1.0) for e in edges):
                raise ValueError("bin edges must lie in (0, 1]")
            if any(b <= a for a, b in zip(edges, edges[1:])):
                raise ValueError("bin edges must be strictly increasing")
            if edges[-1] != 1.0:
                raise ValueError("the last bin edge must be 1.0")
        #: Upper bin edges; bin ``i`` is ``(edges[i-1], edges[i]]``.
        self.edges: tuple[float, ...] = edges
        cdf = [0.0] + [regularised_incomplete_beta(e, self.alpha, self.beta) for e in edges]
        cdf[-1] = 1.0
        #: Exact probability of each bin (sum to 1).
        self.probabilities: tuple[float, ...] = tuple(
            max(hi - lo, 0.0) for lo, hi in zip(cdf, cdf[1:]))
        self.cumulative: tuple[float, ...] = _cumulative(self.probabilities)
        self._last = len(edges) - 1

    @property
    def mean(self) -> float:
        """Mean of the continuous Beta(α, β): α / (α + β)."""
        return self.alpha / (self.alpha + self.beta)

    def sample(self, u: Uniform, _bisect=bisect_right) -> int:
        """A bin index in ``0..len(edges)-1`` with one draw of ``u``."""
        i = _bisect(self.cumulative, u())
        return i if i <= self._last else self._last

    def __repr__(self) -> str:
        return f"BetaConfidence({self.alpha}, {self.beta}, bins={len(self.edges)})"


def _numeric_values(values: Sequence[str]) -> list[tuple[int, float]]:
    out = []
    for index, value in enumerate(values):
        if value == "null":
            continue
        try:
            out.append((index, float(value)))
        except (TypeError, ValueError):
            raise ValueError(f"confidence value {value!r} is neither 'null' nor a number") from None
    if not out:
        raise ValueError("no numeric confidence values")
    numbers = [x for _, x in out]
    if any(b <= a for a, b in zip(numbers, numbers[1:])):
        raise ValueError("confidence values must be strictly increasing")
    if not 0.0 < numbers[0] or numbers[-1] != 1.0:
        raise ValueError("confidence values must lie in (0, 1] and end at 1.0")
    return out


def confidence_bins(values: Sequence[str]) -> tuple[float, ...]:
    """Upper bin edges for ConfScore's values, skipping ``"null"``.

    ``confidence_bins(("null", "0.1", …, "1.0")) == (0.1, 0.2, …, 1.0)``; pass the result as
    ``BetaConfidence(α, β, bins=...)``. Bin ``i`` is the ``i``-th non-null value; see
    :func:`confidence_value_indices` for the value index of each bin.
    """
    return tuple(x for _, x in _numeric_values(values))


def confidence_value_indices(values: Sequence[str]) -> tuple[int, ...]:
    """For each bin of :func:`confidence_bins`, the index of its value in ``values``.

    With Table IV's ``("null", "0.1", …, "1.0")`` this is ``(1, 2, …, 10)``.
    """
    return tuple(i for i, _ in _numeric_values(values))


class Recognition:
    """Simulated speech recognition of user acts, with confidence scores (section 5.1).

    The paper distorts *the values* of user responses at an error rate of 20 %.  Here a value is
    distorted within its act's family (``families``: ``((acts, error_rate), ...)``): a wrong
    yes/no, a wrong role, a wrong answer choice.  A distorted act becomes a uniformly random
    other act of its family; the act of a one-act family (a name, an answer) keeps its name, its
    value is simply wrong.  Acts in no family carry no value and are never distorted.  The
    confidence is drawn from Beta(6,2) (``good``) for a value heard right and from Beta(2,6)
    (``bad``) for a distorted one.  One draw decides the distortion and picks the wrong act, one
    more draws the confidence.
    """

    def __init__(self, acts: Sequence[str], values: Sequence[str],
                 families: Sequence[tuple[Sequence[str], float]] = (),
                 good: tuple[int, int] = (6, 2), bad: tuple[int, int] = (2, 6)) -> None:
        self.acts = tuple(acts)
        self.values = tuple(values)
        index = {a: i for i, a in enumerate(self.acts)}
        #: per act index: (its family's other acts, the value error rate)
        self.rows: list[tuple[tuple[int, ...], float]] = [((), 0.0)] * len(self.acts)
        for members, rate in families:
            rate = _check_rate(rate)
            unknown = [a for a in members if a not in index]
            if unknown:
                raise ValueError(f"unknown user act in a recognition family: {unknown[0]}")
            ids = [index[a] for a in members]
            for i in ids:
                if i == 0:
                    raise ValueError(f"{self.acts[0]} (nothing said) cannot be in a family")
                self.rows[i] = (tuple(j for j in ids if j != i), rate)
        bins = confidence_bins(self.values)
        self.value_of_bin = confidence_value_indices(self.values)
        self.good = BetaConfidence(*good, bins=bins)
        self.bad = BetaConfidence(*bad, bins=bins)

    def hear(self, act: int, u: Callable[[], float]) -> tuple[int, int]:
        """(recognised act index, confidence value index); (0, -1) for no act."""
        if act == 0:
            return 0, -1
        others, rate = self.rows[act]
        r = u()
        if r >= rate:
            return act, self.value_of_bin[self.good.sample(u)]
        if others:
            k = int(r / rate * len(others))
            act = others[k if k < len(others) else len(others) - 1]
        return act, self.value_of_bin[self.bad.sample(u)]


class ContextUser:
    """User acts with memory: P(a_usr | a_sys, the user's previous act), Witten-Bell backoff.

    With ``c(a, m, w)`` the count of user act ``w`` after system act ``a`` when the user's last
    spoken act was ``m`` (``None`` before they said anything; silent turns do not change it),
    ``c(a, m) = Σ_w c(a, m, w)`` and ``T(a, m)`` the number of distinct acts seen there::

        P(w | a, m) = (c(a, m, w) + T(a, m) · P_bigram(w | a)) / (c(a, m) + T(a, m))

    and ``P_bigram(w | a)`` for a context never seen: the paper's Witten-Bell bigram
    (:class:`WittenBellBigram`), which the model contains and backs off to.
    """

    FORMAT = "flexhrl-witten-bell-context"
    VERSION = 1

    def __init__(self, bigram: WittenBellBigram,
                 counts: Mapping[tuple[int, int], Mapping[int, int]]) -> None:
        self.bigram = bigram
        self.events = bigram.events
        n = len(self.events)
        self.counts = {k: {w: int(c) for w, c in row.items() if c}
                       for k, row in counts.items() if any(row.values())}
        self._rows: dict[int, tuple[float, ...]] = {}
        self._probabilities: dict[int, tuple[float, ...]] = {}
        for (a, m), row in self.counts.items():
            total, types = sum(row.values()), len(row)
            base = self.bigram._table[a]
            p = tuple((row.get(w, 0) + types * base[w]) / (total + types) for w in range(n))
            self._probabilities[a * n + m] = p
            self._rows[a * n + m] = _cumulative(p)
        self._n = n
        self._last = n - 1

    @classmethod
    def fit(cls, triples: Iterable[tuple[str, str, str]], contexts: Sequence[str],
            events: Sequence[str]) -> "ContextUser":
        """From (system act, previous user act, user act) triples."""
        triples = list(triples)
        bigram = WittenBellBigram.fit(((a, w) for a, _, w in triples), contexts, events)
        counts: dict[tuple[int, int], dict[int, int]] = {}
        for a, m, w in triples:
            key = (bigram.context_index(a), bigram.event_index(m))
            row = counts.setdefault(key, {})
            j = bigram.event_index(w)
            row[j] = row.get(j, 0) + 1
        return cls(bigram, counts)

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

    def to_dict(self) -> dict[str, Any]:
        contexts, events = self.bigram.contexts, self.events
        counts: dict[str, dict[str, dict[str, int]]] = {}
        for (a, m), row in sorted(self.counts.items()):
            counts.setdefault(contexts[a], {})[events[m]] = {events[w]: c
                                                            for w, c in sorted(row.items())}
        return {"format": self.FORMAT, "version": self.VERSION, "bigram": self.bigram.to_dict(),
                "counts": counts}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ContextUser":
        if data.get("format") != cls.FORMAT:
            raise ValueError(f"not a {cls.FORMAT} document: format={data.get('format')!r}")
        if data.get("version") != cls.VERSION:
            raise ValueError(f"unsupported version {data.get('version')!r} "
                             f"(expected {cls.VERSION})")
        bigram = WittenBellBigram.from_dict(data["bigram"])
        counts: dict[tuple[int, int], dict[int, int]] = {}
        try:
            for a, by_memory in data.get("counts", {}).items():
                for m, row in by_memory.items():
                    key = (bigram.context_index(a), bigram.event_index(m))
                    for w, c in row.items():
                        if not isinstance(c, Integral) or isinstance(c, bool) or c < 0:
                            raise ValueError(f"bad count for ({a}, {m}, {w}): {c!r}")
                        counts.setdefault(key, {})[bigram.event_index(w)] = int(c)
        except KeyError as exc:
            raise ValueError(f"unknown name in counts: {exc.args[0]}") from None
        return cls(bigram, counts)


def load_user_model(data: Mapping[str, Any]) -> WittenBellBigram | ContextUser:
    """The user model saved in ``data`` (``user.json``), whichever of the two kinds it is."""
    if data.get("format") == ContextUser.FORMAT:
        return ContextUser.from_dict(data)
    return WittenBellBigram.from_dict(data)
