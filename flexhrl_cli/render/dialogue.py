"""Simulated interactions in the layout of the paper's Table III, with Fig. 4's stack operations."""

from __future__ import annotations

from rich.table import Table

from ..experiment.simulate import Dialogue, Summary
from .console import escape

SPEAKER = {"system": "Robot", "user": "User"}  # the Agent column of Table V, on every line


def dialogue_table(dialogue: Dialogue, number: int) -> Table:
    outcome = "success" if dialogue.success else "failure"
    table = Table(title=f"dialogue {number}: {outcome}, reward {dialogue.reward:.2f}, "
                  f"{dialogue.steps} primitive steps, flexible transitions: case 1 × "
                  f"{dialogue.case1}, case 2 × {dialogue.case2}", title_justify="left",
                  show_lines=False, expand=False)
    table.add_column("No.", justify="right", style="dim", no_wrap=True)
    table.add_column("Model", style="bold", no_wrap=True)
    table.add_column("State", min_width=24, overflow="fold")
    table.add_column("Action", style="cyan", overflow="fold")
    table.add_column("Description of action  [magenta]⟨stack⟩[/]", min_width=20,
                     overflow="fold")
    for i, row in enumerate(dialogue.rows, 1):
        said = [f"{SPEAKER[who]}: {escape(text)}" if who == "system"
                else f"[italic yellow]{SPEAKER.get(who, 'User')}: {escape(text)}[/]"
                for who, text, _ in row.utterances if text]
        if row.note:
            said.append(f"[dim]{escape(row.note)}[/]")
        if row.operations():
            said.append(f"[magenta]⟨{escape(row.operations())}⟩[/]")
        table.add_row(f"{i:02d}", escape(row.subtask), escape(row.state), escape(row.action),
                      "\n".join(said))
    return table


def conversation_table(dialogue: Dialogue, number: int) -> Table:
    """Table V's layout: agent, dialogue act, utterance, subtask (shown where it changes)."""
    outcome = "success" if dialogue.success else "failure"
    table = Table(title=f"dialogue {number}: {outcome}, reward {dialogue.reward:.2f}, "
                  f"{dialogue.steps} system turns, flexible transitions: case 1 × "
                  f"{dialogue.case1}, case 2 × {dialogue.case2}", title_justify="left")
    table.add_column("Agent", style="bold", no_wrap=True)
    table.add_column("Dialogue Action", style="cyan", overflow="fold")
    table.add_column("Utterance", overflow="fold")
    table.add_column("Subtask", style="magenta", overflow="fold")
    current = ""
    for row in dialogue.rows:
        subtask = ""
        if row.subtask != current and row.action:
            current = subtask = row.subtask
        if row.stack and ("flexible" in row.stack or "interrupt" in row.stack
                          or "case" in row.stack):  # a push that came of an earlier turn
            table.add_row("", "", f"[magenta]⟨{escape(row.stack)}⟩[/]", "")
        for who, text, act in row.utterances:
            agent = SPEAKER.get(who, "User")
            if who == "user" and not text:
                continue
            shown = f"[italic yellow]{escape(text)}[/]" if who == "user" else escape(text)
            table.add_row(agent, escape(act or ""), shown, escape(subtask))
            subtask = ""
        if row.after:  # the transition these turns caused, after them
            table.add_row("", "", f"[magenta]⟨{escape(row.after)}⟩[/]", "")
    return table


def summary_table(summary: Summary, title: str) -> Table:
    table = Table(title=title, title_justify="left")
    table.add_column("dialogues", justify="right")
    table.add_column("success rate", justify="right")
    table.add_column("average reward", justify="right")
    table.add_column("average length", justify="right")
    table.add_column("flexible transitions / dialogue", justify="right")
    table.add_row(str(summary.dialogues), f"{summary.success_rate:.1%}",
                  f"{summary.average_reward:.2f}", f"{summary.average_length:.1f}",
                  f"{summary.flexible_transitions:.2f}")
    return table


def changed_world_line(changes, trained_with) -> str:
    """The one line that says a policy ran in a world changed since its training (``--set``)."""
    trained = ", ".join(trained_with) or "no --set"
    return (f"world changed by --set since training: {', '.join(changes)} "
            f"(the policy was trained with {trained})")
