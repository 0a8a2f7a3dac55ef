"""The compiled training loop: ``FlexHSMQ`` with its episodes run in C (``_cloop``).

The pure-Python learner (``learner.py``) stays the reference and the readable form of
Algorithm 1.  :class:`CompiledLearner` is a ``FlexHSMQ`` whose ``run_episode`` hands the whole
episode (learner, Q, stack, declared world, random stream) to the extension, which gives for
the same seed the same episodes, θ and state spaces, byte for byte
(tests/engine/test_compiled_equal.py).  What it cannot run it leaves to the reference in the
same object: a traced episode (``simulate``) or a scripted policy.

Shared state stays where the reference keeps it: θ in each ``LinearQ.weights`` (a float64
array the C loop writes in place; a sparse θ's defaultdict, which it writes back into after
every call, _cloop_sparse.h), the state spaces in ``StateSpace.unseen`` / ``.switch``
(the loop reports what it adds), the random stream in ``self.u`` (the block of
``rng.random(block)`` and the position in it: the loop refills it exactly where
``RandomStream`` would).  ``_cloop`` is imported only when a compiled learner is made.
"""

from __future__ import annotations

from collections import deque
from typing import Sequence

import numpy as np

from .hierarchy import Environment, Hierarchy
from .learner import (DECISION_LIMIT, GOAL_STATE, INTERRUPTED, NO_ACTION, STEP_LIMIT,
                      TERMINAL_STATE, Episode, FlexHSMQ)
from .qfunction import LinearQ
from .randomness import RandomStream

SPARSE_LIMIT = 2 ** 62  # sparse θ (_cloop_sparse.h): weight indices are int64
# _cloop_core.h's END_* codes, in order
ENDS_BY_CODE = (GOAL_STATE, TERMINAL_STATE, INTERRUPTED, NO_ACTION, STEP_LIMIT, DECISION_LIMIT)


def _module():
    from . import _cloop  # the extension; absent where it was not built

    return _cloop


def available() -> bool:
    """Does the compiled extension import (was it built)?"""
    try:
        _module()
    except ImportError:
        return False
    return True


def unsupported(hierarchy: Hierarchy, env: Environment, *, trace: bool = False) -> str | None:
    """None if ``CompiledLearner`` runs this hierarchy and world exactly as ``FlexHSMQ`` does;
    otherwise why not, in a few words.  Cheap: it builds no table."""
    try:
        return _why_not(hierarchy, env, trace)
    except Exception as error:  # a question, never a failure; the reference runs instead
        return f"not compiled ({type(error).__name__})"


def _why_not(hierarchy: Hierarchy, env: Environment, trace: bool) -> str | None:
    from .compiled_tables import TABLE_LIMIT, table_size

    if trace:
        return "a trace is recorded"
    if not available():
        return "the compiled engine is not built"
    world = _world(env, len(hierarchy.tasks))
    if isinstance(world, str):
        return world
    radices, tasks = world["radices"], hierarchy.tasks
    sources = []
    for task in tasks:
        tests = getattr(task.available, "tests", None)
        plan = getattr(task.reward, "plan", None)
        ends = getattr(task.outcome, "sources", None)
        if tests is None or plan is None or ends is None:
            return "custom hierarchy"
        sources += list(tests) + [" ".join(ends)] + [test for _, test, _ in plan[3]]
        decision = set(task.decision_vars)
        if any(v not in decision for t in task.templates for v in t):
            return "a feature template outside the decision state"
        size = (1 if task.bias else 0) + len(task.actions) * sum(
            int(np.prod([radices[v] for v in t], dtype=object)) for t in task.templates)
        if size >= SPARSE_LIMIT:
            return "more weights than 64-bit indices number"
    if _cyclic(tasks):
        return "a recursive hierarchy"
    preds = [world["success"], world["unresponsive"]]
    effects = list(world["start"]) + [e for a in world["actions"] for e in a]
    for m in range(len(tasks)):
        preds += [when for when, _, _ in world["rules"][m]]
        for when, _, items in world["events"][m]:
            preds.append(when)
            effects += items
    preds += [when for when, _ in effects]
    if any(table is None for _, table in effects):
        return "an effect the compiled loop does not know"
    if any(p is not None and getattr(p, "source", None) is None for p in preds):
        return "a condition without its source"
    sources += [p.source for p in preds if p is not None]
    if any(table_size(s, radices) > TABLE_LIMIT for s in sources):
        return "a condition over too many joint values"
    return None


def _world(env, n_tasks: int) -> dict | str:
    """The world as tables (``DeclaredWorld.loop_tables``), or as a world whose methods the C
    loop calls (``loop_calls``: they are a function of the knowledge base, the draws and the
    world's own state, e.g. the learnt world), or why neither."""
    tables = getattr(env, "loop_tables", None)
    if tables is None:
        return "custom Environment"
    world = tables()
    if not isinstance(world, str):
        return world
    compiler = getattr(env, "compiler", None)
    if not getattr(env, "loop_calls", False) or compiler is None:
        return world
    from .compiled_learnt import declared_tables

    learnt = declared_tables(env)  # its step in C (compiled_learnt.py), or why not
    if not isinstance(learnt, str):
        return learnt
    return {"compiler": compiler, "radices": [len(v) for v in compiler.values], "calls": True,
            "start": [], "actions": [], "events": [[]] * n_tasks, "rules": [[]] * n_tasks,
            "success": None, "unresponsive": None}


def _cyclic(tasks) -> bool:
    """Does a subtask reach itself through its children?"""
    for start in range(len(tasks)):
        todo, seen = deque(c for c in tasks[start].children if c >= 0), set()
        while todo:
            c = todo.popleft()
            if c == start:
                return True
            if c not in seen:
                seen.add(c)
                todo.extend(x for x in tasks[c].children if x >= 0)
    return False


class ArrayStream(RandomStream):
    """``RandomStream`` as a block and a position, so that the C loop can share it: the same
    floats in the same order, a new block of ``rng.random(block)`` when one runs out."""

    def __init__(self, rng: np.random.Generator, block: int = 8192) -> None:
        super().__init__(rng, block)
        self.buf: np.ndarray | None = None
        self.pos = 0

    def __call__(self) -> float:
        if self.buf is None or self.pos >= len(self.buf):
            self.buf, self.pos = self.rng.random(self.block), 0
        self.pos += 1
        return float(self.buf[self.pos - 1])


class ArrayQ(LinearQ):
    """``LinearQ`` whose θ is a float64 array (dense), written in place by the C loop."""

    @property
    def dense(self) -> bool:
        return True

    @classmethod
    def of(cls, q: LinearQ) -> "ArrayQ":
        out = cls.__new__(cls)
        out.__dict__.update(q.__dict__)
        out.weights = np.array(q.weights, dtype=np.float64)
        return out


class CompiledLearner(FlexHSMQ):
    """``FlexHSMQ`` with its training and greedy episodes run by the compiled loop."""

    def __init__(self, hierarchy: Hierarchy, env: Environment, *, flexible: bool, alpha: float,
                 rng: np.random.Generator, max_steps: int, kb_radices: Sequence[int]) -> None:
        super().__init__(hierarchy, env, flexible=flexible, alpha=alpha, rng=rng,
                         max_steps=max_steps, kb_radices=kb_radices)
        reason = unsupported(hierarchy, env)
        if reason is not None:
            raise ValueError(f"the compiled loop cannot run this: {reason}")
        from .compiled_tables import Pack

        self.u = ArrayStream(rng)
        # dense θ: a float64 array shared with C; sparse: the defaultdict, which the loop's
        # hash map (_cloop_sparse.h) writes back into after every call
        self.q = [ArrayQ.of(q) if q.dense else q for q in self.q]
        world = _world(env, len(self.tasks))
        assert not isinstance(world, str)
        compiler = world["compiler"]

        def make(source: str, label: str):
            return compiler.function(f"def _f(kb):\n    return {source}\n", label)
        ints, floats, tables = Pack(world["radices"], make).build(hierarchy, world, self)
        self._cloop = _module().Loop(ints, floats, tables, [q.weights for q in self.q],
                                    float(hierarchy.gamma), float(alpha))
        self._calls = bool(world.get("calls"))
        self._learnt = None
        if world.get("learnt"):  # the learnt world's step in C, or its methods in Python
            from .compiled_learnt import attach

            self._learnt = attach(self._cloop, env, ints, len(self.tasks))
            self._calls = self._learnt is None
        self._kb_bound = self.kb
        if self._calls:  # its methods run in Python, on self.kb
            self._cloop.set_world(env, self.kb)
            replace = getattr(env, "replace_evidence", None)
            if replace is not None:  # the support's evidence, the costliest of its parts
                replace(_evidence)
        self._weights = [q.weights for q in self.q]
        self._synced = [(-1, -1, -1, -1)] * len(self.tasks)

    def reseed(self, rng: np.random.Generator) -> None:
        self.u = ArrayStream(rng)

    # -- keeping the C loop and the reference's state the same -------------------------------
    def _sync_in(self) -> None:
        """Hand the C loop what changed on the Python side (a loaded policy, a reference run)."""
        if self._learnt is not None:
            self._learnt.set_state(_learnt().state_in(self.env))
        if self._calls and self.kb is not self._kb_bound:  # a new knowledge-base list
            self._cloop.set_world(self.env, self.kb)
            self._kb_bound = self.kb
        for m, (qf, space) in enumerate(zip(self.q, self.spaces)):
            if qf.weights is not self._weights[m] and not qf.dense:  # sparse: a dict
                if not isinstance(qf.weights, dict):
                    raise TypeError(f"sparse weights of subtask {m} are not a dict")
                self._cloop.set_weights(m, qf.weights)  # loaded into the loop's map
                self._weights[m] = qf.weights
            elif qf.weights is not self._weights[m]:
                w = qf.weights
                if not (isinstance(w, np.ndarray) and w.dtype == np.float64
                        and w.flags.c_contiguous and w.flags.writeable):
                    w = qf.weights = np.array(list(w) if not hasattr(w, "items") else
                                              _dense(w, qf.size), dtype=np.float64)
                self._cloop.set_weights(m, w)
                self._weights[m] = w
            mark = (id(space.unseen), len(space.unseen), id(space.switch), len(space.switch))
            if mark != self._synced[m]:
                self._cloop.set_states(m, np.fromiter(space.unseen, np.int64),
                                      np.fromiter(space.switch, np.int64))
                self._synced[m] = mark

    def _sync_out(self, state: tuple) -> None:
        buf, pos, self.decisions, self.options, kb, log = state
        if self._learnt is not None:
            _learnt().state_out(self.env, self._learnt.state())
        self.u.buf, self.u.pos = buf, pos
        self.kb[:] = kb
        for i in range(0, len(log), 3):
            space = self.spaces[log[i]]
            (space.switch if log[i + 2] else space.unseen).add(log[i + 1])
        if log:
            self._synced = [(id(s.unseen), len(s.unseen), id(s.switch), len(s.switch))
                            for s in self.spaces]

    def _compiled(self) -> bool:
        return self.policy is None and isinstance(self.u, ArrayStream)

    # -- episodes -----------------------------------------------------------------------------
    def run_episode(self, epsilon: float, *, learn: bool = True, trace=None) -> Episode:
        if trace is not None or not self._compiled():
            try:
                return super().run_episode(epsilon, learn=learn, trace=trace)
            finally:  # the reference changed sparse θ in its dict: the loop reloads it
                self._weights = [None if not q.dense else w for q, w in zip(self.q,
                                                                           self._weights)]
        self.epsilon, self.learn, self.trace = epsilon, learn, None
        self._sync_in()
        u = self.u
        try:
            out, state = self._cloop.run(float(epsilon), bool(learn), u.rng, u.buf, u.pos,
                                         self.decisions, self.options)
        except BaseException:  # a world in Python raised: keep what the run did up to there
            self._sync_out(self._cloop.state())
            raise
        self._sync_out(state)
        reward, steps, success, case1, case2, discounted, end = out
        self.steps = steps
        episode = self._episode = Episode(reward, steps, bool(success), case1, case2,
                                          discounted, ENDS_BY_CODE[end])
        return episode

    def run_episodes(self, epsilons, learn: bool = True) -> dict:
        """Episodes in a row, one per ε of ``epsilons``: per episode, the fields of ``Episode``
        and what train.py reads after it (``state_action_size()``, ``unseen_states()``,
        ``outside_state_actions()``, ``switch_state_actions()``), as arrays; ``end`` a list."""
        eps = np.ascontiguousarray(epsilons, dtype=np.float64).reshape(-1)
        n = len(eps)
        if not self._compiled():
            return _rows([self._reference_row(float(e), learn) for e in eps])
        self.learn, self.trace = learn, None
        self._sync_in()
        floats, ints = np.zeros((n, 2)), np.zeros((n, 9), dtype=np.int64)
        u = self.u
        if n:
            try:
                state = self._cloop.run_many(eps, bool(learn), u.rng, u.buf, u.pos,
                                             self.decisions, self.options,
                                             floats.reshape(-1), ints.reshape(-1))
            except BaseException:
                self._sync_out(self._cloop.state())
                raise
            self._sync_out(state)
            self.epsilon, self.steps = float(eps[-1]), int(ints[-1, 0])
        return {"reward": floats[:, 0].copy(), "discounted_return": floats[:, 1].copy(),
                "steps": ints[:, 0].copy(), "success": ints[:, 1].copy(),
                "case1": ints[:, 2].copy(), "case2": ints[:, 3].copy(),
                "end": [ENDS_BY_CODE[k] for k in ints[:, 4]],
                "state_actions": ints[:, 5].copy(), "unseen_states": ints[:, 6].copy(),
                "outside_state_actions": ints[:, 7].copy(),
                "switch_state_actions": ints[:, 8].copy()}

    def _reference_row(self, epsilon: float, learn: bool) -> dict:
        ep = self.run_episode(epsilon, learn=learn)
        return {"reward": ep.reward, "discounted_return": ep.discounted_return,
                "steps": ep.steps, "success": int(ep.success), "case1": ep.case1,
                "case2": ep.case2, "end": ep.end, "state_actions": self.state_action_size(),
                "unseen_states": self.unseen_states(),
                "outside_state_actions": self.outside_state_actions(),
                "switch_state_actions": self.switch_state_actions()}


def _learnt():
    from . import compiled_learnt

    return compiled_learnt


def _evidence(evidence):
    """``_cloop.Evidence``: world/learnt.py's Evidence (``tables``: per target, its parents
    as (kind, index, stride) and its counts) with ``least`` in C."""
    sources, first, counts, starts = [], [0], [], [0]
    for parents, row in evidence.tables:
        for triple in parents:
            sources += [int(x) for x in triple]
        first.append(len(sources) // 3)
        counts += [int(c) for c in row]
        starts.append(len(counts))
    return _module().Evidence(*(np.asarray(x, dtype=np.int64) for x in
                                (sources or [0, 0, 0], first, counts or [0], starts)))


def _rows(rows: list[dict]) -> dict:
    keys = ("reward", "discounted_return", "steps", "success", "case1", "case2", "end",
            "state_actions", "unseen_states", "outside_state_actions", "switch_state_actions")
    out: dict = {}
    for k in keys:
        values = [r[k] for r in rows]
        out[k] = values if k == "end" else np.asarray(
            values, dtype=np.float64 if k in ("reward", "discounted_return") else np.int64)
    return out


def _dense(weights, size: int) -> list[float]:
    out = [0.0] * size
    for k, v in weights.items():
        out[k] = v
    return out
