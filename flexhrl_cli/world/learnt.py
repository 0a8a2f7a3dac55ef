"""A world whose user, T and G come from models fitted to example dialogues (``flexhrl fit``).

After each system act a_sys:

1. the user's act a_usr ~ P(a_usr | a_sys, the user's previous act) (Witten-Bell, backing off
   to the paper's bigram P(a_usr | a_sys); or the bigram alone, ``models.user: bigram``);
2. speech recognition distorts the value of the response within its act family at the
   declared rate (``models.recognition``; world/usersim.py, ``Recognition``);
3. T changes the state: one joint change drawn given (a_sys, the recognised act, the state
   before), with Witten-Bell backoff to a Bayesian network drawn in order (world/change.py),
   the confidence variable and the logged counters included (Algorithm 1, line 7: "update
   knowledge base").

After each primitive act G's table gives the subtask in focus, m' ~ P(m' | m, f, a).  Sampling
reads numpy tables (``compiled.npz``); pgmpy is not imported.  Parts the domain declares
(``models: {user: declared, ...}``) keep the YAML's own effects, events and rules.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..engine.hierarchy import KB
from ..errors import SpecError
from ..domain.model import Domain
from .change import ChangeModel, JointSampler, NetworkSampler
from .compile import Compiler
from .stateuser import StateUser, load_user_model
from .usersim import Recognition
from .declared import DeclaredWorld

Uniform = Callable[[], float]
SYSTEM, USER, SUBTASK = "a_sys", "a_usr", "m"
_KIND = {SYSTEM: 1, USER: 2, SUBTASK: 3}


@dataclass(frozen=True)
class FittedModels:
    """The fitted models' contents, read once: all a LearntWorld needs, with no file access.

    ``compare`` reads them in the driver and ships them with each task, so workers (Ray on
    another machine) never open the driver's paths.
    """

    manifest: dict
    user: dict | None  # the Witten-Bell bigrams of user.json, when the user is fitted
    arrays: dict[str, np.ndarray]  # compiled.npz: "part/target" -> conditional table


def _network(data, manifest: dict, name: str, index: dict[str, int],
             out: Path) -> NetworkSampler | None:
    """The compiled tables of network ``name``, in its targets' order, for ancestral sampling."""
    part = manifest["parts"].get(name)
    if part is None:
        return None
    states = manifest["states"]
    order = {t: j for j, t in enumerate(part["targets"])}
    tables, writes = [], []
    for target in part["targets"]:
        parents = sorted(part["parents"][target])
        table = np.asarray(data[f"{name}/{target}"], dtype=np.float64)
        _check_table(table, parents, states, target, out)
        strides, acc = [], 1
        for p in reversed(parents):
            strides.append(acc)
            acc *= len(states[p])
        if table.shape[0] != acc:
            raise ValueError(f"{name}/{target} has {table.shape[0]} rows, expected {acc}")
        sources = []
        for p, stride in zip(parents, reversed(strides)):
            if p in _KIND:
                sources.append((_KIND[p], 0, stride))
            elif p in order:
                if order[p] >= order[target]:
                    raise ValueError(f"{name}/{target}: parent {p} is not an earlier target")
                sources.append((4, order[p], stride))
            else:
                sources.append((0, index[p], stride))
        cumulative = np.cumsum(table, axis=1)
        # from the last state of non-zero probability on, exactly 1.0: a draw can
        # neither land past the end nor on a state of probability 0 (as in bayesnet)
        last = table.shape[1] - 1 - np.argmax(table[:, ::-1] > 0, axis=1)
        for r, k in enumerate(last):
            cumulative[r, k:] = 1.0
        tables.append((sources, cumulative.tolist()))
        var = target[len("next_"):]
        writes.append(index.get(var, -1))
    return NetworkSampler(writes, tables)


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
                 fitted: FittedModels, flat: bool = False) -> None:
        super().__init__(domain, compiler, task_index, flat)
        spec = domain.models
        assert spec is not None
        self.acts = list(fitted.manifest["states"][USER])
        self.user = None
        if spec.user and fitted.user is not None:
            try:
                self.user = load_user_model(fitted.user)
                if isinstance(self.user, StateUser):
                    self.user.bind(compiler.index, compiler.values)
            except (ValueError, KeyError, TypeError) as exc:
                raise SpecError(f"fitted user model is unreadable: {exc}",
                                where=str(Path(spec.output) / "user.json"),
                                expected=f"run: flexhrl fit {domain.source}") from None
        self.confidence = compiler.index.get(spec.confidence, -1) if spec.confidence else -1
        values = compiler.values[self.confidence] if self.confidence >= 0 else ("1.0",)
        try:
            self.recognition = Recognition(self.acts, values, spec.families, spec.good, spec.bad)
        except ValueError as exc:
            raise SpecError(str(exc), where=f"{domain.source} models.recognition.families",
                            expected="the user acts of the domain's effects and events") from None
        self.t = None
        self.g = None
        try:
            data, manifest, out = fitted.arrays, fitted.manifest, Path(spec.output)
            if spec.transitions and "change" in manifest["parts"]:
                inputs = manifest["parts"]["change"]["inputs"]
                model = ChangeModel.from_arrays(data)
                network = _network(data, manifest, "transitions", compiler.index, out)
                self.t = JointSampler(model, [compiler.index[v] for v in inputs], network)
            if not flat:
                self.g = _network(data, manifest, "subtasks", compiler.index, out)
        except (KeyError, ValueError) as exc:
            raise SpecError(f"fitted models are unreadable: {exc}", where=str(out / "compiled.npz"),
                            expected=f"run: flexhrl fit {domain.source}") from None
        # system acts the corpus never shows: the fitted T and user have no evidence for them,
        # so they run their declared effects (the YAML's model) instead
        seen = {key[0] for key in self.t.model.levels[-1]} if self.t is not None else None
        self.declared_only = frozenset(range(len(self.action_names))) - seen \
            if seen is not None else frozenset()
        self._texts = _act_texts(domain)
        self._last = (0, 0)
        self._fresh = False
        self._memory = 0  # the user's last spoken act (0: nothing yet)
        self._sees_state = isinstance(self.user, StateUser)
        self._repeats = getattr(self.user, "repeats", frozenset())  # acts the memory skips

    def reset(self, kb: KB, u: Uniform) -> None:
        super().reset(kb, u)
        self._memory = 0

    def execute(self, action: int, kb: KB, u: Uniform, said: list | None) -> None:
        if self.user is None or self.t is None or action in self.declared_only:
            super().execute(action, kb, u, said)
            return
        if said is not None:
            said.append(("system", self.fill(self.says[action], kb) if self.says[action] else "",
                         self.action_names[action]))
        act = (self.user.draw(action, self._memory, u, kb) if self._sees_state else
               self.user.draw(action, self._memory, u))
        if act and act not in self._repeats:
            self._memory = act
        heard, _ = self.recognition.hear(act, u)
        # T draws the confidence variable too: in the corpus's world the effects set it
        self.t.step(kb, action, heard, 0, u)
        self._last, self._fresh = (action, heard), True
        if said is not None and act:
            text = self._texts.get(self.acts[act], "")
            said.append(("user", self.fill(text, kb) if text else f"[{self.acts[act]}]",
                         self.acts[act]))

    def react(self, task: int, kb: KB, u: Uniform, said: list | None) -> None:
        if self.user is None:  # the user's initiative is part of the fitted user model
            super().react(task, kb, u, said)

    def focus(self, task: int, kb: KB, u: Uniform) -> int:
        if self.g is None:
            return super().focus(task, kb, u)
        if not self._fresh:  # G follows a primitive act of the subtask in focus
            return task
        self._fresh = False
        action, heard = self._last
        return self.g.draw(kb, action, heard, task, u)[0]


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
