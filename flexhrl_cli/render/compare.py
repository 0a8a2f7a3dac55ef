"""What `flexhrl compare` shows: one progress bar over all runs, then the results table."""

from __future__ import annotations

from rich.console import Group
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.progress import TimeRemainingColumn
from rich.table import Table

from ..experiment.compare import CompareResult, RunSpec
from .console import err, escape


class CompareProgress:
    """A bar over every (control, run), advancing as each run is written."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(bar_width=24), MofNCompleteColumn(),
            TextColumn("runs  last: {task.fields[last]}"), TimeElapsedColumn(),
            TimeRemainingColumn(), console=err, transient=False)
        self.task = None

    def on_start(self, total: int, kept: int) -> None:
        self.progress.start()
        self.task = self.progress.add_task(self.label, total=total, completed=kept,
                                           last="-" if not kept else f"{kept} kept")

    def on_run(self, spec: RunSpec) -> None:
        if self.task is not None:
            self.progress.update(self.task, advance=1, last=spec.name)

    def stop(self) -> None:
        self.progress.stop()


def _p(test: dict) -> str:
    if test.get("p") is None:
        return "n/a"
    return f"U={test['statistic']:g}, p={test['p']:.3g}" if "zero_method" not in test \
        else f"W={test['statistic']:g}, p={test['p']:.3g}"


def compare_summary(result: CompareResult) -> Group:
    s = result.summary
    config = result.config
    table = Table(title=f"{escape(s['domain'])}: {config.runs} runs × {config.episodes:,} "
                        f"dialogues per control ({config.world} world, seed {config.seed})",
                  title_justify="left")
    table.add_column("control", style="bold")
    table.add_column("final avg reward\n(mean ± std over runs)", justify="right")
    table.add_column("|S×A| initial → final\n(mean over runs)", justify="right")
    table.add_column("dialogues to 95 %\nof final return", justify="right")
    table.add_column("primitive steps\nto 95 %", justify="right")
    for control, c in s["controls"].items():
        fr, sa, reach = c["final_reward"], c["state_actions"], c["reach_95"]
        table.add_row(escape(control), f"{fr['mean']:.2f} ± {fr['std']:.2f}",
                      f"{sa['initial']:,} → {sa['final_mean']:,.0f}",
                      "-" if reach["episode"] is None else f"{reach['episode']:,}",
                      "-" if reach["primitive_steps"] is None
                      else f"{reach['primitive_steps']:,}")
    parts: list = [table]
    growth = s.get("growth_ratio")
    if growth is not None:
        g = "n/a (strict did not grow)" if growth["growth"] is None else f"{growth['growth']:.2f}×"
        f = "n/a" if growth["final"] is None else f"{growth['final']:.3f}×"
        parts.append(f"[bold]growth ratio flexible/strict[/]: {g} of (final − initial) |S×A|, "
                     f"{f} of final |S×A|  (paper, Fig. 5: 29× growth)")
    if s["tests"]:
        tests = Table(title="final reward, pairwise tests over runs (two-sided)",
                      title_justify="left")
        tests.add_column("pair", style="bold")
        tests.add_column("mean difference", justify="right")
        tests.add_column("Mann–Whitney U (unpaired)", justify="right")
        tests.add_column("Wilcoxon signed-rank (paired, zero_method=wilcox)", justify="right")
        for t in s["tests"]:
            tests.add_row(f"{escape(t['a'])} vs {escape(t['b'])}", f"{t['mean_difference']:+.2f}",
                          _p(t["mann_whitney_u"]), _p(t["wilcoxon"]))
        parts.append(tests)
    if result.kept:
        parts.append(f"{len(result.kept)} runs kept from before, {len(result.computed)} trained "
                     "now")
    parts.append("[bold]written[/]: " + ", ".join(escape(str(p)) for p in result.files))
    return Group(*parts)
