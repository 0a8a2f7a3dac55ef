"""Naive-Bayes classifier networks: one class variable, the only root and every feature's parent.

This is what the dialogue-act recogniser (``dialogue/nlu.py``) learns: P(class | evidence) ∝
P(class) · Π_f P(f = v_f | class). The parameters are BDeu-smoothed with an equivalent sample
size *per variable* (pgmpy's ``DiscreteBayesianEstimator(prior_type="BDeu")``), which
``bayesnet.fit_network`` (one size for every variable) does not offer; the network is otherwise
a ``bayesnet.FittedNetwork`` whose targets are the features, compiled, saved and loaded like
every other network (``bayesnet.compile_network``, ``save_network``, ``load_network``).

pgmpy and pandas are imported inside the functions.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from .bayesnet import ROLE_PROPERTY, ROLE_TARGET, FittedNetwork, compile_network
from .fit import _token

__all__ = ["class_prior", "class_query", "fit_naive_bayes", "state_tokens"]


def state_tokens(values: Sequence[str]) -> list[str]:
    """BIF-safe tokens for a variable's states, distinct and in the same order."""
    taken: set[str] = set()
    return [_token(v, taken) for v in values]


def fit_naive_bayes(rows: list[dict[str, str]], states: dict[str, list[str]], root: str,
                    features: Sequence[str], ess: Mapping[str, float]) -> FittedNetwork:
    """The network ``root`` -> every feature, with BDeu parameters, as a ``FittedNetwork``.

    ``rows`` hold a token of every variable of ``states``; ``ess`` is the equivalent sample
    size of each variable. The features are the network's targets (each compiled to
    P(feature | root)); the root's own table is read with :func:`class_prior`.
    """
    import pandas as pd
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator

    features = tuple(features)
    frame = pd.DataFrame({v: pd.Categorical([r[v] for r in rows], categories=states[v])
                          for v in states})
    model = DiscreteBayesianNetwork()
    model.add_nodes_from(list(states))
    model.add_edges_from((root, f) for f in features)
    estimator = DiscreteBayesianEstimator(state_names=states, prior_type="BDeu",
                                          equivalent_sample_size=dict(ess))
    estimator.fit(model, frame)
    model.add_cpds(*estimator.parameters_)
    model.check_model()
    for f in features:
        model.nodes[f][ROLE_PROPERTY] = ROLE_TARGET
    return FittedNetwork(model=model, targets=features,
                         conditionals=compile_network(model, features),
                         states={v: tuple(states[v]) for v in states})


def class_prior(network: FittedNetwork, root: str) -> np.ndarray:
    """P(root) in the order of ``network.states[root]``; ``ValueError`` unless it is a root."""
    cpd = network.model.get_cpds(root)
    if cpd.variables[1:]:
        raise ValueError(f"{root} must be the network's root")
    order = [list(cpd.state_names[root]).index(t) for t in network.states[root]]
    return np.asarray(cpd.values, dtype=float).reshape(-1)[order]


def class_query(engine: Any, root: str, evidence: Mapping[str, str]) -> dict[str, float]:
    """P(root | evidence) by a pgmpy inference ``engine`` (``bayesnet.inference_engine``),
    keyed by the root's state tokens; ``evidence`` maps variables to state tokens."""
    factor = engine.query([root], evidence=dict(evidence), show_progress=False)
    return dict(zip((str(s) for s in factor.state_names[root]),
                    np.asarray(factor.values, dtype=float).tolist()))
