"""The hierarchy and its declared world as the flat tables the compiled loop runs (``_cloop``).

Nothing here knows a domain: the world hands over its data (``DeclaredWorld.loop_tables``),
each generated predicate its ``source`` and each effect its ``table``.  A condition becomes a
truth table over the variables it reads, filled by calling the generated Python predicate on
every joint value of them, so the C loop and the reference agree on it by construction.  The
layout (the header, the sections and their row widths) is the one of ``_cloop_core.h``.
"""

from __future__ import annotations

import itertools
import math
import re
from typing import Callable, Sequence

import numpy as np

from .hierarchy import Hierarchy, Task

TABLE_LIMIT = 1 << 22  # entries of one condition's truth table
_KB = re.compile(r"kb\[(\d+)\]")  # generated code reads the knowledge base only so

HEADER = ("n_vars", "n_tasks", "max_steps", "flexible", "block", "start_off", "start_n",
          "unresponsive", "success", "max_actions", "max_templates")
SECTIONS = ("pred", "pvar", "eff", "actions", "event_ix", "event", "rule_ix", "rule", "focus",
            "task", "act", "tmpl", "tvar", "svar", "init", "rrule", "rpos", "radix")
FLOAT_SECTIONS = ("global", "eff", "event", "rule", "task", "rrule")
TASK_FIELDS = ("na", "composite", "bias", "ntmpl", "tmpl", "act", "svar", "nsvar", "init",
               "ninit", "outcome", "rrule", "nrrule", "has_turn", "has_same", "size0", "wsize")
E_SET, E_UNIFORM, E_CHOOSE, E_COPY, E_MOVE, E_BETA = range(6)


# a condition's truth table by (its source, the radices of the variables it reads): a function
# of them alone, so one process (a worker of `compare`, many runs) fills each once
_TRUTH: dict[tuple, bytes] = {}
_TRUTH_LIMIT = 1 << 24  # bytes kept over all of them


class Unsupported(Exception):
    """What the compiled loop cannot run (its message is ``unsupported()``'s reason)."""


def kb_vars(source: str) -> list[int]:
    """The knowledge-base indices a generated expression reads, in increasing order."""
    return sorted({int(x) for x in _KB.findall(source)})


def table_size(source: str, radices: Sequence[int]) -> int:
    return math.prod(radices[v] for v in kb_vars(source))


class Pack:
    """Builds the three arrays (int64 I, float64 D, uint8 B) of one learner."""

    def __init__(self, radices: Sequence[int], make: Callable[[str, str], Callable]) -> None:
        self.radices = list(radices)
        self.make = make  # (source, label) -> a predicate over the knowledge base
        self.ints = {name: [] for name in SECTIONS}
        self.floats = {name: [] for name in FLOAT_SECTIONS}
        self.tables = bytearray()
        self._ids: dict[tuple, int] = {}

    # -- conditions ---------------------------------------------------------------------------
    def predicate(self, fn: Callable | None, source: str | None = None) -> int:
        """The id of a truth table for ``fn`` (a generated predicate); -1 for None."""
        if fn is None and source is None:
            return -1
        source = source if source is not None else getattr(fn, "source", None)
        if source is None:
            raise Unsupported("a condition without its source")
        return self._table(("p", source), kb_vars(source),
                           fn if fn is not None else self.make(source, "guard"), bool)

    def outcome(self, task: Task) -> int:
        sources = getattr(task.outcome, "sources", None)
        if sources is None:
            raise Unsupported("a subtask's end without its sources")
        return self._table(("o", task.index, sources), kb_vars(" ".join(sources)),
                           task.outcome, int)

    def _table(self, key: tuple, variables: list[int], fn: Callable, kind) -> int:
        found = self._ids.get(key)
        if found is not None:
            return found
        radices = [self.radices[v] for v in variables]
        if math.prod(radices) > TABLE_LIMIT:
            raise Unsupported("a condition over too many joint values")
        strides, acc = [], 1
        for r in reversed(radices):
            strides.append(acc)
            acc *= r
        strides.reverse()
        offset = len(self.tables)
        known = (key[1], tuple(variables), tuple(radices)) if key[0] == "p" else None
        if known is not None and known in _TRUTH:
            self.tables += _TRUTH[known]
        else:
            kb = [0] * len(self.radices)
            for values in itertools.product(*(range(r) for r in radices)):  # first var slowest
                for v, x in zip(variables, values):
                    kb[v] = x
                self.tables.append(int(kind(fn(kb))))
            if known is not None and sum(map(len, _TRUTH.values())) < _TRUTH_LIMIT:
                _TRUTH[known] = bytes(self.tables[offset:])
        rows = self.ints["pred"]
        pid = len(rows) // 3
        rows += [len(variables), len(self.ints["pvar"]) // 2, offset]
        for v, s in zip(variables, strides):
            self.ints["pvar"] += [v, s]
        self._ids[key] = pid
        return pid

    # -- effects ------------------------------------------------------------------------------
    def effects(self, items) -> tuple[int, int]:
        """(first record in EFF, number of records) of a list of ``(when, table)`` effects."""
        out = self.ints["eff"]
        first = len(out)
        for when, table in items:
            body = self._effect(table)
            record = [0, self.predicate(when)] + body
            record[0] = len(record)
            out += record
        return first, len(items)

    def _effect(self, table) -> list[int]:
        if table is None:
            raise Unsupported("an effect the compiled loop does not know")
        kind, d = table[0], self.floats["eff"]
        if kind == "set":
            return [E_SET, len(table[1])] + [x for pair in table[1] for x in pair]
        if kind == "uniform":
            body = [E_UNIFORM, len(table[1])]
            for i, choices in table[1]:
                body += [i, len(choices), *choices]
            return body
        if kind in ("choose", "beta"):
            if kind == "choose":
                _, i, steps = table
                bounds, values = [b for b, _ in steps], [j for _, j in steps]
            else:
                _, i, bounds, values = table
            if len(bounds) != len(values):
                raise Unsupported("a distribution of another shape")
            d_first = len(d)
            d += [float(b) for b in bounds]
            return [E_CHOOSE if kind == "choose" else E_BETA, i, len(values), d_first, *values]
        if kind == "copy":
            _, t, key, correct, others, p = table
            d.append(float(p))
            head = [E_COPY, t, key, len(d) - 1, len(correct), *correct]
            n_slots = 1 + max([c for c in correct] + list(others) + [-1]) + 1
            return head + self._slots(len(head), n_slots, lambda s: others.get(s - 1, ()))
        if kind == "move":
            _, t, aims, others_t, p = table
            d.append(float(p))
            head = [E_MOVE, t, len(d) - 1, len(aims), *aims]
            return head + self._slots(len(head), len(aims), lambda s: others_t[s])
        raise Unsupported(f"an effect of kind {kind!r}")

    @staticmethod
    def _slots(head: int, n: int, items: Callable[[int], Sequence[int]]) -> list[int]:
        """Per slot (offset from the record's start, count), then the items: the record starts
        with its length and ``when`` (2), then ``head`` words of the effect."""
        out, tail = [], []
        start = 2 + head + 2 * n
        for s in range(n):
            values = list(items(s))
            out += [start + len(tail), len(values)]
            tail += values
        return out + tail

    # -- the whole learner --------------------------------------------------------------------
    def build(self, hierarchy: Hierarchy, world: dict, learner) -> tuple:
        """(I, D, B) for ``learner`` (a FlexHSMQ over ``hierarchy`` and ``world``)."""
        tasks, ints, floats = hierarchy.tasks, self.ints, self.floats
        start = self.effects(world["start"])
        for effects in world["actions"]:
            ints["actions"] += list(self.effects(effects))
        for key, rows, probabilities in (("event", world["events"], "event"),
                                         ("rule", world["rules"], "rule")):
            ints[key + "_ix"].append(0)
            for m in range(len(tasks)):
                for row in rows[m]:
                    if key == "event":
                        when, p, effects = row
                        ints["event"] += [self.predicate(when), *self.effects(effects)]
                    else:
                        when, target, p = row
                        ints["rule"] += [self.predicate(when), target]
                    floats[probabilities].append(float(p))
                ints[key + "_ix"].append(len(floats[probabilities]))
        for var, value in learner._focus_slots:
            ints["focus"] += [var, value]
        for m, task in enumerate(tasks):
            self._task(m, task, learner)
        ints["radix"] += self.radices
        floats["global"] += [float(hierarchy.gamma), float(learner.alpha)]
        header = [len(self.radices), len(tasks), learner.max_steps, int(learner.flexible),
                  learner.u.block, start[0], start[1], self.predicate(world["unresponsive"]),
                  self.predicate(world["success"]), max(len(t.actions) for t in tasks),
                  max(len(t.templates) for t in tasks)]
        return self._arrays(header)

    def _task(self, m: int, task: Task, learner) -> None:
        ints, floats = self.ints, self.floats
        qf, space = learner.q[m], learner.spaces[m]
        tests = getattr(task.available, "tests", None)
        plan = getattr(task.reward, "plan", None)
        if tests is None or plan is None or len(tests) != len(task.actions):
            raise Unsupported("a subtask whose functions carry no tables (custom hierarchy)")
        step, turns, same, rules = plan
        act_first = len(ints["act"]) // 4
        turn_set = set(turns[0]) if turns else set()
        for a, test in enumerate(tests):
            guard = -1 if test == "True" else self.predicate(None, test)
            ints["act"] += [task.children[a], task.primitives[a], guard, int(a in turn_set)]
        tmpl_first = len(ints["tmpl"]) // 3
        for variables, strides, base in qf.templates:
            ints["tmpl"] += [len(variables), len(ints["tvar"]) // 2, base]
            for v, s in zip(variables, strides):
                ints["tvar"] += [v, s]
        svar_first = len(ints["svar"]) // 2
        for v, s in zip(task.state_vars, task.state_strides):
            ints["svar"] += [v, s]
        init_first = len(ints["init"])
        initial = sorted(int(k) for k in task.initial_states) \
            if task.initial_states is not None else None
        ints["init"] += initial or []
        rrule_first = len(ints["rrule"]) // 3
        for positions, test, value in rules:
            ints["rrule"] += [self.predicate(None, test), len(ints["rpos"]),
                              -1 if positions is None else len(positions)]
            ints["rpos"] += list(positions or ())
            floats["rrule"].append(float(value))
        row = dict(na=len(task.actions), composite=int(learner._composite[m]),
                   bias=int(qf.bias), ntmpl=len(qf.templates), tmpl=tmpl_first, act=act_first,
                   svar=svar_first, nsvar=len(task.state_vars), init=init_first,
                   ninit=-1 if initial is None else len(initial), outcome=self.outcome(task),
                   rrule=rrule_first, nrrule=len(rules), has_turn=int(bool(turns)),
                   has_same=int(same is not None), size0=space.size0, wsize=qf.size)
        ints["task"] += [row[f] for f in TASK_FIELDS]
        pseudo_goal, pseudo_terminal = task.pseudo
        floats["task"] += [float(pseudo_goal), float(pseudo_terminal), float(step),
                           float(turns[1]) if turns else 0.0,
                           float(same) if same is not None else 0.0]

    def _arrays(self, header: list[int]) -> tuple:
        ints = list(header) + [0] * (len(SECTIONS) + len(FLOAT_SECTIONS))
        for k, name in enumerate(SECTIONS):
            ints[len(HEADER) + k] = len(ints)
            ints += self.ints[name]
        floats: list[float] = []
        for k, name in enumerate(FLOAT_SECTIONS):
            ints[len(HEADER) + len(SECTIONS) + k] = len(floats)
            floats += self.floats[name]
        return (np.asarray(ints, dtype=np.int64), np.asarray(floats + [0.0], dtype=np.float64),
                np.frombuffer(bytes(self.tables) + b"\0", dtype=np.uint8))
