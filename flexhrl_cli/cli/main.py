"""The ``flexhrl`` application: registers one command per module; imports nothing heavy."""

from __future__ import annotations

from typing import Annotated

import typer

from .. import __version__
from .usage import Command, Group
from . import (compare, evaluate, fidelity, fit, grid, info, play, plot, report, simulate,
               states, study, train, validate)

app = typer.Typer(
    name="flexhrl", cls=Group, no_args_is_help=True, add_completion=False,
    rich_markup_mode="rich",
    help="Learn dialogue policies with non-strict hierarchical reinforcement learning "
         "(FlexHSMQ, Cuayáhuitl et al. 2014).\n\nStart with: flexhrl info domains/taxi.yaml",
)
app.command("validate", cls=Command)(validate.validate)
app.command("info", cls=Command)(info.info)
app.command("states", cls=Command)(states.states)
app.command("train", cls=Command)(train.train)
app.command("simulate", cls=Command)(simulate.simulate)
app.command("fit", cls=Command)(fit.fit)
app.command("play", cls=Command)(play.play)
app.command("report", cls=Command)(report.report)
app.command("study", cls=Command)(study.study)
app.command("compare", cls=Command)(compare.compare)
app.command("evaluate", cls=Command)(evaluate.evaluate)
app.command("plot", cls=Command)(plot.plot)
app.command("fidelity", cls=Command)(fidelity.fidelity)
app.command("grid", cls=Command)(grid.grid)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"flexhrl {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Show the version and exit.")] = False,
) -> None:
    """flexhrl: non-strict hierarchical RL for interactive systems and robots."""
    from ..readers.text import forget_reads

    forget_reads()  # one command's inputs (a test runs many commands in one process)


def run() -> None:
    """The console script: the command, then the process's exit."""
    try:
        app()
    finally:
        # the process ends next: its last collections over everything loaded (scipy and
        # matplotlib after a comparison: 0.2-0.4 s) would free nothing that matters.
        # Exit handlers (atexit, multiprocessing's, temporary folders) still run.
        import gc

        gc.freeze()
