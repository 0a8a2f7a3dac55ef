"""A grid over corpus designs (``flexhrl grid``): every cell, local or on Ray, resumable.

The driver reads the grid file, the domain and the population once; for each cell still to do
it loads the domains the cell needs and sends them with the task (``grid_cell.CellTask``), so
workers never open the driver's paths. A cell is a pure function of its task (its seeds come
from ``--seed``, ``grid_spec.seeds``), so results depend neither on ``--jobs`` nor on the
backend nor on the order cells finish. The parent writes each finished cell: first its work
folder (``work/NAME/``: corpus, fitted models, policies; replaced whole), then its result
(``cells/NAME.json``, atomically), which marks it done. ``--resume DIR`` computes only the
cells without a result, and the tables (``table.json``, ``table.csv``) are made from the
result files alone: a resumed grid's tables are byte-identical to an uninterrupted one's.
Nothing here prints or draws.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from .. import __version__
from ..errors import FlexHRLError, SpecError, UsageError
from ..readers import read_json
from ..writers.files import (replace_folder, staging_folder, write_atomic, write_json_atomic)
from .compare import POLL_SECONDS, _init_worker, start_ray, stop_pool
from .grid_cell import CELL_FORMAT, CellTask, fit_overrides, needed, run_cell
from .grid_spec import Budget, Cell, GridSpec, cells, read_grid, seeds
from .grid_table import TABLE_CSV, TABLE_JSON, rows, write_tables
from .population import Population, read_population

CONFIG_FILE = "grid.json"
CELLS, WORK = "cells", "work"
FIGURE_FILE = "grid.png"

__all__ = ["GridInterrupted", "GridResult", "plan", "run_grid"]


# --------------------------------------------------------------------------- the grid's folder


def read_config(folder: Path) -> GridSpec:
    path = Path(folder) / CONFIG_FILE
    if not path.exists():
        raise UsageError("no grid to resume here", where=str(path),
                         expected=f"a folder with the {CONFIG_FILE} that flexhrl grid wrote")
    data = read_json(path, what="grid file", error=UsageError)
    try:
        grid = data["grid"]
        return GridSpec(str(grid["source"]), str(grid["domain"]), str(grid["population"]),
                        float(grid["wizard_randomness"]),
                        {k: tuple(v) for k, v in grid["axes"].items()},
                        Budget(**grid["budget"]), bool(grid["quick"]), int(grid["seed"]))
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise UsageError(f"not a grid's {CONFIG_FILE} ({exc.__class__.__name__}: {exc})",
                         where=str(path), expected="the file flexhrl grid wrote") from None


def plan(grid: Path | None, *, quick: bool = False, seed: int | None = None,
         out: Path | None = None, resume: Path | None = None) -> tuple[GridSpec, Path]:
    """The grid to run and its folder: a new one, or the one in ``resume``; options given with
    ``--resume`` must not contradict the saved grid."""
    if resume is None:
        if grid is None:
            raise UsageError("missing GRID", where="flexhrl grid",
                             expected="a grid file, e.g. domains/quiz/grid.yaml, or --resume DIR")
        spec = read_grid(grid, quick=quick, seed=seed or 0)
        return spec, out if out is not None else Path("runs") / f"{Path(grid).stem}-grid"
    if out is not None and out.resolve() != resume.resolve():
        raise UsageError("--out and --resume name different folders", where="--out",
                         expected="only --resume DIR")
    saved = read_config(resume)
    if seed is not None and seed != saved.seed:
        raise UsageError("differs from the grid being resumed", where="--seed", found=seed,
                         expected=f"{saved.seed} (or leave it out)")
    if grid is not None:
        given = read_grid(grid, quick=quick or saved.quick, seed=saved.seed)
        if given.digest() != saved.digest():
            raise UsageError("the grid differs from the one being resumed", where=str(grid),
                             expected=f"the grid saved in {resume / CONFIG_FILE} (or leave "
                                      "GRID out)")
    elif quick and not saved.quick:
        raise UsageError("differs from the grid being resumed", where="--quick",
                         expected="leave it out: the saved grid is the full one")
    return saved, resume


def cell_path(folder: Path, cell: Cell) -> Path:
    return Path(folder) / CELLS / f"{cell.name}.json"


def read_cell(path: Path, cell: Cell, spec: GridSpec) -> dict | None:
    """A finished cell's result, or None when missing, partial or of another grid."""
    try:
        data = read_json(path, what="grid cell")
    except FlexHRLError:
        return None
    if not isinstance(data, dict) or data.get("format") != CELL_FORMAT \
            or data.get("cell") != cell.as_dict() or data.get("seeds") != seeds(spec, cell) \
            or len(data.get("policies") or ()) != 2 * spec.budget.runs:
        return None
    return data


# --------------------------------------------------------------------------- backends


class GridInterrupted(KeyboardInterrupt):
    """Ctrl-C during a grid: ``kept`` of ``total`` cells are on disk."""

    def __init__(self, kept: int, total: int, folder: Path) -> None:
        super().__init__(f"{kept} of {total} cells kept in {folder}")
        self.kept, self.total, self.folder = kept, total, folder


Done = Callable[[Cell, tuple[dict, dict[str, bytes]]], None]


def _run_local(tasks: list[CellTask], jobs: int, done: Done) -> None:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    if jobs == 1:  # no pool: the same function in this process
        for task in tasks:
            done(task.cell, run_cell(task))
        return
    context = multiprocessing.get_context("spawn")
    executor = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context,
                                   initializer=_init_worker, initargs=(None, os.getpid()))
    try:
        pending = {executor.submit(run_cell, task): task.cell for task in tasks}
        while pending:
            finished, _ = wait(pending, timeout=POLL_SECONDS, return_when=FIRST_COMPLETED)
            for future in finished:
                done(pending.pop(future), future.result())
    except BaseException:
        stop_pool(executor)
        raise
    executor.shutdown(wait=True)


def _run_ray(tasks: list[CellTask], address: str | None, done: Done) -> None:
    started = start_ray(address)  # refuses in one line first when Ray is missing
    import ray

    remote = ray.remote(num_cpus=1, max_retries=0)(run_cell)
    pending: dict = {}
    try:
        pending = {remote.remote(task): task.cell for task in tasks}
        while pending:
            finished, _ = ray.wait(list(pending), num_returns=1, timeout=POLL_SECONDS)
            for ref in finished:
                done(pending.pop(ref), ray.get(ref))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()


# --------------------------------------------------------------------------- the grid


@dataclass
class GridResult:
    spec: GridSpec
    folder: Path
    rows: list[dict]
    computed: list[Cell] = field(default_factory=list)
    kept: list[Cell] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)


def cell_population(population: Population, cell: Cell) -> Population:
    """The population with the cell's wizard."""
    return Population(population.source, population.people, cell.follow, cell.strict_every,
                      population.common)


def _tasks(spec: GridSpec, todo: list[Cell], population: Population) -> list[CellTask]:
    from ..domain import load_domain

    cache: dict[tuple[str, ...], object] = {}

    def load(overrides: tuple[str, ...]):
        if overrides not in cache:
            cache[overrides] = load_domain(spec.domain, overrides=list(overrides))
        return cache[overrides]

    base = load(())
    tasks = []
    for cell in todo:
        people = cell_population(population, cell)
        wanted = needed(cell, people, base)
        tasks.append(CellTask(cell, spec.budget, seeds(spec, cell), spec.wizard_randomness,
                              people, fit_overrides(cell), {o: load(o) for o in wanted}))
    return tasks


def _prepare(spec: GridSpec, folder: Path, backend: str, resume: bool) -> Population:
    from ..domain import load_domain

    if folder.exists() and not folder.is_dir():
        raise UsageError("not a folder", where=str(folder), expected="a folder for the results")
    if backend not in ("local", "ray"):
        raise UsageError("unknown backend", where="--backend", found=backend,
                         expected="local or ray")
    domain = load_domain(spec.domain)
    if domain.models is None:
        raise SpecError("the grid's domain declares no learnt models", where=spec.domain,
                        expected="a domain with a 'models:' section")
    population = read_population(spec.population)
    config = {"flexhrl": __version__, "grid": spec.as_dict(), "digest": spec.digest(),
              "spec_hash": domain.spec_hash}
    if resume:
        saved = read_json(folder / CONFIG_FILE, what="grid file", error=UsageError)
        if saved.get("spec_hash") != domain.spec_hash:
            raise UsageError("the domain changed since this grid started",
                             where=str(folder / CONFIG_FILE),
                             expected="the same domain file (or a new --out)")
    for stale in (TABLE_CSV, TABLE_JSON, FIGURE_FILE):  # earlier tables never look current
        (folder / stale).unlink(missing_ok=True)
    if not resume:
        for cell in cells(spec):  # a fresh grid never mixes in an earlier one's cells
            cell_path(folder, cell).unlink(missing_ok=True)
        write_json_atomic(folder / CONFIG_FILE, config)
    return population


def _write_cell(folder: Path, cell: Cell, result: dict, files: dict[str, bytes]) -> None:
    target = folder / WORK / cell.name
    staging = staging_folder(target)
    for name, content in files.items():
        write_atomic(staging / name, lambda handle, c=content: handle.write(c))
    replace_folder(staging, target)
    write_json_atomic(cell_path(folder, cell), result)  # last: the cell is done


def run_grid(spec: GridSpec, folder: Path, *, jobs: int | None = None, backend: str = "local",
             address: str | None = None, resume: bool = False,
             on_start: Callable[[int, int], None] | None = None,
             on_cell: Callable[[Cell], None] | None = None) -> GridResult:
    """Compute every cell of ``spec`` not yet in ``folder``, then the tables.

    ``on_start(total, kept)`` once the cells to do are known, ``on_cell(cell)`` as each is
    written. On Ctrl-C the cells in progress are stopped and ``GridInterrupted`` says how many
    are kept. With ``resume=False`` an earlier grid in ``folder`` is replaced.
    """
    folder = Path(folder)
    population = _prepare(spec, folder, backend, resume)
    everything = cells(spec)
    kept = [c for c in everything if read_cell(cell_path(folder, c), c, spec) is not None]
    todo = [c for c in everything if c not in kept]
    result = GridResult(spec, folder, [], kept=kept)
    tasks = _tasks(spec, todo, population) if todo else []
    if on_start is not None:
        on_start(len(everything), len(kept))

    def done(cell: Cell, outcome: tuple[dict, dict[str, bytes]]) -> None:
        _write_cell(folder, cell, *outcome)
        result.computed.append(cell)
        if on_cell is not None:
            on_cell(cell)

    if tasks:
        try:
            if backend == "ray":
                _run_ray(tasks, address, done)
            else:
                _run_local(tasks, jobs or os.cpu_count() or 1, done)
        except KeyboardInterrupt:
            raise GridInterrupted(len(kept) + len(result.computed), len(everything),
                                  folder) from None
    results = []
    for cell in everything:
        data = read_cell(cell_path(folder, cell), cell, spec)
        if data is None:
            raise UsageError("a cell's result is missing or damaged",
                             where=str(cell_path(folder, cell)),
                             expected="flexhrl grid --resume DIR to compute it again")
        results.append(data)
    result.rows = rows(spec, results)
    result.files = [folder / CONFIG_FILE, folder / CELLS, folder / WORK,
                    *write_tables(folder, spec, result.rows)]
    return result
