"""The world of a declared domain: effects, the simulated user's initiative (events) and G.

:class:`DeclaredWorld` applies the YAML's effects to the knowledge base, lets the simulated user
take the initiative (events), and answers G from the declared rules. ``learnt.py`` and
``human.py`` replace parts of it; ``world.py`` builds it with the engine's hierarchy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from ..engine.hierarchy import KB
from ..domain.model import Domain
from .compile import CompiledEffect, Compiler, fill_template, run_effects

Uniform = Callable[[], float]


@dataclass(frozen=True)
class _Event:
    name: str
    probability: float
    when: Callable[[KB], bool] | None
    effects: tuple[CompiledEffect, ...]


@dataclass(frozen=True)
class _Rule:
    when: Callable[[KB], bool] | None
    target: int
    probability: float


def events_with(domain: Domain, compiler: Compiler, task_index: dict[str, int], flat: bool,
                rates: Sequence[float] | None = None) -> list[list[_Event]]:
    """Per task, the declared events that may run in it, in order; event i with probability
    ``rates[i]`` (None: the declared ones; ``models.fallback: fitted`` gives fitted ones)."""
    out: list[list[_Event]] = [[] for _ in task_index]
    for i, event in enumerate(domain.events):
        p = event.probability if rates is None else float(rates[i])
        compiled = _Event(event.name, p, compiler.predicate(event.when),
                          compiler.effects(event.effects))
        for name, m in task_index.items():
            # a flat learner has no subtasks: the person may act whenever `when` holds
            if flat or event.subtasks is None or name in event.subtasks:
                out[m].append(compiled)
    return out


def rules_with(domain: Domain, compiler: Compiler, task_index: dict[str, int], flat: bool,
               probabilities: Sequence[float] | None = None) -> list[list[_Rule]]:
    """Per task, the declared G rules that apply in it, in order (none for a flat learner);
    rule i with probability ``probabilities[i]`` (None: the declared ones;
    ``models.subtask_fallback: fitted`` gives fitted ones)."""
    out: list[list[_Rule]] = [[] for _ in task_index]
    for i, rule in enumerate(() if flat else domain.transitions):
        p = rule.probability if probabilities is None else float(probabilities[i])
        compiled = _Rule(compiler.predicate(rule.when), task_index[rule.target], p)
        for name, m in task_index.items():
            if rule.sources is None or name in rule.sources:
                out[m].append(compiled)
    return out


class DeclaredWorld:
    """Environment whose dynamics, user initiative and G are all declared in the YAML."""

    # why the compiled loop (engine/compiled.py) does not run this world; None: it does
    uncompiled: str | None = None

    def __init__(self, domain: Domain, compiler: Compiler, task_index: dict[str, int],
                 flat: bool = False) -> None:
        self.domain = domain
        self.compiler = compiler  # its tables, for the compiled loop (engine/compiled.py)
        self.n_vars = len(domain.variables)
        self.names = [v.values for v in domain.variables]
        self.index = dict(compiler.index)
        self._start = compiler.effects(domain.start)
        self._actions = [compiler.effects(a.effects) for a in domain.actions]
        self.says = [a.say for a in domain.actions]
        self._success = compiler.predicate(domain.success)
        self._unresponsive = compiler.predicate(domain.unresponsive)
        self._unresponsive_user = domain.unresponsive_user
        self._unresponsive_act = domain.unresponsive_act
        self.action_names = [a.name for a in domain.actions]
        # per task: (kb index, value) that its getting control writes, or (-1, -1)
        self._focus_slots: list[tuple[int, int]] = [(-1, -1)] * len(task_index)
        if domain.focus_variable is not None:
            var = compiler.index[domain.focus_variable]
            values = compiler.values[var]
            for name, m in task_index.items():
                value = domain.focus_value(name)  # its name, or its focus_values entry
                if value in values:
                    self._focus_slots[m] = (var, values.index(value))
        self._events = events_with(domain, compiler, task_index, flat)
        self._rules = rules_with(domain, compiler, task_index, flat)

    def reset(self, kb: KB, u: Uniform) -> None:
        run_effects(self._start, kb, u)

    def execute(self, action: int, kb: KB, u: Uniform, said: list[str] | None) -> None:
        if said is not None:
            said.append(("system", self.fill(self.says[action], kb) if self.says[action] else "",
                         self.action_names[action]))
        if self._unresponsive is not None and self._unresponsive(kb):
            if said is not None and (self._unresponsive_user or self._unresponsive_act):
                said.append(("user", self.fill(self._unresponsive_user or "", kb),
                             self._unresponsive_act))
            return
        run_effects(self._actions[action], kb, u, said, self.names, self.index)

    def react(self, task: int, kb: KB, u: Uniform, said: list[str] | None) -> None:
        for event in self._events[task]:
            if (event.when is None or event.when(kb)) and u() < event.probability:
                run_effects(event.effects, kb, u, said, self.names, self.index)

    def focus(self, task: int, kb: KB, u: Uniform) -> int:
        for rule in self._rules[task]:
            if rule.target != task and (rule.when is None or rule.when(kb)) and (
                    rule.probability >= 1.0 or u() < rule.probability):
                return rule.target
        return task

    def on_focus(self, task: int, kb: KB) -> None:
        var, value = self._focus_slots[task]
        if var >= 0:
            kb[var] = value

    def focus_slot(self, task: int) -> tuple[int, int]:
        """(kb index, value) ``on_focus(task)`` writes, or (-1, -1)."""
        return self._focus_slots[task]

    def success(self, kb: KB) -> bool:
        return self._success(kb) if self._success is not None else False

    def loop_tables(self) -> dict | str:
        """This world as data for the compiled loop (engine/compiled.py), or why it is not.

        Effects are ``(when, table)`` pairs (``compile.py`` keeps each effect's ``table`` and
        each predicate's ``source``); the rest is the lists the methods above read.
        """
        if type(self) is not DeclaredWorld:  # a subclass acts otherwise
            return self.uncompiled or f"{type(self).__name__}: not compiled"

        def effects(items):
            return [(e.when, getattr(e.apply, "table", None)) for e in items]
        return {
            "compiler": self.compiler, "radices": [len(v) for v in self.names],
            "start": effects(self._start), "actions": [effects(a) for a in self._actions],
            "events": [[(e.when, e.probability, effects(e.effects)) for e in events]
                       for events in self._events],
            "rules": [[(r.when, r.target, r.probability) for r in rules] for rules in self._rules],
            "focus_slots": list(self._focus_slots), "success": self._success,
            "unresponsive": self._unresponsive}

    def fill(self, template: str, kb: KB) -> str:
        return fill_template(template, kb, self.names, self.index)

