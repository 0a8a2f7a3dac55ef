"""flexhrl compare DOMAIN [--controls strict,flexible,flat] [--runs R] [--jobs J] [--resume DIR]"""

from __future__ import annotations

import functools
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..readers import values
from .common import (Control, EpisodesOption, SetOption, WorldOption, choice, choices_metavar,
                     guarded, optional_seed_option, whole)


class Backend(str, Enum):
    local = "local"
    ray = "ray"


DomainArgument = Annotated[Optional[Path], typer.Argument(
    metavar="DOMAIN", help="Domain YAML file, e.g. domains/quiz.yaml \\[optional with --resume].")]
ControlsOption = Annotated[Optional[str], typer.Option(  # the parser gives a tuple of names
    "--controls", metavar="CONTROLS",
    parser=lambda value: values.names_list(value, [c.value for c in Control], "--controls"),
    help="Comma-separated controls to compare, e.g. strict,flexible \\[default: "
         "strict,flexible,flat, those available].")]
RunsOption = Annotated[Optional[int], typer.Option(
    "--runs", metavar="N", parser=whole("--runs", values.RUNS),
    help="Runs per control, paired by seed \\[default: 10].")]
JobsOption = Annotated[Optional[int], typer.Option(
    "--jobs", "-j", metavar="N", parser=whole("--jobs", values.JOBS),
    help="Worker processes for the local backend; results do not depend on it \\[default: all "
         "cores].")]
SeedOption = optional_seed_option(
    "Seed; run k of every control uses SeedSequence(seed).spawn(runs)[k] \\[default: 0].")
OutOption = Annotated[Optional[Path], typer.Option(
    metavar="DIR", help="Folder for runs/*.csv, summary.json, reward.png and state_actions.png; "
                        "an earlier comparison there is replaced \\[default: runs/NAME-compare].")]
ResumeOption = Annotated[Optional[Path], typer.Option(
    metavar="DIR", help="Complete the comparison in this folder: its finished runs are kept, "
                        "the others trained (parameters from its compare.json).")]
BackendOption = Annotated[Backend, typer.Option(
    "--backend", metavar=choices_metavar(Backend), parser=choice("--backend", Backend),
    help="local: worker processes on this machine; ray: one Ray task per run "
         "(pip install .\\[ray] on every node). The domain, its grammar and fitted models "
         "are read here once and sent with the tasks: no shared disk is needed.")]
AddressOption = Annotated[Optional[str], typer.Option(
    metavar="ADDRESS",
    help="Ray cluster address for --backend ray, e.g. auto or ray://host:10001. Not given: "
         "ray.init() without an address, which attaches to a Ray already running on this "
         "machine (ray start, or RAY_ADDRESS set) and else starts a local one for this run.")]
FormatOption = Annotated[str, typer.Option(
    "--format", metavar="png|svg|pdf",
    help="Figures as png, svg or pdf (PDF fonts embedded as TrueType).")]
DpiOption = Annotated[Optional[int], typer.Option(
    "--dpi", metavar="N", parser=whole("--dpi", values.DPI),
    help="Resolution of the figures' raster parts, from 50 to 1,200 \\[default: 120].")]


@guarded
def compare(domain: DomainArgument = None, controls: ControlsOption = None,
            runs: RunsOption = None, episodes: EpisodesOption = None, jobs: JobsOption = None,
            seed: SeedOption = None, out: OutOption = None, resume: ResumeOption = None,
            backend: BackendOption = Backend.local, address: AddressOption = None,
            world: WorldOption = None, set_: SetOption = None, format_: FormatOption = "png",
            dpi: DpiOption = None) -> None:
    """Train each control over many seeds and compare them, like the paper's Fig. 5."""
    from ..experiment.compare import CompareInterrupted, check_backend, compare as run_compare
    from ..experiment.comparison import (CONFIG_FILE, FIGURE_FILES, SUMMARY_FILE,
                                         CompareRequest, plan)
    from ..readers import not_an_input
    from ..render.compare import CompareProgress, compare_summary
    from ..render.console import err, escape
    from ..render.console import out as console
    from ..errors import UsageError
    from ..render.figures import FORMATS, comparison_figures, warm_up

    if format_.lower() not in FORMATS:
        raise UsageError("unknown figure format", where="--format", found=format_,
                         expected="png, svg or pdf")

    config, folder = plan(CompareRequest(
        domain=domain, controls=controls,
        runs=runs, episodes=episodes, seed=seed, world=world.value if world else None,
        overrides=tuple(set_) if set_ else None, out=out, resume=resume))
    check_backend(backend.value)  # before the progress bar is drawn
    for name in (SUMMARY_FILE, *FIGURE_FILES, *(() if resume else (CONFIG_FILE,))):
        not_an_input(folder / name, "--out")  # outputs never replace inputs
    progress = CompareProgress(f"{Path(config.domain).stem}: {', '.join(config.controls)}",
                               config.episodes)
    try:
        result = run_compare(config, folder, jobs=jobs, backend=backend.value, address=address,
                             resume=resume is not None, on_start=progress.on_start,
                             on_run=progress.on_run, on_progress=progress.on_progress,
                             progress=lambda text: err.print(f"[cyan]{escape(text)}[/]"),
                             figures=functools.partial(comparison_figures,
                                                       fmt=format_.lower(), dpi=dpi),
                             warm_up=warm_up)
    except CompareInterrupted as stop:
        progress.stop()
        err.print(f"[yellow]interrupted[/]: {stop.kept} of {stop.total} runs kept in "
                  f"{escape(str(stop.folder))}; complete them with: flexhrl compare --resume "
                  f"{escape(str(stop.folder))}")
        raise typer.Exit(130) from None
    finally:
        progress.stop()
    console.print(compare_summary(result))
