"""How well the fitted models predict dialogues they were not fitted to (``flexhrl fit``).

The corpus is split by dialogue: every ``HOLD_OUT``-th dialogue (the 5th, 10th, ... in file
order) is held out, the models are fitted to the others, and on the held-out turns:

* **T's next-state accuracy**: the mean probability that one draw of T gives the turn's actual
  next state (all of T's variables at once), i.e. the expected accuracy of a single draw;
* **T's never-seen rate**: the mean probability that one draw gives a joint state that no turn of
  the training dialogues shows (before or after);
* both also for the Bayesian network alone (every f'_i drawn from it, no joint changes), and
  the held-out data's own never-seen rate (how often the actual next state is new): a draw
  cannot be expected to do better than the data;
* **the user model's log-likelihood**: the mean natural log of the probability of the user's
  actual act, per turn, for the fitted user model and for the paper's bigram.

Everything is exact (sums over the model's outcomes), not sampled.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..world.change import ChangeModel

HOLD_OUT = 5

__all__ = ["HOLD_OUT", "held_out_dialogues", "t_figures", "user_figures"]


def held_out_dialogues(dialogues: Sequence[str], every: int = HOLD_OUT) -> set[str]:
    """The held-out dialogues: the ``every``-th, ``2·every``-th, ... in the given order."""
    return {d for i, d in enumerate(dialogues) if i % every == every - 1}


def _network_probabilities(network, evidence: dict[str, int], targets: Sequence[str],
                           states: np.ndarray) -> np.ndarray:
    """P_net(targets = each row of ``states`` | evidence), vectorised over the rows."""
    p = np.ones(len(states))
    column = {t: j for j, t in enumerate(targets)}
    for j, t in enumerate(targets):
        c = network[t]
        row = np.zeros(len(states), dtype=np.int64)
        for name, card in zip(c.parents, c.parent_cards):
            value = states[:, column[name]] if name in column else evidence[name]
            row = row * card + value
        p *= c.table[row, states[:, j]]
    return p


def t_figures(change: ChangeModel | None, network, turns, *, inputs: Sequence[str],
              targets: Sequence[str], network_inputs: Sequence[str],
              seen: set[tuple[int, ...]]) -> dict:
    """Accuracy and never-seen rate of T (and of its network alone) on encoded ``turns``.

    ``turns`` are ``(a, h, before, after)`` with ``before``/``after`` the values of ``inputs``;
    ``targets`` are the network's target names (``next_X``), in the order of
    ``change.target_inputs``; ``network_inputs`` names the network's inputs, in the order
    ``inputs`` then a_sys, a_usr; ``seen`` the training joint states (target values).
    """
    seen_states = np.asarray(sorted(seen), dtype=np.int64).reshape(len(seen), len(targets))
    target_inputs = change.target_inputs if change is not None else None
    accuracy, unseen, net_accuracy, net_unseen, data_unseen = [], [], [], [], []
    for a, h, before, after in turns:
        evidence = dict(zip(network_inputs, list(before) + [a, h]))
        if target_inputs is None:
            raise ValueError("no change model")
        actual = tuple(after[i] for i in target_inputs)
        data_unseen.append(float(actual not in seen))
        p_actual = float(_network_probabilities(network, evidence, targets,
                                                np.asarray([actual]))[0])
        p_seen = float(_network_probabilities(network, evidence, targets, seen_states).sum())
        net_accuracy.append(p_actual)
        net_unseen.append(1.0 - p_seen)
        mixture, left = change.mixture(a, h, before)
        hit = left * p_actual
        miss = left * (1.0 - p_seen)
        for k, w in mixture.items():
            state = change.apply(k, before)
            values = tuple(state[i] for i in target_inputs)
            if values == actual:
                hit += w
            if values not in seen:
                miss += w
        accuracy.append(hit)
        unseen.append(miss)

    def mean(xs: list[float]) -> float | None:  # null: no held-out turn to judge T on
        return round(float(np.mean(xs)), 4) if xs else None

    return {"turns": len(accuracy), "next_state_accuracy": mean(accuracy),
            "never_seen_rate": mean(unseen), "network_next_state_accuracy": mean(net_accuracy),
            "network_never_seen_rate": mean(net_unseen),
            "data_never_seen_rate": mean(data_unseen)}


def user_figures(model, bigram, triples, states=None) -> dict:
    """Mean log P(user act) per turn of ``model`` (a ContextUser, or with ``states`` a
    StateUser) and of ``bigram``.

    ``triples`` are ``(system act index, memory index, user act index)``; ``states`` the
    states before those turns (variable name -> value), for a model that sees them.
    """
    ll, ll_bigram = [], []
    for n, (a, m, w) in enumerate(triples):
        p = model.probabilities(a, m, states[n]) if states is not None else \
            model.probabilities(a, m)
        ll.append(math.log(p[w]))
        ll_bigram.append(math.log(bigram.probabilities(a, m)[w]))
    return {"turns": len(ll), "log_likelihood": round(float(np.mean(ll)), 4) if ll else None,
            "bigram_log_likelihood": round(float(np.mean(ll_bigram)), 4) if ll else None}
