"""What `flexhrl grid` shows: a bar over cells, the table of verdicts, and one figure.

The figure puts each row of the grid at (fitted-world gap, source-world gap), the gap being the
mean paired difference flexible − strict with its 95 % interval on both axes: rows in the
white quadrants (upper right, lower left) have verdicts that agree, rows in the grey ones are
ranked backwards by the fitted world. Colour is the user model, the marker the wizard's follow
rate, a hollow marker a corpus with never-following dialogues.
"""

from __future__ import annotations

from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.progress import TimeRemainingColumn
from rich.table import Table

from ..experiment.grid import FIGURE_FILE, GridResult
from ..experiment.grid_spec import USER_MODELS, Cell
from .console import err, escape
from .figures import OKABE_ITO, _pyplot, _save

MARKERS = ("o", "s", "^", "D", "v", "P", "X")


class GridProgress:
    """One bar over the grid's cells, with an ETA; fed by ``run_grid``'s callbacks."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.progress = Progress(TextColumn("{task.description}"), BarColumn(bar_width=24),
                                 MofNCompleteColumn(), TextColumn("cells"), TimeElapsedColumn(),
                                 TimeRemainingColumn(), console=err, transient=False)
        self.task = None

    def on_start(self, total: int, kept: int) -> None:
        self.progress.start()
        self.task = self.progress.add_task(f"[bold]{escape(self.label)}", total=total,
                                           completed=kept)

    def on_cell(self, cell: Cell) -> None:
        if self.task is not None:
            self.progress.advance(self.task)

    def stop(self) -> None:
        self.progress.stop()


def _mean(cell: dict) -> str:
    return f"{cell['mean']:.0f}±{(cell['high'] - cell['low']) / 2:.0f}"


def _verdict(v: dict) -> str:
    return f"{v['winner'][:4]} {v['gap']['mean']:+.0f}"


def grid_table(result: GridResult) -> Table:
    spec = result.spec
    b = spec.budget
    errors = spec.axes["error_rate"]
    one = f", error rate {errors[0]:g}" if len(errors) == 1 else ""
    table = Table(title=f"grid{' (quick)' if spec.quick else ''}: {len(result.rows)} designs, "
                        f"{b.runs} runs × {b.episodes:,} training dialogues per control and "
                        f"corpus seed, {b.dialogues} greedy dialogues per world (seed "
                        f"{spec.seed}{one})", title_justify="left")
    names = ["follow", "never", "n", "user", "err", "source S", "source F", "fitted S",
             "fitted F", "source says", "fitted says", "agree", "off"]
    if one:
        names.remove("err")
    for name in names:
        table.add_column(name, justify="left" if name in ("user", "source says", "fitted says")
                         else "right", no_wrap=True)
    for row in result.rows:
        off = row["off_support_share"]
        agree = "[green]yes[/]" if row["agree"] else "[red]no[/]"
        table.add_row(f"{row['follow']:g}", row["never_following_share"], str(row["size"]),
                      row["user"], *([] if one else [f"{row['error_rate']:g}"]),
                      _mean(row["strict_source"]),
                      _mean(row["flexible_source"]), _mean(row["strict_fitted"]),
                      _mean(row["flexible_fitted"]), _verdict(row["verdict_source"]),
                      _verdict(row["verdict_fitted"]),
                      f"{agree} {row['agree_seeds']}/{row['corpus_seeds']}",
                      "missing" if off is None else f"{100 * off:.1f} %")
    table.caption = ("never: share of never-following dialogues; S, F: strict, flexible policies "
                     "trained in the fitted world, dialogue reward mean±95 % half-width over "
                     "corpus seeds × training runs; says: the winner and flexible − strict, "
                     "paired; agree k/K: on k of K corpus seeds; off: fitted-world steps off "
                     "the corpus's support")
    covered = [row["corpus_interval"][c] for row in result.rows
               for c in ("strict", "flexible") if "corpus_interval" in row]
    if covered:  # budget.bootstrap: how often the corpus interval holds the source's figure
        inside = sum(c["covered"] for c in covered)
        total = sum(c["policies"] for c in covered)
        half = sum(c["half_width"] * c["policies"] for c in covered) / total
        table.caption += (f"; corpus intervals ({spec.budget.bootstrap} refitted worlds): the "
                          f"source world's reward inside in {inside} of {total} policies, mean "
                          f"half-width {half:.1f}")
    return table


def grid_figure(result: GridResult) -> Path:
    """The grid's one figure (``grid.png`` in its folder)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.2, 6.0), layout="constrained")
    users = list(USER_MODELS)
    follows = sorted({r["follow"] for r in result.rows}, reverse=True)
    xs = [r["verdict_fitted"]["gap"] for r in result.rows]
    ys = [r["verdict_source"]["gap"] for r in result.rows]
    span = max([1.0] + [abs(v) for g in xs + ys for v in (g["low"], g["high"])]) * 1.08
    ax.fill_between([0, span], -span, 0, color="0.9", zorder=0)
    ax.fill_between([-span, 0], 0, span, color="0.9", zorder=0)
    ax.axhline(0, color="0.5", lw=0.8)
    ax.axvline(0, color="0.5", lw=0.8)
    ax.plot([-span, span], [-span, span], color="0.6", lw=0.8, ls=":", label="fitted = source")
    seen = set()
    for row, x, y in zip(result.rows, xs, ys):
        colour = OKABE_ITO[users.index(row["user"]) % len(OKABE_ITO)]
        marker = MARKERS[follows.index(row["follow"]) % len(MARKERS)]
        label = f"{row['user']}, follow {row['follow']:g}"
        ax.errorbar(x["mean"], y["mean"], xerr=[[x["mean"] - x["low"]], [x["high"] - x["mean"]]],
                    yerr=[[y["mean"] - y["low"]], [y["high"] - y["mean"]]], fmt=marker,
                    color=colour, mfc="none" if row["strict_every"] else colour, ms=7,
                    elinewidth=0.8, capsize=2, label=None if label in seen else label)
        seen.add(label)
    ax.set_xlim(-span, span)
    ax.set_ylim(-span, span)
    ax.set_xlabel("fitted world: flexible − strict (dialogue reward)")
    ax.set_ylabel("source world: flexible − strict (dialogue reward)")
    b = result.spec.budget
    ax.set_title(f"Does the fitted world rank the controls right? ({len(result.rows)} designs, "
                 f"{b.runs} runs)\ngrey: ranked backwards; hollow: never-following dialogues",
                 fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7, frameon=False)
    path = result.folder / FIGURE_FILE
    _save(fig, path)
    plt.close(fig)
    return path
