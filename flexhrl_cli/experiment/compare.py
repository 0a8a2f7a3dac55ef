"""Multi-run comparisons of controls (Fig. 5): R paired runs per control, local or on Ray.

Each (control, run k) trains with the seed of ``SeedSequence(seed).spawn(runs)[k]``, the same
for every control (paired runs), so a run is a pure function of (domain, control, seed): results
do not depend on the number of workers or on the order in which runs finish. The parent writes
each run's curve atomically as soon as it arrives, so an interrupted comparison keeps every
finished run and ``resume`` computes only the missing ones. Nothing here prints.

scipy and ray are imported inside the functions that need them.
"""

from __future__ import annotations

import csv
import math
import os
import signal
from dataclasses import asdict, dataclass, field
from itertools import combinations
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from .. import __version__
from ..engine.learner import REWARD_DEFINITION
from ..errors import UsageError
from ..domain.model import Domain
from ..world.learnt import FittedModels
from ..readers import read_json
from .files import write_csv_atomic, write_json_atomic
from .train import CURVE_COLUMNS, TrainConfig, make_learner, train

CONFIG_FILE = "compare.json"
SUMMARY_FILE = "summary.json"
FIGURE_FILES = ("reward.png", "state_actions.png")
RUNS_FOLDER = "runs"
FINAL_FRACTION = 0.10  # the final average reward is the mean over the last 10 % of episodes
SMOOTHING_FRACTION = 0.01  # figures and time-to-95 %: moving average over 1 % of the episodes
REACH_FRACTION = 0.95


# --------------------------------------------------------------------------- configuration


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


# --------------------------------------------------------------------------- one run (workers)


@dataclass(frozen=True)
class Shipment:
    """Everything a run needs, read once by the driver and sent with the tasks.

    The domain as loaded (YAML, ``--set`` overrides and the grammar's initial states) and, for
    the learnt world, the fitted models' contents: workers never open the driver's paths, so a
    Ray cluster needs no shared disk.  It travels by the backend's own pickling (process pool
    or Ray object store), never through a file.
    """

    domain: Domain
    world: str
    episodes: int
    fitted: FittedModels | None = None


def make_shipment(domain: Domain, config: CompareConfig) -> Shipment:
    fitted = None
    if config.world == "learnt":
        from ..world.learnt import read_fitted

        fitted = read_fitted(domain)
    return Shipment(domain, config.world, config.episodes, fitted)


PROGRESS_EVERY = {"local": 10, "ray": 250}  # episodes between two reports from a worker
_SLOTS = None  # in a pool worker: the shared array of episodes done per run slot


class _Report:
    """Training callback that tells the driver how many episodes a run has done."""

    def __init__(self, send: Callable[[int], None], every: int) -> None:
        self.send, self.every, self.done = send, every, 0

    def on_start(self, episodes: int) -> None:
        pass

    def on_episode(self, row) -> bool:
        self.done += 1
        if self.done % self.every == 0:
            self.send(self.done)
        return True

    def on_end(self) -> None:
        if self.done % self.every:
            self.send(self.done)


def run_one(shipment: Shipment, control: str, seed: int, slot: int = -1, sink=None
            ) -> list[dict]:
    """Train one run and return its learning curve rows (plain dicts: picklable, any backend).

    Progress goes to run slot ``slot``: into the pool's shared array, to a Ray actor
    (``sink``), or to a callable ``sink(slot, done)`` in this process. Reporting draws no
    random number: the curve is the same with and without it.
    """
    report = None
    if slot >= 0 and (sink is not None or _SLOTS is not None):
        if callable(sink):
            send, every = (lambda done: sink(slot, done)), PROGRESS_EVERY["local"]
        elif sink is not None:  # a Ray actor handle
            send, every = (lambda done: sink.set.remote(slot, done)), PROGRESS_EVERY["ray"]
        else:
            def send(done: int, _slots=_SLOTS) -> None:
                _slots[slot] = done
            every = PROGRESS_EVERY["local"]
        report = _Report(send, every)
    result = train(shipment.domain, TrainConfig(control=control, world=shipment.world,
                                                episodes=shipment.episodes, seed=seed),
                   report, fitted=shipment.fitted)
    return result.curve_dicts()


def _init_worker(slots, parent: int | None = None) -> None:
    """Pool worker initializer: Ctrl-C reaches the whole process group; only the parent
    handles it. ``slots`` is the shared array the worker writes its progress to.

    The worker also ends with its parent, ``kill -9`` included (Linux: PR_SET_PDEATHSIG), so a
    killed comparison leaves no orphan computing on; the resource tracker then sees its pipe
    close and ends too.
    """
    global _SLOTS
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _SLOTS = slots
    _die_with_parent(parent)


def _die_with_parent(parent: int | None) -> None:
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return  # not Linux: workers end when their task queue closes, as before
    if parent is not None and os.getppid() != parent:  # the parent died before prctl
        os._exit(1)


# --------------------------------------------------------------------------- curves on disk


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


# --------------------------------------------------------------------------- backends


class CompareInterrupted(KeyboardInterrupt):
    """Ctrl-C during a comparison: ``kept`` of ``total`` runs are on disk."""

    def __init__(self, kept: int, total: int, folder: Path) -> None:
        super().__init__(f"{kept} of {total} runs kept in {folder}")
        self.kept, self.total, self.folder = kept, total, folder


class BackendUnavailable(UsageError):
    """The chosen backend cannot be used here (e.g. Ray is not installed)."""


RunDone = Callable[[RunSpec], None]
Progress = Callable[[dict[str, int]], None]  # run name -> training dialogues done so far
POLL_SECONDS = 0.25


def _run_local(shipment: Shipment, todo: list[RunSpec], folder: Path, jobs: int,
               done: RunDone, on_progress: Progress | None) -> None:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    if jobs == 1:  # no pool: the same function in this process (same results, easy to debug)
        for spec in todo:
            sink = None
            if on_progress is not None:
                sink = lambda slot, n, name=spec.name: on_progress({name: n})  # noqa: E731
            write_curve(folder, spec, run_one(shipment, spec.control, spec.seed, 0, sink))
            done(spec)
        return
    context = multiprocessing.get_context("spawn")  # no fork of a parent with threads
    slots = context.RawArray("q", len(todo))  # one writer per slot: no lock needed
    executor = ProcessPoolExecutor(max_workers=min(jobs, len(todo)), mp_context=context,
                                   initializer=_init_worker, initargs=(slots, os.getpid()))
    try:
        pending = {executor.submit(run_one, shipment, spec.control, spec.seed,
                                   slot if on_progress is not None else -1): (slot, spec)
                   for slot, spec in enumerate(todo)}
        while pending:
            finished, _ = wait(pending, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED)
            for future in finished:
                slot, spec = pending.pop(future)
                write_curve(folder, spec, future.result())
                done(spec)
            if on_progress is not None:
                on_progress({spec.name: int(slots[slot]) for slot, spec in pending.values()})
    except BaseException:
        processes = list((getattr(executor, "_processes", None) or {}).values())
        executor.shutdown(wait=False, cancel_futures=True)
        for process in processes:  # stop the runs in progress now, not when they finish
            if process.is_alive():
                process.terminate()
        for process in processes:
            process.join(timeout=5)
        raise
    executor.shutdown(wait=True)


class _Counts:
    """The Ray tasks' progress: episodes done per run slot (a Ray actor)."""

    def __init__(self, slots: int) -> None:
        self.done = [0] * slots

    def set(self, slot: int, done: int) -> None:
        self.done[slot] = done

    def get(self) -> list[int]:
        return self.done


def _run_ray(shipment: Shipment, todo: list[RunSpec], folder: Path, address: str | None,
             done: RunDone, on_progress: Progress | None) -> None:
    try:
        import ray
    except ImportError:
        raise BackendUnavailable("the ray backend needs Ray, which is not installed",
                                 where="--backend ray",
                                 expected="pip install .[ray] (or pip install 'ray>=2.9')"
                                 ) from None
    started = not ray.is_initialized()
    if started:
        try:
            ray.init(address=address or None, include_dashboard=False, log_to_driver=False,
                     configure_logging=False)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise BackendUnavailable(f"cannot start or reach Ray: {exc}",
                                     where=f"--address {address}" if address else "--backend ray"
                                     ) from None
    task = ray.remote(num_cpus=1, max_retries=0)(run_one)
    pending: dict = {}
    counts = None
    try:
        shipped = ray.put(shipment)  # once into the object store, not once per task
        if on_progress is not None:
            counts = ray.remote(num_cpus=0)(_Counts).remote(len(todo))
        pending = {task.remote(shipped, spec.control, spec.seed,
                               slot if counts is not None else -1, counts): (slot, spec)
                   for slot, spec in enumerate(todo)}
        while pending:
            finished, _ = ray.wait(list(pending), num_returns=1, timeout=POLL_SECONDS)
            for ref in finished:
                slot, spec = pending.pop(ref)
                write_curve(folder, spec, ray.get(ref))
                done(spec)
            if counts is not None and pending:
                now = ray.get(counts.get.remote())
                on_progress({spec.name: now[slot] for slot, spec in pending.values()})
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if counts is not None:
            ray.kill(counts)
        if started:
            ray.shutdown()


# --------------------------------------------------------------------------- the comparison


@dataclass
class CompareResult:
    config: CompareConfig
    folder: Path
    summary: dict
    computed: list[RunSpec] = field(default_factory=list)  # runs trained by this call
    kept: list[RunSpec] = field(default_factory=list)  # runs read back from an earlier call
    files: list[Path] = field(default_factory=list)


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


def compare(config: CompareConfig, folder: Path, *, jobs: int | None = None,
            backend: str = "local", address: str | None = None, resume: bool = False,
            on_start: Callable[[int, int], None] | None = None,
            on_run: RunDone | None = None, progress: Callable[[str], None] | None = None,
            on_progress: Progress | None = None, figures: bool = True) -> CompareResult:
    """Run every (control, run) of ``config`` not yet on disk in ``folder``; summarise; draw.

    ``on_start(total, kept)`` is called once the runs to do are known and the domain has been
    read (workers get it in memory), ``on_run(spec)`` as each run is written, and
    ``on_progress({run name: dialogues done})`` every so often for the runs in progress. On
    Ctrl-C the runs in progress are stopped and ``CompareInterrupted`` says how many are kept.
    With ``resume=False`` an earlier comparison in ``folder`` is replaced.
    """
    from ..domain import load_domain
    from .runs import ensure_models

    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError("not a folder", where=str(folder), expected="a folder for the results")
    domain = load_domain(config.domain, overrides=config.overrides)
    if config.spec_hash and domain.spec_hash != config.spec_hash:
        raise UsageError("the domain changed since this comparison started",
                         where=str(folder / CONFIG_FILE),
                         expected="the same domain file and --set overrides (or a new --out)")
    if backend not in ("local", "ray"):
        raise UsageError("unknown backend", where="--backend", found=backend,
                         expected="local or ray")
    specs = run_specs(config)
    for stale in (SUMMARY_FILE, *FIGURE_FILES):  # results of an earlier start never look current
        (folder / stale).unlink(missing_ok=True)
    if not resume:
        for spec in specs:  # a fresh comparison never mixes in the curves of an earlier one
            curve_path(folder, spec).unlink(missing_ok=True)
        write_json_atomic(folder / CONFIG_FILE, config.as_dict())
    kept = [s for s in specs if read_curve(curve_path(folder, s), config.episodes) is not None]
    todo = [s for s in specs if s not in kept]
    if todo and config.world == "learnt":
        ensure_models(domain, progress)  # once here, not in every worker at the same time
    shipment = make_shipment(domain, config) if todo else None
    result = CompareResult(config, folder, {}, kept=kept)
    if on_start is not None:
        on_start(len(specs), len(kept))

    def done(spec: RunSpec) -> None:
        result.computed.append(spec)
        if on_run is not None:
            on_run(spec)

    if todo:
        try:
            assert shipment is not None
            if backend == "ray":
                _run_ray(shipment, todo, folder, address, done, on_progress)
            else:
                _run_local(shipment, todo, folder, jobs or os.cpu_count() or 1, done,
                           on_progress)
        except KeyboardInterrupt:
            raise CompareInterrupted(len(kept) + len(result.computed), len(specs),
                                     folder) from None
    initial = {c: make_learner(domain, c, np.random.default_rng(0))[0].state_action_size()
               for c in config.controls}  # as train_and_save counts it
    curves = load_curves(config, folder)
    result.summary = summarise(config, curves, initial, domain_name=domain.name)
    summary_path = folder / SUMMARY_FILE
    write_json_atomic(summary_path, result.summary)
    result.files = [folder / CONFIG_FILE, folder / RUNS_FOLDER, summary_path]
    if figures:
        from ..render.figures import reward_figure, state_actions_figure

        reward_png, space_png = (folder / name for name in FIGURE_FILES)
        title = f"{domain.name} ({config.world} world)"
        reward_figure(curves, reward_png, title=title)
        state_actions_figure(curves, space_png, title=title)
        result.files += [reward_png, space_png]
    return result


# --------------------------------------------------------------------------- summary


@dataclass
class Curves:
    """Every run's curve, per control: arrays of shape (runs, episodes)."""

    episodes: np.ndarray
    reward: dict[str, np.ndarray]
    state_actions: dict[str, np.ndarray]
    steps: dict[str, np.ndarray]


def load_curves(config: CompareConfig, folder: Path) -> Curves:
    reward: dict[str, list] = {c: [] for c in config.controls}
    space: dict[str, list] = {c: [] for c in config.controls}
    steps: dict[str, list] = {c: [] for c in config.controls}
    for spec in sorted(run_specs(config), key=lambda s: (s.control, s.index)):
        path = curve_path(folder, spec)
        columns = read_curve(path, config.episodes)
        if columns is None:
            raise UsageError("a run's curve is missing or incomplete", where=str(path),
                             expected=f"{config.episodes} rows with the columns "
                                      f"{','.join(CURVE_COLUMNS)}")
        reward[spec.control].append(columns["reward"])
        space[spec.control].append(columns["state_actions"])
        steps[spec.control].append(columns["steps"])
    stack = lambda d: {c: np.vstack(v) for c, v in d.items()}  # noqa: E731
    return Curves(np.arange(1, config.episodes + 1), stack(reward), stack(space), stack(steps))


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis; the first points average what there is."""
    values = np.asarray(values, dtype=float)
    window = max(1, int(window))
    cumsum = np.cumsum(values, axis=-1)
    out = cumsum.copy()
    out[..., window:] = cumsum[..., window:] - cumsum[..., :-window]
    counts = np.minimum(np.arange(1, values.shape[-1] + 1), window)
    return out / counts


def smoothing_window(episodes: int) -> int:
    """1 % of the episodes, but at least 10 (short runs are noisy), and at most all of them."""
    return max(1, min(episodes, max(10, round(SMOOTHING_FRACTION * episodes))))


def final_window(episodes: int) -> int:
    return max(1, math.ceil(FINAL_FRACTION * episodes))


def _number(x) -> float | None:
    x = float(x)
    return None if math.isnan(x) or math.isinf(x) else x


def _std(values: np.ndarray) -> float:
    return float(np.std(values, ddof=1)) if len(values) > 1 else 0.0


def _tests(a: np.ndarray, b: np.ndarray) -> dict:
    import warnings

    from scipy import stats

    out: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tiny samples: scipy warns; the numbers say enough
        try:
            r = stats.mannwhitneyu(a, b, alternative="two-sided")
            out["mann_whitney_u"] = {"statistic": _number(r.statistic), "p": _number(r.pvalue),
                                     "alternative": "two-sided", "paired": False}
        except ValueError as exc:
            out["mann_whitney_u"] = {"statistic": None, "p": None, "error": str(exc)}
        try:
            r = stats.wilcoxon(a, b, zero_method="wilcox")
            out["wilcoxon"] = {"statistic": _number(r.statistic), "p": _number(r.pvalue),
                               "alternative": "two-sided", "paired": True,
                               "zero_method": "wilcox", "method": "auto (scipy default)"}
        except ValueError as exc:  # e.g. every paired difference is zero
            out["wilcoxon"] = {"statistic": None, "p": None, "zero_method": "wilcox",
                               "paired": True, "error": str(exc)}
    return out


def reach_point(mean_reward: np.ndarray, mean_steps: np.ndarray, episodes: int) -> dict:
    """First episode at which the smoothed mean curve reaches 95 % of its final return."""
    window = smoothing_window(episodes)
    smooth = moving_average(mean_reward, window)
    final = float(np.mean(mean_reward[-final_window(episodes):]))
    threshold = final - (1.0 - REACH_FRACTION) * abs(final)  # = 0.95 × final when final > 0
    hits = np.nonzero(smooth >= threshold)[0]
    hits = hits[hits >= window - 1]  # full windows only: not one lucky first dialogue
    start = float(smooth[window - 1]) if len(smooth) >= window else final
    if len(hits) == 0 or final <= start:  # a curve that never rose was not learnt
        return {"final_return": final, "threshold": threshold, "episode": None,
                "primitive_steps": None}
    at = int(hits[0])
    return {"final_return": round(final, 6), "threshold": round(threshold, 6),
            "episode": at + 1, "primitive_steps": int(round(float(np.sum(mean_steps[:at + 1]))))}


def wilcoxon_min_p(pairs: int) -> float:
    """The smallest two-sided p the exact signed-rank test can give with ``pairs`` pairs:
    every difference of one sign, 2 of the 2^n equally likely sign patterns."""
    return min(1.0, 2.0 / 2 ** pairs)


def too_few_runs(runs: int, controls: int, alpha: float = 0.05) -> str | None:
    if controls < 2 or wilcoxon_min_p(runs) < alpha:
        return None
    need = next(n for n in range(1, 64) if wilcoxon_min_p(n) < alpha)
    return (f"{runs} runs per control: the paired Wilcoxon test cannot reach p < {alpha:g} "
            f"(its smallest p is {wilcoxon_min_p(runs):.3g}); use --runs {need} or more")


def summarise(config: CompareConfig, curves: Curves, initial: dict[str, int],
              domain_name: str = "") -> dict:
    """Final rewards, |S×A| growth, pairwise tests and time to 95 %, as a JSON-ready dict."""
    import scipy

    n = config.episodes
    tail = final_window(n)
    controls: dict[str, dict] = {}
    finals: dict[str, np.ndarray] = {}
    for c in config.controls:
        reward = curves.reward[c]
        final = reward[:, -tail:].mean(axis=1)
        finals[c] = final
        space = curves.state_actions[c][:, -1].astype(int)
        mean_steps = curves.steps[c].mean(axis=0)
        controls[c] = {
            "final_reward": {"per_run": [round(float(x), 6) for x in final],
                             "mean": round(float(final.mean()), 6),
                             "std": round(_std(final), 6)},
            "state_actions": {"initial": int(initial[c]), "final_per_run": space.tolist(),
                              "final_mean": round(float(space.mean()), 3),
                              "growth_mean": round(float(space.mean()) - initial[c], 3)},
            "primitive_steps_per_run": [int(x) for x in curves.steps[c].sum(axis=1)],
            "reach_95": reach_point(reward.mean(axis=0), mean_steps, n),
        }
    growth = None
    if "flexible" in controls and "strict" in controls:
        f, s = controls["flexible"]["state_actions"], controls["strict"]["state_actions"]
        growth = {
            "growth": _number(f["growth_mean"] / s["growth_mean"]) if s["growth_mean"] else None,
            "final": _number(f["final_mean"] / s["final_mean"]) if s["final_mean"] else None,
            "definition": "flexible/strict of the mean over runs of (final - initial) |S×A| "
                          "('growth') and of the final |S×A| ('final'); null when strict's is 0",
        }
    tests = []
    for a, b in combinations(config.controls, 2):
        tests.append({"a": a, "b": b, "mean_difference": round(float(np.mean(finals[a] -
                                                                              finals[b])), 6),
                      **_tests(finals[a], finals[b])})
    return {
        "flexhrl": __version__, "domain": domain_name, "spec_hash": config.spec_hash,
        "config": config.as_dict(),
        "reward_definition": REWARD_DEFINITION,
        "final_reward_definition": f"per run, the mean reward of the last {tail} episodes "
                                   f"({FINAL_FRACTION:.0%} of {n}); mean and std (ddof=1) over "
                                   f"the {config.runs} runs",
        "controls": controls,
        "growth_ratio": growth,
        "tests": tests,
        "tests_definition": "on the per-run final rewards: scipy.stats.mannwhitneyu "
                            "(two-sided, unpaired) and scipy.stats.wilcoxon (paired by run "
                            "seed, two-sided, zero_method='wilcox', default method)",
        "scipy": scipy.__version__,
        "reach_95_definition": f"first episode at which the mean curve over runs, smoothed by a "
                               f"{smoothing_window(n)}-episode moving average (full windows "
                               "only), reaches "
                               f"final - {1 - REACH_FRACTION:.2f}·|final| (final = mean of the "
                               "last 10 % of the mean curve); primitive_steps = mean over runs "
                               "of the primitive steps taken up to that episode",
        "smoothing_window": smoothing_window(n),
        "warnings": [w for w in (too_few_runs(config.runs, len(config.controls)),) if w],
    }
