"""One cell of a grid, as a worker computes it: corpus, fit, training, both worlds.

:func:`run_cell` is a pure function of its :class:`CellTask`: it makes the cell's corpus
(``grid_corpus.make_corpus``) in a temporary folder of its own, fits the domain's models to it
(``models.fit``), trains strict and flexible policies for every training seed in the fitted
world, and runs each policy greedily in the fitted world and in the source world (the declared
world made the way the corpus was: ``fidelity``'s ``--population`` schedule of people and
wizards). It returns the cell's figures and the files it made (corpus, models, policies) as
bytes, for the driver to write: a worker needs no shared disk, and opens none of the driver's
paths (the domains it needs travel loaded, in the task).
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..domain.model import Domain
from ..errors import FlexHRLError, SpecError
from .grid_corpus import corpus_overrides, make_corpus
from .grid_spec import USER_MODELS, Budget, Cell
from .population import Population

CONTROLS = ("strict", "flexible")
CELL_FORMAT = "flexhrl-grid-cell"

__all__ = ["CONTROLS", "CellTask", "needed", "run_cell", "source_world"]


@dataclass(frozen=True)
class CellTask:
    """Everything one cell needs, domains loaded: it travels to the worker by pickling."""

    cell: Cell
    budget: Budget
    seeds: dict
    randomness: float
    population: Population  # the cell's: its wizard's follow and strict_every
    fit_overrides: tuple[str, ...]
    domains: dict[tuple[str, ...], Domain]  # --set overrides -> the domain loaded with them

    def load(self, overrides: Sequence[str]) -> Domain:
        return self.domains[tuple(overrides)]


def fit_overrides(cell: Cell) -> tuple[str, ...]:
    """The ``--set`` overrides of the domain the cell fits and trains with."""
    return (*USER_MODELS[cell.user], f"models.recognition.error_rate={cell.error_rate}")


def source_overrides(population: Population, person: str, base: Domain,
                     fit: Sequence[str]) -> tuple[str, ...]:
    """One person's declared world of the source world (``fidelity --population --set``)."""
    return (*fit, *population.overrides(person, base))


def needed(cell: Cell, population: Population, base: Domain) -> list[tuple[str, ...]]:
    """Every override list whose domain :func:`run_cell` loads, for the driver to ship."""
    fit = fit_overrides(cell)
    out = [(), fit]
    for person, _ in population.people:
        out.append(tuple(corpus_overrides(population, person, base, cell.follow,
                                          cell.error_rate)))
        out.append(source_overrides(population, person, base, fit))
    return list(dict.fromkeys(out))


def source_world(load: Callable[[Sequence[str]], Domain], domain: Domain,
                 population: Population, policy: Path, control: str, seed: int, count: int,
                 fit: Sequence[str]) -> dict:
    """``count`` greedy dialogues of ``policy`` on the population's schedule.

    The schedule of ``fidelity._run_population`` (``fidelity --population``): dialogue n's
    person and, under flexible control, its wizard (its strict dialogues never meet a request);
    any other control is the policy's own. One generator for the whole schedule.
    """
    from .policy import load_policy
    from .train import make_learner

    rng = np.random.default_rng(seed)
    learners: dict = {}
    rewards, steps, wins = [], [], []
    base = load(())
    for n in range(count):
        person, scheduled = population.schedule(n)
        control_n = scheduled if control == "flexible" else control
        learner = learners.get((person, control_n))
        if learner is None:
            world = load(source_overrides(population, person, base, fit))
            learner, _ = make_learner(world, control_n, rng, world="declared")
            load_policy(policy, learner, domain)  # the policy is of the domain it trained in
            learners[person, control_n] = learner
        learner.reseed(rng)
        episode = learner.run_episode(0.0, learn=False)
        rewards.append(episode.reward)
        steps.append(episode.steps)
        wins.append(episode.success)
    return _figures(rewards, steps, wins)


def _figures(rewards: list, steps: list, wins: list) -> dict:
    return {"reward": round(float(np.mean(rewards)), 6),
            "success": round(float(np.mean(wins)), 6),
            "steps": round(float(np.mean(steps)), 6)}


def fitted_world(domain: Domain, fitted, policy: Path, control: str, seed: int,
                 count: int) -> tuple[dict, dict | None]:
    """``count`` greedy dialogues of ``policy`` in the fitted world, and its support tally."""
    from .policy import load_policy
    from .train import make_learner

    learner, world = make_learner(domain, control, np.random.default_rng(seed), world="learnt",
                                  fitted=fitted)
    load_policy(policy, learner, domain)
    rewards, steps, wins = [], [], []
    for _ in range(count):
        episode = learner.run_episode(0.0, learn=False)
        rewards.append(episode.reward)
        steps.append(episode.steps)
        wins.append(episode.success)
    tally = getattr(world, "support_tally", None)  # the fallback's count, where it exists
    support = None
    if callable(tally):
        total, off = tally()
        support = {"steps": int(total), "off_support": int(off)}
    return _figures(rewards, steps, wins), support


def _bootstrap(domain: Domain, policies: list[dict], folder: Path, budget: Budget,
               seed: int) -> None:
    """Each policy's corpus interval (``experiment.bootstrap``): its mean reward in
    ``budget.bootstrap`` worlds refitted to resamplings of the cell's corpus, added to its row."""
    from .bootstrap import corpus_interval, refitted_worlds

    means: list[list[float]] = [[] for _ in policies]
    for refit, fitted, evaluation in refitted_worlds(domain, budget.bootstrap,
                                                     np.random.default_rng(seed)):
        for row, out in zip(policies, means):
            path = folder / f"{row['control']}-{row['run']}.npz"
            figures, _ = fitted_world(refit, fitted, path, row["control"], evaluation,
                                      budget.bootstrap_dialogues)
            out.append(figures["reward"])
    for row, out in zip(policies, means):
        row["fitted"]["bootstrap"] = corpus_interval(row["fitted"]["reward"], out).as_dict()


def run_cell(task: CellTask) -> tuple[dict, dict[str, bytes]]:
    """The cell's result (a JSON-ready dict) and its files (relative path -> bytes)."""
    work = Path(tempfile.mkdtemp(prefix="flexhrl-grid-"))
    try:
        return _run_cell(task, work)
    except FlexHRLError as exc:  # name the cell, not the temporary folder it worked in
        where = str(exc.where or "").replace(str(work), "work/" + task.cell.name)
        raise type(exc)(exc.message, where=f"grid cell {task.cell.name}: {where}",
                        found=exc.found, expected=exc.expected) from None
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _run_cell(task: CellTask, work: Path) -> tuple[dict, dict[str, bytes]]:
    from ..models.corpus import corpus_summary, write_corpus
    from ..models.fit import fit_models, read_fitted
    from .policy import save_policy
    from .train import TrainConfig, train

    cell, budget = task.cell, task.budget
    base = task.load(())
    header, turns = make_corpus(
        task.load, task.population, dialogues=cell.size, seed=task.seeds["corpus"],
        error_rate=cell.error_rate, randomness=task.randomness, follow=cell.follow,
        description="Synthetic Wizard-of-Oz-style dialogues of one cell of a flexhrl grid "
                    "(docs/grid.md).",
        generator=f"flexhrl grid, cell {cell.name}")
    corpus_path = work / "corpus.jsonl"
    summary = corpus_summary(write_corpus(corpus_path, header, turns, domain=base))
    loaded = task.load(task.fit_overrides)
    if loaded.models is None:
        raise SpecError("the grid's domain declares no learnt models", where=loaded.source,
                        expected="a 'models:' section")
    domain = replace(loaded, models=replace(loaded.models, corpus=str(corpus_path),
                                            output=str(work / "models")))
    manifest = fit_models(domain)
    fitted = read_fitted(domain)
    policies = []
    evaluation = task.seeds["evaluation"]
    for run, seed in enumerate(task.seeds["training"]):
        for control in CONTROLS:
            result = train(domain, TrainConfig(control=control, world="learnt",
                                               episodes=budget.episodes, seed=seed),
                           fitted=fitted)
            path = work / "policies" / f"{control}-{run}.npz"
            save_policy(path, result.learner, domain, control=control, seed=seed,
                        episodes=budget.episodes, world="learnt")
            in_fitted, support = fitted_world(domain, fitted, path, control, evaluation,
                                              budget.dialogues)
            in_source = source_world(task.load, domain, task.population, path, control,
                                     evaluation, budget.dialogues, task.fit_overrides)
            policies.append({"control": control, "run": run, "seed": seed,
                             "fitted": in_fitted, "source": in_source, "support": support})
    if budget.bootstrap:
        _bootstrap(domain, policies, work / "policies", budget, task.seeds["bootstrap"])
    result = {"format": CELL_FORMAT, "version": 1, "name": cell.name, "cell": cell.as_dict(),
              "seeds": task.seeds, "budget": budget.as_dict(),
              "corpus": {k: summary[k] for k in ("dialogues", "turns", "user_turns")},
              "held_out": manifest.get("held_out", {}).get("turns"),
              "policies": policies}
    files = {str(p.relative_to(work)): p.read_bytes()
             for p in sorted(work.rglob("*")) if p.is_file()}
    return result, files
