"""`validate`, `info` and `states` output: the hierarchy as a tree and a Table I-style table."""

from __future__ import annotations

from rich.console import Group
from rich.table import Table
from rich.tree import Tree

from ..domain.model import Domain
from ..world.world import flat_space, subtask_space
from .console import err, escape, out


def hierarchy_tree(domain: Domain) -> Tree:
    """The expanded hierarchy; a template instance shows its template and parameters."""
    instances = {i.name: i for i in domain.instances}

    def label(name: str) -> str:
        if name not in instances:
            return f"[bold]{escape(name)}[/]"
        inst = instances[name]
        given = ", ".join(f"{k}={v}" for k, v in inst.binding)
        return (f"[bold]{escape(name)}[/]  "
                f"[dim](template {escape(inst.template)}: {escape(given)})[/]")

    def add(node: Tree, name: str) -> None:
        sub = domain.subtask(name)
        for action in sub.actions:
            if domain.is_subtask(action):
                add(node.add(label(action)), action)
        prims = [a for a in sub.actions if not domain.is_subtask(a)]
        if prims:
            node.add("[dim]" + escape(", ".join(prims)) + "[/]")

    tree = Tree(f"[bold]{escape(domain.root.name)}[/]  [dim](root)[/]")
    add(tree, domain.root.name)
    return tree


def space_table(domain: Domain) -> Group:
    table = Table(title=f"{escape(domain.name)}: subtasks (Table I)", title_justify="left")
    for col, kw in (("subtask", {"no_wrap": True}), ("variables", {}),
                    ("|A|", {"justify": "right"}), ("full |S×A|", {"justify": "right"}),
                    ("initial |S|", {"justify": "right"}),
                    ("initial |S×A|", {"justify": "right"}), ("Q", {})):
        table.add_column(col, **kw)
    total = 0
    for sub in domain.subtasks:
        states, actions = subtask_space(domain, sub)
        total += states * actions
        sizes = " × ".join(str(len(domain.variable(v).values)) for v in sub.variables)
        initial = domain.initial_states_of(sub.name)
        table.add_row(escape(sub.name), escape(", ".join(sub.variables)), str(actions),
                      f"{sizes} × {actions} = {states * actions:,}",
                      f"{len(initial):,}" if initial is not None else f"{states:,} (all)",
                      f"{initial_space(domain, sub):,}", sub.q.kind)
    table.add_section()
    table.add_row("[bold]total[/]", "", "", f"[bold]{total:,}[/]", "",
                  f"[bold]{initial_total(domain):,}[/]", "")
    fs, fa = flat_space(domain)
    table.add_row("flat MDP", f"all {len(domain.observed_variables)} observed variables",
                  str(fa), f"{fs:,} × {fa} = {fs * fa:,}", "", "", "")
    return Group(table, SPACES_NOTE)


#: The three sizes of a state-action space, one name each (docs/architecture.md, "Three sizes").
SPACES_NOTE = ("full |S×A|: every combination of a subtask's variables' values, times its "
               "actions (Table I); initial |S×A|: the grammar's initial states only, where "
               "learning starts; |S×A| in use (train, compare): the initial one plus the states "
               "a flexible learner added as it acted outside it")


def initial_space(domain: Domain, sub) -> int:
    """|S×A| of one subtask over its initial states (all states without a grammar symbol)."""
    states, actions = subtask_space(domain, sub)
    initial = domain.initial_states_of(sub.name)
    return (len(initial) if initial is not None else states) * actions


def initial_total(domain: Domain) -> int:
    """The initial |S×A|: Σ over the subtasks of their initial states × actions."""
    return sum(initial_space(domain, sub) for sub in domain.subtasks)


def totals(domain: Domain) -> tuple[int, int]:
    """(full hierarchical Σ|S×A|, full flat |S×A|)."""
    total = sum(s * a for s, a in (subtask_space(domain, sub) for sub in domain.subtasks))
    fs, fa = flat_space(domain)
    return total, fs * fa


def print_validation(domain: Domain) -> None:
    total, flat = totals(domain)
    prims = len(domain.actions)
    out.print(f"[green]✓[/] {escape(domain.source)}: domain '{escape(domain.name)}' is valid")
    out.print(f"  {len(domain.variables)} variables ({len(domain.observed_variables)} observed), "
              f"{prims} primitive actions, {len(domain.subtasks)} subtasks, "
              f"{len(domain.events)} user events, {len(domain.transitions)} G rules")
    if domain.grammar_path:
        counts = ", ".join(f"{n} {len(s):,}" for n, s in domain.initial_states)
        out.print(f"  grammar {escape(_relative(domain.grammar_path))}: initial states "
                  f"{escape(counts)}")
    out.print(f"  full |S×A| {total:,} (a flat MDP's: {flat:,}); initial |S×A| "
              f"{initial_total(domain):,} (the initial states learning starts from)")
    for line in template_lines(domain):
        out.print(f"  {escape(line)}")
    for line in silent_events(domain):
        err.print(f"[yellow]warning:[/] {escape(line)}")


def silent_events(domain: Domain) -> list[str]:
    """The events that can never fire: an event is tried only after a primitive step taken
    inside one of its ``subtasks`` (docs/domain-spec.md, Events), and none of those takes one."""
    primitive = {a.name for a in domain.actions}
    stepping = {s.name for s in domain.subtasks if primitive & set(s.actions)}
    lines = []
    for event in domain.events:
        if event.subtasks is not None and not stepping & set(event.subtasks):
            lines.append(f"event '{event.name}' can never fire: events are tried only after a "
                         f"primitive step inside one of their subtasks, and none of "
                         f"{', '.join(event.subtasks)} has a primitive action (list one that "
                         f"does: {', '.join(sorted(stepping))})")
    return lines


def template_lines(domain: Domain) -> list[str]:
    """One line per template instance: what it expanded to."""
    lines = []
    for inst in domain.instances:
        given = ", ".join(f"{k}={v}" for k, v in inst.binding)
        parts = [f"variables {', '.join(inst.variables)}" if inst.variables else "",
                 f"actions {', '.join(inst.actions)}" if inst.actions else "",
                 f"{inst.events} event{'s' * (inst.events != 1)}" if inst.events else "",
                 f"{inst.transitions} G rule{'s' * (inst.transitions != 1)}"
                 if inst.transitions else ""]
        lines.append(f"subtask {inst.name} = template {inst.template}({given}): "
                     + "; ".join(p for p in parts if p))
    return lines


def states_table(domain: Domain, subtask: str | None, limit: int) -> Table:
    table = Table(title="initial state spaces", title_justify="left")
    table.add_column("subtask")
    table.add_column("states", justify="right")
    table.add_column("source")
    for sub in domain.subtasks:
        if subtask is not None and sub.name != subtask:
            continue
        initial = domain.initial_states_of(sub.name)
        states, _ = subtask_space(domain, sub)
        if initial is None:
            table.add_row(escape(sub.name), f"{states:,}", "product of its variables")
        else:
            table.add_row(escape(sub.name), f"{len(initial):,}",
                          f"grammar symbol {escape(sub.initial_symbol or '')}")
    return table


def state_listing(domain: Domain, subtask: str, limit: int) -> Table:
    sub = domain.subtask(subtask)
    initial = domain.initial_states_of(subtask)
    table = Table(title=f"initial states of {escape(subtask)}", title_justify="left")
    table.add_column("#", justify="right")
    table.add_column("state")
    if initial is None:
        import itertools

        values = [domain.variable(v).values for v in sub.variables]
        initial = tuple(itertools.islice(itertools.product(*values), limit))
    for i, state in enumerate(initial[:limit]):
        text = " ∧ ".join(f"{v}({x})" for v, x in zip(sub.variables, state))
        table.add_row(str(i + 1), escape(text))
    return table


def _relative(path: str) -> str:
    import os

    try:
        return os.path.relpath(path)
    except ValueError:
        return path
