"""Structure search for the domain's Bayesian networks: BDeu-scored hill climbing in a fixed order.

:func:`_hill_climb` sets up the search space (edges into the class labels, optionally between
them in their drawing order, required edges kept) and runs pgmpy's ``HillClimbSearch`` with two
replacements defined lazily here: :func:`_ordered_search_class` enumerates moves in a fixed order
(so a fit does not depend on string hashing) and :func:`_bdeu_score_class` scores with numpy
counts.  :func:`_fixed_edges` checks a structure given by hand.  pgmpy is imported lazily.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np


def _hill_climb(frame, variables: list[str], state_names: dict[str, list[str]],
                targets: list[str], max_indegree: int, ess: float, whitelist: bool,
                required: Sequence[tuple[str, str]] = (), target_order: bool = False
                ) -> tuple[list[tuple[str, str]], dict[str, str]]:
    """BDeu hill climbing over the search space ``fit_network`` describes; (edges, forced).

    Ties between equally good moves are broken by a fixed order (the order of ``variables``),
    never by Python's string hashing, so a fit is a function of its data.  A target that the
    search leaves without a parent (no single edge raises the score) gets the one non-target
    parent with the best BDeu local score, returned in ``forced`` (it becomes
    ``FittedNetwork.forced_parents``).  ``required`` edges (prior knowledge, e.g. f_i -> f'_i)
    are kept whatever the score; they count towards ``max_indegree``.
    """
    from pgmpy.causal_discovery import ExpertKnowledge

    target_set = set(targets)
    inputs = [v for v in variables if v not in target_set]
    forbidden, search_space = _search_space(variables, targets, whitelist, target_order)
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


def _search_space(variables: list[str], targets: list[str], whitelist: bool,
                  target_order: bool) -> tuple[set[tuple[str, str]], list[tuple[str, str]]]:
    """The black list (out of a target, except with ``target_order`` into a later target) and
    the edges the search may add, in a fixed order."""
    rank = {t: i for i, t in enumerate(targets)}
    forbidden = {(t, v) for t in targets for v in variables
                 if v != t and not (target_order and v in rank and rank[v] > rank[t])}
    if not whitelist:
        return forbidden, [(x, y) for y in variables for x in variables
                           if x != y and (x, y) not in forbidden]
    inputs = [v for v in variables if v not in rank]
    search_space = [(x, t) for t in targets for x in inputs]
    if target_order:
        search_space += [(a, b) for b in targets for a in targets if rank[a] < rank[b]]
    return forbidden, search_space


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
        from pgmpy.causal_discovery import HillClimbSearch

        class OrderedHillClimbSearch(HillClimbSearch):
            def __init__(self, *, candidates, order, **kwargs):
                super().__init__(**kwargs)
                self._candidates = list(dict.fromkeys(tuple(e) for e in candidates))
                self._position = {v: i for i, v in enumerate(order)}

            def _legal_operations_dag(self, model, scoring_method, tabu_list, max_indegree,
                                      forbidden_edges, required_edges):
                tabu = set(tabu_list)
                forbidden, required = set(forbidden_edges), set(required_edges)
                p = self._position
                edges = sorted(model.edges(), key=lambda e: (p[e[1]], p[e[0]]))
                yield from _additions(model, scoring_method, tabu, max_indegree, forbidden,
                                      self._candidates)
                yield from _removals(model, scoring_method, tabu, required, edges)
                yield from _flips(model, scoring_method, tabu, max_indegree, forbidden, required,
                                  edges)

        _SEARCH_CLASS = OrderedHillClimbSearch
    return _SEARCH_CLASS


def _additions(model, scoring_method, tabu, max_indegree, forbidden, candidates):
    """Legal ``+`` moves over the search space, in its order, with their score deltas."""
    import networkx as nx

    present = set(model.edges())
    local = scoring_method.local_score
    for x, y in candidates:
        if (x, y) in present or (y, x) in present:
            continue
        operation = ("+", (x, y))
        if operation in tabu or (x, y) in forbidden or nx.has_path(model, y, x):
            continue
        old = tuple(model.get_parents(y))
        if len(old) + 1 <= max_indegree:
            yield operation, (local(y, old + (x,)) - local(y, old)
                              + scoring_method.structure_prior_ratio("+"))


def _removals(model, scoring_method, tabu, required, edges):
    """Legal ``-`` moves over the current edges (in the fixed order), with their deltas."""
    local = scoring_method.local_score
    for x, y in edges:
        operation = ("-", (x, y))
        if operation not in tabu and (x, y) not in required:
            old = tuple(model.get_parents(y))
            new = tuple(v for v in old if v != x)
            yield operation, (local(y, new) - local(y, old)
                              + scoring_method.structure_prior_ratio("-"))


def _flips(model, scoring_method, tabu, max_indegree, forbidden, required, edges):
    """Legal ``flip`` moves over the current edges (in the fixed order), with their deltas."""
    import networkx as nx

    local = scoring_method.local_score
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

        class NumpyBDeu(BDeu):
            def __init__(self, data, equivalent_sample_size=10, state_names=None):
                super().__init__(data, equivalent_sample_size=equivalent_sample_size,
                                 state_names=state_names)
                self._codes = {}
                self._cards = {}
                for var in self.variables:
                    names = list(self.state_names[var])
                    self._codes[var] = _state_codes(self.data[var], names)
                    self._cards[var] = len(names)
                self._cache = {}

            def local_score(self, variable, parents):
                # the same parent set in any order gives the same number, bit for bit
                key = (variable, tuple(sorted(parents, key=str)))
                value = self._cache.get(key)
                if value is None:
                    value = self._cache[key] = _bdeu_local_score(
                        self._codes, self._cards, float(self.equivalent_sample_size),
                        variable, key[1])
                return value

        _BDEU_CLASS = NumpyBDeu
    return _BDEU_CLASS


def _state_codes(column, names: list[str]) -> np.ndarray:
    """Each row's state index in ``names`` (a categorical column is remapped, not searched)."""
    position = {s: i for i, s in enumerate(names)}
    if hasattr(column, "cat"):
        remap = np.array([position[c] for c in column.cat.categories], dtype=np.int64)
        return remap[column.cat.codes.to_numpy()]
    return np.array([position[v] for v in column], dtype=np.int64)


def _bdeu_local_score(codes: Mapping[str, np.ndarray], cards: Mapping[str, int], ess: float,
                      variable: str, parents: Sequence[str]) -> float:
    """BDeu local score of ``variable`` given ``parents``, counted with ``numpy.bincount``."""
    from scipy.special import gammaln

    r = cards[variable]
    q = 1
    j = np.zeros(len(codes[variable]), dtype=np.int64)
    for p in parents:
        j = j * cards[p] + codes[p]
        q *= cards[p]
    alpha = ess / q
    beta = ess / (q * r)
    cells = np.bincount(j * r + codes[variable])
    cells = cells[cells > 0]
    configs = np.bincount(j)
    configs = configs[configs > 0]
    # Cells and configurations with no data contribute exactly 0.
    return float(np.sum(gammaln(cells + beta)) - cells.size * gammaln(beta)
                 + configs.size * gammaln(alpha) - np.sum(gammaln(configs + alpha)))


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
