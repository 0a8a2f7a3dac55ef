"""The corpus's own sampling error: the fitted world refitted to resamplings of its corpus.

A fitted world's greedy figures have intervals for its own dialogues' noise only.  What the
corpus happened to show (a handful of rare acts more or fewer) moves them further, and a user
with no source world cannot see it.  The dialogue bootstrap makes it visible: draw the corpus's
dialogues with replacement, as many as it has (each copy renamed ``ID~j``: ids stay unique),
fit the domain's models to that corpus, and run the same policy in the refitted world; the
spread of its mean reward over B such worlds is the corpus's sampling error.  The **corpus
interval** is the fitted world's own reward ± 1.96 × that standard deviation
(docs/grid.md, "The corpus's own sampling error").

Every draw comes from the one generator the caller passes: the resampling of replicate b,
then its evaluation seed.  The refitted models live in a temporary folder and go with it.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Iterator, Sequence

import numpy as np

from ..domain.model import Domain
from ..errors import SpecError

Z = 1.959963984540054  # the normal distribution's 97.5 % point
DIALOGUES = 500  # greedy dialogues per policy in each refitted world, by default

__all__ = ["DIALOGUES", "CorpusInterval", "corpus_interval", "lead_interval",
           "paired_intervals", "policy_interval", "refitted_worlds", "resample"]


@dataclass(frozen=True)
class CorpusInterval:
    """One policy's reward in the fitted world with the corpus's sampling error around it."""

    reward: float  # in the world fitted to the corpus itself
    replicates: tuple[float, ...]  # its mean reward in each refitted world
    sd: float  # their standard deviation (n - 1)

    @property
    def low(self) -> float:
        return self.reward - Z * self.sd

    @property
    def high(self) -> float:
        return self.reward + Z * self.sd

    def covers(self, value: float) -> bool:
        return self.low <= value <= self.high

    def as_dict(self) -> dict:
        return {"replicates": [round(r, 6) for r in self.replicates], "sd": round(self.sd, 6),
                "low": round(self.low, 6), "high": round(self.high, 6)}


def corpus_interval(reward: float, replicates: Sequence[float]) -> CorpusInterval:
    """The corpus interval of a fitted-world ``reward`` from its refitted worlds' means."""
    values = tuple(float(r) for r in replicates)
    if len(values) < 2:
        raise ValueError("a corpus interval needs at least two refitted worlds")
    sd = float(np.std(values, ddof=1))
    if not math.isfinite(sd):
        raise ValueError("the refitted worlds' rewards are not finite")
    return CorpusInterval(float(reward), values, sd)


def resample(turns: Sequence, rng: np.random.Generator) -> list:
    """The turns of as many dialogues as ``turns`` holds, drawn with replacement (in the draw's
    order, the j-th copy renamed ``ID~j``); ``turns`` are corpus Turns, dialogues contiguous."""
    by: dict[str, list] = {}
    for turn in turns:
        by.setdefault(turn.dialogue, []).append(turn)
    ids = list(by)
    out = []
    for j, k in enumerate(rng.integers(0, len(ids), size=len(ids)), start=1):
        out.extend(replace(t, dialogue=f"{ids[k]}~{j}") for t in by[ids[k]])
    return out


def refitted_worlds(domain: Domain, replicates: int, rng: np.random.Generator, *,
                    progress: Callable[[int, int], None] | None = None
                    ) -> Iterator[tuple[Domain, object, int]]:
    """For each of ``replicates`` resamplings of ``domain``'s corpus: (the domain pointing at
    the resampled corpus and its models, the fitted models, an evaluation seed), fitted in a
    temporary folder that is gone when the iteration ends."""
    corpus = _corpus(domain)
    with tempfile.TemporaryDirectory(prefix="flexhrl-bootstrap-") as tmp:
        for b, (turns, seed) in enumerate(_draws(corpus, replicates, rng)):
            yield (*_refit(domain, corpus.header, turns, Path(tmp) / str(b)), seed)
            if progress is not None:
                progress(b + 1, replicates)


def _draws(corpus, replicates: int, rng: np.random.Generator) -> Iterator[tuple[list, int]]:
    """Each refitted world's draws from ``rng``, in this order: its resampled corpus turns, then
    its evaluation seed."""
    for _ in range(replicates):
        turns = resample(corpus.turns, rng)
        yield turns, int(rng.integers(0, 2**32))


def _corpus(domain: Domain):
    from ..models.corpus import load_corpus

    if domain.models is None:
        raise SpecError("the domain declares no learnt models", where=domain.source,
                        expected="a 'models:' section naming a corpus")
    return load_corpus(domain.models.corpus, domain)


def _refit(domain: Domain, header: dict, turns: list, folder: Path) -> tuple[Domain, object]:
    """(``domain`` pointing at ``turns`` written to ``folder`` and its models there, the models
    fitted to them)."""
    from ..models.corpus import write_corpus
    from ..models.fit import fit_models
    from ..models.fitted import read_fitted

    folder.mkdir(parents=True, exist_ok=True)
    write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
    refit = replace(domain, models=replace(domain.models, corpus=str(folder / "corpus.jsonl"),
                                           output=str(folder / "models")))
    fit_models(refit)
    return refit, read_fitted(refit)


def policy_interval(domain: Domain, policy: Path, control: str, reward: float, refits: int,
                    dialogues: int, rng: np.random.Generator, *, overrides: Sequence[str] = (),
                    progress: Callable[[int, int], None] | None = None, jobs: int = 1
                    ) -> CorpusInterval:
    """The corpus interval of ``policy`` (``reward``: its mean in ``domain``'s fitted world):
    its mean reward over ``dialogues`` greedy dialogues in each of ``refits`` refitted worlds."""
    return paired_intervals(domain, [(policy, control, reward)], refits, dialogues, rng,
                            overrides=overrides, progress=progress, jobs=jobs)[0]


def paired_intervals(domain: Domain, policies: Sequence[tuple[Path, str, float]], refits: int,
                     dialogues: int, rng: np.random.Generator, *, overrides: Sequence[str] = (),
                     progress: Callable[[int, int], None] | None = None, jobs: int = 1
                     ) -> list[CorpusInterval]:
    """The corpus interval of each (policy file, control, fitted-world reward) over the same
    ``refits`` refitted worlds, every policy's dialogues there drawn from that world's one
    evaluation seed (common random numbers: the same policy twice gives the same means).

    The resamplings and seeds are drawn first (``_draws``, as ``refitted_worlds``); ``jobs`` > 1
    refits and runs them in that many spawned processes, with the same figures."""
    corpus = _corpus(domain)
    args = [(domain, corpus.header, turns, seed, list(policies), dialogues, list(overrides))
            for turns, seed in _draws(corpus, refits, rng)]
    means: list = [None] * refits
    if jobs <= 1 or refits < 2:
        for b, a in enumerate(args):
            means[b] = _replicate(*a)
            if progress is not None:
                progress(b + 1, refits)
    else:
        _in_pool(args, means, min(jobs, refits), progress)
    return [corpus_interval(reward, [m[i] for m in means])
            for i, (_, _, reward) in enumerate(policies)]


def _in_pool(args: list, means: list, jobs: int, progress) -> None:
    import multiprocessing
    import os
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    from .compare import POLL_SECONDS, _init_worker, stop_pool

    executor = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context(
        "spawn"), initializer=_init_worker, initargs=(None, os.getpid()))
    try:
        pending = {executor.submit(_replicate, *a): b for b, a in enumerate(args)}
        while pending:
            finished, _ = wait(pending, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED)
            for future in finished:
                means[pending.pop(future)] = future.result()
                if progress is not None:
                    progress(sum(m is not None for m in means), len(means))
    except BaseException:
        stop_pool(executor)
        raise
    executor.shutdown(wait=True)


def _replicate(domain: Domain, header: dict, turns: list, seed: int,
               policies: list[tuple[Path, str, float]], dialogues: int,
               overrides: list[str]) -> list[float]:
    """One refitted world (its corpus ``turns``) and each policy's mean reward over
    ``dialogues`` greedy dialogues there, each from ``seed``."""
    from .policy import load_policy
    from .train import make_learner

    out = []
    with tempfile.TemporaryDirectory(prefix="flexhrl-bootstrap-") as tmp:
        refit, fitted = _refit(domain, header, turns, Path(tmp))
        for policy, control, _ in policies:
            learner, _ = make_learner(refit, control, np.random.default_rng(seed),
                                      world="learnt", fitted=fitted)
            load_policy(policy, learner, refit, overrides=overrides)
            out.append(float(np.mean([learner.run_episode(0.0, learn=False).reward
                                      for _ in range(dialogues)])))
    return out


def lead_interval(first: CorpusInterval, second: CorpusInterval) -> CorpusInterval:
    """The corpus interval of ``first``'s lead over ``second`` (reward minus reward), from the
    two policies' means in the same refitted worlds (``paired_intervals``)."""
    if len(first.replicates) != len(second.replicates):
        raise ValueError("a lead needs the two policies' means in the same refitted worlds")
    return corpus_interval(first.reward - second.reward,
                           [a - b for a, b in zip(first.replicates, second.replicates)])
