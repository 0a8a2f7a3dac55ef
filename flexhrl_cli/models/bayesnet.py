"""Bayesian networks of a domain's dynamics, learnt with pgmpy, sampled from numpy tables.

Cuayáhuitl et al. (2014), section 5.1, represent the state transition functions as a Bayesian
network over the discrete variables {f_i, f'_i, a} and the subtask transition functions as a
separate network over {f_i, a, m, m'}; the f'_i (resp. m') are the *class labels*.  This module
learns such a network from discrete data (``fit_network``), keeps the pgmpy model for reference
queries, and compiles every class label's conditional distribution into a numpy table
(``CompiledConditional``) that the training loop samples with one uniform draw and a ``bisect``.

Why the compiled tables are exact: no edge leads from a target (class label) to an input, and an
edge between two targets only goes from an earlier to a later one in the order ``targets`` gives
(``target_order=True``; by default targets are leaves and never linked).  Given every input, the
joint distribution of the targets is then the product of their CPDs taken in that order, so
drawing each target from its compiled table, one after another with the earlier draws as
evidence (``sample_joint``), draws from P(targets | inputs) exactly.  A pgmpy query (``FittedNetwork.query``) costs ~0.6 ms (VE) on a
15-variable network, a compiled sample under a microsecond (``bench/compiled_sampling.py``).

Conventions:

- Every variable's states are the ones given to ``fit_network`` (``states``), in that order,
  whether or not they occur in the data; a value's *index* is its position in that list.  The
  parameters are BDeu-smoothed, so unseen values keep a non-zero probability.
- A compiled table's parents are sorted by name and its rows are indexed in mixed radix, the
  first parent most significant (the layout of pgmpy's ``TabularCPD.get_values()``).
- pgmpy is imported inside the functions, never at module level (``import pgmpy`` takes ~2 s).
- Bad arguments (unknown variables, values outside ``states``, a target with children) raise
  ``ValueError``; a BIF file that cannot be read raises ``SpecError`` (one line, ``where`` = the
  path); a network that cannot be written as BIF raises ``OutputError``.
"""

from __future__ import annotations

import itertools
import re
import time
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence

import numpy as np

from ..errors import OutputError, SpecError
from ..readers import read_text
from ..readers.limits import MAX_BIF_BYTES

if TYPE_CHECKING:  # pragma: no cover - typing only
    from pgmpy.models import DiscreteBayesianNetwork

__all__ = ["CompiledConditional", "FittedNetwork", "compile_network", "fit_network",
           "inference_engine", "load_network", "save_network"]

#: Node property (written into the BIF file) that marks a class label.
ROLE_PROPERTY = "flexhrl_role"
ROLE_TARGET = "target"
#: Node property holding a class label's position in the order targets are drawn in.
ORDER_PROPERTY = "flexhrl_order"

# What pgmpy's BIF reader parses back unchanged: it splits states on commas, strips blanks,
# turns quotes into blanks and cuts comments at "//" and "/*"; names must also survive its
# header regexes.  Anything outside these sets is refused by save_network.
_BIF_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*\Z")
_BIF_STATE = re.compile(r"[A-Za-z0-9_.+\-]+\Z")


# --------------------------------------------------------------------------------------------
# compiled conditionals


@dataclass(eq=False)
class CompiledConditional:
    """P(target | parents) as a numpy table, with a cumulative copy for sampling.

    ``table[index(evidence), k]`` is the probability of the target's ``k``-th state; ``table``
    has shape ``(prod(parent_cards), card(target))`` (one row when there are no parents).
    ``evidence`` maps (at least) every parent to its *value index*; extra keys are ignored, so a
    whole state row can be passed.
    """

    target: str
    parents: tuple[str, ...]
    parent_cards: tuple[int, ...]
    table: np.ndarray
    states: tuple[str, ...] = ()
    parent_states: tuple[tuple[str, ...], ...] = ()
    cumulative: np.ndarray = field(init=False, repr=False)
    _radix: tuple[tuple[str, int], ...] = field(init=False, repr=False)
    _cum_rows: list[list[float]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        table = np.ascontiguousarray(self.table, dtype=float)
        rows = int(np.prod(self.parent_cards, dtype=np.int64)) if self.parent_cards else 1
        if len(self.parents) != len(self.parent_cards):
            raise ValueError(f"{self.target}: {len(self.parents)} parents but "
                             f"{len(self.parent_cards)} cardinalities")
        if table.ndim != 2 or table.shape[0] != rows or table.shape[1] < 1:
            raise ValueError(f"{self.target}: table of shape {table.shape}, expected "
                             f"({rows}, card({self.target}))")
        if not self.states:
            self.states = tuple(str(k) for k in range(table.shape[1]))
        if len(self.states) != table.shape[1]:
            raise ValueError(f"{self.target}: {len(self.states)} states but the table has "
                             f"{table.shape[1]} columns")
        if (table < 0).any() or not np.allclose(table.sum(axis=1), 1.0, rtol=0, atol=1e-6):
            raise ValueError(f"{self.target}: a row of the table is not a distribution")
        self.table = table
        strides = []
        stride = 1
        for card in reversed(self.parent_cards):
            strides.append(stride)
            stride *= card
        self._radix = tuple(zip(self.parents, reversed(strides)))
        cumulative = np.cumsum(table, axis=1)
        # Make the sampler immune to rounding: from the last state with a non-zero probability
        # on, the cumulative value is exactly 1.0, so bisect_right(row, u) with u in [0, 1)
        # never returns a state of probability 0 nor an index past the end.
        last = table.shape[1] - 1 - np.argmax(table[:, ::-1] > 0, axis=1)
        for r, k in enumerate(last):
            cumulative[r, k:] = 1.0
        self.cumulative = cumulative
        self._cum_rows = cumulative.tolist()

    @property
    def card(self) -> int:
        """The number of states of the target."""
        return self.table.shape[1]

    def index(self, evidence: Mapping[str, int]) -> int:
        """The table row of ``evidence`` (parents' value indices, first parent most significant)."""
        i = 0
        for name, stride in self._radix:
            i += evidence[name] * stride
        return i

    def probabilities(self, row: Mapping[str, int]) -> np.ndarray:
        """P(target | parents as in ``row``), one probability per target state (a read-only view)."""
        out = self.table[self.index(row)]
        out.flags.writeable = False
        return out

    def sample(self, row: Mapping[str, int], u: Callable[[], float]) -> int:
        """The index of a target state drawn from P(target | row), using one draw ``u()``."""
        return bisect_right(self._cum_rows[self.index(row)], u())

    def sample_state(self, row: Mapping[str, int], u: Callable[[], float]) -> str:
        """Like ``sample``, but the state's name."""
        return self.states[self.sample(row, u)]


# --------------------------------------------------------------------------------------------
# the fitted network


@dataclass(eq=False)
class FittedNetwork:
    """A pgmpy ``DiscreteBayesianNetwork`` and the compiled conditional of each target.

    ``states`` gives every variable's states in index order; ``forced_parents`` the targets that
    hill climbing left without a parent and the single parent given to them instead (see
    ``fit_network``); ``structure_seconds`` / ``parameter_seconds`` how long learning took
    (``None`` for a loaded network).
    """

    model: Any  # pgmpy.models.DiscreteBayesianNetwork
    targets: tuple[str, ...]
    conditionals: dict[str, CompiledConditional]
    states: dict[str, tuple[str, ...]]
    forced_parents: dict[str, str] = field(default_factory=dict)
    structure_seconds: float | None = None
    parameter_seconds: float | None = None
    _inference: Any = field(default=None, init=False, repr=False)

    def __getitem__(self, target: str) -> CompiledConditional:
        return self.conditionals[target]

    def parents(self, target: str) -> tuple[str, ...]:
        """The target's parents, sorted by name."""
        return self.conditionals[target].parents

    @property
    def edges(self) -> list[tuple[str, str]]:
        """The network's edges, sorted."""
        return sorted((str(a), str(b)) for a, b in self.model.edges())

    def encode(self, values: Mapping[str, str]) -> dict[str, int]:
        """Value names to value indices (the keys of ``values`` must be variables)."""
        out = {}
        for name, value in values.items():
            try:
                out[name] = self.states[name].index(str(value))
            except KeyError:
                raise ValueError(f"unknown variable {name!r}") from None
            except ValueError:
                raise ValueError(f"{name} = {value!r} is not one of {list(self.states[name])}"
                                 ) from None
        return out

    def sample(self, target: str, row: Mapping[str, int], u: Callable[[], float]) -> int:
        """``self[target].sample(row, u)``."""
        return self.conditionals[target].sample(row, u)

    def sample_joint(self, row: Mapping[str, int], u: Callable[[], float]) -> dict[str, int]:
        """Every target drawn in order, each given the inputs in ``row`` and the earlier draws."""
        evidence = dict(row)
        for target in self.targets:
            evidence[target] = self.conditionals[target].sample(evidence, u)
        return {t: evidence[t] for t in self.targets}

    def joint_probability(self, row: Mapping[str, int], values: Mapping[str, int]) -> float:
        """P(targets = ``values`` | the inputs in ``row``): the product of the compiled CPDs."""
        evidence = {**row, **values}
        p = 1.0
        for target in self.targets:
            p *= float(self.conditionals[target].table[self.conditionals[target].index(evidence),
                                                        values[target]])
        return p

    def query(self, target: str, evidence: Mapping[str, str]) -> dict[str, float]:
        """P(target | evidence) computed by pgmpy's VariableElimination (slow: for checking)."""
        if self._inference is None:
            self._inference = inference_engine(self.model, "ve")
        if target in evidence:
            raise ValueError(f"the evidence names the queried variable {target!r}")
        factor = self._inference.query([target], evidence={k: str(v) for k, v in evidence.items()},
                                       show_progress=False)
        names = factor.state_names[target]
        values = np.asarray(factor.values, dtype=float)
        return {str(s): float(p) for s, p in zip(names, values)}


def inference_engine(model: DiscreteBayesianNetwork, kind: str = "ve") -> Any:
    """pgmpy's ``VariableElimination`` (``"ve"``) or ``BeliefPropagation`` (``"bp"``) on ``model``.

    Imported here, silencing the FutureWarning that ``pgmpy.inference`` 1.1.2 triggers by
    importing the deprecated ``pgmpy.estimators`` package.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=FutureWarning, message=r".*pgmpy\.estimators")
        from pgmpy.inference import BeliefPropagation, VariableElimination
    if kind == "ve":
        return VariableElimination(model)
    if kind == "bp":
        return BeliefPropagation(model)
    raise ValueError(f"kind must be 've' or 'bp', got {kind!r}")


# --------------------------------------------------------------------------------------------
# learning


def fit_network(rows: Sequence[Mapping[str, str]], states: Mapping[str, Sequence[str]],
                targets: Sequence[str], *, structure: str = "hillclimb",
                parents: Mapping[str, Sequence[str]] | None = None, max_indegree: int = 3,
                equivalent_sample_size: float = 5.0, whitelist: bool = True,
                target_order: bool = False,
                required: Sequence[tuple[str, str]] = (),
                persistence: Mapping[str, str] | None = None,
                persistence_weight: float = 1.0) -> FittedNetwork:
    """Learn a discrete Bayesian network whose ``targets`` are leaves, and compile it.

    ``rows`` are complete observations (every variable of ``states`` in every row); ``states``
    lists every variable's possible values (all of them, seen or not).

    ``structure="hillclimb"``: pgmpy's ``HillClimbSearch`` with the BDeu score (equivalent
    sample size ``equivalent_sample_size``), at most ``max_indegree`` parents a node, every edge
    out of a target black-listed (so targets are leaves and never linked to one another) and,
    with ``whitelist=True`` (the default), only edges from non-targets into targets allowed: the
    network then predicts each label from {f_i, a} (or {f_i, a, m}) as in the paper, the
    non-targets are roots, and the search stays small (it is the dominant cost otherwise).  With
    ``whitelist=False`` edges among non-targets are searched as well.  With ``target_order`` an
    edge from a target to a *later* target (in the order of ``targets``) is offered too, so that
    targets that change together are drawn together (``sample_joint``).  Ties between equally
    good moves are broken by a fixed order (the order of ``states``), never by Python's string
    hashing, so a fit is a function of its data.  A target that the search
    leaves without a parent (no single edge raises the score) gets the one non-target parent
    with the best BDeu local score, recorded in ``FittedNetwork.forced_parents``.  ``required``
    edges (prior knowledge, e.g. f_i -> f'_i) are kept whatever the score; they count towards
    ``max_indegree``.

    ``persistence`` maps a target to the input holding its current value (``next_X -> X``; both
    with the same states): their prior is BDeu's plus ``persistence_weight`` pseudo-counts on
    "unchanged", so a parent configuration the data never show predicts no change rather than a
    uniformly random value.  The prior is then a Dirichlet one (pgmpy's
    ``DiscreteBayesianEstimator(prior_type="dirichlet", pseudo_counts=...)``).

    ``structure="fixed"``: no search; ``parents`` maps variables to their parents (variables not
    mentioned are roots); targets must not be anyone's parent.

    Parameters are then estimated with ``DiscreteBayesianEstimator(prior_type="BDeu",
    equivalent_sample_size=...)`` over the full state lists.
    """
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator

    variables = list(states)
    state_names = _state_names(states)
    targets = _check_targets(targets, variables)
    if max_indegree < 1:
        raise ValueError(f"max_indegree must be at least 1, got {max_indegree}")
    if not equivalent_sample_size > 0:
        raise ValueError(f"equivalent_sample_size must be positive, got {equivalent_sample_size}")
    frame = _frame(rows, variables, state_names)

    started = time.perf_counter()
    forced: dict[str, str] = {}
    if structure == "hillclimb":
        if parents is not None:
            raise ValueError("parents= is only for structure='fixed'")
        edges, forced = _hill_climb(frame, variables, state_names, targets, max_indegree,
                                    equivalent_sample_size, whitelist, required, target_order)
    elif structure == "fixed":
        if parents is None:
            raise ValueError("structure='fixed' needs parents=")
        edges = _fixed_edges(parents, variables, targets)
    else:
        raise ValueError(f"structure must be 'hillclimb' or 'fixed', got {structure!r}")
    structure_seconds = time.perf_counter() - started

    started = time.perf_counter()
    model = DiscreteBayesianNetwork()
    model.add_nodes_from(variables)
    model.add_edges_from(edges)
    if persistence:
        pseudo = _persistence_counts(model, state_names, equivalent_sample_size, persistence,
                                     persistence_weight)
        estimator = DiscreteBayesianEstimator(state_names=state_names, prior_type="dirichlet",
                                              pseudo_counts=pseudo)
    else:
        estimator = DiscreteBayesianEstimator(state_names=state_names, prior_type="BDeu",
                                              equivalent_sample_size=equivalent_sample_size)
    estimator.fit(model, frame)
    model.add_cpds(*estimator.parameters_)
    model.check_model()
    for i, t in enumerate(targets):
        model.nodes[t][ROLE_PROPERTY] = ROLE_TARGET
        model.nodes[t][ORDER_PROPERTY] = str(i)
    conditionals = compile_network(model, targets)
    parameter_seconds = time.perf_counter() - started
    _check_order(edges, targets)
    return FittedNetwork(model=model, targets=tuple(targets), conditionals=conditionals,
                         states={v: tuple(state_names[v]) for v in variables},
                         forced_parents=forced, structure_seconds=structure_seconds,
                         parameter_seconds=parameter_seconds)


def _check_order(edges: Sequence[tuple[str, str]], targets: Sequence[str]) -> None:
    rank = {t: i for i, t in enumerate(targets)}
    for a, b in edges:
        if a in rank and (b not in rank or rank[b] <= rank[a]):
            raise ValueError(f"edge {a} -> {b} leaves a target for an input or an earlier target")


def _state_names(states: Mapping[str, Sequence[str]]) -> dict[str, list[str]]:
    if not states:
        raise ValueError("no variables")
    out = {}
    for name, values in states.items():
        if isinstance(values, str):
            raise ValueError(f"{name}: states must be a list of values, not the string {values!r}")
        names = [str(v) for v in values]
        if not names:
            raise ValueError(f"{name}: no states")
        if len(set(names)) != len(names):
            raise ValueError(f"{name}: repeated states in {names}")
        out[str(name)] = names
    return out


def _check_targets(targets: Sequence[str], variables: list[str]) -> list[str]:
    if isinstance(targets, str):
        targets = [targets]
    targets = list(targets)
    if not targets:
        raise ValueError("no targets")
    unknown = [t for t in targets if t not in variables]
    if unknown:
        raise ValueError(f"targets {unknown} are not variables")
    if len(set(targets)) != len(targets):
        raise ValueError(f"repeated targets in {targets}")
    return targets


def _frame(rows: Sequence[Mapping[str, str]], variables: list[str],
           state_names: dict[str, list[str]]):
    import pandas as pd

    if len(rows) == 0:
        raise ValueError("no rows of data")
    columns: dict[str, list[str]] = {v: [] for v in variables}
    allowed = {v: set(s) for v, s in state_names.items()}
    for i, row in enumerate(rows):
        for v in variables:
            try:
                value = str(row[v])
            except KeyError:
                raise ValueError(f"row {i}: no value for {v!r}") from None
            if value not in allowed[v]:
                raise ValueError(f"row {i}: {v} = {value!r} is not one of {state_names[v]}")
            columns[v].append(value)
    # Categoricals carry every state (even unseen ones) and make pgmpy's counting fast.
    return pd.DataFrame({v: pd.Categorical(columns[v], categories=state_names[v])
                         for v in variables})


def _hill_climb(frame, variables: list[str], state_names: dict[str, list[str]],
                targets: list[str], max_indegree: int, ess: float, whitelist: bool,
                required: Sequence[tuple[str, str]] = (), target_order: bool = False
                ) -> tuple[list[tuple[str, str]], dict[str, str]]:
    from pgmpy.causal_discovery import ExpertKnowledge

    target_set = set(targets)
    inputs = [v for v in variables if v not in target_set]
    rank = {t: i for i, t in enumerate(targets)}
    # Out of a target is forbidden, except (target_order) into a later target.
    forbidden = {(t, v) for t in targets for v in variables
                 if v != t and not (target_order and v in rank and rank[v] > rank[t])}
    if whitelist:
        search_space = [(x, t) for t in targets for x in inputs]
        if target_order:
            search_space += [(a, b) for b in targets for a in targets if rank[a] < rank[b]]
    else:
        search_space = [(x, y) for y in variables for x in variables
                        if x != y and (x, y) not in forbidden]
    required = [tuple(e) for e in required]
    for a, b in required:
        if b not in target_set or a in target_set:
            raise ValueError(f"required edge {a} -> {b} must go from an input into a target")
    search_space += [e for e in required if e not in set(search_space)]
    knowledge = ExpertKnowledge(forbidden_edges=forbidden, required_edges=required or None)
    score = _bdeu_score_class()(frame, equivalent_sample_size=ess, state_names=state_names)
    search = _ordered_search_class()(candidates=search_space, order=variables,
                                     scoring_method=score, max_indegree=max_indegree,
                                     expert_knowledge=knowledge, return_type="dag",
                                     show_progress=False)
    search.fit(frame)
    dag = search.causal_graph_
    position = {v: i for i, v in enumerate(variables)}
    edges = sorted(((str(a), str(b)) for a, b in dag.edges()),
                   key=lambda e: (position[e[1]], position[e[0]]))
    forced: dict[str, str] = {}
    for t in targets:
        if dag.in_degree(t) == 0 and inputs:
            # Best single parent by BDeu local score (ties: the first in ``states`` order).  An
            # edge from an input into a target cannot close a cycle, and one parent respects
            # max_indegree >= 1.
            best = max(inputs, key=lambda x: score.local_score(t, (x,)))
            forced[t] = best
            edges.append((best, t))
    bad = [(a, b) for a, b in edges if (a, b) in forbidden]
    if bad:  # pragma: no cover - guarded by the black list
        raise RuntimeError(f"structure search produced forbidden edges: {bad}")
    return edges, forced


_SEARCH_CLASS: Any = None


def _ordered_search_class() -> Any:
    """pgmpy's ``HillClimbSearch``, enumerating its moves in a fixed order (defined lazily).

    pgmpy 1.1.2 enumerates the edges it could add from a Python ``set`` of variable pairs, and
    ``max`` keeps the first of equally good moves, so ties were broken by string hashing: two
    fits of one corpus under different ``PYTHONHASHSEED`` values could differ.  This subclass
    enumerates the same three kinds of move (add, remove, flip; same legality rules and score
    deltas) over ``candidates`` (the search space, in the given order) and the current edges in
    the order of ``order``.  Restricting additions to the search space up front also spares the
    cycle checks of the ~2,000 pairs outside it.
    """
    global _SEARCH_CLASS
    if _SEARCH_CLASS is None:
        import networkx as nx
        from pgmpy.causal_discovery import HillClimbSearch

        class OrderedHillClimbSearch(HillClimbSearch):
            def __init__(self, *, candidates, order, **kwargs):
                super().__init__(**kwargs)
                self._candidates = list(dict.fromkeys(tuple(e) for e in candidates))
                self._position = {v: i for i, v in enumerate(order)}

            def _ordered(self, edges):
                p = self._position
                return sorted(edges, key=lambda e: (p[e[1]], p[e[0]]))

            def _legal_operations_dag(self, model, scoring_method, tabu_list, max_indegree,
                                      forbidden_edges, required_edges):
                tabu = set(tabu_list)
                forbidden, required = set(forbidden_edges), set(required_edges)
                present = set(model.edges())
                local = scoring_method.local_score
                for x, y in self._candidates:
                    if (x, y) in present or (y, x) in present:
                        continue
                    operation = ("+", (x, y))
                    if operation in tabu or (x, y) in forbidden or nx.has_path(model, y, x):
                        continue
                    old = tuple(model.get_parents(y))
                    if len(old) + 1 <= max_indegree:
                        yield operation, (local(y, old + (x,)) - local(y, old)
                                          + scoring_method.structure_prior_ratio("+"))
                edges = self._ordered(present)
                for x, y in edges:
                    operation = ("-", (x, y))
                    if operation not in tabu and (x, y) not in required:
                        old = tuple(model.get_parents(y))
                        new = tuple(v for v in old if v != x)
                        yield operation, (local(y, new) - local(y, old)
                                          + scoring_method.structure_prior_ratio("-"))
                for x, y in edges:
                    operation = ("flip", (x, y))
                    if (operation in tabu or ("flip", (y, x)) in tabu or (x, y) in required
                            or (y, x) in forbidden):
                        continue
                    if any(len(path) > 2 for path in nx.all_simple_paths(model, x, y)):
                        continue
                    old_x, old_y = tuple(model.get_parents(x)), tuple(model.get_parents(y))
                    if len(old_x) + 1 <= max_indegree:
                        new_y = tuple(v for v in old_y if v != x)
                        yield operation, (local(x, old_x + (y,)) + local(y, new_y)
                                          - local(x, old_x) - local(y, old_y)
                                          + scoring_method.structure_prior_ratio("flip"))

        _SEARCH_CLASS = OrderedHillClimbSearch
    return _SEARCH_CLASS


_BDEU_CLASS: Any = None


def _bdeu_score_class() -> Any:
    """pgmpy's ``BDeu`` structure score with a numpy local score (defined lazily, cached).

    pgmpy 1.1.2 counts with a pandas ``groupby``/``unstack`` per candidate parent set (~4 ms);
    this counts with ``numpy.bincount`` on integer codes (tens of µs), which makes hill climbing
    over ~40 variables several times faster.  It is also the exact BDeu formula when some state
    of the child never occurs: pgmpy drops those rows of the count table and so omits
    (unseen states x observed parent configurations) terms lgamma(beta) (a bias against
    parents); with every state observed the two agree to rounding (see the tests).
    """
    global _BDEU_CLASS
    if _BDEU_CLASS is None:
        from pgmpy.structure_score import BDeu
        from scipy.special import gammaln

        class NumpyBDeu(BDeu):
            def __init__(self, data, equivalent_sample_size=10, state_names=None):
                super().__init__(data, equivalent_sample_size=equivalent_sample_size,
                                 state_names=state_names)
                self._codes = {}
                self._cards = {}
                for var in self.variables:
                    names = list(self.state_names[var])
                    position = {s: i for i, s in enumerate(names)}
                    column = self.data[var]
                    if hasattr(column, "cat"):
                        remap = np.array([position[c] for c in column.cat.categories],
                                         dtype=np.int64)
                        codes = remap[column.cat.codes.to_numpy()]
                    else:
                        codes = np.array([position[v] for v in column], dtype=np.int64)
                    self._codes[var] = codes
                    self._cards[var] = len(names)
                self._cache = {}

            def local_score(self, variable, parents):
                # the same parent set in any order gives the same number, bit for bit
                key = (variable, tuple(sorted(parents, key=str)))
                value = self._cache.get(key)
                if value is None:
                    value = self._cache[key] = self._local_score(variable, key[1])
                return value

            def _local_score(self, variable, parents):
                r = self._cards[variable]
                q = 1
                j = np.zeros(len(self._codes[variable]), dtype=np.int64)
                for p in parents:
                    j = j * self._cards[p] + self._codes[p]
                    q *= self._cards[p]
                ess = float(self.equivalent_sample_size)
                alpha = ess / q
                beta = ess / (q * r)
                cells = np.bincount(j * r + self._codes[variable])
                cells = cells[cells > 0]
                configs = np.bincount(j)
                configs = configs[configs > 0]
                # Cells and configurations with no data contribute exactly 0.
                return float(np.sum(gammaln(cells + beta)) - cells.size * gammaln(beta)
                             + configs.size * gammaln(alpha) - np.sum(gammaln(configs + alpha)))

        _BDEU_CLASS = NumpyBDeu
    return _BDEU_CLASS


def _persistence_counts(model, state_names: Mapping[str, Sequence[str]], ess: float,
                        persistence: Mapping[str, str], weight: float) -> dict[str, np.ndarray]:
    """BDeu pseudo-counts for every node, plus ``weight`` on "unchanged" for persistent ones.

    Shapes follow pgmpy's CPDs: (card(node), prod(card(parent))) with the parents sorted by
    name, the first the most significant digit of the column index.
    """
    out: dict[str, np.ndarray] = {}
    for node in model.nodes():
        parents = sorted(model.get_parents(node))
        cards = [len(state_names[p]) for p in parents]
        columns = int(np.prod(cards, dtype=np.int64)) if cards else 1
        card = len(state_names[node])
        counts = np.full((card, columns), ess / (card * columns), dtype=float)
        source = persistence.get(node)
        if source is not None:
            if source not in parents:
                raise ValueError(f"persistence: {source} is not a parent of {node}")
            if list(state_names[source]) != list(state_names[node]):
                raise ValueError(f"persistence: {source} and {node} have different states")
            position = parents.index(source)
            stride = int(np.prod(cards[position + 1:], dtype=np.int64)) if cards else 1
            column = np.arange(columns)
            counts[(column // stride) % cards[position], column] += weight
        out[node] = counts
    return out


def _fixed_edges(parents: Mapping[str, Sequence[str]], variables: list[str],
                 targets: list[str]) -> list[tuple[str, str]]:
    import networkx as nx

    known = set(variables)
    target_set = set(targets)
    edges = []
    for child, ps in parents.items():
        if isinstance(ps, str):
            ps = [ps]
        for p in ps:
            for name in (child, p):
                if name not in known:
                    raise ValueError(f"parents: unknown variable {name!r}")
            if p in target_set and not (child in target_set
                                        and targets.index(p) < targets.index(child)):
                raise ValueError(f"parents: target {p!r} cannot be a parent (of {child!r}): "
                                 f"a target's children must be later targets")
            if p == child:
                raise ValueError(f"parents: {child!r} cannot be its own parent")
            edges.append((p, child))
    graph = nx.DiGraph(edges)
    if not nx.is_directed_acyclic_graph(graph):
        raise ValueError(f"parents: the graph has a cycle: {nx.find_cycle(graph)}")
    return edges


# --------------------------------------------------------------------------------------------
# compiling


def compile_network(model: DiscreteBayesianNetwork,
                    targets: Sequence[str]) -> dict[str, CompiledConditional]:
    """The compiled conditional of each target of a fitted pgmpy model.

    Raises ``ValueError`` if a target is not a node, has a child that is not a later target
    (then drawing the targets in order would not draw from P(targets | inputs)) or has no CPD,
    or if the state lists of a parent disagree between CPDs.
    """
    targets = list(targets)
    nodes = set(model.nodes())
    own_states: dict[str, tuple[str, ...]] = {}
    for cpd in model.get_cpds():
        own_states[str(cpd.variable)] = tuple(str(s) for s in cpd.state_names[cpd.variable])
    out: dict[str, CompiledConditional] = {}
    for t in targets:
        if t not in nodes:
            raise ValueError(f"target {t!r} is not a variable of the network")
        later = set(targets[targets.index(t) + 1:])
        children = sorted(str(c) for c in model.successors(t) if str(c) not in later)
        if children:
            raise ValueError(f"target {t!r} has children {children}: a target's children must "
                             f"be later targets")
        cpd = model.get_cpds(t)
        if cpd is None:
            raise ValueError(f"target {t!r} has no conditional probability table")
        evidence = [str(v) for v in cpd.variables[1:]]
        values = np.asarray(cpd.values, dtype=float)  # shape (card, *parent cards)
        order = sorted(range(len(evidence)), key=lambda i: evidence[i])
        values = np.transpose(values, [0] + [1 + i for i in order])
        ps = tuple(evidence[i] for i in order)
        cards = tuple(int(values.shape[1 + i]) for i in range(len(ps)))
        table = values.reshape(values.shape[0], -1).T.copy()
        parent_states = tuple(tuple(str(s) for s in cpd.state_names[p]) for p in ps)
        for p, s in zip(ps, parent_states):
            if p in own_states and own_states[p] != s:
                raise ValueError(f"{t}: the states of parent {p} are {list(s)} here but "
                                 f"{list(own_states[p])} in its own table")
        out[t] = CompiledConditional(target=t, parents=ps, parent_cards=cards, table=table,
                                     states=tuple(str(s) for s in cpd.state_names[t]),
                                     parent_states=parent_states)
    return out


# --------------------------------------------------------------------------------------------
# BIF files


def save_network(network: FittedNetwork, path: str | Path, *, verify: bool = True) -> None:
    """Write ``network`` as a BIF file, atomically (a temporary file next to it, then a rename).

    The targets are marked with the node property ``flexhrl_role = target`` so that
    ``load_network`` finds them again.  Probabilities are written as ``str(numpy.float64)``,
    i.e. Python's shortest repr that round-trips, so a file read back gives bit-identical
    tables; with ``verify`` (the default) the text is parsed back and compared before anything
    is written.  Raises ``OutputError`` for a variable or state name that pgmpy's BIF reader
    would not read back (commas, blanks, quotes, parentheses, ...), a failed verification or an
    OS error.
    """
    from ..writers.files import write_text_atomic

    path = Path(path)
    model = network.model
    for name, values in network.states.items():
        if not _BIF_NAME.match(name):
            raise OutputError("variable name cannot be written to BIF", where=str(path),
                              found=name, expected="letters, digits, '_', '.', '-'")
        for value in values:
            if not _BIF_STATE.match(value):
                raise OutputError(f"state of {name} cannot be written to BIF", where=str(path),
                                  found=value, expected="letters, digits, '_', '.', '+', '-'")
    for i, t in enumerate(network.targets):
        model.nodes[t][ROLE_PROPERTY] = ROLE_TARGET
        model.nodes[t][ORDER_PROPERTY] = str(i)
    text = _bif_text(model)
    if verify:
        try:
            back = _bif_reader(text).get_model()
            again = compile_network(back, network.targets)
        except Exception as exc:  # noqa: BLE001 - pgmpy/pyparsing raise many kinds
            raise OutputError(f"BIF text does not read back: {_one_line(exc)}",
                              where=str(path)) from None
        for t, c in network.conditionals.items():
            d = again[t]
            if (d.parents != c.parents or d.states != c.states
                    or d.table.shape != c.table.shape or np.abs(d.table - c.table).max() > 1e-12):
                raise OutputError(f"BIF round trip changed the table of {t}", where=str(path))
    write_text_atomic(path, text)


def _bif_text(model) -> str:
    """The text pgmpy's ``BIFWriter(model)`` writes, built with joins rather than one string
    concatenation and one template per table row (~20 s for the quiz's T network); the tests
    compare the two byte for byte."""
    out = [f"network {model.name or 'unknown'} {{\n}}\n"]
    cpds = {str(cpd.variable): cpd for cpd in model.get_cpds()}
    nodes = sorted(model.nodes())
    for var in nodes:
        states = [str(x) for x in cpds[var].state_names[var]]
        props = "".join(f"    property {k} = {v} ;\n" for k, v in sorted(model.nodes[var].items()))
        out.append(f"variable {var} {{\n    type discrete [ {len(states)} ] "
                   f"{{ {', '.join(states)} }};\n{props}}}\n")
    for var in nodes:
        cpd = cpds[var]
        parents = [str(p) for p in cpd.variables[1:]]
        if not parents:
            values = ", ".join(map(repr, np.asarray(cpd.values, dtype=float).ravel().tolist()))
            out.append(f"probability ( {var} ) {{\n    table {values} ;\n}}\n")
            continue
        rows = np.asarray(cpd.get_values(), dtype=float).T.tolist()
        configs = itertools.product(*[[str(x) for x in cpd.state_names[p]] for p in parents])
        body = "".join(f"    ( {', '.join(c)} ) {', '.join(map(repr, row))};\n"
                       for c, row in zip(configs, rows))
        out.append(f"probability ( {var} | {', '.join(parents)} ) {{\n{body}\n}}\n")
    return "".join(out)


def load_network(path: str | Path, targets: Sequence[str] | None = None) -> FittedNetwork:
    """Read a BIF file written by ``save_network`` and compile it.

    ``targets`` defaults to the variables marked ``flexhrl_role = target`` in the file, in the
    order given by their ``flexhrl_order`` property (else the file's, i.e. sorted by name).  Any failure — unreadable file, BIF that does not parse,
    inconsistent tables, a target that is not a leaf — raises a one-line ``SpecError`` whose
    ``where`` is the path.
    """
    path = Path(path)
    where = str(path)
    text = read_text(path, what="Bayesian network file",
                     max_bytes=MAX_BIF_BYTES)  # bounded: docs/input-limits.md
    if "variable" not in text or "probability" not in text:
        raise SpecError("not a BIF file (no variable or probability blocks)", where=where,
                        expected="a Bayesian network written by flexhrl")
    try:
        reader = _bif_reader(text)
        model = reader.get_model()
        model.check_model()
    except Exception as exc:  # noqa: BLE001 - pgmpy/pyparsing raise many kinds
        raise SpecError(f"corrupt BIF file: {_one_line(exc)}", where=where,
                        expected="a Bayesian network written by flexhrl") from None
    if targets is None:
        marked = [str(n) for n in reader.variable_names
                  if model.nodes[n].get(ROLE_PROPERTY) == ROLE_TARGET]

        def rank(name: str) -> tuple[int, int]:  # the drawing order, where the file has one
            value = str(model.nodes[name].get(ORDER_PROPERTY, "")).strip()
            return (int(value), 0) if value.isdigit() else (len(marked), marked.index(name))

        targets = sorted(marked, key=rank)
        if not targets:
            raise SpecError(f"no variable is marked '{ROLE_PROPERTY} = {ROLE_TARGET}'",
                            where=where, expected="a Bayesian network written by flexhrl")
    targets = list(targets)
    try:
        conditionals = compile_network(model, targets)
    except ValueError as exc:
        raise SpecError(f"unusable Bayesian network: {_one_line(exc)}", where=where) from None
    states = {}
    for cpd in model.get_cpds():
        states[str(cpd.variable)] = tuple(str(s) for s in cpd.state_names[cpd.variable])
    return FittedNetwork(model=model, targets=tuple(targets), conditionals=conditionals,
                         states=states)


_BIF_READER_CLASS: Any = None


def _bif_reader(text: str) -> Any:
    """pgmpy's ``BIFReader`` on ``text`` (with node properties), minus a 1-second overhead.

    pgmpy 1.1.2 builds its pyparsing grammars afresh for every reader, with
    ``pyparsing.unicode.alphanums`` in two ``Word``s; pyparsing spends ~0.9 s collapsing that
    character set into ranges, whatever the file's size.  Those two ``Word``s belong to
    expressions the reader builds but never uses (``__init__`` parses names, states and headers
    with regular expressions and uses only ``name_expr``, ``property_expr`` and ``cpd_expr``),
    so this subclass builds the same grammars with ASCII ``alphanums`` there, once per process.
    """
    global _BIF_READER_CLASS
    if _BIF_READER_CLASS is None:
        import pyparsing as pp
        from pgmpy.readwrite import BIFReader

        grammars: dict[str, tuple] = {}

        class FastBIFReader(BIFReader):
            def get_variable_grammar(self):
                if "variable" not in grammars:
                    name_expr = (pp.Suppress("variable") + pp.Regex(r"[^{]+").set_parse_action(
                        lambda t: t[0].strip()) + pp.Suppress("{"))
                    state_value = pp.Regex(r"[^,};]+").set_parse_action(lambda t: t[0].strip())
                    state_expr = (pp.Suppress("type") + pp.Suppress(pp.Word(pp.alphanums + "_-."))
                                  + pp.Suppress("[") + pp.Suppress(pp.Word(pp.nums))
                                  + pp.Suppress("]") + pp.Suppress("{")
                                  + pp.Group(state_value + pp.ZeroOrMore(pp.Suppress(",")
                                                                         + state_value))
                                  + pp.Suppress("}") + pp.Suppress(";"))
                    property_expr = (pp.Suppress("property") + pp.CharsNotIn(";")
                                     + pp.Suppress(";"))
                    grammars["variable"] = (name_expr, state_expr, property_expr)
                return grammars["variable"]

            def get_probability_grammar(self):
                if "probability" not in grammars:
                    word_expr = (pp.Word(pp.alphanums + "-_.") + pp.Suppress(pp.Optional("|"))
                                 + pp.Suppress(pp.Optional(",")))
                    num_expr = pp.Word(pp.nums + "-+eE.") + pp.Suppress(pp.Optional(","))
                    probability_expr = (pp.Suppress("probability") + pp.Suppress("(")
                                        + pp.OneOrMore(word_expr) + pp.Suppress(")"))
                    state_value = pp.Regex(r"[^,)]+").set_parse_action(lambda t: t[0].strip())
                    optional_expr = (pp.Suppress("(") + state_value
                                     + pp.ZeroOrMore(pp.Suppress(",") + state_value)
                                     + pp.Suppress(")"))
                    attributes = optional_expr | pp.Suppress("table") | pp.Suppress("default")
                    cpd_expr = attributes + pp.OneOrMore(num_expr)
                    grammars["probability"] = (probability_expr, cpd_expr)
                return grammars["probability"]

        _BIF_READER_CLASS = FastBIFReader
    return _BIF_READER_CLASS(string=text, include_properties=True)


def _one_line(exc: BaseException, limit: int = 200) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    if len(text) > limit:
        text = text[:limit - 3] + "..."
    return f"{type(exc).__name__}: {text}"
