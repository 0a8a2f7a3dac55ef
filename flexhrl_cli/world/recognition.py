"""Speech recognition in the simulated user: recognition noise and confidence scores.

Cuayáhuitl et al. (2014), section 5.1: the values of user responses are distorted by an equally
distributed speech recognition error rate (20 %), and recognition confidence scores come from
Beta(6, 2) for good recognition and Beta(2, 6) for bad recognition.

* :func:`recognise` / :class:`RecognitionTable` — recognition noise on a value index.
* :class:`BetaConfidence` — Beta(α, β) confidence scores discretised to ConfScore's bins;
  :func:`confidence_bins` / :func:`confidence_value_indices` relate bins to Table IV's values.
* :class:`Recognition` — which act is recognised (an error stays within the act's family).

Each sample takes one uniform draw ``u()``, as everywhere in the simulated user.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from numbers import Integral
from typing import Any, Callable, Sequence

from .draw import Uniform, _cumulative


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
