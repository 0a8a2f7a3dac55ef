"""What the train and simulate commands do, as library functions (no terminal output)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import __version__
from ..engine.learner import REWARD_DEFINITION
from ..errors import FlexHRLError, UsageError
from ..readers import read_bytes
from ..readers.limits import MAX_NPZ_BYTES
from ..domain.model import Domain
from ..writers.files import csv_writer, json_writer, write_set
from .policy import (check_domain, load_policy, override_changes, policy_writer,
                     read_policy_info, same_identity)
from .simulate import Dialogue, Summary, run_dialogues
from .train import CURVE_COLUMNS, TrainCallback, TrainConfig, TrainResult, make_learner, train

EVALUATION_STREAM = 1  # evaluation draws from SeedSequence(seed).spawn(2)[1], training from [0]


@dataclass
class TrainReport:
    domain: Domain
    result: TrainResult
    folder: Path
    evaluation: Summary | None
    initial_state_actions: int
    files: list[Path] = field(default_factory=list)
    fitted: str | None = None  # why the models were (re)fitted before training, if they were
    init: dict | None = None  # the policy training continued from (``--init``), if any


def seeds(seed: int) -> tuple[int, int]:
    """(training seed, evaluation seed), independent streams of one seed."""
    train_ss, eval_ss = np.random.SeedSequence(seed).spawn(2)
    return int(train_ss.generate_state(1)[0]), int(eval_ss.generate_state(1)[0])


def ensure_models(domain: Domain, progress=None) -> str | None:
    """Fit the domain's models when they are missing or stale; return why, or None."""
    from ..models.fit import fit_models, models_status
    from ..writers.files import tidy

    check_world(domain, "learnt")
    check_models_folder(domain)
    if domain.models is not None:  # what killed fits left beside the models goes first
        tidy(Path(domain.models.output))
    reason = models_status(domain)
    if reason is not None:
        if progress is not None:
            progress(f"fitting the models ({reason}) into {domain.models.output} "
                     f"(models.output of {domain.source})")
        fit_models(domain, progress=progress)
    return reason


def check_models_folder(domain: Domain) -> None:
    """A missing corpus is called missing, and another domain's models are not overwritten
    (a copied YAML names its original's folder until its ``models.output`` is changed)."""
    from ..readers import read_json

    spec = domain.models
    if spec is None:
        return
    if not os.path.lexists(spec.corpus):  # a FIFO or folder is the reader's to refuse
        raise UsageError("the corpus is missing", where=f"{domain.source} models.corpus",
                         found=os.path.relpath(spec.corpus), expected="a corpus file (JSON Lines, "
                         "docs/corpus-format.md), relative to the domain file")
    manifest = Path(spec.output) / "manifest.json"
    if not manifest.is_file():
        return
    try:
        data = read_json(manifest, what="models' manifest")
    except FlexHRLError:  # an unreadable manifest: models_status says so and the fit replaces it
        return
    owner = data.get("domain") if isinstance(data, dict) else None
    if isinstance(owner, str) and owner != domain.name:
        raise UsageError("the models folder holds another domain's models",
                         where=f"{domain.source} models.output",
                         found=f"{os.path.relpath(spec.output)} (fitted for '{owner}')",
                         expected=f"a folder of this domain's own (e.g. models.output: "
                                  f"{domain.name}/models), or delete that folder to refit it")


def check_init(domain: Domain, control: str, policy: Path,
               overrides: Sequence[str] = ()) -> dict:
    """Refuse, in one line, a policy to continue from that is not of this domain and control;
    return what summary.json records of it."""
    import hashlib

    from ..errors import PolicyFileError

    info = read_policy_info(policy)
    where = f"--init {policy}"
    if info.domain != domain.name:
        raise PolicyFileError("the policy to continue from belongs to another domain",
                              where=where, found=info.domain,
                              expected=f"a policy of '{domain.name}'")
    if not same_identity(info.meta, domain):  # learning: settings may differ (policy reuse)
        trained = info.meta.get("overrides")
        differ = [] if not isinstance(trained, list) else [
            f"{k}: {old or 'not set'} then, {new or 'not set'} now"
            for k, old, new in override_changes(trained, overrides)
            if not k.startswith("learning.")]
        raise PolicyFileError("the policy to continue from was trained on another version of "
                              "the domain" + (f" (--set {'; '.join(differ)})" if differ else
                                              " (or other --set overrides outside learning.*)"),
                              where=where, found=f"spec hash {info.spec_hash}",
                              expected=f"{domain.spec_hash}" + (
                                  f"; repeat its --set: {' '.join(trained)}"
                                  if differ and trained else ""))
    if info.control != control:
        raise PolicyFileError("the policy to continue from was trained under another control",
                              where=where, found=info.control,
                              expected=f"{control} (or --control {info.control})")
    data = read_bytes(policy, what="policy file", error=PolicyFileError, max_bytes=MAX_NPZ_BYTES)
    return {"path": str(policy), "sha256": hashlib.sha256(data).hexdigest(),
            "control": info.control, "world": info.meta.get("world"), "seed": info.seed,
            "episodes": info.episodes}


def check_world(domain: Domain, world: str | None) -> None:
    """A learnt world asked of a domain without ``models:`` is one line, before any work."""
    if world == "learnt" and domain.models is None:
        raise UsageError("a learnt world needs fitted models, and this domain declares none",
                         where=domain.source, expected="--world declared, or a 'models:' "
                         "section naming a corpus")


def default_world(domain: Domain) -> str:
    return domain.models.world if domain.models is not None else "declared"


def train_and_save(domain: Domain, control: str, folder: Path, *, episodes: int | None = None,
                   seed: int = 0, alpha: float | None = None, evaluate: int = 200,
                   callback: TrainCallback | None = None, world: str | None = None,
                   progress=None, init: Path | None = None,
                   overrides: Sequence[str] = ()) -> TrainReport:
    """Train, evaluate greedily, and write policy.npz, curve.csv and summary.json to ``folder``.

    Files are written only after training finished, and replaced as a set (``write_set``), so
    an interrupted or killed run leaves the earlier run's three files as they were. ``init``
    continues from a saved policy. ``overrides``, the ``--set`` the domain was loaded with, are
    recorded in the policy, so a later run can name the ones that differ.
    """
    init_record = (check_init(domain, control, init, overrides) if init is not None
                   else None)
    world = world or default_world(domain)
    fitted = ensure_models(domain, progress) if world == "learnt" else None
    train_seed, eval_seed = seeds(seed)
    config = TrainConfig(control=control, world=world, episodes=episodes, seed=train_seed,
                         alpha=alpha)
    initial = make_learner(domain, control, np.random.default_rng(0))[0].state_action_size()
    result = train(domain, config, callback, init=init)
    evaluation = None
    if evaluate:
        result.learner.reseed(np.random.default_rng(eval_seed))
        _, evaluation = run_dialogues(result.learner, domain, evaluate)
    report = TrainReport(domain, result, Path(folder), evaluation, initial, fitted=fitted,
                         init=init_record)
    folder = Path(folder)
    policy_path, curve_path, summary_path = (folder / "policy.npz", folder / "curve.csv",
                                             folder / "summary.json")
    report.files = write_set(folder, {  # the three come from one run, whenever a kill lands
        policy_path.name: policy_writer(result.learner, domain, control=control, seed=seed,
                                        episodes=result.config.episodes, world=world,
                                        overrides=overrides),
        curve_path.name: csv_writer(CURVE_COLUMNS, result.curve_dicts()),
        summary_path.name: json_writer(summary_dict(report), str(summary_path))})
    return report


def summary_dict(report: TrainReport) -> dict:
    result = report.result
    learner = result.learner
    return {
        "flexhrl": __version__, "domain": report.domain.name,
        "spec_hash": report.domain.spec_hash, "control": result.config.control,
        "world": result.config.world,
        "seed_sequence": "numpy.random.SeedSequence(seed).spawn(2): [0] training, [1] evaluation",
        "episodes": result.config.episodes, "alpha": result.config.alpha,
        "epsilon": {"start": result.config.epsilon_start, "end": result.config.epsilon_end,
                    "decay": result.config.epsilon_decay},
        "discount": report.domain.discount,
        "reward_definition": REWARD_DEFINITION,
        "primitive_steps": result.primitive_steps, "seconds": round(result.seconds, 3),
        "steps_per_second": round(result.primitive_steps / result.seconds)
        if result.seconds else None,
        "branching_factor": round(learner.branching_factor(), 3),
        "state_actions": {"initial": report.initial_state_actions,
                          "final": learner.state_action_size(),
                          "unseen_states": learner.unseen_states(),
                          "outside_state_actions": learner.outside_state_actions(),
                          "switch_state_actions": learner.switch_state_actions(),
                          "per_subtask": {t.name: {"states": s.size, "unseen": len(s.unseen),
                                                   "switch": len(s.switch),
                                                   "actions": len(t.actions)}
                                          for t, s in zip(learner.tasks, learner.spaces)}},
        "evaluation": report.evaluation.as_dict() if report.evaluation else None,
        "init_policy": report.init,
    }


@dataclass
class SimulationResult:
    dialogues: list[Dialogue]
    summary: Summary
    control: str
    policy_label: str
    world: str = "declared"
    changes: tuple[str, ...] = ()  # the --set world knobs that differ from the policy's training
    trained_with: tuple[str, ...] = ()  # the policy's own --set


def simulate_policy(domain: Domain, policy: Path | None, control: str | None, count: int,
                    seed: int, *, record: int = 1, only_flexible: bool = False,
                    world: str | None = None, progress=None,
                    overrides: Sequence[str] = ()) -> SimulationResult:
    """Greedy dialogues with a saved policy, or with one trained now when ``policy`` is None.

    ``overrides``: the ``--set`` the domain was loaded with (see ``load_policy``)."""
    changes: tuple[str, ...] = ()
    trained_with: tuple[str, ...] = ()
    if policy is not None:
        info = read_policy_info(policy)
        trained_with = tuple(info.meta.get("overrides") or ())
        check_domain(info.meta, domain, str(policy))
        control = control or info.control
        world = world or info.meta.get("world") or default_world(domain)
        if world == "learnt":
            ensure_models(domain, progress)
        learner, _ = make_learner(domain, control, np.random.default_rng(seed), world=world,
                                  reference=True)  # traces are the reference engine's
        changes = load_policy(policy, learner, domain, overrides=overrides).changes
        label = str(policy)
    else:
        control = control or "flexible"
        world = world or default_world(domain)
        if world == "learnt":
            ensure_models(domain, progress)
        result = train(domain, TrainConfig(control=control, world=world, seed=seeds(seed)[0]),
                       reference=True)
        learner = result.learner
        learner.reseed(np.random.default_rng(seed))
        label = f"trained now ({result.config.episodes} episodes)"
    dialogues, summary = run_dialogues(learner, domain, count, record=record,
                                       only_flexible=only_flexible)
    return SimulationResult(dialogues, summary, control, label, world, changes, trained_with)
