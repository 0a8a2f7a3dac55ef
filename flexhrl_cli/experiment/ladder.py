"""Fidelity judged by ranking: a fixed ladder of policies in the fitted and the source world.

A fitted world is good for what a user does with it when it ranks robots as the world its
corpus came from does.  ``run_ladder`` runs a fixed ladder of policies, from the worst a policy
may do to the best the fitted world can train:

1. ``random``: the uniformly random policy (flexible control);
2. ``wizard``: the corpus's scripted wizard (``scripted.wizard``, flexible control);
3. ``strict-5`` and ``flexible-5``: trained in the fitted world for 5 dialogues;
4. ``strict-full`` and ``flexible-full``: trained in the fitted world for the domain's budget
   (``learning.episodes``, or ``budget``).

Each runs ``dialogues`` greedy dialogues in the fitted world and as many in the source world
(the declared world made the way the corpus was: ``population.py``), on the same seed.  Per
policy: reward (Student t) and success (Wilson) with 95 % intervals in each world, the reward
gap (fitted − source) and the share of fitted-world steps off the corpus's support.  Over the
ladder: the Spearman rank correlation of the mean rewards, whether the two worlds' best policy
is the same, and each world's verdict on strict against flexible control (the full-budget
pair).  Everything returned is plain data (dicts, lists, floats) for ``fidelity --ladder`` and
the grid (issue 19).
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Callable, Sequence

import numpy as np

from ..domain.model import Domain
from .evaluate import support_dict, t_interval, wilson_interval
from .scripted import wizard
from .population import Population
from .train import TrainConfig, make_learner, train

__all__ = ["LADDER", "GAP_LIMIT", "RHO_TARGET", "WARN_SHARE", "run_ladder", "spearman",
           "summarise_ladder", "support_check", "unresolved"]

# (label, control, training dialogues: 0 random, -1 the wizard, None the full budget)
LADDER = (("random", "flexible", 0), ("wizard", "flexible", -1), ("strict-5", "strict", 5),
          ("flexible-5", "flexible", 5), ("strict-full", "strict", None),
          ("flexible-full", "flexible", None))
GAP_LIMIT = 30.0   # issue 19's bound on |fitted − source| reward per dialogue
RHO_TARGET = 0.9   # ... and on the ladder's rank correlation
# `fit` warns when the uniformly random policy, under either control, spends more than this
# share of its fitted-world steps off the support (docs/corpus-format.md, "The support")
WARN_SHARE = 0.10
CHECK_DIALOGUES = 100

Setup = Callable[[object], None]


def _uniform(m, available, kb, u):
    return available[int(u() * len(available))]


def _copier(trained) -> Setup:
    """Put a trained learner's θ (and its unseen states) into another learner of the domain."""
    def setup(learner) -> None:
        for qs, qd, ss, sd in zip(trained.q, learner.q, trained.spaces, learner.spaces):
            if qs.dense:
                qd.weights[:] = list(qs.weights)
            else:
                qd.weights = defaultdict(float, qs.weights)
            sd.unseen = set(ss.unseen)
    return setup


def _stats(rewards: Sequence[float], wins: Sequence[bool], lengths: Sequence[int]) -> dict:
    mean, low, high = t_interval(rewards)
    s_low, s_high = wilson_interval(int(sum(wins)), len(wins))
    return {"reward": {"mean": mean, "low": low, "high": high},
            "success": {"rate": float(np.mean(wins)), "low": s_low, "high": s_high},
            "length": float(np.mean(lengths)), "dialogues": len(rewards)}


def _episodes(learner, count: int) -> tuple[list[float], list[bool], list[int]]:
    rewards, wins, lengths = [], [], []
    for _ in range(count):
        ep = learner.run_episode(0.0, learn=False)
        rewards.append(float(ep.reward))
        wins.append(bool(ep.success))
        lengths.append(int(ep.steps))
    return rewards, wins, lengths


def _fitted_world(domain: Domain, control: str, setup: Setup, seed: int, count: int,
                  fitted) -> tuple[dict, dict]:
    learner, env = make_learner(domain, control, np.random.default_rng(seed), world="learnt",
                                fitted=fitted)
    setup(learner)
    env.reset_support_tally()  # type: ignore[attr-defined]
    stats = _stats(*_episodes(learner, count))
    return stats, support_dict(*env.support_tally())  # type: ignore[attr-defined]


def _source_world(domain: Domain, population: Population, control: str, setup: Setup,
                  seed: int, count: int, overrides: Sequence[str]) -> dict:
    """``count`` dialogues in the corpus's world, on the population's schedule: a flexible
    policy meets requests as the schedule's wizards did, a strict one never (as in
    ``fidelity --population``)."""
    from ..domain import load_domain

    rng = np.random.default_rng(seed)
    learners: dict[tuple[str, str], object] = {}
    rewards, wins, lengths = [], [], []
    for n in range(count):
        person, scheduled = population.schedule(n)
        control_n = scheduled if control == "flexible" else control
        learner = learners.get((person, control_n))
        if learner is None:
            world = load_domain(domain.source, overrides=[
                *overrides, *population.overrides(person, domain)])
            learner, _ = make_learner(world, control_n, rng, world="declared")
            setup(learner)
            learners[person, control_n] = learner
        learner.reseed(rng)  # type: ignore[attr-defined]
        r, w, n_steps = _episodes(learner, 1)
        rewards += r
        wins += w
        lengths += n_steps
    return _stats(rewards, wins, lengths)


def support_check(domain: Domain, fitted=None, dialogues: int = CHECK_DIALOGUES,
                  seed: int = 0) -> dict[str, dict]:
    """Per control, the uniformly random policy's support tally over ``dialogues`` fitted-world
    dialogues: how much of what a policy may do the corpus leaves unsupported."""
    from ..models.fit import read_fitted

    fitted = fitted if fitted is not None else read_fitted(domain)
    out = {}
    for control in ("strict", "flexible"):
        learner, env = make_learner(domain, control, np.random.default_rng(seed),
                                    world="learnt", fitted=fitted)
        learner.policy = _uniform
        _episodes(learner, dialogues)
        out[control] = support_dict(*env.support_tally())  # type: ignore[attr-defined]
    return out


def run_ladder(domain: Domain, population: Population, *, dialogues: int = 300, seed: int = 1,
               train_seed: int = 1, budget: int | None = None, wizard_randomness: float = 0.3,
               fitted=None, overrides: Sequence[str] = (), progress=None) -> dict:
    """The ladder of the module's docstring, as plain data (``summarise_ladder`` adds the
    figures over the ladder).  ``fitted``: the models in memory (read when not given);
    ``overrides``: the ``--set`` the domain was loaded with, for the source world's domains."""
    from ..models.fit import read_fitted

    fitted = fitted if fitted is not None else read_fitted(domain)
    full = budget if budget is not None else domain.learning.episodes
    say = progress or (lambda text: None)
    rows = []
    for label, control, episodes in LADDER:
        trained = None
        if episodes == 0:
            setup: Setup = lambda learner: setattr(learner, "policy", _uniform)  # noqa: E731
        elif episodes == -1:
            scripted = wizard(wizard_randomness)
            setup = lambda learner, s=scripted: setattr(learner, "policy", s)  # noqa: E731
        else:
            trained = full if episodes is None else episodes
            say(f"ladder: training {label} ({trained} dialogues in the fitted world)")
            result = train(domain, TrainConfig(control=control, world="learnt",
                                               episodes=trained, seed=train_seed),
                           fitted=fitted, record_every=max(1, trained))
            setup = _copier(result.learner)
        say(f"ladder: {label} in the fitted and the source world")
        in_fitted, support = _fitted_world(domain, control, setup, seed, dialogues, fitted)
        in_source = _source_world(domain, population, control, setup, seed, dialogues,
                                  overrides)
        rows.append({"policy": label, "control": control, "trained_dialogues": trained,
                     "worlds": {"fitted": in_fitted, "source": in_source},
                     "reward_gap": in_fitted["reward"]["mean"] - in_source["reward"]["mean"],
                     "support": support})
    return summarise_ladder(rows, {"dialogues": dialogues, "seed": seed,
                                   "train_seed": train_seed, "budget": full,
                                   "wizard_randomness": wizard_randomness,
                                   "min_support": domain.models.min_support
                                   if domain.models else None})


def summarise_ladder(rows: list[dict], settings: dict | None = None) -> dict:
    """The figures over a ladder's rows (each with ``worlds.{fitted,source}.reward.mean``)."""
    fitted = [r["worlds"]["fitted"]["reward"]["mean"] for r in rows]
    source = [r["worlds"]["source"]["reward"]["mean"] for r in rows]
    by_label = {r["policy"]: r for r in rows}
    verdicts = {}
    if "strict-full" in by_label and "flexible-full" in by_label:
        for world in ("fitted", "source"):
            margin = (by_label["flexible-full"]["worlds"][world]["reward"]["mean"]
                      - by_label["strict-full"]["worlds"][world]["reward"]["mean"])
            verdicts[world] = {"winner": "flexible" if margin > 0 else "strict",
                               "flexible_minus_strict": margin}
    best_fitted = rows[int(np.argmax(fitted))]["policy"] if rows else None
    best_source = rows[int(np.argmax(source))]["policy"] if rows else None
    gaps = [abs(r["reward_gap"]) for r in rows]
    return {"settings": settings or {}, "policies": rows,
            "spearman": spearman(fitted, source),
            "best": {"fitted": best_fitted, "source": best_source,
                     "agree": best_fitted == best_source},
            "verdict": {**verdicts, "agree": (len(verdicts) == 2 and verdicts["fitted"]["winner"]
                                              == verdicts["source"]["winner"])},
            "largest_gap": max(gaps) if gaps else 0.0,
            "gaps_within": all(g <= GAP_LIMIT for g in gaps),
            "source_unresolved": unresolved(rows, "source")}


def unresolved(rows: list[dict], world: str) -> list[list[str]]:
    """The pairs of policies whose 95 % reward intervals in ``world`` overlap, in the ladder's
    order: that world cannot tell them apart at the ladder's number of dialogues, so their
    order there (and the rank correlation's part that depends on it) is not resolved."""
    out = []
    for i, a in enumerate(rows):
        for b in rows[i + 1:]:
            ra, rb = a["worlds"][world]["reward"], b["worlds"][world]["reward"]
            if ra["low"] <= rb["high"] and rb["low"] <= ra["high"]:
                out.append([a["policy"], b["policy"]])
    return out


def spearman(x: Sequence[float], y: Sequence[float]) -> float | None:
    """Spearman's rank correlation (ties take their average rank); None when either side has
    fewer than two values or all its values are equal."""
    if len(x) != len(y):
        raise ValueError("two sequences of the same length expected")
    if len(x) < 2:
        return None
    rx, ry = _ranks(x), _ranks(y)
    mx, my = sum(rx) / len(rx), sum(ry) / len(ry)
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    if sxx == 0 or syy == 0:
        return None
    return sxy / math.sqrt(sxx * syy)


def _ranks(values: Sequence[float]) -> list[float]:
    """Ranks from 1, ties at their average rank."""
    order = sorted(range(len(values)), key=lambda i: values[i])
    ranks = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            ranks[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return ranks
