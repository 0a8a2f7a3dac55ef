"""What a comparison is, and where it lives on disk.

A :class:`CompareConfig` names the domain, the controls, the runs and their seeds; it is written
to ``compare.json``, so that ``--resume DIR`` completes the comparison it describes. Each run's
curve is ``runs/CONTROL-K.csv``. :func:`plan` turns what the command line asks for into the
comparison to run, checking a resumed one against the options given. Running it is
``compare.py``; summarising it ``summary.py``.
"""

from __future__ import annotations

import csv
from array import array
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .. import __version__
from ..errors import UsageError
from ..readers import read_json, read_lines, shown, values
from ..readers.limits import MAX_CURVE_BYTES, MAX_CURVE_LINE
from ..writers.files import write_csv_atomic
from .train import CURVE_COLUMNS, make_learner

CONFIG_FILE = "compare.json"
SUMMARY_FILE = "summary.json"
FIGURE_FILES = ("reward.png", "state_actions.png")
RUNS_FOLDER = "runs"
DEFAULT_RUNS = 10
CONTROL_NAMES = ("flexible", "strict", "flat")
WORLDS = ("learnt", "declared")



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
        """The comparison a ``compare.json`` describes, each value checked as strictly as the
        command line checks it (``readers/values.py``), its key path named when refused."""
        def at(key: str) -> str:
            return f"{where} {key}"

        def get(key: str, kind: type | tuple[type, ...], expected: str) -> object:
            if key not in data:
                raise UsageError(f"comparison file lacks '{key}'", where=where,
                                 expected="the compare.json that flexhrl compare wrote")
            value = data[key]
            if not isinstance(value, kind) or isinstance(value, bool):
                raise UsageError("not a comparison file value", where=at(key),
                                 found=shown(repr(value), 60), expected=expected)
            return value

        def whole(key: str, bound: values.Whole) -> int:
            return bound.check(get(key, int, bound.expected()), at(key))

        controls = get("controls", list, "a list of controls")
        overrides = data.get("overrides", [])
        if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
            raise UsageError("not a comparison file value", where=at("overrides"),
                             found=shown(repr(overrides), 60), expected="a list of KEY=VALUE")
        spec_hash = data.get("spec_hash", "")
        if not isinstance(spec_hash, str):
            raise UsageError("not a comparison file value", where=at("spec_hash"),
                             found=shown(repr(spec_hash), 60), expected="a hash (text)")
        return cls(domain=str(get("domain", str, "the domain file's path")),
                   controls=values.names_list(controls, CONTROL_NAMES, at("controls")),
                   runs=whole("runs", values.RUNS), episodes=whole("episodes", values.EPISODES),
                   seed=whole("seed", values.SEED),
                   world=values.one_of(get("world", str, "learnt or declared"), WORLDS,
                                       at("world")),
                   overrides=tuple(overrides), spec_hash=spec_hash)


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
    """A run's curve as one array per column, or None when missing, partial, unreadable or
    holding a number that is not finite: such a run is trained again, never summarised.

    Read through the bounded reader: a regular file of at most MAX_CURVE_BYTES, line by line.
    """
    flat, count = array("d"), 0
    try:
        lines = (raw.decode("utf-8") for raw in read_lines(
            path, what="run curve", error=UsageError, max_bytes=MAX_CURVE_BYTES,
            max_line=MAX_CURVE_LINE))
        reader = csv.reader(lines)
        if tuple(next(reader, ())) != CURVE_COLUMNS:
            return None
        for row in reader:
            if count >= episodes or len(row) != len(CURVE_COLUMNS):
                return None
            flat.extend(float(x) for x in row)
            count += 1
    except (UsageError, OSError, ValueError, TypeError, UnicodeDecodeError, csv.Error):
        return None
    if count != episodes:
        return None
    return _checked(np.frombuffer(flat, dtype=np.float64).reshape(count, len(CURVE_COLUMNS)),
                    episodes)


def curve_columns(rows: Sequence[dict], episodes: int) -> dict[str, np.ndarray] | None:
    """The columns :func:`read_curve` would read back from ``write_curve(rows)``'s file, from
    the rows in memory (the same float64 values: a CSV number is its value's shortest repr),
    or None where it would find the curve unusable."""
    if len(rows) != episodes or any(len(r) != len(CURVE_COLUMNS) for r in rows):
        return None
    if not {type(v) for r in rows for v in r.values()} <= {int, float}:
        return None  # another type's text in the file: let read_curve judge that
    try:
        table = np.array([[r[name] for name in CURVE_COLUMNS] for r in rows], dtype=np.float64
                         ).reshape(len(rows), len(CURVE_COLUMNS))
    except (KeyError, TypeError, ValueError):
        return None
    return _checked(table, episodes)


def _checked(table: np.ndarray, episodes: int) -> dict[str, np.ndarray] | None:
    if not np.all(np.isfinite(table)):
        return None
    columns = {name: table[:, i].copy() for i, name in enumerate(CURVE_COLUMNS)}
    if not np.array_equal(columns["episode"], np.arange(1, episodes + 1)):
        return None
    return columns
