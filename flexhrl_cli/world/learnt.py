"""A world whose user, T and G come from models fitted to example dialogues (``flexhrl fit``).

After each system act a_sys:

1. the user's act a_usr ~ P(a_usr | a_sys), Witten-Bell bigrams;
2. speech recognition hears it right with probability 1 − error rate, else a uniformly random
   other act, with a confidence from Beta(6,2) or Beta(2,6) written to the confidence variable;
3. every f'_i ~ P(f'_i | parents) from T's compiled tables, its parents read from the state
   *before* the act, a_sys and the recognised act (Algorithm 1, line 7: "update knowledge base").

After each primitive act G's table gives the subtask in focus, m' ~ P(m' | m, f, a).  Sampling
reads numpy-compiled tables (``compiled.npz``); pgmpy is not imported.  Parts the domain
declares (``models: {user: declared, ...}``) keep the YAML's own effects, events and rules.
"""

from __future__ import annotations

from bisect import bisect_right
from contextlib import nullcontext
from pathlib import Path
from typing import Callable

import numpy as np

from ..engine.hierarchy import KB
from ..errors import SpecError
from ..readers import read_json, read_npz
from ..spec.model import Domain
from .compile import Compiler
from .usersim import Recognition, WittenBellBigram
from .world import DeclaredWorld

Uniform = Callable[[], float]
SYSTEM, USER, SUBTASK = "a_sys", "a_usr", "m"


class _Table:
    """One compiled conditional: where each parent's value comes from, and cumulative rows."""

    __slots__ = ("target", "sources", "rows")

    def __init__(self, target: int, sources: list[tuple[int, int]], rows: list[list[float]]):
        self.target = target      # KB index of the variable it predicts (-1 for m')
        self.sources = sources    # (source, stride): source >= 0 a KB index, -1 a_sys, -2 a_usr,
        self.rows = rows          # -3 the subtask m


def _load_tables(domain: Domain, out: Path, manifest: dict, name: str,
                 index: dict[str, int]) -> list[_Table]:
    part = manifest["parts"].get(name)
    if part is None:
        return []
    states = manifest["states"]
    special = {SYSTEM: -1, USER: -2, SUBTASK: -3}
    try:
        with nullcontext(read_npz(out / "compiled.npz", what="fitted models", error=SpecError,
                                  expected=f"run: flexhrl fit {domain.source}")) as data:
            tables = []
            for target in part["targets"]:
                parents = sorted(part["parents"][target])
                table = data[f"{name}/{target}"]
                _check_table(table, parents, states, target, out)
                strides, acc = [], 1
                for p in reversed(parents):
                    strides.append(acc)
                    acc *= len(states[p])
                sources = [(special[p] if p in special else index[p], s)
                           for p, s in zip(parents, reversed(strides))]
                cumulative = np.cumsum(table, axis=1)
                # from the last state of non-zero probability on, exactly 1.0: a draw can
                # neither land past the end nor on a state of probability 0 (as in bayesnet)
                last = table.shape[1] - 1 - np.argmax(table[:, ::-1] > 0, axis=1)
                for r, k in enumerate(last):
                    cumulative[r, k:] = 1.0
                var = target[len("next_"):]
                tables.append(_Table(index.get(var, -1), sources, cumulative.tolist()))
            return tables
    except (OSError, KeyError, ValueError) as exc:
        raise SpecError(f"fitted models are unreadable: {exc}", where=str(out / "compiled.npz"),
                        expected=f"run: flexhrl fit {domain.source}") from None


def _check_table(table: np.ndarray, parents: list[str], states: dict, target: str,
                 out: Path) -> None:
    """A compiled table has one row per parent configuration and sums to 1 in each row."""
    rows = int(np.prod([len(states[p]) for p in parents], dtype=np.int64))
    shape = (rows, len(states[target]))
    if table.shape != shape or (table.size and not np.allclose(table.sum(axis=1), 1.0)):
        raise SpecError(f"fitted table of '{target}' is malformed", where=str(out / "compiled.npz"),
                        found=f"shape {list(table.shape)}",
                        expected=f"shape {list(shape)} with rows summing to 1; run: flexhrl fit")


class LearntWorld(DeclaredWorld):
    """DeclaredWorld with the user, T and G replaced by fitted models where the spec says so."""

    def __init__(self, domain: Domain, compiler: Compiler, task_index: dict[str, int],
                 manifest: dict, flat: bool = False) -> None:
        super().__init__(domain, compiler, task_index, flat)
        spec = domain.models
        assert spec is not None
        out = Path(spec.output)
        self.acts = list(manifest["states"][USER])
        self.user = None
        if spec.user:
            try:
                data = read_json(out / "user.json", what="fitted user model")
                self.user = WittenBellBigram.from_dict(data)
            except (OSError, ValueError, KeyError, TypeError) as exc:
                raise SpecError(f"fitted user model is unreadable: {exc}",
                                where=str(out / "user.json"),
                                expected=f"run: flexhrl fit {domain.source}") from None
        self.confidence = compiler.index.get(spec.confidence, -1) if spec.confidence else -1
        values = compiler.values[self.confidence] if self.confidence >= 0 else ("1.0",)
        self.recognition = Recognition(self.acts, values, spec.error_rate, spec.good, spec.bad)
        self.t_tables = _load_tables(domain, out, manifest, "transitions", compiler.index)
        g = [] if flat else _load_tables(domain, out, manifest, "subtasks", compiler.index)
        self.g_table = g[0] if g else None
        self._texts = _act_texts(domain)
        self._last = (0, 0)
        self._fresh = False

    def execute(self, action: int, kb: KB, u: Uniform, said: list | None) -> None:
        if self.user is None or not self.t_tables:
            super().execute(action, kb, u, said)
            return
        if said is not None:
            said.append(("system", self.fill(self.says[action], kb) if self.says[action] else "",
                         self.action_names[action]))
        act = self.user.sample(action, u)
        heard, confidence = self.recognition.hear(act, u)
        new = []
        for table in self.t_tables:
            row = 0
            for source, stride in table.sources:
                row += (kb[source] if source >= 0 else action if source == -1 else heard) * stride
            cumulative = table.rows[row]
            k = bisect_right(cumulative, u())
            new.append((table.target, k if k < len(cumulative) else len(cumulative) - 1))
        for target, value in new:
            kb[target] = value
        if confidence >= 0 and self.confidence >= 0:
            kb[self.confidence] = confidence
        self._last, self._fresh = (action, heard), True
        if said is not None and act:
            text = self._texts.get(self.acts[act], "")
            said.append(("user", self.fill(text, kb) if text else f"[{self.acts[act]}]",
                         self.acts[act]))

    def react(self, task: int, kb: KB, u: Uniform, said: list | None) -> None:
        if self.user is None:  # the user's initiative is part of the fitted user model
            super().react(task, kb, u, said)

    def focus(self, task: int, kb: KB, u: Uniform) -> int:
        if self.g_table is None:
            return super().focus(task, kb, u)
        if not self._fresh:  # G follows a primitive act of the subtask in focus
            return task
        self._fresh = False
        action, heard = self._last
        row = 0
        for source, stride in self.g_table.sources:
            value = (kb[source] if source >= 0 else action if source == -1 else
                     heard if source == -2 else task)
            row += value * stride
        cumulative = self.g_table.rows[row]
        k = bisect_right(cumulative, u())
        return min(k, len(cumulative) - 1)


def _act_texts(domain: Domain) -> dict[str, str]:
    """A declared utterance for each user act, to show learnt acts as words."""
    texts: dict[str, str] = {}
    effects = [e for a in domain.actions for e in a.effects]
    effects += [e for ev in domain.events for e in ev.effects]
    for effect in effects:
        if effect.act and effect.user and effect.act not in texts:
            texts[effect.act] = effect.user
    if domain.unresponsive_act and domain.unresponsive_user and "{" not in domain.unresponsive_user:
        texts.setdefault(domain.unresponsive_act, domain.unresponsive_user)
    return texts
