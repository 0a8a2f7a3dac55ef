"""flexhrl grid GRID.yaml [--quick] [--jobs J] [--backend local|ray] [--out DIR] [--resume DIR]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import choice, choices_metavar, guarded, optional_seed_option
from .compare import AddressOption, Backend, JobsOption

GridArgument = Annotated[Optional[Path], typer.Argument(
    metavar="GRID",
    help="Grid file (docs/grid.md), e.g. domains/quiz/grid.yaml \\[optional with --resume].")]
QuickOption = Annotated[bool, typer.Option(
    "--quick", help="Run the grid file's quick: preset (a subset of its axes, smaller "
                    "budgets).")]
SeedOption = optional_seed_option(
    "Seed of the training, corpus and evaluation streams (docs/grid.md) \\[default: 0].")
OutOption = Annotated[Optional[Path], typer.Option(
    metavar="DIR",
    help="Folder for grid.json, cells/, work/, table.json, table.csv and grid.png; an earlier "
         "grid there is replaced \\[default: runs/NAME-grid].")]
ResumeOption = Annotated[Optional[Path], typer.Option(
    metavar="DIR",
    help="Complete the grid in this folder: its finished cells are kept, the others computed "
         "(parameters from its grid.json).")]
GridBackendOption = Annotated[Backend, typer.Option(
    "--backend", metavar=choices_metavar(Backend), parser=choice("--backend", Backend),
    help="local: worker processes on this machine; ray: one Ray task per cell. The domains "
         "each cell needs are read here and sent with the task: no shared disk is needed.")]


@guarded
def grid(grid_file: GridArgument = None, quick: QuickOption = False, jobs: JobsOption = None,
         backend: GridBackendOption = Backend.local, address: AddressOption = None,
         seed: SeedOption = None, out: OutOption = None, resume: ResumeOption = None) -> None:
    """Over a grid of corpus designs: fit, train in the fitted world, judge in both worlds."""
    from ..experiment.grid import GridInterrupted, plan, run_grid
    from ..render.console import err, escape
    from ..render.console import out as console
    from ..render.grid import GridProgress, grid_figure, grid_table

    spec, folder = plan(grid_file, quick=quick, seed=seed, out=out, resume=resume)
    progress = GridProgress(f"{Path(spec.source).name}{' --quick' if spec.quick else ''}")
    try:
        result = run_grid(spec, folder, jobs=jobs, backend=backend.value, address=address,
                          resume=resume is not None, on_start=progress.on_start,
                          on_cell=progress.on_cell)
    except GridInterrupted as stop:
        progress.stop()
        err.print(f"[yellow]interrupted[/]: {stop.kept} of {stop.total} cells kept in "
                  f"{escape(str(stop.folder))}; complete them with: flexhrl grid --resume "
                  f"{escape(str(stop.folder))}")
        raise typer.Exit(130) from None
    finally:
        progress.stop()
    result.files.append(grid_figure(result))
    console.print(grid_table(result))
    console.print(f"wrote {escape(', '.join(str(p) for p in result.files))}")
