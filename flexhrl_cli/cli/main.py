"""The ``flexhrl`` application: registers one command per module; imports nothing heavy."""

from __future__ import annotations

from typing import Annotated

import typer

from .. import __version__
from . import (compare, evaluate, fidelity, fit, info, play, plot, report, simulate, states, study,
               train, validate)

app = typer.Typer(
    name="flexhrl", no_args_is_help=True, add_completion=False, rich_markup_mode="rich",
    help="Learn dialogue policies with non-strict hierarchical reinforcement learning "
         "(FlexHSMQ, Cuayáhuitl et al. 2014).\n\nStart with: flexhrl info domains/taxi.yaml",
)
app.command("validate")(validate.validate)
app.command("info")(info.info)
app.command("states")(states.states)
app.command("train")(train.train)
app.command("simulate")(simulate.simulate)
app.command("fit")(fit.fit)
app.command("play")(play.play)
app.command("report")(report.report)
app.command("study")(study.study)
app.command("compare")(compare.compare)
app.command("evaluate")(evaluate.evaluate)
app.command("plot")(plot.plot)
app.command("fidelity")(fidelity.fidelity)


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


def run() -> None:
    app()
