"""Multi-run comparisons of controls (Fig. 5): R paired runs per control, local or on Ray.

Each (control, run k) trains with the seed of ``SeedSequence(seed).spawn(runs)[k]``, the same
for every control (paired runs), so a run is a pure function of (domain, control, seed): results
do not depend on the number of workers or on the order in which runs finish. The parent writes
each run's curve atomically as soon as it arrives, so an interrupted comparison keeps every
finished run and ``resume`` computes only the missing ones. Nothing here prints or draws: the
command draws the figures from the result's curves (``render/figures.py``).

ray is imported inside the functions that need it. What a comparison is and its files are in
``comparison.py``, its summary in ``summary.py``.
"""

from __future__ import annotations

import os
import pickle
import signal
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import UsageError
from ..domain.model import Domain
from ..engine import kept
from ..world.learnt import FittedModels
from ..writers.files import write_json_atomic
from .comparison import (CONFIG_FILE, FIGURE_FILES, RUNS_FOLDER, SUMMARY_FILE, CompareConfig,
                         RunSpec, curve_columns, curve_path, read_curve, run_specs,
                         write_curve)
from .summary import Curves, load_curves, summarise
from .train import TrainConfig, make_learner, train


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
        from ..models.fit import read_fitted

        fitted = read_fitted(domain)
    return Shipment(domain, config.world, config.episodes, fitted)


PROGRESS_EVERY = {"local": 10, "ray": 250}  # episodes between two reports from a worker
_SLOTS = None  # in a pool worker: the shared array of episodes done per run slot


class _Report:
    """Training callback that tells the driver how many episodes a run has done."""

    may_stop = False  # never stops a run: the compiled loop may run its episodes in batches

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
    with kept.keeping():  # the world's fitted part and its packed tables, once per process
        result = train(shipment.domain, TrainConfig(control=control, world=shipment.world,
                                                    episodes=shipment.episodes, seed=seed),
                       report, fitted=shipment.fitted)
    return result.curve_dicts()


_SHIPPED: tuple[str, Shipment] | None = None  # in a pool worker: the last shipment, by digest


def _ready() -> int:
    """A pool worker's first task: it has started (and imported this module)."""
    return os.getpid()


def _run_shipped(digest: str, payload: bytes, control: str, seed: int, slot: int = -1
                 ) -> list[dict]:
    """:func:`run_one` in a pool worker: the shipment travels pickled once by the driver
    (``payload``) with every task, and is unpickled once per worker (``digest``)."""
    global _SHIPPED
    if _SHIPPED is None or _SHIPPED[0] != digest:
        _SHIPPED = (digest, pickle.loads(payload))
    return run_one(_SHIPPED[1], control, seed, slot)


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


# --------------------------------------------------------------------------- backends


class CompareInterrupted(KeyboardInterrupt):
    """Ctrl-C during a comparison: ``kept`` of ``total`` runs are on disk."""

    def __init__(self, kept: int, total: int, folder: Path) -> None:
        super().__init__(f"{kept} of {total} runs kept in {folder}")
        self.kept, self.total, self.folder = kept, total, folder


class BackendUnavailable(UsageError):
    """The chosen backend cannot be used here (e.g. Ray is not installed)."""


RunDone = Callable[[RunSpec], None]
Finished = Callable[[RunSpec, list[dict]], None]  # a run's curve rows, as they arrive
Progress = Callable[[dict[str, int]], None]  # run name -> training dialogues done so far
POLL_SECONDS = 0.25


class _Pool:
    """The local backend's worker processes and their progress slots (one per run).

    Started (``_ready`` tasks: every worker is spawned and imports now) before the driver reads
    the domain, so their start-up overlaps its own. Nothing big goes with a worker's start: a
    spawn waits until the child has read what it is sent.
    """

    def __init__(self, workers: int, slots: int) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        context = multiprocessing.get_context("spawn")  # no fork of a parent with threads
        self.slots = context.RawArray("q", max(1, slots))  # one writer per slot: no lock
        self.executor = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                            initializer=_init_worker,
                                            initargs=(self.slots, os.getpid()))
        try:
            for _ in range(workers):
                self.executor.submit(_ready)
        except BaseException:
            self.stop()
            raise

    def stop(self) -> None:
        stop_pool(self.executor)

    def close(self) -> None:
        self.executor.shutdown(wait=True)


def _workers(jobs: int | None, runs: int) -> int:
    return max(1, min(jobs or os.cpu_count() or 1, runs))


def _run_local(shipment: Shipment, todo: list[RunSpec], jobs: int, finished: Finished,
               on_progress: Progress | None, pool: _Pool | None = None,
               slot_of: dict[RunSpec, int] | None = None) -> None:
    """Train ``todo``: in this process (``jobs`` 1), else in ``pool`` (started here when not
    given; its progress slot for a run is ``slot_of[run]``, else its place in ``todo``).
    The pool is closed here, or stopped at once on an error or Ctrl-C."""
    import hashlib
    from concurrent.futures import FIRST_COMPLETED, wait

    if jobs == 1 and pool is None:  # no pool: the same function here (same results, easy
        for spec in todo:  # to debug)
            sink = None
            if on_progress is not None:
                sink = lambda slot, n, name=spec.name: on_progress({name: n})  # noqa: E731
            finished(spec, run_one(shipment, spec.control, spec.seed, 0, sink))
        return
    if pool is None or slot_of is None:
        slot_of = {spec: k for k, spec in enumerate(todo)}
    try:
        if pool is None:
            pool = _Pool(_workers(jobs, len(todo)), len(todo))
        slots = pool.slots
        payload = pickle.dumps(shipment, protocol=pickle.HIGHEST_PROTOCOL)  # once, not per run
        digest = hashlib.blake2b(payload, digest_size=16).hexdigest()
        pending = {pool.executor.submit(_run_shipped, digest, payload, spec.control, spec.seed,
                                        slot_of[spec] if on_progress is not None else -1):
                   (slot_of[spec], spec) for spec in todo}
        while pending:
            ended, _ = wait(pending, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED)
            for future in ended:
                slot, spec = pending.pop(future)
                finished(spec, future.result())
            if on_progress is not None:
                on_progress({spec.name: int(slots[slot]) for slot, spec in pending.values()})
    except BaseException:
        if pool is not None:
            pool.stop()
        raise
    pool.close()


class _Counts:
    """The Ray tasks' progress: episodes done per run slot (a Ray actor)."""

    def __init__(self, slots: int) -> None:
        self.done = [0] * slots

    def set(self, slot: int, done: int) -> None:
        self.done[slot] = done

    def get(self) -> list[int]:
        return self.done


def stop_pool(executor) -> None:
    """Shut ``executor`` down at once: pending work cancelled, the runs in progress stopped now,
    not when they finish (after an error or Ctrl-C)."""
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


def start_ray(address: str | None) -> bool:
    """Ray reached (``address``) or started here; whether this call started it (and so shuts
    it down when done). Refused in one line when Ray is missing or cannot be reached."""
    check_backend("ray")
    import ray

    if ray.is_initialized():
        return False
    try:
        ray.init(address=address or None, include_dashboard=False, log_to_driver=False,
                 configure_logging=False)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        raise BackendUnavailable(f"cannot start or reach Ray: {exc}",
                                 where=f"--address {address}" if address else "--backend ray"
                                 ) from None
    return True


def check_backend(backend: str) -> None:
    """The backend can be used here; checked before anything is printed or trained."""
    if backend != "ray":
        return
    try:
        import ray  # noqa: F401  (imported here anyway when the backend is used)
    except ImportError:
        raise BackendUnavailable("the ray backend needs Ray, which is not installed",
                                 where="--backend ray",
                                 expected="pip install .[ray] (or pip install 'ray>=2.9')"
                                 ) from None


def _run_ray(shipment: Shipment, todo: list[RunSpec], address: str | None,
             finished: Finished, on_progress: Progress | None) -> None:
    started = start_ray(address)  # refuses in one line first when Ray is missing
    import ray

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
            ended, _ = ray.wait(list(pending), num_returns=1, timeout=POLL_SECONDS)
            for ref in ended:
                slot, spec = pending.pop(ref)
                finished(spec, ray.get(ref))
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
    curves: Curves | None = None  # every run's curve, for the figures
    domain_name: str = ""


def _warming(warm_up: Callable[[], None] | None):
    """A started daemon thread importing what the summary (and ``warm_up``, the figures)
    will need. Its failures are ignored here: the same import, done again where it is
    needed, says what is wrong."""
    import threading

    from .summary import warm_up as summary_warm_up

    def run() -> None:
        for step in (summary_warm_up, warm_up):
            try:
                if step is not None:
                    step()
            except Exception:  # noqa: BLE001  (raised again by the import where it is used)
                pass

    thread = threading.Thread(target=run, name="flexhrl-warm-up", daemon=True)
    thread.start()
    return thread


def _prepare(config: CompareConfig, folder: Path, backend: str, resume: bool) -> Domain:
    """Check the folder, the domain and the backend; clear what an earlier start left there."""
    from ..domain import load_domain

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
    figures_any = tuple(Path(n).with_suffix(f'.{x}').name for n in FIGURE_FILES
                        for x in ('png', 'svg', 'pdf'))
    for stale in (SUMMARY_FILE, *figures_any):  # results of an earlier start never look current
        (folder / stale).unlink(missing_ok=True)
    if not resume:
        for spec in run_specs(config):  # a fresh comparison never mixes in an earlier one's curves
            curve_path(folder, spec).unlink(missing_ok=True)
        write_json_atomic(folder / CONFIG_FILE, config.as_dict())
    return domain


def compare(config: CompareConfig, folder: Path, *, jobs: int | None = None,
            backend: str = "local", address: str | None = None, resume: bool = False,
            on_start: Callable[[int, int], None] | None = None,
            on_run: RunDone | None = None, progress: Callable[[str], None] | None = None,
            on_progress: Progress | None = None,
            figures: Callable[[CompareResult], list[Path]] | None = None,
            warm_up: Callable[[], None] | None = None) -> CompareResult:
    """Run every (control, run) of ``config`` not yet on disk in ``folder``; summarise.

    ``on_start(total, kept)`` is called once the runs to do are known and the domain has been
    read (workers get it in memory), ``on_run(spec)`` as each run is written, and
    ``on_progress({run name: dialogues done})`` every so often for the runs in progress. On
    Ctrl-C the runs in progress are stopped and ``CompareInterrupted`` says how many are kept.
    With ``resume=False`` an earlier comparison in ``folder`` is replaced. ``figures(result)``
    draws the figures before ``summary.json`` is written, so a folder with a summary always
    has the figures of that summary (a kill in between leaves no summary: ``--resume``).
    ``warm_up()`` (the figures' imports) runs in a thread while the runs train, beside the
    summary's own (scipy.stats): what the end needs is imported by then, not after.
    """
    folder = Path(folder)
    specs = run_specs(config)
    pool = None  # a fresh comparison trains every run: its workers start now, not after
    if backend == "local" and not resume and _workers(jobs, len(specs)) > 1:
        pool = _Pool(_workers(jobs, len(specs)), len(specs))
    try:
        return _compare(config, folder, specs, pool, jobs=jobs, backend=backend,
                        address=address, resume=resume, on_start=on_start, on_run=on_run,
                        progress=progress, on_progress=on_progress, figures=figures,
                        warm_up=warm_up)
    except BaseException:
        if pool is not None:
            pool.stop()  # a no-op once the runs closed or stopped it
        raise


def _compare(config: CompareConfig, folder: Path, specs: list[RunSpec], pool: _Pool | None,
             *, jobs, backend, address, resume, on_start, on_run, progress, on_progress,
             figures, warm_up) -> CompareResult:
    from .runs import ensure_models

    domain = _prepare(config, folder, backend, resume)
    kept = [s for s in specs if read_curve(curve_path(folder, s), config.episodes) is not None]
    todo = [s for s in specs if s not in kept]
    if todo and config.world == "learnt":
        ensure_models(domain, progress)  # once here, not in every worker at the same time
    shipment = make_shipment(domain, config) if todo else None
    result = CompareResult(config, folder, {}, kept=kept)
    if on_start is not None:
        on_start(len(specs), len(kept))

    known: dict[RunSpec, dict[str, np.ndarray]] = {}  # the curves written: no reading back

    def finished(spec: RunSpec, rows: list[dict]) -> None:
        write_curve(folder, spec, rows)
        columns = curve_columns(rows, config.episodes)
        if columns is not None:  # else read back, and judged, as a kept run's is
            known[spec] = columns
        result.computed.append(spec)
        if on_run is not None:
            on_run(spec)

    warming = _warming(warm_up) if todo else None
    if todo:
        try:
            assert shipment is not None
            if backend == "ray":
                _run_ray(shipment, todo, address, finished, on_progress)
            else:
                _run_local(shipment, todo, jobs or os.cpu_count() or 1, finished, on_progress,
                           pool, {spec: k for k, spec in enumerate(specs)})
        except KeyboardInterrupt:
            raise CompareInterrupted(len(kept) + len(result.computed), len(specs),
                                     folder) from None
    initial = {c: make_learner(domain, c, np.random.default_rng(0))[0].state_action_size()
               for c in config.controls}  # as train_and_save counts it
    if warming is not None:
        warming.join()  # never two threads importing one module
    result.curves = curves = load_curves(config, folder, known)
    curves.initial = initial  # the figure draws |S_0×A| + the switch state-actions
    result.domain_name = domain.name
    result.summary = summarise(config, curves, initial, domain_name=domain.name)
    drawn = figures(result) if figures is not None else []
    summary_path = folder / SUMMARY_FILE  # written last: it completes the set the figures are of
    write_json_atomic(summary_path, result.summary)
    result.files = [folder / CONFIG_FILE, folder / RUNS_FOLDER, *drawn, summary_path]
    return result


