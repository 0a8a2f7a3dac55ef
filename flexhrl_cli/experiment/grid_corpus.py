"""Making a synthetic corpus the Wizard-of-Oz way: a population's people and a scripted wizard.

This is the body of ``domains/quiz/make_corpus.py`` as a library function, so that ``flexhrl
grid`` makes each cell's corpus the same way (the script calls it with its own header text and
writes the same file as before for the same arguments). Dialogue n (from 0) takes its person and
its control from :meth:`Population.schedule`: a strict dialogue comes from a wizard who never
meets a pending request; in the others the wizard meets one with probability ``follow`` per
turn (every G rule's probability). The wizard takes the first available action of the subtask,
and with probability ``randomness`` any available action (``fidelity.wizard``). Speech
recognition distorts the person's acts at ``error_rate`` (``models.recognition``).
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..domain.model import Domain
from ..models.corpus import corpus_variables
from ..models.recording import Recognition, record_dialogue, user_acts
from .fidelity import wizard
from .population import Population
from .train import make_learner

Loader = Callable[[Sequence[str]], Domain]  # --set overrides -> the domain loaded with them

__all__ = ["Loader", "corpus_overrides", "make_corpus"]


def corpus_overrides(population: Population, person: str, base: Domain, follow: float,
                     error_rate: float) -> list[str]:
    """The ``--set`` overrides of one person's corpus dialogues, in the order the script has
    always used (its file depends on it): the person's, the wizard's follow, the error rate."""
    follows = [f"transitions.{i}.probability={follow}" for i in range(len(base.transitions))]
    return [*dict(population.people)[person], *follows,
            f"models.recognition.error_rate={error_rate}"]


def make_corpus(load: Loader, population: Population, *, dialogues: int, seed: int,
                error_rate: float, randomness: float, follow: float, description: str,
                generator: str) -> tuple[dict, list]:
    """(header, turns) of ``dialogues`` dialogues, all drawn from one generator seeded ``seed``.

    ``load(overrides)`` gives the domain with those ``--set`` overrides (``load(())`` the domain
    as written); a caller that ships domains to workers passes a cache.
    """
    rng = np.random.default_rng(seed)
    worlds: dict = {}
    turns: list[dict] = []
    base = load(())
    for n in range(dialogues):
        persona, control = population.schedule(n)  # strict: a wizard who never follows
        if (persona, control) not in worlds:
            domain = load(corpus_overrides(population, persona, base, follow, error_rate))
            learner, _ = make_learner(domain, control, rng)
            learner.policy = wizard(randomness)
            assert domain.models is not None
            confidence = domain.variable(domain.models.confidence).values
            recognition = Recognition(user_acts(domain), confidence, domain.models.families,
                                      domain.models.good, domain.models.bad)
            worlds[persona, control] = (domain, learner, recognition)
        domain, learner, recognition = worlds[persona, control]
        learner.reseed(rng)  # one generator for the whole corpus
        name = f"d{n + 1:03d}-{persona}" + ("-strict" if control == "strict" else "")
        turns.extend(record_dialogue(learner, domain, name, recognition))
    header = {"format": "flexhrl-corpus", "version": 1, "domain": base.name, "synthetic": True,
              "description": description, "generator": generator,
              "seed": seed, "variables": list(corpus_variables(base))}
    return header, turns
