"""What a grid over corpus designs is: the ``flexhrl-grid`` file, its cells and their seeds.

A grid file (docs/grid.md) names a domain, the population whose people make the corpora, the
axes and the budgets::

    format: flexhrl-grid
    version: 1
    domain: ../quiz.yaml             # relative to the grid file
    population: population.yaml      # its people; the wizard comes from the axes
    wizard_randomness: 0.3           # how often the scripted wizard takes any available action
    axes:
      follow: [1.0, 0.8, 0.5]        # per turn, how likely the wizard meets a pending request
      strict_every: [0, 3]           # every k-th dialogue from a wizard who never does (0: none)
      size: [21, 60]                 # dialogues per corpus
      corpus_seed: [0, 1, 2]         # indices; the seeds derive from --seed
      user: [bigram, context-last, context-pending, state]
      error_rate: [0.2]              # speech recognition errors (corpus and fitted world)
    budget: {runs: 5, episodes: 3000, dialogues: 300}
    quick:                           # --quick: a subset of every axis, and its own budget
      axes: {follow: [1.0, 0.5], ...}
      budget: {runs: 3, episodes: 1500, dialogues: 200}

A cell is one point of the axes' product. Seeds (``--seed S``): the children of
``SeedSequence(S).spawn(3)`` are the training, corpus and evaluation streams; training run r
of every cell and control uses ``train.spawn(r + 1)[r]`` (paired: the same seeds everywhere),
corpus seed index k ``corpus.spawn(k + 1)[k]``, and every greedy evaluation the one seed of the
evaluation stream. A spawned child depends on its index only, so a quick cell's corpus is the
full grid's corpus of the same design.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SpecError
from ..readers import read_yaml

FORMAT = "flexhrl-grid"
VERSION = 1
AXES = ("follow", "strict_every", "size", "corpus_seed", "user", "error_rate")
BUDGET = ("runs", "episodes", "dialogues")
BOOTSTRAP = ("bootstrap", "bootstrap_dialogues")  # optional (docs/grid.md)
# every drawn act T lacks evidence for is undone; G's rules keep their declared probabilities
_UNDONE = ("models.support.keep_act=false", "models.support.keep_choice=false",
           "models.subtask_fallback=declared")
_KEPT = ("models.support.keep_act=true", "models.support.keep_choice=false",
         "models.subtask_fallback=declared")
USER_MODELS = {  # the grid's name -> the --set overrides of the domain's models: section
    # each names its fallback person, whether the initiative act is kept and G's rules off G's
    # support, so that a value means the same whatever the YAML's default
    "bigram": ("models.user=bigram", "models.fallback=declared", *_UNDONE),
    "context-last": ("models.user=context", "models.memory=last", "models.fallback=declared",
                     *_UNDONE),
    "context-pending": ("models.user=context", "models.memory=pending",
                        "models.fallback=declared", *_UNDONE),
    "state": ("models.user=state", "models.fallback=declared", *_UNDONE),
    # measured after the rule of docs/user-model-selection.md was fixed (its last section)
    "latent-2": ("models.user=latent", "models.kinds=2", "models.fallback=declared", *_UNDONE),
    # ... and the fallback person fitted to the corpus (its section "A fallback person ...")
    "state-fitted-person": ("models.user=state", "models.fallback=fitted", *_UNDONE),
    "latent-2-fitted-person": ("models.user=latent", "models.kinds=2", "models.fallback=fitted",
                               *_UNDONE),
    # ... and the initiative act kept where T lacks evidence (its section "The drawn act kept")
    "latent-2-fitted-person-keep-act": ("models.user=latent", "models.kinds=2",
                                        "models.fallback=fitted", *_KEPT),
    # ... and G's rules with probabilities fitted to the corpus (its section "G's rules ...")
    "latent-2-fitted-person-keep-act-fitted-g": (
        "models.user=latent", "models.kinds=2", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=false",
        "models.subtask_fallback=fitted"),
    # ... and the fitted user's choice of no initiative kept (its section "The fitted user's
    # choice of no initiative kept")
    "latent-2-fitted-person-keep-act-fitted-g-keep-choice": (
        "models.user=latent", "models.kinds=2", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=true",
        "models.subtask_fallback=fitted"),
    # ... and, from the eighth session's section "Two more candidates": A, B and A with B
    "latent-2-fitted-person-keep-act-fitted-g-repeat-declared": (
        "models.user=latent", "models.kinds=2", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=true",
        "models.subtask_fallback=fitted", "models.support.repeat_declared=true"),
    "latent-2-fitted-person-keep-act-fitted-g-same-subtask-repeats": (
        "models.user=latent", "models.kinds=2", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=false",
        "models.subtask_fallback=fitted", "models.repeat_turns=same_subtask"),
    "latent-2-fitted-person-keep-act-fitted-g-repeat-declared-same-subtask-repeats": (
        "models.user=latent", "models.kinds=2", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=true",
        "models.subtask_fallback=fitted", "models.support.repeat_declared=true",
        "models.repeat_turns=same_subtask"),
    # ... and C, the same session's "The person's choice kept except while they insist"
    "latent-2-fitted-person-keep-act-fitted-g-insist-declared": (
        "models.user=latent", "models.kinds=2", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=true",
        "models.subtask_fallback=fitted", "models.support.insist_declared=true"),
}
# the ninth session's D (three kinds of person) and D + C: two of the values above, with K = 3
for _name in ("latent-2-fitted-person-keep-act-fitted-g",
              "latent-2-fitted-person-keep-act-fitted-g-insist-declared"):
    USER_MODELS[_name.replace("latent-2", "latent-3", 1)] = tuple(
        s.replace("models.kinds=2", "models.kinds=3") for s in USER_MODELS[_name])
# the tenth session's F (the person's initiative from the events on every step): D + C with it
USER_MODELS["latent-3-fitted-person-keep-act-fitted-g-insist-declared-initiative-events"] = (
    *USER_MODELS["latent-3-fitted-person-keep-act-fitted-g-insist-declared"],
    "models.initiative=events")
# the twelfth session's H (docs/user-model-selection.md): F with the fallback fit's check of
# the observed changes
USER_MODELS["latent-3-fitted-person-keep-act-fitted-g-insist-declared-initiative-events-"
            "check-changes"] = (
    *USER_MODELS["latent-3-fitted-person-keep-act-fitted-g-insist-declared-initiative-events"],
    "models.fallback_check=changes")
# options added after a value was named keep their earlier meaning in it (their old default)
_LATER = {"models.support.repeat_declared": "false", "models.repeat_turns": "all",
          "models.support.insist_declared": "false", "models.initiative": "user",
          "models.fallback_check": "sets"}
for _name, _sets in list(USER_MODELS.items()):
    _given = {s.split("=", 1)[0] for s in _sets}
    USER_MODELS[_name] = _sets + tuple(f"{k}={v}" for k, v in _LATER.items() if k not in _given)

__all__ = ["AXES", "Budget", "Cell", "GridSpec", "USER_MODELS", "cells", "read_grid", "seeds"]


@dataclass(frozen=True)
class Budget:
    runs: int  # training seeds per control
    episodes: int  # training dialogues per run
    dialogues: int  # greedy dialogues per policy and world
    bootstrap: int = 0  # refits to resampled corpora per cell (0: none; docs/grid.md)
    bootstrap_dialogues: int = 500  # greedy dialogues per policy in each refitted world

    def as_dict(self) -> dict:
        """The budget as the grid's files record it; without a bootstrap, as before it existed
        (so a grid's digest and cells do not change with the option's existence)."""
        data = asdict(self)
        if not self.bootstrap:
            del data["bootstrap"], data["bootstrap_dialogues"]
        return data


@dataclass(frozen=True)
class Cell:
    """One point of the grid: a corpus design, a corpus seed (index), a user model."""

    follow: float
    strict_every: int
    size: int
    corpus_seed: int
    user: str
    error_rate: float

    @property
    def name(self) -> str:
        return (f"follow{self.follow:g}-every{self.strict_every}-n{self.size}-"
                f"seed{self.corpus_seed}-{self.user}-err{self.error_rate:g}")

    @property
    def design(self) -> tuple:
        """The row this cell counts in: everything but the corpus seed."""
        return (self.follow, self.strict_every, self.size, self.user, self.error_rate)

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class GridSpec:
    """A grid as run: the axes and budget (the quick preset's when ``quick``), resolved."""

    source: str  # the grid file
    domain: str  # absolute path
    population: str  # absolute path
    wizard_randomness: float
    axes: dict[str, tuple]
    budget: Budget
    quick: bool
    seed: int

    def as_dict(self) -> dict:
        return {"source": self.source, "domain": self.domain, "population": self.population,
                "wizard_randomness": self.wizard_randomness,
                "axes": {k: list(v) for k, v in self.axes.items()},
                "budget": self.budget.as_dict(), "quick": self.quick, "seed": self.seed}

    def digest(self) -> str:
        """What the results depend on (not where the grid file lies)."""
        data = {k: v for k, v in self.as_dict().items() if k != "source"}
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def cells(spec: GridSpec) -> list[Cell]:
    """Every cell, in a fixed order (the axes' product, the last axis fastest)."""
    out = [()]
    for axis in AXES:
        out = [(*point, value) for point in out for value in spec.axes[axis]]
    return [Cell(*point) for point in out]


def _child(seed: int, stream: int, index: int) -> int:
    parent = np.random.SeedSequence(seed).spawn(3)[stream]
    return int(parent.spawn(index + 1)[index].generate_state(1)[0])


def seeds(spec: GridSpec, cell: Cell) -> dict:
    """The training seeds (per run index), the corpus seed and the evaluation seed of a cell."""
    evaluation = int(np.random.SeedSequence(spec.seed).spawn(3)[2].generate_state(1)[0])
    out = {"training": [_child(spec.seed, 0, r) for r in range(spec.budget.runs)],
           "corpus": _child(spec.seed, 1, cell.corpus_seed), "evaluation": evaluation}
    if spec.budget.bootstrap:  # a fourth stream (spawn(4)'s first three are spawn(3)'s)
        parent = np.random.SeedSequence(spec.seed).spawn(4)[3]
        out["bootstrap"] = int(parent.spawn(cell.corpus_seed + 1)[cell.corpus_seed]
                               .generate_state(1)[0])
    return out


# --------------------------------------------------------------------------- reading the file


def read_grid(path: str | Path, *, quick: bool = False, seed: int = 0) -> GridSpec:
    """Read and check a grid file; every problem is one SpecError with file:line key path."""
    data, source = read_yaml(path, what="grid file")

    def fail(key: tuple, found: Any, expected: str) -> SpecError:
        return SpecError("grid file is malformed", where=source.where(key),
                         found="null" if found is None else found, expected=expected)

    _keys(data, (), ("format", "version", "domain", "population", "wizard_randomness", "axes",
                     "budget", "quick"), ("format", "version", "domain", "population", "axes",
                                          "budget"), fail)
    if data["format"] != FORMAT:
        raise fail(("format",), data["format"], f"'{FORMAT}'")
    if data["version"] != VERSION or isinstance(data["version"], bool):
        raise fail(("version",), data["version"], str(VERSION))
    base = Path(path).resolve().parent
    files = {}
    for key in ("domain", "population"):
        if not isinstance(data[key], str) or not data[key].strip():
            raise fail((key,), data[key], "a file path, relative to the grid file")
        files[key] = (base / data[key]).resolve()
        if not files[key].is_file():
            raise fail((key,), data[key], "an existing file, relative to the grid file")
    randomness = _number(data.get("wizard_randomness", 0.3), ("wizard_randomness",), fail)
    axes = _axes(data["axes"], ("axes",), fail, None)
    budget = _budget(data["budget"], ("budget",), fail)
    if quick:
        if "quick" not in data:
            raise fail(("quick",), None, "a quick: section for --quick (axes and budget)")
        _keys(data["quick"], ("quick",), ("axes", "budget"), ("axes", "budget"), fail)
        axes = _axes(data["quick"]["axes"], ("quick", "axes"), fail, axes)
        budget = _budget(data["quick"]["budget"], ("quick", "budget"), fail)
    elif "quick" in data:  # checked even when not used: a broken preset is found at once
        _keys(data["quick"], ("quick",), ("axes", "budget"), ("axes", "budget"), fail)
        _axes(data["quick"]["axes"], ("quick", "axes"), fail, axes)
        _budget(data["quick"]["budget"], ("quick", "budget"), fail)
    return GridSpec(str(path), str(files["domain"]), str(files["population"]), randomness,
                    axes, budget, quick, int(seed))


def _keys(data: Any, key: tuple, allowed: tuple, required: tuple, fail) -> None:
    if not isinstance(data, dict):
        raise fail(key, type(data).__name__, "a mapping with " + ", ".join(required))
    for name in data:
        if name not in allowed:
            raise fail((*key, name), name, "one of " + ", ".join(allowed))
    for name in required:
        if name not in data:
            raise fail(key, None, f"a key '{name}'")


def _number(value: Any, key: tuple, fail, low: float = 0.0, high: float = 1.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
        raise fail(key, value, f"a number from {low:g} to {high:g}")
    return float(value)


def _whole(value: Any, key: tuple, fail, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise fail(key, value, f"a whole number, {low} or more")
    return int(value)


def _axes(data: Any, key: tuple, fail, full: dict[str, tuple] | None) -> dict[str, tuple]:
    """The axes at ``key``; with ``full`` (the quick preset), each value must be one of its."""
    if full is None:
        _keys(data, key, AXES, AXES, fail)
    else:
        _keys(data, key, AXES, (), fail)
    axes = {}
    for axis in AXES:
        if full is not None and axis not in data:
            axes[axis] = full[axis]  # the quick preset keeps an axis it does not name
            continue
        values = data[axis]
        if not isinstance(values, list) or not values:
            raise fail((*key, axis), values, "a non-empty list")
        checked = []
        for i, value in enumerate(values):
            where = (*key, axis, i)
            if axis in ("follow", "error_rate"):
                value = _number(value, where, fail)
            elif axis == "strict_every":
                value = _whole(value, where, fail, 0)
            elif axis == "size":  # the fit holds out every 5th dialogue: at least one
                value = _whole(value, where, fail, 5)
            elif axis == "corpus_seed":
                value = _whole(value, where, fail, 0)
            elif value not in USER_MODELS:
                raise fail(where, value, "one of " + ", ".join(USER_MODELS))
            if value in checked:
                raise fail(where, value, "each value once")
            if full is not None and value not in full[axis]:
                raise fail(where, value, f"one of the grid's own {axis} values "
                                         f"{list(full[axis])} (the quick preset is a subset)")
            checked.append(value)
        axes[axis] = tuple(checked)
    return axes


def _budget(data: Any, key: tuple, fail) -> Budget:
    _keys(data, key, (*BUDGET, *BOOTSTRAP), BUDGET, fail)
    given = [_whole(data[k], (*key, k), fail, 1) for k in BUDGET]
    bootstrap = _whole(data.get("bootstrap", 0), (*key, "bootstrap"), fail, 0)
    if bootstrap == 1 or bootstrap > 1000:  # a standard deviation needs two; each is a fit
        raise fail((*key, "bootstrap"), bootstrap, "0 (none) or 2 to 1000 refitted worlds")
    dialogues = _whole(data.get("bootstrap_dialogues", 500), (*key, "bootstrap_dialogues"),
                       fail, 1)
    return Budget(*given, bootstrap=bootstrap, bootstrap_dialogues=dialogues)
