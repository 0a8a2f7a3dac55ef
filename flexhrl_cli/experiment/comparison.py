"""What a comparison is, and where it lives on disk.

A :class:`CompareConfig` names the domain, the controls, the runs and their seeds; it is written
to ``compare.json``, so that ``--resume DIR`` completes the comparison it describes. Each run's
curve is ``runs/CONTROL-K.csv``. :func:`plan` turns what the command line asks for into the
comparison to run, checking a resumed one against the options given. Running it is
``compare.py``; summarising it ``summary.py``.
"""

from __future__ import annotations

import csv
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .. import __version__
from ..errors import UsageError
from ..readers import read_json
from ..writers.files import write_csv_atomic
from .train import CURVE_COLUMNS, make_learner

CONFIG_FILE = "compare.json"
SUMMARY_FILE = "summary.json"
FIGURE_FILES = ("reward.png", "state_actions.png")
RUNS_FOLDER = "runs"
DEFAULT_RUNS = 10



@dataclass(frozen=True)
class CompareConfig:
    """What a comparison computes; written to ``compare.json`` so that it can be resumed."""

    domain: str  # absolute path of the domain YAML
    controls: tuple[str, ...]
    runs: int
    episodes: int
    seed: int = 0
    world: str = "declared"
    overrides: tuple[str, ...] = ()
    spec_hash: str = ""

    def as_dict(self) -> dict:
        data = asdict(self)
        data["controls"] = list(self.controls)
        data["overrides"] = list(self.overrides)
        return {"flexhrl": __version__, **data,
                "seed_sequence": "run k of every control trains with "
                                 "int(SeedSequence(seed).spawn(runs)[k].generate_state(1)[0])"}

    @classmethod
    def from_dict(cls, data: dict, where: str) -> "CompareConfig":
        try:
            return cls(domain=str(data["domain"]), controls=tuple(str(c) for c in data["controls"]),
                       runs=int(data["runs"]), episodes=int(data["episodes"]),
                       seed=int(data["seed"]), world=str(data["world"]),
                       overrides=tuple(str(o) for o in data.get("overrides", ())),
                       spec_hash=str(data.get("spec_hash", "")))
        except (KeyError, TypeError, ValueError) as exc:
            raise UsageError(f"not a comparison file ({exc.__class__.__name__}: {exc})",
                             where=where, expected="the compare.json that flexhrl compare wrote"
                             ) from None


@dataclass(frozen=True)
class RunSpec:
    """One run: a control and its index; ``seed`` is the training seed it derives from."""

    control: str
    index: int
    seed: int

    @property
    def name(self) -> str:
        return f"{self.control}-{self.index}"


def default_controls() -> tuple[str, ...]:
    """strict, flexible and flat: those of them that the learner accepts."""
    from . import train as _train

    return tuple(c for c in ("strict", "flexible", "flat") if c in _train.CONTROLS)


def run_seeds(seed: int, runs: int) -> list[int]:
    """The training seed of each run index, shared by every control (paired comparison)."""
    return [int(ss.generate_state(1)[0]) for ss in np.random.SeedSequence(seed).spawn(runs)]


def run_specs(config: CompareConfig) -> list[RunSpec]:
    seeds = run_seeds(config.seed, config.runs)
    return [RunSpec(control, k, seeds[k]) for k in range(config.runs)
            for control in config.controls]


def curve_path(folder: Path, spec: RunSpec) -> Path:
    return Path(folder) / RUNS_FOLDER / f"{spec.name}.csv"


def read_config(folder: Path) -> CompareConfig:
    path = Path(folder) / CONFIG_FILE
    if not path.exists():
        raise UsageError("no comparison to resume here", where=str(path),
                         expected=f"a folder with the {CONFIG_FILE} that flexhrl compare wrote")
    data = read_json(path, what="comparison file", error=UsageError)
    if not isinstance(data, dict):
        raise UsageError("not a comparison file", where=str(path), expected="a JSON object")
    return CompareConfig.from_dict(data, str(path))


def make_config(domain_path: str | Path, *, controls: Sequence[str], runs: int,
                episodes: int | None, seed: int = 0, world: str | None = None,
                overrides: Sequence[str] = ()) -> CompareConfig:
    """Resolve a comparison's parameters (the domain's defaults filled in) and check them."""
    from ..domain import load_domain
    from .runs import default_world

    domain = load_domain(domain_path, overrides=tuple(overrides))
    controls = tuple(dict.fromkeys(c.strip() for c in controls if c.strip()))
    if not controls:
        raise UsageError("no control to compare", where="--controls",
                         expected="e.g. strict,flexible,flat")
    for control in controls:
        try:
            make_learner(domain, control, np.random.default_rng(0))
        except ValueError as exc:
            raise UsageError(str(exc), where="--controls", found=control) from None
    if runs < 1:
        raise UsageError("at least one run per control", where="--runs", found=runs)
    return CompareConfig(domain=str(Path(domain_path).resolve()), controls=controls, runs=runs,
                         episodes=episodes or domain.learning.episodes, seed=seed,
                         world=world or default_world(domain), overrides=tuple(overrides),
                         spec_hash=domain.spec_hash)


@dataclass(frozen=True)
class CompareRequest:
    """A comparison as the command line asks for it; None where an option was left out."""

    domain: Path | None = None
    controls: tuple[str, ...] | None = None
    runs: int | None = None
    episodes: int | None = None
    seed: int | None = None
    world: str | None = None
    overrides: tuple[str, ...] | None = None
    out: Path | None = None
    resume: Path | None = None


def plan(request: CompareRequest) -> tuple[CompareConfig, Path]:
    """The comparison to run and its folder: a new one, or the one in ``request.resume``, whose
    saved parameters the options given must not contradict."""
    if request.resume is not None:
        return _resumed(request), request.resume
    if request.domain is None:
        raise UsageError("missing DOMAIN", where="flexhrl compare",
                         expected="a domain YAML file, or --resume DIR")
    config = make_config(request.domain, controls=request.controls or default_controls(),
                         runs=request.runs or DEFAULT_RUNS, episodes=request.episodes,
                         seed=request.seed if request.seed is not None else 0,
                         world=request.world, overrides=request.overrides or ())
    folder = request.out if request.out is not None else \
        Path("runs") / f"{Path(config.domain).stem}-compare"
    return config, folder


def _resumed(request: CompareRequest) -> CompareConfig:
    resume = request.resume
    assert resume is not None
    if request.out is not None and request.out.resolve() != resume.resolve():
        raise UsageError("--out and --resume name different folders", where="--out",
                         expected="only --resume DIR")
    config = read_config(resume)
    given = {"DOMAIN": str(request.domain.resolve()) if request.domain else None,
             "--controls": (tuple(c.strip() for c in request.controls) if request.controls
                            else None),
             "--runs": request.runs, "--episodes": request.episodes, "--seed": request.seed,
             "--world": request.world, "--set": request.overrides or None}
    saved = {"DOMAIN": config.domain, "--controls": config.controls, "--runs": config.runs,
             "--episodes": config.episodes, "--seed": config.seed, "--world": config.world,
             "--set": config.overrides}
    for name, value in given.items():
        if value is not None and value != saved[name]:
            raise UsageError("differs from the comparison being resumed", where=name,
                             found=str(value), expected=f"{saved[name]} (or leave it out)")
    return config




def write_curve(folder: Path, spec: RunSpec, rows: Iterable[dict]) -> Path:
    path = curve_path(folder, spec)
    write_csv_atomic(path, CURVE_COLUMNS, rows)
    return path


def read_curve(path: Path, episodes: int) -> dict[str, np.ndarray] | None:
    """A run's curve as one array per column, or None when missing, partial or unreadable."""
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            if tuple(reader.fieldnames or ()) != CURVE_COLUMNS:
                return None
            rows = list(reader)
        if len(rows) != episodes:
            return None
        columns = {name: np.array([float(r[name]) for r in rows]) for name in CURVE_COLUMNS}
    except (OSError, ValueError, TypeError, csv.Error):
        return None
    if not np.array_equal(columns["episode"], np.arange(1, episodes + 1)):
        return None
    return columns
