"""A rich progress bar fed by the training callbacks."""

from __future__ import annotations

from collections import deque

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from .console import err


class TrainProgress:
    """Shows episodes done, the mean reward and success of the last 100, and |S×A| growth."""

    may_stop = False  # never stops training: the compiled loop may run episodes in batches

    def __init__(self, label: str, window: int = 100, refresh_every: int = 25) -> None:
        self.label = label
        self.rewards: deque[float] = deque(maxlen=window)
        self.wins: deque[int] = deque(maxlen=window)
        self.refresh_every = refresh_every
        self.progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(bar_width=24), MofNCompleteColumn(),
            TextColumn("reward {task.fields[reward]}  success {task.fields[success]}  "
                       "|S×A| {task.fields[space]}"), TimeElapsedColumn(),
            console=err, transient=False)
        self.task = None
        self._count = 0

    def on_start(self, episodes: int) -> None:
        self.progress.start()
        self.task = self.progress.add_task(self.label, total=episodes, reward="-", success="-",
                                           space="-")

    def on_episode(self, row) -> bool:
        self.rewards.append(row.reward)
        self.wins.append(row.success)
        self._count += 1
        if self._count % self.refresh_every == 0:
            self.progress.update(self.task, completed=self._count,
                                 reward=f"{sum(self.rewards) / len(self.rewards):.1f}",
                                 success=f"{sum(self.wins) / len(self.wins):.0%}",
                                 space=f"{row.state_actions:,}")
        return True

    def on_end(self) -> None:
        if self.task is not None:
            self.progress.update(self.task, completed=self._count)
        self.progress.stop()
