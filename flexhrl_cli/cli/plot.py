"""flexhrl plot RUN_DIR... [--out FILE.png|svg|pdf] [--format png|svg|pdf] [--dpi N] [--window N]

A folder written by ``flexhrl compare`` (with compare.json) is drawn as that comparison's two
Fig. 5 figures instead, named after ``--out`` (FILE-reward.pdf, FILE-state_actions.pdf).
"""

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
                               "side by side; or "
                                                    "one folder written by 'flexhrl compare'.")],
    out: Annotated[Path, typer.Option(
        metavar="FILE", help="The figure: .png, .svg or .pdf; the plotted numbers go to a .csv "
                             "beside it, as FILE-plotted.csv.")] = Path("plot.png"),
    window: Annotated[Optional[int], typer.Option(
        "--window", metavar="N", parser=whole("--window", values.WINDOW),
        help="Moving average of the reward over this many dialogues \\[default: 1 % of the "
             "longest run, at least 10].")] = None,
    format_: Annotated[Optional[str], typer.Option(
        "--format", metavar="png|svg|pdf",
        help="png, svg or pdf (PDF fonts embedded as TrueType) \\[default: the "
             "suffix of --out].")] = None,
    dpi: Annotated[Optional[int], typer.Option(
        "--dpi", metavar="N", parser=whole("--dpi", values.DPI),
        help="Resolution of the raster parts, from 50 to 1,200 \\[default: 120].")] = None,
) -> None:
    """Draw the learning curves of single training runs side by side."""
    from ..errors import UsageError
    from ..experiment.summary import smoothing_window
    from ..experiment.curves import plotted_columns, plotted_rows, read_run
    from ..readers import not_an_input
    from ..writers.files import write_csv_atomic
    from ..render.console import escape
    from ..render.console import out as console
    from ..render.figures import FORMATS, runs_figure

    if format_ is not None:
        if format_.lower() not in FORMATS:
            raise UsageError("unknown figure format", where="--format", found=format_,
                             expected="png, svg or pdf")
        out = out.with_suffix(f".{format_.lower()}")
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise UsageError("unknown figure format", where="--out", found=str(out),
                         expected="a file name ending in .png, .svg or .pdf")
    if any((folder / "compare.json").is_file() for folder in runs):
        _comparison(runs, out, dpi)
        return
    table = table_path(out)
    curves = [read_run(folder) for folder in runs]
    for written in (out, table):  # outputs never replace what was just read
        not_an_input(written, "--out")
    window = window or smoothing_window(max(len(c.columns["episode"]) for c in curves))
    runs_figure([(c.label, c.columns) for c in curves], out, window, dpi=dpi)
    write_csv_atomic(table, plotted_columns(window), plotted_rows(curves, window))
    console.print(f"[bold]written[/]: {escape(str(out))}, {escape(str(table))} "
                  f"({len(curves)} runs, moving average of {window})")


def _comparison(folders: list[Path], out: Path, dpi: int | None) -> None:
    """A compare folder's two Fig. 5 figures, redrawn from its runs/*.csv."""
    from ..errors import UsageError
    from ..experiment.comparison import FIGURE_FILES, read_config
    from ..experiment.summary import load_curves
    from ..render.console import escape
    from ..render.console import out as console
    from ..render.figures import reward_figure, state_actions_figure

    if len(folders) != 1:
        raise UsageError("a comparison is drawn on its own", where="RUN_DIR",
                         found=f"{len(folders)} folders",
                         expected="one folder written by flexhrl compare, or train folders")
    config = read_config(folders[0])
    curves = load_curves(config, folders[0])
    title = f"{Path(config.domain).stem} ({config.world} world)"
    paths = [out.with_name(f"{out.stem}-{Path(name).stem}{out.suffix}") for name in FIGURE_FILES]
    reward_figure(curves, paths[0], title=title, dpi=dpi)
    state_actions_figure(curves, paths[1], title=title, dpi=dpi)
    console.print(f"[bold]written[/]: {', '.join(escape(str(p)) for p in paths)} "
                  f"({config.runs} runs of {', '.join(config.controls)})")


def table_path(figure: Path) -> Path:
    """The table beside a figure: its own name, never a run's curve.csv (``plot.png`` →
    ``plot-plotted.csv``)."""
    return figure.with_name(f"{figure.stem}-plotted.csv")
