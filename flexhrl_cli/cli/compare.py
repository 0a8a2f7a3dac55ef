"""flexhrl compare DOMAIN [--controls strict,flexible,flat] [--runs R] [--jobs J] [--resume DIR]"""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import SetOption, WorldOption, guarded


class Backend(str, Enum):
    local = "local"
    ray = "ray"


@guarded
def compare(
    domain: Annotated[Optional[Path], typer.Argument(
        help="Domain YAML file, e.g. domains/quiz.yaml [optional with --resume].")] = None,
    controls: Annotated[Optional[str], typer.Option(
        help="Comma-separated controls to compare \\[default: strict,flexible,flat, those "
             "available].")] = None,
    runs: Annotated[Optional[int], typer.Option(
        min=1, help="Runs per control, paired by seed \\[default: 10].")] = None,
    episodes: Annotated[Optional[int], typer.Option(
        min=1, help="Training dialogues per run \\[default: the domain's learning.episodes].")
    ] = None,
    jobs: Annotated[Optional[int], typer.Option(
        "--jobs", "-j", min=1, help="Worker processes for the local backend; results do not "
                                    "depend on it \\[default: all cores].")] = None,
    seed: Annotated[Optional[int], typer.Option(
        help="Seed; run k of every control uses SeedSequence(seed).spawn(runs)[k] "
             "\\[default: 0].")] = None,
    out: Annotated[Optional[Path], typer.Option(
        help="Folder for runs/*.csv, summary.json, reward.png and state_actions.png; an "
             "earlier comparison there is replaced \\[default: runs/NAME-compare].")] = None,
    resume: Annotated[Optional[Path], typer.Option(
        help="Complete the comparison in this folder: its finished runs are kept, the others "
             "trained (parameters from its compare.json).")] = None,
    backend: Annotated[Backend, typer.Option(
        help="local: worker processes on this machine; ray: one Ray task per run "
             "(pip install .\\[ray] on every node). The domain, its grammar and fitted models "
             "are read here once and sent with the tasks: no shared disk is needed.")
    ] = Backend.local,
    address: Annotated[Optional[str], typer.Option(
        help="Ray cluster address for --backend ray, e.g. auto or ray://host:10001 "
             "\\[default: start a local Ray].")] = None,
    world: WorldOption = None,
    set_: SetOption = None,
) -> None:
    """Train each control over many seeds and compare them, like the paper's Fig. 5."""
    from ..errors import UsageError
    from ..experiment.compare import (CompareInterrupted, compare as run_compare,
                                      default_controls, make_config, read_config)
    from ..render.compare import CompareProgress, compare_summary
    from ..render.console import err, escape
    from ..render.console import out as console

    chosen = tuple(controls.split(",")) if controls is not None else None
    if resume is not None:
        if out is not None and out.resolve() != resume.resolve():
            raise UsageError("--out and --resume name different folders", where="--out",
                             expected="only --resume DIR")
        config = read_config(resume)
        given = {"DOMAIN": str(domain.resolve()) if domain else None,
                 "--controls": tuple(c.strip() for c in chosen) if chosen else None,
                 "--runs": runs, "--episodes": episodes, "--seed": seed,
                 "--world": world.value if world else None,
                 "--set": tuple(set_) if set_ else None}
        saved = {"DOMAIN": config.domain, "--controls": config.controls, "--runs": config.runs,
                 "--episodes": config.episodes, "--seed": config.seed, "--world": config.world,
                 "--set": config.overrides}
        for name, value in given.items():
            if value is not None and value != saved[name]:
                raise UsageError("differs from the comparison being resumed", where=name,
                                 found=str(value), expected=f"{saved[name]} (or leave it out)")
        folder = resume
    else:
        if domain is None:
            raise UsageError("missing DOMAIN", where="flexhrl compare",
                             expected="a domain YAML file, or --resume DIR")
        config = make_config(domain, controls=chosen or default_controls(),
                             runs=runs or 10, episodes=episodes,
                             seed=seed if seed is not None else 0,
                             world=world.value if world else None, overrides=set_ or ())
        name = Path(config.domain).stem
        folder = out if out is not None else Path("runs") / f"{name}-compare"
    progress = CompareProgress(f"{Path(config.domain).stem}: {', '.join(config.controls)}",
                               config.episodes)
    try:
        result = run_compare(config, folder, jobs=jobs, backend=backend.value, address=address,
                             resume=resume is not None, on_start=progress.on_start,
                             on_run=progress.on_run, on_progress=progress.on_progress,
                             progress=lambda text: err.print(f"[cyan]{escape(text)}[/]"))
    except CompareInterrupted as stop:
        progress.stop()
        err.print(f"[yellow]interrupted[/]: {stop.kept} of {stop.total} runs kept in "
                  f"{escape(str(stop.folder))}; complete them with: flexhrl compare --resume "
                  f"{escape(str(stop.folder))}")
        raise typer.Exit(130) from None
    finally:
        progress.stop()
    console.print(compare_summary(result))
