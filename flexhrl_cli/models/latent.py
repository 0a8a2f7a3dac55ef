"""EM for the latent user model (``models.user: latent``, ``world/latentuser.py``).

The corpus's people may be of several kinds (a follower, a quitter, ...), each answering in its
own way through a whole dialogue; a per-turn user model averages them into one person.  Here
each dialogue has a latent kind ``k`` out of ``K`` (``models.kinds``), with weights π, and each
kind its own per-turn base model (the state model, or the context model: ``models.memory``'s
repeats and the state variables BIC chose are shared by all kinds).  EM over whole dialogues:

* **E**: each dialogue's responsibilities r_dk ∝ π_k · Π_t P_k(w_t | its context), from the
  product of the likelihoods of all its user turns (in logs, normalised with log-sum-exp);
  responsibilities under ``PRUNE`` are set to 0 and the rest normalised again (a kind's
  Witten-Bell counts the *types* seen in a context, and a responsibility of 1e-30 would make
  every type a seen one);
* **M**: π_k = mean_d r_dk, and each kind's counts c_k(·) = Σ_d r_dk · c_d(·): the base model's
  counts weighted, with the base model's smoothing and backoff (Witten-Bell to the kind's own
  bigram, itself to its unigram).

Initialisation: responsibilities drawn from a flat Dirichlet with the fit's one numpy Generator
(seeded ``SEED``: ``flexhrl fit`` has no seed of its own and is a pure function of corpus and
spec); ``RESTARTS`` starts, each run until the training log-likelihood per user turn changes by
less than ``TOLERANCE`` or for ``ITERATIONS`` rounds; the start with the highest final
log-likelihood is kept (the earlier one on a tie), its kinds ordered by weight, largest first.
With K = 1 every responsibility is 1 and the model is the base model exactly.
"""

from __future__ import annotations

import math
from typing import Any, Collection, Mapping, Sequence

import numpy as np

from ..world.latentuser import LatentUser
from ..world.stateuser import StateUser
from ..world.usersim import ContextUser, WittenBellBigram

SEED = 0
RESTARTS = 3
ITERATIONS = 100
TOLERANCE = 1e-6
PRUNE = 1e-6

__all__ = ["fit_latent", "weighted_model", "mixture_log_likelihood", "dialogue_log_likelihoods",
           "posterior"]

# one user turn, encoded: (system act index, memory index, user act index, the state before)
Turn = tuple[int, int, int, Mapping[str, str]]


def weighted_model(dialogues: Sequence[Sequence[Turn]], weights: Sequence[float],
                   systems: Sequence[str], acts: Sequence[str], variables: Mapping[int, str],
                   repeats: Collection[int], base: str) -> Any:
    """The base model (``state`` or ``context``) from the dialogues' counts, dialogue d's
    weighted by ``weights[d]``: what ``StateUser.fit``/``ContextUser.fit`` give with weights 1."""
    # counts start at int 0: weights 1 (the pooled model) keep them whole numbers
    dense: list[list[float]] = [[0] * len(acts) for _ in systems]
    context: dict[tuple[int, int], dict[int, float]] = {}
    state: dict[tuple[int, str], dict[int, float]] = {}
    for turns, r in zip(dialogues, weights):
        if r <= 0.0:
            continue
        for a, m, w, before in turns:
            dense[a][w] += r
            row = context.setdefault((a, m), {})
            row[w] = row.get(w, 0) + r
            if base == "state" and a in variables:
                row = state.setdefault((a, before[variables[a]]), {})
                row[w] = row.get(w, 0) + r
    model = ContextUser(WittenBellBigram(systems, acts, dense), context, repeats)
    return StateUser(model, variables, state) if base == "state" else model


def dialogue_log_likelihoods(model: Any, dialogues: Sequence[Sequence[Turn]],
                             base: str) -> np.ndarray:
    """Σ_t log P(w_t | ...) of each dialogue under one per-turn model."""
    out = np.zeros(len(dialogues))
    for d, turns in enumerate(dialogues):
        total = 0.0
        for a, m, w, before in turns:
            p = model.probabilities(a, m, before) if base == "state" else \
                model.probabilities(a, m)
            total += math.log(p[w])
        out[d] = total
    return out


def _logsumexp(x: np.ndarray) -> np.ndarray:
    top = np.max(x, axis=1, keepdims=True)
    return (top + np.log(np.sum(np.exp(x - top), axis=1, keepdims=True)))[:, 0]


def _responsibilities(log_joint: np.ndarray) -> tuple[np.ndarray, float]:
    """(r_dk, Σ_d log Σ_k π_k L_dk) from log π_k + log L_dk."""
    norm = _logsumexp(log_joint)
    r = np.exp(log_joint - norm[:, None])
    r[r < PRUNE] = 0.0
    r /= r.sum(axis=1, keepdims=True)
    return r, float(norm.sum())


def _run(dialogues, start: np.ndarray, make, base: str, n_turns: int):
    """One EM run from responsibilities ``start``: (kinds, weights, log-likelihood, rounds)."""
    r, previous, rounds = start, None, 0
    while True:
        weights = r.mean(axis=0)
        kinds = [make(r[:, k]) for k in range(r.shape[1])]
        if rounds == ITERATIONS:
            break
        rounds += 1
        log_l = np.stack([dialogue_log_likelihoods(m, dialogues, base) for m in kinds], axis=1)
        with np.errstate(divide="ignore"):
            r, ll = _responsibilities(np.log(weights)[None, :] + log_l)
        if previous is not None and abs(ll - previous) / n_turns < TOLERANCE:
            weights = r.mean(axis=0)
            kinds = [make(r[:, k]) for k in range(r.shape[1])]
            break
        previous = ll
    log_l = np.stack([dialogue_log_likelihoods(m, dialogues, base) for m in kinds], axis=1)
    with np.errstate(divide="ignore"):
        ll = float(_logsumexp(np.log(weights)[None, :] + log_l).sum())
    return kinds, weights, ll, rounds


def fit_latent(dialogues: Sequence[Sequence[Turn]], k: int, systems: Sequence[str],
               acts: Sequence[str], variables: Mapping[int, str], repeats: Collection[int],
               base: str, rng: np.random.Generator) -> LatentUser:
    """The latent user model of ``k`` kinds fitted by EM to the encoded ``dialogues``."""
    if k < 1 or not dialogues:
        raise ValueError("EM needs at least one kind and one dialogue")

    def make(weights):
        return weighted_model(dialogues, weights, systems, acts, variables, repeats, base)

    n_turns = max(1, sum(len(t) for t in dialogues))
    pooled = make([1] * len(dialogues))
    best = None
    for restart in range(RESTARTS if k > 1 else 1):
        start = rng.dirichlet(np.ones(k), size=len(dialogues)) if k > 1 else \
            np.ones((len(dialogues), 1))
        kinds, weights, ll, rounds = _run(dialogues, start, make, base, n_turns)
        if best is None or ll > best[2] + 1e-12:
            best = (kinds, weights, ll, rounds, restart)
    assert best is not None
    kinds, weights, ll, rounds, restart = best
    order = sorted(range(k), key=lambda j: (-weights[j], j))
    weights = np.asarray([weights[j] for j in order])
    em = {"seed": SEED, "restarts": RESTARTS if k > 1 else 1, "kept_restart": restart,
          "rounds": rounds, "max_rounds": ITERATIONS, "tolerance": TOLERANCE, "prune": PRUNE,
          "dialogues": len(dialogues), "log_likelihood_per_turn": round(ll / n_turns, 6)}
    return LatentUser([kinds[j] for j in order], (weights / weights.sum()).tolist(), pooled, em)


def posterior(model: LatentUser, dialogues: Sequence[Sequence[Turn]]) -> np.ndarray:
    """Each dialogue's responsibilities over the model's kinds (the E step; rows sum to 1)."""
    log_l = np.stack([dialogue_log_likelihoods(m, dialogues, model.base) for m in model.kinds],
                     axis=1)
    with np.errstate(divide="ignore"):
        return _responsibilities(np.log(np.asarray(model.weights))[None, :] + log_l)[0]


def mixture_log_likelihood(model: LatentUser, dialogues: Sequence[Sequence[Turn]]) -> float:
    """Σ_d log Σ_k π_k Π_t P_k(w_t | ...) over the dialogues, divided by their user turns:
    the held-out log-likelihood per user turn (for K = 1 the base model's mean log P)."""
    n = sum(len(t) for t in dialogues)
    if not n:
        return float("nan")
    log_l = np.stack([dialogue_log_likelihoods(m, dialogues, model.base) for m in model.kinds],
                     axis=1)
    with np.errstate(divide="ignore"):
        return float(_logsumexp(np.log(np.asarray(model.weights))[None, :] + log_l).sum()) / n
