"""The user model that sees the state: P(a_usr | a_sys, one state variable of a_sys's).

:class:`StateUser` is the fitted user of ``models.user: state``: for each system act, the
corpus's BIC picks at most one state variable (:func:`choose_variables`) whose value the user's
reply depends on (in the quiz, how many rounds were played when the robot asks whether to go
on); acts without one use the context model of ``usersim.py``.  :func:`load_user_model` reads
whichever of the three kinds ``user.json`` holds.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from typing import Any, Iterable, Mapping, Sequence

from .draw import Uniform, _cumulative
from .usersim import (ContextUser, WittenBellBigram, _number, check_header, count_value,
                      interpolate)

__all__ = ["StateUser", "choose_variables", "load_user_model"]


class StateUser:
    """User acts that depend on the state: P(a_usr | a_sys, one state variable of a_sys's).

    For a system act ``a`` with a variable ``v(a)`` (chosen by :func:`choose_variables`), with
    ``c(a, x, w)`` the count of user act ``w`` after ``a`` when ``v(a)`` had value ``x``::

        P(w | a, x) = (c(a, x, w) + T(a, x) · P_bigram(w | a)) / (c(a, x) + T(a, x))

    backing off to the bigram for a value never seen.  A system act without a variable uses the
    context model (:class:`ContextUser`, the user's last act), which this model contains.
    """

    FORMAT = "flexhrl-witten-bell-state"
    VERSION = 1

    def __init__(self, context: ContextUser, variables: Mapping[int, str],
                 counts: Mapping[tuple[int, str], Mapping[int, int]]) -> None:
        self.context = context
        self.bigram = context.bigram
        self.events = context.events
        self.repeats = context.repeats
        self.variables = dict(variables)  # system act index -> variable name
        self.counts = {k: {w: _number(c) for w, c in row.items() if c}
                       for k, row in counts.items() if any(row.values())}
        self._probabilities = {key: interpolate(row, self.bigram._table[key[0]])
                               for key, row in self.counts.items()}
        self._rows: list[dict[int, tuple[float, ...]]] = []  # per act, value -> cumulative row
        self._where: list[int] = []  # per act, the KB index of its variable (-1: none); bind()

    @classmethod
    def fit(cls, quads: Iterable[tuple[str, str, str, Mapping[str, str]]], contexts: Sequence[str],
            events: Sequence[str], variables: Mapping[str, str],
            repeats: Iterable[str] = ()) -> "StateUser":
        """From (system act, previous user act, user act, the state before) turns; ``variables``
        maps a system act to its state variable (:func:`choose_variables`); ``repeats`` as for
        :meth:`ContextUser.fit`."""
        quads = list(quads)
        context = ContextUser.fit(((a, m, w) for a, m, w, _ in quads), contexts, events, repeats)
        bigram = context.bigram
        counts: dict[tuple[int, str], dict[int, int]] = {}
        for a, _, w, state in quads:
            if a in variables:
                row = counts.setdefault((bigram.context_index(a), state[variables[a]]), {})
                j = bigram.event_index(w)
                row[j] = row.get(j, 0) + 1
        return cls(context, {bigram.context_index(a): v for a, v in variables.items()}, counts)

    def probabilities(self, a: int, m: int, state: Mapping[str, str]) -> tuple[float, ...]:
        """P(· | contexts[a], events[m], the state) as a tuple over the events."""
        v = self.variables.get(a)
        if v is None:
            return self.context.probabilities(a, m)
        return self._probabilities.get((a, state[v]), self.bigram._table[a])

    def bind(self, index: Mapping[str, int], values: Sequence[Sequence[str]]) -> None:
        """Compile for drawing in a world whose KB holds variable ``name`` at ``index[name]``
        with value names ``values[i]``: per system act, that KB index and a row per value."""
        self._where = [-1] * len(self.bigram.contexts)
        self._rows = [{} for _ in self.bigram.contexts]
        self._evidence: list[list[int]] = [[] for _ in self.bigram.contexts]
        for a, v in self.variables.items():
            if v not in index:
                raise ValueError(f"the state user model's variable {v!r} is not in the domain")
            i = self._where[a] = index[v]
            self._rows[a] = {k: _cumulative(self._probabilities.get((a, x), self.bigram._table[a]))
                             for k, x in enumerate(values[i])}
            self._evidence[a] = [sum(self.counts.get((a, x), {}).values()) for x in values[i]]

    def draw(self, a: int, m: int, u: Uniform, kb: Sequence[int] = (),
             _bisect=bisect_right) -> int:
        """One user act index after system act ``a`` with memory ``m`` in state ``kb`` (after
        :meth:`bind`), one draw of ``u``."""
        i = self._where[a]
        if i < 0:
            return self.context.draw(a, m, u)
        row = self._rows[a][kb[i]]
        j = _bisect(row, u())
        return j if j < len(row) else len(row) - 1

    def evidence(self, a: int, m: int, kb: Sequence[int] = ()) -> int:
        """The corpus turns of the context this model draws from (after :meth:`bind`): c(a, x)
        for an act with a variable (x its value in ``kb``), else the context model's c(a, m)."""
        i = self._where[a]
        return self.context.evidence(a, m) if i < 0 else self._evidence[a][kb[i]]

    def to_dict(self) -> dict[str, Any]:
        contexts, events = self.bigram.contexts, self.events
        counts: dict[str, dict[str, dict[str, int]]] = {}
        for (a, x), row in sorted(self.counts.items()):
            counts.setdefault(contexts[a], {})[x] = {events[w]: c for w, c in sorted(row.items())}
        return {"format": self.FORMAT, "version": self.VERSION, "context": self.context.to_dict(),
                "variables": {contexts[a]: v for a, v in sorted(self.variables.items())},
                "counts": counts}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], weighted: bool = False) -> "StateUser":
        check_header(data, cls.FORMAT, cls.VERSION)
        context = ContextUser.from_dict(data["context"], weighted)
        bigram = context.bigram
        variables, counts = {}, {}
        try:
            for a, v in dict(data.get("variables", {})).items():
                if not isinstance(v, str):
                    raise ValueError(f"bad variable for {a}: {v!r}")
                variables[bigram.context_index(a)] = v
            for a, by_value in dict(data.get("counts", {})).items():
                ai = bigram.context_index(a)
                if ai not in variables:
                    raise ValueError(f"counts for {a}, which has no variable")
                for x, row in dict(by_value).items():
                    for w, c in dict(row).items():
                        counts.setdefault((ai, str(x)), {})[bigram.event_index(w)] = \
                            count_value(c, f"({a}, {x}, {w})", weighted)
        except KeyError as exc:
            raise ValueError(f"unknown name in the state user model: {exc.args[0]}") from None
        return cls(context, variables, counts)


def choose_variables(quads: Sequence[tuple[str, str, str, Mapping[str, str]]],
                     candidates: Sequence[str]) -> dict[str, str]:
    """Per system act, the state variable that best tells its user acts apart, if any.

    For act a with n turns, the score of grouping its user acts by variable v is the
    log-likelihood of the counts per value of v minus (k/2)·log n, with k the free parameters
    (a distribution over a's user acts per value of v): BIC.  The act gets the best v when that
    beats no grouping at all; ties go to the earlier candidate.
    """
    by_act: dict[str, list[tuple[str, Mapping[str, str]]]] = {}
    for a, _, w, state in quads:
        by_act.setdefault(a, []).append((w, state))
    chosen = {}
    for a, rows in by_act.items():
        n = len(rows)
        best, best_v = _bic([(0, w) for w, _ in rows], n), None
        for v in candidates:
            score = _bic([(state[v], w) for w, state in rows], n)
            if score > best + 1e-9:
                best, best_v = score, v
        if best_v is not None:
            chosen[a] = best_v
    return chosen


def _bic(pairs: Sequence[tuple[Any, str]], n: int) -> float:
    """Log-likelihood of the user acts grouped by value, less (k/2)·log n: k = (values seen)
    × (distinct user acts after the system act, less one)."""
    groups: dict[Any, dict[str, int]] = {}
    for x, w in pairs:
        row = groups.setdefault(x, {})
        row[w] = row.get(w, 0) + 1
    ll = 0.0
    for row in groups.values():
        total = sum(row.values())
        ll += sum(c * math.log(c / total) for c in row.values())
    k = len(groups) * (len({w for _, w in pairs}) - 1)
    return ll - 0.5 * k * math.log(n)


def load_user_model(data: Mapping[str, Any]) -> WittenBellBigram | ContextUser | StateUser:
    """The user model saved in ``data`` (``user.json``), whichever of the three kinds it is
    (``latentuser.load_any`` reads the latent one too)."""
    if data.get("format") == StateUser.FORMAT:
        return StateUser.from_dict(data)
    if data.get("format") == ContextUser.FORMAT:
        return ContextUser.from_dict(data)
    return WittenBellBigram.from_dict(data)
