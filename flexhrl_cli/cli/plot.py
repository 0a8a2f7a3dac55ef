"""flexhrl plot RUN_DIR... [--out FILE.png|svg|pdf] [--window N]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..readers import values
from .common import guarded, whole


@guarded
def plot(
    runs: Annotated[list[Path], typer.Argument(
        metavar="RUN...", help="Folders written by 'flexhrl train' (each with curve.csv), drawn "
                               "side by side.")],
    out: Annotated[Path, typer.Option(
        metavar="FILE", help="The figure: .png, .svg or .pdf; the plotted numbers go to a .csv "
                             "beside it, as FILE-plotted.csv.")] = Path("plot.png"),
    window: Annotated[Optional[int], typer.Option(
        "--window", metavar="N", parser=whole("--window", values.WINDOW),
        help="Moving average of the reward over this many dialogues \\[default: 1 % of the "
             "longest run, at least 10].")] = None,
) -> None:
    """Draw the learning curves of single training runs side by side."""
    from ..errors import UsageError
    from ..experiment.summary import smoothing_window
    from ..experiment.curves import plotted_columns, plotted_rows, read_run
    from ..readers import not_an_input
    from ..writers.files import write_csv_atomic
    from ..render.console import escape
    from ..render.console import out as console
    from ..render.figures import runs_figure

    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise UsageError("unknown figure format", where="--out", found=str(out),
                         expected="a file name ending in .png, .svg or .pdf")
    table = table_path(out)
    curves = [read_run(folder) for folder in runs]
    for written in (out, table):  # outputs never replace what was just read
        not_an_input(written, "--out")
    window = window or smoothing_window(max(len(c.columns["episode"]) for c in curves))
    runs_figure([(c.label, c.columns) for c in curves], out, window)
    write_csv_atomic(table, plotted_columns(window), plotted_rows(curves, window))
    console.print(f"[bold]written[/]: {escape(str(out))}, {escape(str(table))} "
                  f"({len(curves)} runs, moving average of {window})")


def table_path(figure: Path) -> Path:
    """The table beside a figure: its own name, never a run's curve.csv (``plot.png`` →
    ``plot-plotted.csv``)."""
    return figure.with_name(f"{figure.stem}-plotted.csv")
