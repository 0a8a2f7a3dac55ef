"""The summary `flexhrl train` prints."""

from __future__ import annotations

from rich.table import Table

from ..experiment.runs import TrainReport
from .console import escape
from .info import totals


def training_summary(report: TrainReport) -> Table:
    result = report.result
    learner = result.learner
    table = Table(title=f"{escape(report.domain.name)}: {result.config.control} control",
                  title_justify="left", show_header=False)
    table.add_column("what", style="bold")
    table.add_column("value")
    rate = result.primitive_steps / result.seconds if result.seconds else 0.0
    world = result.config.world
    table.add_row("world", world + (f" (models fitted first: {report.fitted})"
                                    if report.fitted else ""))
    init = report.init
    if init:
        table.add_row("continued from", f"{escape(init['path'])} ({init['episodes']:,} dialogues, "
                      f"seed {init['seed']})")
    table.add_row("training", f"{len(result.curve):,} dialogues, {result.primitive_steps:,} "
                  f"primitive steps in {result.seconds:.1f} s ({rate:,.0f} steps/s)")
    table.add_row("branching", f"{learner.branching_factor():.2f} actions available per decision "
                  "on average")
    table.add_row("|S×A|", f"initial {report.initial_state_actions:,} → in use "
                  f"{learner.state_action_size():,} ({learner.unseen_states():,} unseen states "
                  f"{'added' if learner.flexible else 'met, not added (static spaces)'}); "
                  f"full {totals(report.domain)[0]:,}")
    if report.evaluation is not None:
        ev = report.evaluation
        table.add_row("greedy policy", f"{ev.success_rate:.1%} success over {ev.dialogues} "
                      f"dialogues, average reward {ev.average_reward:.2f}, average length "
                      f"{ev.average_length:.1f} steps, {ev.flexible_transitions:.2f} flexible "
                      "transitions per dialogue")
    table.add_row("written", "\n".join(escape(str(p)) for p in report.files))
    return table
