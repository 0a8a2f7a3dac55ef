"""What `flexhrl evaluate` prints: one table of estimates with 95 % intervals."""

from __future__ import annotations

from rich.console import Group
from rich.table import Table

from .console import escape


def evaluation_table(data: dict) -> Group:
    table = Table(title=f"{escape(data['domain'])}: {data['dialogues']:,} greedy dialogues, "
                        f"{escape(data['control'])} control, {escape(data['world'])} world, "
                        f"seed {data['seed']}", title_justify="left")
    table.add_column("measure", style="bold")
    table.add_column("estimate", justify="right")
    table.add_column(f"{data['level']:.0%} interval", justify="right")
    table.add_column("method")
    s = data["success"]
    table.add_row("success", f"{s['rate']:.1%}", f"[{s['low']:.1%}, {s['high']:.1%}]",
                  f"Wilson ({s['successes']} of {data['dialogues']})")
    for key, label in (("reward", "dialogue reward"), ("length", "length (primitive steps)"),
                       ("flexible_transitions", "flexible transitions")):
        m = data[key]
        table.add_row(label, f"{m['mean']:.2f}", f"[{m['low']:.2f}, {m['high']:.2f}]",
                      "Student t")
    corpus = data.get("corpus_interval")
    if corpus is not None:
        table.add_row("reward, corpus's chance", f"sd {corpus['sd']:.2f}",
                      f"[{corpus['low']:.2f}, {corpus['high']:.2f}]",
                      f"{corpus['refits']} refitted worlds × {corpus['dialogues']:,} dialogues")
    parts: list = [table, f"policy: {escape(data['policy'])}; domain spec hash "
                          f"{escape(data['spec_hash'])}"]
    if data.get("support") is not None:
        parts.append(support_line(data["support"]))
    if data["min_success"] is not None:
        verdict = "[green]passed[/]" if data["passed"] else "[red]failed[/]"
        parts.append(f"{verdict}: success {s['rate']:.1%} "
                     f"{'≥' if data['passed'] else '<'} --min-success {data['min_success']:.1%}")
    return Group(*parts)


def support_line(support: dict) -> str:
    """The share of a learnt world's steps off the corpus's support (docs/corpus-format.md)."""
    return (f"off the corpus's support: {support['share']:.1%} of {support['steps']:,} steps "
            f"ran the declared world's step")
