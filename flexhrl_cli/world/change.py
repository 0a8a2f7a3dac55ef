"""T as joint changes: what one system act does to the state, drawn as one coherent change.

Sampling each f'_i on its own from a Bayesian network gives joint states no dialogue ever showed
(an answer heard as wrong leading to AnswerState = correct; a question closed in one variable and
still open in another).  So T draws, after system act a and recognised user act h in state s,
one *change* (the new values of the variables that changed, all at once) from an interpolated
Witten-Bell model over five levels of context:

1. (a, h, s): the whole state before, observed and logged variables;
2. (a, h, s restricted to R(a)): R(a) holds the variables a changes anywhere in the corpus and
   the inputs the network found their next values to depend on; a change seen at this level
   only sets variables of R(a), from the values they had when it was seen;
3. (a, h): what the act does after that user act (the values it sets), whatever the state;
4. (a, s restricted to R(a)): what the act does in that state, whatever the user said;
5. (a): what the act does, whatever the state and the user;
6. the Bayesian network (``models/bayesnet.py``), every f'_i drawn in a fixed order given the
   inputs and the earlier draws.

The levels that keep h come first: what the user said decides most of a change (a request to
switch roles resets the round; an answer moves the question on), so a change seen after one user
act is passed to turns with another only after every level that tells them apart.

A change sets each variable it touches to a value, except where a value is better told as a
step from the one before.  On a turn where the act did something, the change sets every target
the corpus shows the act changing after that user act, to its value on this turn, even where
the value stayed the same: a score given when the game was already over says "game over", and
drawn at a level blind to the state it must still end the game, not leave it running.  A turn
where nothing changed (the user did not let the act happen) stays "no change".  For a
*counter* (a variable whose values are the integers 0, 1, 2, … in order) and act a: if the
corpus
shows fewer distinct steps (new − old) than distinct new values, a's changes of it are
kept as steps (``SHIFT + step``), and drawing the change moves the counter by that step
(within its values).  So a counter's "one more" drawn at a level that ignores the state (3, 5)
is still one more, not the value the counter had where the change was seen.

With ``c(x, k)`` the count of change ``k`` in context x, ``c(x)`` their sum and ``T(x)`` the
number of distinct changes seen in x, level x keeps weight λ(x) = c(x) / (c(x) + T(x)) and
passes 1 − λ(x) to the next level (λ = 0 for a context never seen)::

    P(k | x1) = λ(x1) c(x1, k) / c(x1)
                + (1 − λ(x1)) [λ(x2) c(x2, k) / c(x2) + (1 − λ(x2)) [...]]

down to the network, which takes what the last level leaves.

Fitting (``ChangeModel.fit``) counts; ``ChangeModel.arrays`` / ``ChangeModel.from_arrays`` store
the counts as numpy arrays (``compiled.npz``); ``JointSampler`` draws with a few uniform draws
and a dictionary look-up.  No pgmpy here.
"""

from __future__ import annotations

from bisect import bisect_right
from operator import itemgetter
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

Uniform = Callable[[], float]
Key = tuple[int, int, tuple[int, ...]]
# the levels of context, as named in the arrays: (name, keeps h, which state values)
LEVELS = (("exact", True, "all"), ("relevant", True, "relevant"), ("act_heard", True, "none"),
          ("act_state", False, "relevant"), ("act", False, "none"))

__all__ = ["ChangeModel", "JointSampler", "NetworkSampler", "change_of", "SHIFT"]

SHIFT = 16384  # a change value >= SHIFT // 2 is a step, SHIFT + (new index − old index)


def change_of(before: Sequence[int], after: Sequence[int],
              steps: Sequence[bool] = ()) -> tuple[int, ...]:
    """The change from ``before`` to ``after`` (target values): the new value, or −1 if the same;
    ``SHIFT + (after − before)`` for the targets ``steps`` marks."""
    return tuple(-1 if b2 == b1 else SHIFT + b2 - b1 if j < len(steps) and steps[j] else b2
                 for j, (b1, b2) in enumerate(zip(before, after)))


def _moved(value: int, code: int, top: int) -> int:
    """``value`` after change code ``code`` (a step or a value), within 0..top."""
    if code < SHIFT // 2:
        return code
    return min(max(value + code - SHIFT, 0), top)


def _step_targets(turns, n_system: int, target_inputs, counters: Sequence[bool]
                  ) -> list[list[bool]]:
    """Per act and target: is the target a counter whose changes are better told as steps?"""
    n_targets = len(target_inputs)
    values = [[set() for _ in range(n_targets)] for _ in range(n_system)]
    steps = [[set() for _ in range(n_targets)] for _ in range(n_system)]
    for a, _, before, after in turns:
        for j, i in enumerate(target_inputs):
            if after[i] != before[i]:
                values[a][j].add(after[i])
                steps[a][j].add(after[i] - before[i])
    return [[j < len(counters) and counters[j] and len(steps[a][j]) < len(values[a][j])
             for j in range(n_targets)] for a in range(n_system)]


def _positions(which: str, n_inputs: int, relevant: Sequence[int]) -> Sequence[int]:
    return range(n_inputs) if which == "all" else relevant if which == "relevant" else ()


def _getter(positions: Sequence[int]) -> Callable[[Sequence[int]], tuple[int, ...]]:
    positions = list(positions)
    if not positions:
        return lambda values: ()
    if len(positions) == 1:
        i = positions[0]
        return lambda values: (values[i],)
    return itemgetter(*positions)


class ChangeModel:
    """Counts of joint changes at two levels of context (see the module's docstring).

    ``inputs`` are the state variables of the contexts (positions 0..n−1), ``targets`` the
    variables T changes, given as input positions (``target_inputs[j]`` is the input holding
    target j's current value).  ``relevant[a]`` are the input positions of levels 2 and 3 for
    system act a.  ``changes[k]`` is change k (one new value or −1 per target); ``levels[n]``
    maps a context key ``(a, h, values)`` of level n to ``{change: count}`` (h = −1 where the
    level ignores it, ``values`` as ``LEVELS`` says).
    """

    LEVELS = LEVELS  # for the compiled loop (engine/compiled_learnt.py), which may not import it

    def __init__(self, target_inputs: Sequence[int], relevant: Sequence[Sequence[int]],
                 changes: Sequence[tuple[int, ...]],
                 levels: Sequence[Mapping[Key, Mapping[int, int]]],
                 tops: Sequence[int] = ()) -> None:
        self.target_inputs = tuple(int(i) for i in target_inputs)
        # the highest value index of each target (a step stays within 0..top)
        self.tops = tuple(int(v) for v in tops) or (SHIFT - 1,) * len(self.target_inputs)
        self.relevant = tuple(tuple(int(i) for i in r) for r in relevant)
        self.changes = [tuple(int(v) for v in c) for c in changes]
        self.levels = [{k: dict(v) for k, v in level.items()} for level in levels]
        self._getters = [_getter(r) for r in self.relevant]
        # per level and context: (λ, ((change, c / c(x)), ...)), for the mixtures
        self._rows = [{key: (sum(row.values()) / (sum(row.values()) + len(row)),
                             tuple((k, c / sum(row.values())) for k, c in row.items()))
                       for key, row in level.items() if row} for level in self.levels]

    # -- fitting ------------------------------------------------------------------------------

    @classmethod
    def fit(cls, turns: Iterable[tuple[int, int, Sequence[int], Sequence[int]]], *,
            n_system: int, target_inputs: Sequence[int],
            depends: Mapping[int, Sequence[int]] | None = None,
            sizes: Sequence[int] = (), counters: Sequence[bool] = ()) -> "ChangeModel":
        """Count ``(a, h, inputs before, inputs after)`` turns.

        ``depends`` maps a target position to the input positions its next value depends on
        (the network's input parents); they join R(a) for every act a that changes the target.
        ``sizes`` are the targets' numbers of values (steps stay within them); ``counters``
        marks the targets that are counters (see the module's docstring).
        """
        turns = [(int(a), int(h), tuple(b), tuple(x)) for a, h, b, x in turns]
        target_inputs = list(target_inputs)
        depends = depends or {}
        stepped = _step_targets(turns, n_system, target_inputs, counters)
        encoded = []
        heard: dict[tuple[int, int], set[int]] = {}  # the targets act a changes after h
        for a, h, before, after in turns:
            change = change_of([before[i] for i in target_inputs],
                               [after[i] for i in target_inputs], stepped[a])
            for j, v in enumerate(change):
                if v >= 0:
                    heard.setdefault((a, h), set()).add(j)
            encoded.append((a, h, before, after, change))
        # a turn where the act did something sets every target it sets after that user act
        # elsewhere, to its value (the same one, if so): a score given while the game was
        # already over says "game over", which drawn in another state must set it
        for n, (a, h, before, after, change) in enumerate(encoded):
            if any(v >= 0 for v in change):
                change = tuple(after[target_inputs[j]] if v == -1 and j in heard[(a, h)]
                               and not stepped[a][j] else v for j, v in enumerate(change))
            encoded[n] = (a, h, before, change)
        touched: list[set[int]] = [set() for _ in range(n_system)]  # what a changes, after any h
        for (a, _), js in heard.items():
            touched[a] |= js
        relevant = []
        for a in range(n_system):
            positions = {target_inputs[j] for j in touched[a]}
            for j in touched[a]:
                positions.update(depends.get(j, ()))
            relevant.append(tuple(sorted(positions)))
        index: dict[tuple[int, ...], int] = {}
        changes: list[tuple[int, ...]] = []
        levels: list[dict[Key, dict[int, int]]] = [{} for _ in LEVELS]
        tops = [int(n) - 1 for n in sizes]
        model = cls(target_inputs, relevant, [], [], tops)
        for a, h, before, change in encoded:
            k = index.get(change)
            if k is None:
                k = index[change] = len(changes)
                changes.append(change)
            for level, key in zip(levels, model.keys(a, h, before)):
                row = level.setdefault(key, {})
                row[k] = row.get(k, 0) + 1
        return cls(target_inputs, relevant, changes, levels, tops)

    # -- probabilities -------------------------------------------------------------------------

    def keys(self, a: int, h: int, before: Sequence[int]) -> tuple[Key, ...]:
        before = tuple(before)
        relevant = self._getters[a](before)
        values = {"all": before, "relevant": relevant, "none": ()}
        return tuple((a, h if keep else -1, values[which]) for _, keep, which in LEVELS)

    def mixture(self, a: int, h: int, before: Sequence[int]) -> tuple[dict[int, float], float]:
        """``({change: probability}, the probability left to the network)`` in context (a, h, s)."""
        return self._mixture(zip(self._rows, self.keys(a, h, before)))

    def mixture_relevant(self, a: int, h: int, relevant: tuple[int, ...]
                         ) -> tuple[dict[int, float], float]:
        """The mixture of a state never seen whole: levels 2 on, from the values of R(a)."""
        keys = tuple((a, h if keep else -1, relevant if which == "relevant" else ())
                     for _, keep, which in LEVELS[1:])
        return self._mixture(zip(self._rows[1:], keys))

    @staticmethod
    def _mixture(pairs) -> tuple[dict[int, float], float]:
        out: dict[int, float] = {}
        left = 1.0
        for level, key in pairs:
            found = level.get(key)
            if found is None:
                continue
            lam, row = found
            weight = left * lam
            for k, p in row:
                out[k] = out.get(k, 0.0) + weight * p
            left *= 1.0 - lam
        return out, left

    def apply(self, k: int, before: Sequence[int]) -> tuple[int, ...]:
        """The inputs after change ``k`` in state ``before``."""
        after = list(before)
        for j, v in enumerate(self.changes[k]):
            if v >= 0:
                i = self.target_inputs[j]
                after[i] = _moved(before[i], v, self.tops[j])
        return tuple(after)

    # -- saving --------------------------------------------------------------------------------

    def arrays(self, n_inputs: int, prefix: str = "change/") -> dict[str, np.ndarray]:
        """The counts as numpy arrays (for ``compiled.npz``)."""
        n_system = len(self.relevant)
        relevant = np.zeros((n_system, n_inputs), dtype=np.int8)
        for a, r in enumerate(self.relevant):
            relevant[a, list(r)] = 1
        out = {prefix + "targets": np.asarray(self.target_inputs, dtype=np.int32),
               prefix + "tops": np.asarray(self.tops, dtype=np.int32),
               prefix + "relevant": relevant,
               prefix + "changes": np.asarray(self.changes, dtype=np.int16).reshape(
                   len(self.changes), len(self.target_inputs))}
        for level, (name, _, which) in zip(self.levels, LEVELS):
            keys = np.full((len(level), 2 + n_inputs), -1, dtype=np.int16)
            offsets = np.zeros(len(level) + 1, dtype=np.int64)
            outcomes, counts = [], []
            for i, ((a, h, values), row) in enumerate(level.items()):
                keys[i, 0], keys[i, 1] = a, h
                positions = _positions(which, n_inputs, self.relevant[a])
                for p, v in zip(positions, values):
                    keys[i, 2 + p] = v
                for k in sorted(row):
                    outcomes.append(k)
                    counts.append(row[k])
                offsets[i + 1] = len(outcomes)
            out[f"{prefix}{name}/keys"] = keys
            out[f"{prefix}{name}/offsets"] = offsets
            out[f"{prefix}{name}/outcomes"] = np.asarray(outcomes, dtype=np.int32)
            out[f"{prefix}{name}/counts"] = np.asarray(counts, dtype=np.int32)
        return out

    @classmethod
    def from_arrays(cls, data: Mapping[str, np.ndarray], prefix: str = "change/") -> "ChangeModel":
        """Inverse of :meth:`arrays`; ``ValueError`` or ``KeyError`` when they do not fit."""
        target_inputs, relevant, changes, tops, n_inputs = _read_header(data, prefix)
        levels = [_read_level(data, f"{prefix}{name}", which, n_inputs, relevant, len(changes))
                  for name, _, which in LEVELS]
        return cls(target_inputs, relevant, changes, levels, tops)


def _read_header(data: Mapping[str, np.ndarray], prefix: str):
    """The targets, R(a), the changes and the tops of ``ChangeModel.arrays``, checked."""
    target_inputs = [int(i) for i in data[prefix + "targets"]]
    relevant_mask = np.asarray(data[prefix + "relevant"])
    relevant = [tuple(int(i) for i in np.flatnonzero(row)) for row in relevant_mask]
    changes = [tuple(int(v) for v in row) for row in np.asarray(data[prefix + "changes"])]
    if relevant_mask.ndim != 2 or any(len(c) != len(target_inputs) for c in changes):
        raise ValueError(f"{prefix}changes: tables of inconsistent shapes")
    n_inputs = relevant_mask.shape[1]
    if any(not 0 <= i < n_inputs for i in target_inputs):
        raise ValueError(f"{prefix}targets: an input index out of range")
    tops = [int(v) for v in data[prefix + "tops"]]
    if len(tops) != len(target_inputs) or any(v < 0 for v in tops):
        raise ValueError(f"{prefix}tops: one highest value index per target expected")
    for c in changes:
        for v, top in zip(c, tops):
            if not (v == -1 or 0 <= v <= top or (v >= SHIFT // 2 and abs(v - SHIFT) <= top)):
                raise ValueError(f"{prefix}changes: a value or step out of range ({v})")
    return target_inputs, relevant, changes, tops, n_inputs


def _read_level(data: Mapping[str, np.ndarray], name: str, which: str, n_inputs: int,
                relevant: list[tuple[int, ...]], n_changes: int) -> dict[Key, dict[int, int]]:
    """One backoff level of ``ChangeModel.arrays`` (``name``: its key prefix), checked."""
    keys = np.asarray(data[f"{name}/keys"])
    offsets = np.asarray(data[f"{name}/offsets"])
    outcomes = np.asarray(data[f"{name}/outcomes"])
    counts = np.asarray(data[f"{name}/counts"])
    if keys.shape[1] != 2 + n_inputs or len(offsets) != len(keys) + 1:
        raise ValueError(f"{name}: tables of inconsistent shapes")
    if len(outcomes) and (outcomes.max() >= n_changes or outcomes.min() < 0):
        raise ValueError(f"{name}: a change index out of range")
    level: dict[Key, dict[int, int]] = {}
    for i, row in enumerate(keys.tolist()):
        a, h = row[0], row[1]
        if not 0 <= a < len(relevant):
            raise ValueError(f"{name}: a system act index out of range")
        values = tuple(row[2 + p] for p in _positions(which, n_inputs, relevant[a]))
        lo, hi = int(offsets[i]), int(offsets[i + 1])
        level[(a, h, values)] = dict(zip(outcomes[lo:hi].tolist(), counts[lo:hi].tolist()))
    return level


class NetworkSampler:
    """Ancestral sampling from compiled conditionals (one table per target, in order).

    Each table's row is the mixed-radix index of its parents' values; a parent is ``("kb", i)``
    (the KB before), ``("sys",)``, ``("usr",)``, ``("task",)`` or ``("target", j)`` (target j's
    value drawn earlier in the same step).  ``rows`` are cumulative, the last bound 1.0.
    """

    __slots__ = ("targets", "tables")

    def __init__(self, targets: Sequence[int],
                 tables: Sequence[tuple[Sequence[tuple[int, int, int]], list[list[float]]]]
                 ) -> None:
        self.targets = list(targets)          # KB index each table writes (-1: none, e.g. m')
        # per table: ((kind, index, stride), ...) with kind 0 kb, 1 a_sys, 2 a_usr, 3 m,
        # 4 an earlier target; and the cumulative rows
        self.tables = [(tuple(sources), rows) for sources, rows in tables]

    def draw(self, kb: Sequence[int], a: int, h: int, m: int, u: Uniform,
             _bisect=bisect_right) -> list[int]:
        drawn: list[int] = []
        for sources, rows in self.tables:
            r = 0
            for kind, i, stride in sources:
                r += (kb[i] if kind == 0 else a if kind == 1 else h if kind == 2 else
                      m if kind == 3 else drawn[i]) * stride
            row = rows[r]
            k = _bisect(row, u())
            drawn.append(k if k < len(row) else len(row) - 1)
        return drawn


class JointSampler:
    """T in the training loop: one coherent change per step, or the network's draw.

    The whole mixture of a context (every level and the network's share) is computed the first
    time the context occurs and kept, so a step is a dictionary look-up or two and one draw: the
    contexts the corpus shows whole are kept by state, the others by the values of R(a) their
    mixture depends on (at most ``memo`` of those).
    """

    def __init__(self, model: ChangeModel, input_kb: Sequence[int],
                 network: NetworkSampler | None, memo: int = 1_000_000) -> None:
        self.model = model
        self.input_kb = list(input_kb)
        self.target_kb = [self.input_kb[i] for i in model.target_inputs]
        self._state = _getter(self.input_kb)
        self.network = network
        self._limit = memo
        # per change: the (KB index, value) pairs it sets, and the (KB index, step, top) it moves
        self._sets = [(tuple((self.target_kb[j], v) for j, v in enumerate(c)
                             if 0 <= v < SHIFT // 2),
                       tuple((self.target_kb[j], v - SHIFT, model.tops[j])
                             for j, v in enumerate(c) if v >= SHIFT // 2))
                      for c in model.changes]
        self._memo: dict[Key, tuple[list[float], list]] = {}
        self._memo_relevant: dict[Key, tuple[list[float], list]] = {}
        self._seen = model.levels[0]
        self._relevant = [_getter([self.input_kb[i] for i in r]) for r in model.relevant]

    def entry(self, a: int, h: int, state: tuple[int, ...]) -> tuple[list[float], list]:
        """Cumulative probabilities and, per outcome, the pairs it sets (None: the network)."""
        return self._compile(*self.model.mixture(a, h, state))

    def _compile(self, mixture: dict[int, float], left: float) -> tuple[list[float], list]:
        cumulative, outcomes, acc = [], [], 0.0
        for k in sorted(mixture):
            acc += mixture[k]
            cumulative.append(acc)
            outcomes.append(self._sets[k])
        if left > 0 or not outcomes:
            cumulative.append(1.0)
            outcomes.append(None if self.network is not None else ((), ()))
        cumulative[-1] = 1.0
        return cumulative, outcomes

    def lookup(self, kb: Sequence[int], a: int, h: int) -> tuple[list[float], list]:
        """The context's entry (:meth:`entry`'s form), kept: a function of (a, h, the inputs)
        alone (the compiled loop keeps it by them, engine/compiled_learnt.py)."""
        key = (a, h, self._state(kb))
        entry = self._memo.get(key)
        if entry is None:
            if key in self._seen:  # a whole state the corpus shows after (a, h)
                entry = self._memo[key] = self.entry(a, h, key[2])
            else:  # the mixture depends on the values of R(a) alone
                rkey = (a, h, self._relevant[a](kb))
                entry = self._memo_relevant.get(rkey)
                if entry is None:
                    entry = self._compile(*self.model.mixture_relevant(a, h, rkey[2]))
                    if len(self._memo_relevant) < self._limit:
                        self._memo_relevant[rkey] = entry
        return entry

    def step(self, kb: list[int], a: int, h: int, m: int, u: Uniform,
             _bisect=bisect_right) -> None:
        cumulative, outcomes = self.lookup(kb, a, h)
        k = _bisect(cumulative, u())
        change = outcomes[k if k < len(outcomes) else len(outcomes) - 1]
        if change is None:
            drawn = self.network.draw(kb, a, h, m, u)  # type: ignore[union-attr]
            for i, v in zip(self.network.targets, drawn):  # type: ignore[union-attr]
                kb[i] = v
            return
        sets, steps = change
        for i, v in sets:
            kb[i] = v
        for i, d, top in steps:
            v = kb[i] + d
            kb[i] = 0 if v < 0 else top if v > top else v
