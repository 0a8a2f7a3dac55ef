"""The simulated world of a declared domain, and the engine's view of its hierarchy.

:func:`build` turns a validated :class:`Domain` into the engine's :class:`Hierarchy` (tasks with
compiled preconditions, end conditions and rewards) and a :class:`DeclaredWorld` that applies
effects, lets the simulated user take the initiative (events) and answers G from declared rules.
"""

from __future__ import annotations

from typing import Callable, Sequence

from ..engine.hierarchy import KB, Hierarchy, Task
from ..domain.conditions import Condition
from ..domain.model import Domain, QSpec, Subtask
from .compile import Compiler
from .declared import DeclaredWorld
from .learnt import FittedModels, LearntWorld


def build(domain: Domain, *, learnt: bool = False, fitted: FittedModels | None = None
          ) -> tuple[Hierarchy, DeclaredWorld, Compiler]:
    """Compile a domain into the engine's hierarchy and its simulated world.

    ``learnt``: the user, T and G come from the models `flexhrl fit` wrote (world/learnt.py),
    whose contents ``fitted`` holds (``models.fit.read_fitted``): the world opens no file.
    """
    compiler = Compiler(domain)
    task_index = {s.name: i for i, s in enumerate(domain.subtasks)}
    action_index = {a.name: i for i, a in enumerate(domain.actions)}
    tasks = [_task(i, s, domain, compiler, task_index, action_index)
             for i, s in enumerate(domain.subtasks)]
    if learnt:
        world: DeclaredWorld = LearntWorld(domain, compiler, task_index, _needed(fitted))
    else:
        world = DeclaredWorld(domain, compiler, task_index)
    return Hierarchy(tasks, domain.discount), world, compiler


def build_flat(domain: Domain, *, learnt: bool = False, fitted: FittedModels | None = None
               ) -> tuple[Hierarchy, DeclaredWorld, Compiler]:
    """One flat MDP derived from any hierarchy: all observed variables, all primitive actions.

    Its preconditions are the actions' own, its end and rewards the root's (the root's goal and
    terminal rewards are the flat learner's own), and Q is tabular: the classic baseline.
    """
    compiler = Compiler(domain)
    root = domain.root
    flat = Subtask(name="flat", variables=tuple(v.name for v in domain.observed_variables),
                   actions=tuple(a.name for a in domain.actions),
                   q=QSpec("tabular", (tuple(v.name for v in domain.observed_variables),),
                           bias=False),
                   goal=root.goal, terminal=root.terminal, rewards=root.rewards)
    task = _task(0, flat, domain, compiler, {"flat": 0},
                 {a.name: i for i, a in enumerate(domain.actions)})
    if learnt:
        world: DeclaredWorld = LearntWorld(domain, compiler, {"flat": 0}, _needed(fitted),
                                           flat=True)
    else:
        world = DeclaredWorld(domain, compiler, {"flat": 0}, flat=True)
    return Hierarchy([task], domain.discount), world, compiler


def _needed(fitted: FittedModels | None) -> FittedModels:
    if fitted is None:  # a programming error: the caller reads the models (models.fit)
        raise ValueError("the learnt world needs its fitted models: models.fit.read_fitted")
    return fitted


def kb_radices(domain: Domain) -> list[int]:
    return [len(v.values) for v in domain.variables]


def _task(i: int, sub: Subtask, domain: Domain, compiler: Compiler, task_index: dict[str, int],
          action_index: dict[str, int]) -> Task:
    idx = compiler.index
    state_vars = tuple(idx[v] for v in sub.variables)
    children = tuple(task_index.get(a, -1) for a in sub.actions)
    primitives = tuple(action_index.get(a, -1) for a in sub.actions)
    guards: list[list[Condition | None]] = []
    for name in sub.actions:
        if name in task_index:
            child = domain.subtask(name)
            guards.append([child.precondition, child.goal, child.terminal])
        else:
            guards.append([domain.action(name).precondition])
    decision = set(state_vars)
    for conds in guards:
        for c in conds:
            if c is not None:
                decision |= {idx[v] for v in c.variables()}
    task = Task(
        index=i, name=sub.name, state_vars=state_vars,
        radices=tuple(len(domain.variables[v].values) for v in state_vars),
        actions=sub.actions, children=children, primitives=primitives,
        available=_available(compiler, sub, guards, children),
        decision_vars=tuple(sorted(decision)),
        outcome=_outcome(compiler, sub),
        reward=_reward(compiler, sub),
        pseudo=(sub.rewards.goal, sub.rewards.terminal),
        templates=tuple(tuple(idx[v] for v in t) for t in sub.q.templates),
        bias=sub.q.bias, kind=sub.q.kind,
    )
    initial = domain.initial_states_of(sub.name)
    if initial is not None:
        task.initial_states = frozenset(
            sum(domain.variables[v].values.index(x) * s
                for v, x, s in zip(state_vars, values, task.state_strides))
            for values in initial)
    return task


def _available(compiler: Compiler, sub: Subtask, guards, children) -> Callable[[KB], tuple]:
    lines, tests = ["def _f(kb):", "    out = []"], []
    for pos, conds in enumerate(guards):
        parts = []
        pre = conds[0]
        if pre is not None and compiler.predicate(pre) is not None:
            parts.append(compiler.source(pre))
        if children[pos] >= 0:  # a child may not be invoked in its own terminal or goal state
            for end in conds[1:]:
                if end is not None:
                    parts.append(f"(not {compiler.source(end)})")
        test = " and ".join(parts) or "True"
        tests.append(test)
        lines.append(f"    if {test}: out.append({pos})")
    lines.append("    return tuple(out)")
    f = compiler.function("\n".join(lines) + "\n", f"preconditions of {sub.name}")
    f.tests = tuple(tests)  # per action: what engine/compiled.py tabulates
    return f


def _outcome(compiler: Compiler, sub: Subtask) -> Callable[[KB], int]:
    goal = compiler.source(sub.goal) if sub.goal is not None else "False"
    terminal = compiler.source(sub.terminal) if sub.terminal is not None else "False"
    code = f"def _f(kb):\n    return 2 if {goal} else (1 if {terminal} else 0)\n"
    f = compiler.function(code, f"end of {sub.name}")
    f.sources = (goal, terminal)
    return f


def _reward(compiler: Compiler, sub: Subtask) -> Callable[[int, bool, int, KB], float]:
    rw = sub.rewards
    lines = ["def _f(a, same, outcome, kb):", f"    r = {rw.step!r}"]
    # the same sum as data (engine/compiled.py): step, (turn actions, turn), same_state, rules
    plan: list = [rw.step, None, None, []]
    if rw.turn:  # a cost per system turn: the subtask's primitive actions, not its children
        turns = tuple(p for p, name in enumerate(sub.actions)
                      if not compiler.domain.is_subtask(name))
        lines.append(f"    if a in {turns!r}: r += {rw.turn!r}")
        plan[1] = (turns, rw.turn)
    if rw.same_state:
        lines.append(f"    if same: r += {rw.same_state!r}")
        plan[2] = rw.same_state
    for rule in rw.rules:
        test = compiler.source(rule.when)
        positions = None if rule.actions is None else tuple(
            p for p, name in enumerate(sub.actions) if name in rule.actions)
        plan[3].append((positions, test, rule.value))
        if positions is not None:
            test = f"a in {positions!r} and {test}"
        lines.append(f"    if {test}: r += {rule.value!r}")
    lines.append("    return r")
    f = compiler.function("\n".join(lines) + "\n", f"rewards of {sub.name}")
    f.plan = (plan[0], plan[1], plan[2], tuple(plan[3]))
    return f


def describe_state(domain: Domain, variables: Sequence[str], kb: KB) -> str:
    """``passengerLoc(R) ∧ taxiLoc(0,3)``: a subtask's state in the paper's notation."""
    index = {v.name: i for i, v in enumerate(domain.variables)}
    return " ∧ ".join(f"{v}({domain.variables[index[v]].values[kb[index[v]]]})"
                      for v in variables)


def subtask_space(domain: Domain, sub: Subtask) -> tuple[int, int]:
    """(|S^m| over the full product of its variables, |A^m|)."""
    states = 1
    for v in sub.variables:
        states *= len(domain.variable(v).values)
    return states, len(sub.actions)


def flat_space(domain: Domain) -> tuple[int, int]:
    """(|S|, |A|) of one flat MDP over every observed variable and every primitive action."""
    states = 1
    for v in domain.observed_variables:
        states *= len(v.values)
    return states, len(domain.actions)
