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
evidence (``sample_joint``), draws from P(targets | inputs) exactly.  A pgmpy query
(``FittedNetwork.query``) costs ~0.6 ms (VE) on a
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

This module owns the fitting (``fit_network``: data checks, structure, parameters); its parts live
next to it and are re-exported here: the compiled tables and the fitted network in
:mod:`.network`, the structure search in :mod:`.structure`, BIF files in :mod:`.bif`.
"""

from __future__ import annotations

import time
from typing import Mapping, Sequence

import numpy as np

from .bif import (_BIF_NAME, _BIF_STATE, _bif_reader, _bif_text, _one_line, load_network,
                  save_network)
from .network import (ORDER_PROPERTY, ROLE_PROPERTY, ROLE_TARGET, CompiledConditional,
                      FittedNetwork, compile_network, inference_engine, mark_targets)
from .structure import _bdeu_score_class, _fixed_edges, _hill_climb, _ordered_search_class

__all__ = ["CompiledConditional", "FittedNetwork", "compile_network", "fit_network",
           "inference_engine", "load_network", "save_network"]

# re-exported: these lived here before the module was split (network, structure, BIF files)
_REEXPORTED = (ORDER_PROPERTY, ROLE_PROPERTY, ROLE_TARGET, _BIF_NAME, _BIF_STATE, _bif_reader,
               _bif_text, _one_line, _ordered_search_class, _bdeu_score_class)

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
    targets that change together are drawn together (``sample_joint``).  ``required`` edges are
    kept whatever the score; ties, forced parents: :func:`.structure._hill_climb`.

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
    variables = list(states)
    state_names = _state_names(states)
    targets = _check_targets(targets, variables)
    _check_limits(max_indegree, equivalent_sample_size)
    frame = _frame(rows, variables, state_names)

    started = time.perf_counter()
    edges, forced = _structure(structure, frame, variables, state_names, targets, parents,
                               max_indegree, equivalent_sample_size, whitelist, required,
                               target_order)
    structure_seconds = time.perf_counter() - started

    started = time.perf_counter()
    model = _parameters(frame, variables, edges, state_names, equivalent_sample_size,
                        persistence, persistence_weight)
    mark_targets(model, targets)
    conditionals = compile_network(model, targets)
    parameter_seconds = time.perf_counter() - started
    _check_order(edges, targets)
    return FittedNetwork(model=model, targets=tuple(targets), conditionals=conditionals,
                         states={v: tuple(state_names[v]) for v in variables},
                         forced_parents=forced, structure_seconds=structure_seconds,
                         parameter_seconds=parameter_seconds)


def _structure(structure: str, frame, variables: list[str], state_names: dict[str, list[str]],
               targets: list[str], parents: Mapping[str, Sequence[str]] | None,
               max_indegree: int, ess: float, whitelist: bool,
               required: Sequence[tuple[str, str]], target_order: bool
               ) -> tuple[list[tuple[str, str]], dict[str, str]]:
    """The edges (searched or given) and the parents the search had to force on targets."""
    if structure == "hillclimb":
        if parents is not None:
            raise ValueError("parents= is only for structure='fixed'")
        return _hill_climb(frame, variables, state_names, targets, max_indegree, ess, whitelist,
                           required, target_order)
    if structure == "fixed":
        if parents is None:
            raise ValueError("structure='fixed' needs parents=")
        return _fixed_edges(parents, variables, targets), {}
    raise ValueError(f"structure must be 'hillclimb' or 'fixed', got {structure!r}")


def _parameters(frame, variables: list[str], edges: Sequence[tuple[str, str]],
                state_names: dict[str, list[str]], ess: float,
                persistence: Mapping[str, str] | None, persistence_weight: float):
    """The pgmpy model on ``edges`` with BDeu (or, with ``persistence``, Dirichlet) CPDs."""
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator

    model = DiscreteBayesianNetwork()
    model.add_nodes_from(variables)
    model.add_edges_from(edges)
    if persistence:
        pseudo = _persistence_counts(model, state_names, ess, persistence, persistence_weight)
        estimator = DiscreteBayesianEstimator(state_names=state_names, prior_type="dirichlet",
                                              pseudo_counts=pseudo)
    else:
        estimator = DiscreteBayesianEstimator(state_names=state_names, prior_type="BDeu",
                                              equivalent_sample_size=ess)
    estimator.fit(model, frame)
    model.add_cpds(*estimator.parameters_)
    model.check_model()
    return model


def _check_limits(max_indegree: int, equivalent_sample_size: float) -> None:
    if max_indegree < 1:
        raise ValueError(f"max_indegree must be at least 1, got {max_indegree}")
    if not equivalent_sample_size > 0:
        raise ValueError(f"equivalent_sample_size must be positive, got {equivalent_sample_size}")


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
