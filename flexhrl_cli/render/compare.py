"""What `flexhrl compare` shows: one progress bar over all runs, then the results table."""

from __future__ import annotations

from rich.console import Group
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.progress import TimeRemainingColumn
from rich.table import Table

from ..experiment.compare import CompareResult
from ..experiment.comparison import RunSpec
from .console import err, escape


class CompareProgress:
    """One bar over every training dialogue of every run (with an ETA), and a line per run in
    progress; fed by ``compare``'s ``on_start``, ``on_progress`` and ``on_run``."""

    def __init__(self, label: str, episodes: int) -> None:
        self.label, self.episodes = label, episodes
        self.progress = Progress(
            TextColumn("{task.description}"), BarColumn(bar_width=24), MofNCompleteColumn(),
            TextColumn("{task.fields[unit]}"), TimeElapsedColumn(), TimeRemainingColumn(),
            console=err, transient=False)
        self.task = None
        self.total = self.finished = 0
        self.running: dict[str, int] = {}  # run name -> its rich task
        self.done: dict[str, int] = {}  # run name -> dialogues done

    def _runs(self) -> str:
        return f"dialogues  runs {self.finished}/{self.total}"

    def on_start(self, total: int, kept: int) -> None:
        self.total, self.finished = total, kept
        self.progress.start()
        self.task = self.progress.add_task(f"[bold]{escape(self.label)}", total=total *
                                           self.episodes, completed=kept * self.episodes,
                                           unit=self._runs())

    def _update(self) -> None:
        if self.task is not None:
            self.progress.update(self.task, completed=self.finished * self.episodes +
                                 sum(self.done.values()), unit=self._runs())

    def on_progress(self, done: dict[str, int]) -> None:
        for name, count in done.items():
            if not count and name not in self.running:
                continue  # queued, not started: no line yet
            if name not in self.running:
                self.running[name] = self.progress.add_task(f"  {escape(name)}",
                                                            total=self.episodes, unit="")
            self.done[name] = count
            self.progress.update(self.running[name], completed=count)
        self._update()

    def on_run(self, spec: RunSpec) -> None:
        self.finished += 1
        self.done.pop(spec.name, None)
        task = self.running.pop(spec.name, None)
        if task is not None:
            self.progress.remove_task(task)
        self._update()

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
    table.add_column("|S×A| initial → in use\n(mean over runs)", justify="right")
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
        parts.append(f"[bold]growth ratio flexible/strict[/]: {g} of the growth (|S×A| in use "
                     f"− initial |S×A|), {f} of the |S×A| in use at the end  (paper, Fig. 5: "
                     "29× growth)")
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
    for warning in s.get("warnings", ()):
        parts.append(f"[yellow]warning[/]: {escape(warning)}")
    if result.kept:
        parts.append(f"{len(result.kept)} runs kept from before, {len(result.computed)} trained "
                     "now")
    parts.append("[bold]written[/]: " + ", ".join(escape(str(p)) for p in result.files))
    return Group(*parts)
