"""Fidelity: the same policies in the fitted (learnt) world and in the declared one.

The corpus of a domain such as the quiz was made in its declared world, so the declared world is
the ground truth the learnt world should reproduce.  ``fidelity`` runs each given policy (or the
corpus's scripted wizard) greedily in both worlds on the same seed and reports, per world:
success rate, dialogue reward, length (primitive steps), flexible transitions per dialogue, and
the Jensen-Shannon divergence (base 2, in [0, 1]) between the two worlds' distributions of the
system acts the policy chose.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ..domain.model import Domain
from ..models.corpus import load_corpus
from .policy import load_policy, read_policy_info
from .evaluate import support_dict
from .population import Population
from .scripted import wizard
from .simulate import Summary
from .train import make_learner

WORLDS = ("learnt", "declared")
CORPUS_WORLD = "corpus's world"  # the declared world made the way the corpus was

__all__ = ["ActCounter", "FidelityRow", "fidelity", "js_divergence", "run_ladder", "wizard"]


def run_ladder(*args, **kwargs) -> dict:
    """``experiment.ladder.run_ladder``: fidelity judged by ranking (issue 19)."""
    from .ladder import run_ladder as run

    return run(*args, **kwargs)


class ActCounter:
    """An engine trace that counts the system acts (primitive actions) taken, by name."""

    def __init__(self, task_actions) -> None:
        self.actions = task_actions
        self.counts: Counter[str] = Counter()

    def push(self, task, depth, kb, reason) -> None:
        pass

    def pop(self, task, depth, kb, reason) -> None:
        pass

    def flexible(self, case, source, target, interrupted) -> None:
        pass

    def step(self, task, kb_before, action, said_system, said) -> None:
        if action >= 0:
            self.counts[self.actions[task][action]] += 1


def js_divergence(p: Counter, q: Counter) -> float:
    """Jensen-Shannon divergence (base 2) between two count distributions; 0 when equal."""
    keys = sorted(set(p) | set(q))
    sp, sq = sum(p.values()), sum(q.values())
    if not keys or not sp or not sq:
        return 0.0
    out = 0.0
    for k in keys:
        a, b = p.get(k, 0) / sp, q.get(k, 0) / sq
        mid = (a + b) / 2
        if a:
            out += 0.5 * a * math.log2(a / mid)
        if b:
            out += 0.5 * b * math.log2(b / mid)
    return max(0.0, out)


@dataclass
class FidelityRow:
    label: str
    control: str
    trained_in: str
    summaries: dict[str, Summary]
    divergence: float
    # the system acts of its learnt-world dialogues that the corpus never shows: per dialogue
    not_in_corpus: dict[str, float] | None = None
    not_in_corpus_share: float = 0.0
    corpus_divergence: float | None = None  # against the corpus's world, when run
    support: tuple[int, int] | None = None  # learnt world: (steps, steps off the support)

    def gap(self, world: str) -> float:
        """|success in the learnt world − success in ``world``|."""
        return abs(self.summaries["learnt"].success_rate - self.summaries[world].success_rate)

    def as_dict(self) -> dict:
        return {"policy": self.label, "control": self.control, "trained_in": self.trained_in,
                "worlds": {w: s.as_dict() for w, s in self.summaries.items()},
                "success_gap": round(abs(self.summaries["learnt"].success_rate
                                         - self.summaries["declared"].success_rate), 4),
                "act_js_divergence": round(self.divergence, 4),
                **({"success_gap_corpus_world": round(self.gap(CORPUS_WORLD), 4),
                    "act_js_divergence_corpus_world": round(self.corpus_divergence, 4)}
                   if self.corpus_divergence is not None else {}),
                "learnt_steps_on_acts_not_in_corpus": round(self.not_in_corpus_share, 4),
                **({"learnt_support": support_dict(*self.support)} if self.support else {}),
                "acts_not_in_corpus_per_dialogue": {k: round(v, 3) for k, v in
                                                    (self.not_in_corpus or {}).items()}}


def _run(domain: Domain, control: str, world: str, seed: int, count: int, policy: Path | None,
         randomness: float, overrides: Sequence[str] = ()):
    learner, env = make_learner(domain, control, np.random.default_rng(seed), world=world)
    if policy is not None:
        load_policy(policy, learner, domain, overrides=overrides)
    else:
        learner.policy = wizard(randomness)
    counter = ActCounter([t.actions for t in learner.tasks])
    summary = _summarise(learner, domain, count, counter)
    tally = env.support_tally() if hasattr(env, "support_tally") else None
    return summary, counter.counts, tally


def _run_population(domain: Domain, population: Population, seed: int, count: int,
                    policy: Path | None, randomness: float, overrides: Sequence[str] = (),
                    control: str = "flexible"):
    """``count`` declared-world dialogues on the population's schedule of people and wizards.

    Under flexible ``control`` the schedule's wizards decide whether a request is met (its
    strict dialogues never meet one, the others at ``follow``): the learnt world's G, fitted to
    those dialogues, does the same for a flexible policy.  Any other control is the policy's
    own in every dialogue: a strict robot never meets a request, whoever made the corpus.
    """
    rng = np.random.default_rng(seed)
    learners: dict[tuple[str, str], object] = {}
    counter = None
    rewards, steps, wins, flex = [], [], [], []
    for n in range(count):
        person, scheduled = population.schedule(n)
        control_n = scheduled if control == "flexible" else control
        learner = learners.get((person, control_n))
        if learner is None:
            world = population.world(person, domain, overrides)  # errors name the entry
            learner, _ = make_learner(world, control_n, rng, world="declared")
            if policy is not None:
                load_policy(policy, learner, domain, overrides=overrides)  # the domain as given
            else:
                learner.policy = wizard(randomness)
            learners[person, control_n] = learner
        if counter is None:
            counter = ActCounter([t.actions for t in learner.tasks])
        learner.reseed(rng)  # one generator for the whole schedule
        ep = learner.run_episode(0.0, learn=False, trace=counter)
        rewards.append(ep.reward)
        steps.append(ep.steps)
        wins.append(ep.success)
        flex.append(ep.case1 + ep.case2)
    summary = Summary(count, float(np.mean(wins)), float(np.mean(rewards)),
                      float(np.mean(steps)), float(np.mean(flex)))
    return summary, counter.counts if counter is not None else Counter()


def _summarise(learner, domain: Domain, count: int, counter: ActCounter) -> Summary:
    rewards, steps, wins, flex = [], [], [], []
    for _ in range(count):
        ep = learner.run_episode(0.0, learn=False, trace=counter)
        rewards.append(ep.reward)
        steps.append(ep.steps)
        wins.append(ep.success)
        flex.append(ep.case1 + ep.case2)
    return Summary(count, float(np.mean(wins)), float(np.mean(rewards)), float(np.mean(steps)),
                   float(np.mean(flex)))


def fidelity(domain: Domain, policies: list[Path], *, count: int = 300, seed: int = 1,
             wizard_randomness: float | None = None, control: str | None = None,
             population: Population | None = None, overrides: Sequence[str] = ()
             ) -> list[FidelityRow]:
    """One row per policy (and one for the wizard when ``wizard_randomness`` is given).

    With ``population``, each policy also runs in the declared world made the way the corpus
    was (its people and wizard): the world the fitted one models."""
    runs: list[tuple[str, str, str, Path | None]] = []
    for path in policies:
        info = read_policy_info(path)
        runs.append((str(path), control or info.control, str(info.meta.get("world", "?")), path))
    if wizard_randomness is not None:
        runs.append((f"corpus wizard (randomness {wizard_randomness})", control or "flexible",
                     "-", None))
    known = set(load_corpus(domain.models.corpus, domain).system_acts) if domain.models else None
    rows = []
    for label, ctrl, trained_in, path in runs:
        summaries, acts, tally = {}, {}, None
        for world in WORLDS:
            summaries[world], acts[world], support = _run(domain, ctrl, world, seed, count,
                                                          path, wizard_randomness or 0.0, overrides)
            tally = support if world == "learnt" else tally
        if population is not None:
            summaries[CORPUS_WORLD], acts[CORPUS_WORLD] = _run_population(
                domain, population, seed, count, path, wizard_randomness or 0.0, overrides,
                control=ctrl)
        row = FidelityRow(label, ctrl, trained_in, summaries,
                          js_divergence(acts["learnt"], acts["declared"]), support=tally)
        if population is not None:
            row.corpus_divergence = js_divergence(acts["learnt"], acts[CORPUS_WORLD])
        if known is not None:
            row.not_in_corpus, row.not_in_corpus_share = not_in_corpus(acts["learnt"], known,
                                                                       count)
        rows.append(row)
    return rows


def not_in_corpus(counts: Counter, known: set[str], dialogues: int
                  ) -> tuple[dict[str, float], float]:
    """The acts of ``counts`` outside ``known``, per dialogue, and their share of all steps.

    The fitted world has no evidence for what such an act does or what people say to it, so it
    runs the act's declared effects (``LearntWorld.declared_only``).
    """
    unseen = {k: v for k, v in sorted(counts.items()) if k not in known}
    total = sum(counts.values())
    return ({k: v / dialogues for k, v in unseen.items()},
            sum(unseen.values()) / total if total else 0.0)
