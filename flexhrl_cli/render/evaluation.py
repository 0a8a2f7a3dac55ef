"""What `flexhrl evaluate` prints: a table of estimates with 95 % intervals per policy, and
with ``--against`` the first policy's lead over the second."""

from __future__ import annotations

from rich.console import Group
from rich.table import Table

from .console import escape


def evaluation_table(data: dict) -> Group:
    parts: list = [_table(data, data)]
    if data.get("against") is not None:
        parts += [_table({**data, **data["against"], "min_success": None}, data),
                  lead_line(data)]
    return Group(*parts)


def lead_line(data: dict) -> Group:
    """``--against``: the first policy's lead over the other, its intervals, and the verdict."""
    lead, first, other = data["lead"], data["control"], data["against"]["control"]
    names = ((escape(first), escape(other)) if first != other else
             (escape(data["policy"]), escape(data["against"]["policy"])))
    table = Table(title=f"the lead of {names[0]} over {names[1]} (reward per dialogue)",
                  title_justify="left")
    _columns(table, data["level"])
    table.add_row("lead", f"{lead['mean']:+.2f}", f"[{lead['low']:.2f}, {lead['high']:.2f}]",
                  "Welch t over the dialogues")
    corpus, judged = lead.get("corpus_interval"), lead["judged"]
    if corpus is not None:
        _corpus_row(table, "lead, corpus's chance", corpus)
        table.add_row("lead, both chances", "", f"[{judged['low']:.2f}, {judged['high']:.2f}]",
                      "√(corpus sd² + dialogues' se²)")
    where = f"beyond the chance of {judged['by']}"
    verdict = {"policy": f"[green]{names[0]} is ahead[/], {where}",
               "against": f"[green]{names[1]} is ahead[/], {where}",
               "unsettled": f"[yellow]neither is ahead[/] {where}" + (
                   ": this corpus cannot tell them apart" if corpus is not None
                   else ": run more dialogues")}[lead["verdict"]]
    if corpus is None and data["world"] == "learnt":
        verdict += ("; the corpus's own chance is not in it: add --bootstrap 20 "
                    "(docs/evaluation-format.md)")
    return Group(table, verdict)


def _columns(table: Table, level: float) -> None:
    table.add_column("measure", style="bold")
    table.add_column("estimate", justify="right")
    table.add_column(f"{level:.0%} interval", justify="right")
    table.add_column("method")


def _corpus_row(table: Table, label: str, corpus: dict) -> None:
    """A corpus interval's row (docs/evaluation-format.md, ``corpus_interval``)."""
    table.add_row(label, f"sd {corpus['sd']:.2f}", f"[{corpus['low']:.2f}, {corpus['high']:.2f}]",
                  f"{corpus['refits']} refitted worlds × {corpus['dialogues']:,} dialogues")


def _table(data: dict, run: dict) -> Group:
    """One policy's table: ``data`` its fields, ``run`` the evaluation's (domain, world, seed)."""
    table = Table(title=f"{escape(run['domain'])}: {run['dialogues']:,} greedy dialogues, "
                        f"{escape(data['control'])} control, {escape(run['world'])} world, "
                        f"seed {run['seed']}", title_justify="left")
    _columns(table, data["level"])
    s = data["success"]
    table.add_row("success", f"{s['rate']:.1%}", f"[{s['low']:.1%}, {s['high']:.1%}]",
                  f"Wilson ({s['successes']} of {data['dialogues']})")
    for key, label in (("reward", "dialogue reward"), ("length", "length (primitive steps)"),
                       ("flexible_transitions", "flexible transitions")):
        m = data[key]
        table.add_row(label, f"{m['mean']:.2f}", f"[{m['low']:.2f}, {m['high']:.2f}]",
                      "Student t")
    if data.get("corpus_interval") is not None:
        _corpus_row(table, "reward, corpus's chance", data["corpus_interval"])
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
