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

The support (docs/corpus-format.md, "The support"): the fitted models answer only where the
corpus shows enough.  A step whose user context (a_sys and the user's memory, or the state
variable of ``models.user: state``) or one of T's parent configurations (the network's, with
the step's recognised act and T's draw) has fewer than ``models.support.min_count`` corpus
turns, or whose act the corpus never shows, is the declared world's step: the act's declared
effects (its person and its T), then the declared events and G rules; the user's memory
follows what that person said.  A step on the support whose G parent configuration lacks the
evidence asks the declared G rules (with probabilities fitted to the corpus under
``models.subtask_fallback: fitted``).  ``support_tally`` counts the steps and those off it.
With ``models.initiative: events`` the person's pure initiative acts come from the declared
events after every step on the support instead of the fitted user (world/initiative.py).
"""

from __future__ import annotations

import hashlib
import json
import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..engine import kept
from ..engine.hierarchy import KB
from ..errors import SpecError
from ..domain.model import Domain
from .change import ChangeModel, JointSampler
from .compile import Compiler, run_effects
from .evidence import Evidence, network as _network
from .fallbackperson import fallback_rates
from .fallbackrules import fallback_rules
from .initiative import fitted_step_events, pure_acts, quiet_user
from .latentuser import LatentUser, load_any
from .stateuser import StateUser
from .usersim import Recognition
from .declared import DeclaredWorld, events_with, rules_with
from .declaredperson import act_texts, person_state

Uniform = Callable[[], float]
SYSTEM, USER, SUBTASK = "a_sys", "a_usr", "m"
# what a declared step keeps under models.support.keep_choice when the fitted user drew an act
# of no initiative: the events that say an act do not fire (no user act is named "")
QUIET = ""


@dataclass(frozen=True)
class FittedModels:
    """The fitted models' contents, read once: all a LearntWorld needs, with no file access.

    ``compare`` reads them in the driver and ships them with each task, so workers (Ray on
    another machine) never open the driver's paths.
    """

    manifest: dict
    user: dict | None  # the Witten-Bell bigrams of user.json, when the user is fitted
    arrays: dict[str, np.ndarray]  # compiled.npz: "part/target" -> conditional table
    # fallback.json (models.fallback: fitted): the fallback person's event rates, else None
    fallback: dict | None = None
    # rules.json (models.subtask_fallback: fitted): G's rules' fitted probabilities, else None
    rules: dict | None = None
    # of the above, computed at construction: what engine/kept.py keys a world by
    digest: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not self.digest:
            object.__setattr__(self, "digest", _digest(self.manifest, self.user, self.arrays,
                                                       self.fallback, self.rules))


def _digest(manifest: dict, user: dict | None, arrays: dict[str, np.ndarray],
            fallback: dict | None = None, rules: dict | None = None) -> str:
    """A digest of the fitted models' contents: the JSON documents (the fallback's and the G
    rules' only when there are some: a digest without them is as before) and every array's
    name, type, shape and bytes."""
    h = hashlib.blake2b(digest_size=20)
    docs = [manifest, user] if fallback is None else [manifest, user, fallback]
    if rules is not None:
        docs.append({"rules": rules})
    h.update(json.dumps(docs, sort_keys=True, default=repr).encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"\0{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _content_key(kind: type, domain: Domain, fitted: FittedModels, flat: bool) -> tuple | None:
    """What a learnt world's fitted part is a function of: its class, the domain as loaded
    (its pickled form: YAML, overrides, grammar) and the models' digest; None outside
    ``kept.keeping()`` or for a domain that does not pickle (then nothing is kept)."""
    if not kept.active():
        return None
    try:
        loaded = hashlib.blake2b(pickle.dumps(domain, protocol=5), digest_size=20).hexdigest()
    except (pickle.PicklingError, TypeError, AttributeError):
        return None
    return (kind, loaded, fitted.digest, bool(flat))


class LearntWorld(DeclaredWorld):
    """DeclaredWorld with the user, T and G replaced by fitted models where the spec says so."""

    uncompiled = "learnt world: not compiled yet"
    # its methods are a function of the knowledge base, the draws and its own state: the
    # compiled loop may call them (engine/compiled.py) instead of running tables
    loop_calls = True
    # ... and this class's step is what engine/compiled_learnt.py packs for the loop to run in
    # C (a subclass, which may act otherwise, has its methods called)
    loop_step = True

    # the fitted part: a function of the domain and the models alone, never changed by a step,
    # so runs of one process may share it (engine/kept.py); the rest is each world's own.  (A
    # latent user's current kind lives on `user`, but every reset sets it, from `_kind`.)
    FITTED = ("acts", "user", "confidence", "recognition", "t", "g", "_t_evidence",
              "_g_evidence", "declared_only", "_texts", "_sees_state", "_latent", "_repeats",
              "min_support", "_act_index", "_person", "_bookkeeping",
              "_fallback_events", "_kind_events", "_initiative", "_fallback_rules", "_quiet",
              "_loud", "_insisting", "_pure", "_fitted_events")
    MUTABLE = ("_last", "_fresh", "_memory", "_declared_step", "_steps", "_off", "_kind",
               "_kept")

    def __init__(self, domain: Domain, compiler: Compiler, task_index: dict[str, int],
                 fitted: FittedModels, flat: bool = False) -> None:
        super().__init__(domain, compiler, task_index, flat)
        # the key of this world's fitted part while runs keep parts (engine/kept.py), else None
        self.content_key = _content_key(type(self), domain, fitted, flat)
        part = kept.get("learnt world", self.content_key)
        if part is None:
            self._fit(domain, compiler, task_index, fitted, flat)
            kept.put("learnt world", self.content_key,
                     {name: self.__dict__[name] for name in self.FITTED})
        else:
            self.__dict__.update(part)
        if self._fallback_events is not None:  # off the support, the fitted rates' events
            self._events = self._fallback_events
        if self._fallback_rules is not None:  # ... and G's rules with fitted probabilities
            self._rules = self._fallback_rules
        self._begin()

    def _begin(self) -> None:
        """The world's own state, as at construction: no step taken, nothing said yet."""
        self._last = (0, 0)
        self._fresh = False
        self._memory = 0  # the user's last spoken act (0: nothing yet)
        self._declared_step = False  # this step is the declared world's (off the support)
        self._kept = None  # the initiative act this declared step keeps (models.support.keep_act)
        self._kind = 0  # this dialogue's kind of person (a latent user's; else 0)
        self._steps = 0
        self._off = 0

    def _fit(self, domain: Domain, compiler: Compiler, task_index: dict[str, int],
             fitted: FittedModels, flat: bool) -> None:
        """The fitted part (``FITTED``) from the models' contents."""
        spec = domain.models
        assert spec is not None
        self.acts = list(fitted.manifest["states"][USER])
        self.user = None
        if spec.user and fitted.user is not None:
            try:
                self.user = load_any(fitted.user)
                if isinstance(self.user, (StateUser, LatentUser)):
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
        self._t_evidence: Evidence | None = None
        self._g_evidence: Evidence | None = None
        try:
            data, manifest, out = fitted.arrays, fitted.manifest, Path(spec.output)
            if spec.transitions and "change" in manifest["parts"]:
                inputs = manifest["parts"]["change"]["inputs"]
                model = ChangeModel.from_arrays(data)
                network, self._t_evidence = _network(data, manifest, "transitions",
                                                     compiler.index, out) or (None, None)
                self.t = JointSampler(model, [compiler.index[v] for v in inputs], network)
            if not flat:
                self.g, self._g_evidence = _network(data, manifest, "subtasks", compiler.index,
                                                    out) or (None, None)
        except (KeyError, ValueError) as exc:
            raise SpecError(f"fitted models are unreadable: {exc}", where=str(out / "compiled.npz"),
                            expected=f"run: flexhrl fit {domain.source}") from None
        # system acts the corpus never shows: the fitted T and user have no evidence for them,
        # so they run their declared effects (the YAML's model) instead
        seen = {key[0] for key in self.t.model.levels[-1]} if self.t is not None else None
        self.declared_only = frozenset(range(len(self.action_names))) - seen \
            if seen is not None else frozenset()
        self._texts = act_texts(domain)
        self._sees_state = isinstance(self.user, StateUser) or (
            isinstance(self.user, LatentUser) and self.user.base == "state")
        self._latent = isinstance(self.user, LatentUser)  # its kind drawn per dialogue (reset)
        self._repeats = getattr(self.user, "repeats", frozenset())  # acts the memory skips
        # the support (docs/corpus-format.md): a context with fewer corpus turns runs declared
        self.min_support = spec.min_support
        self._act_index = {name: i for i, name in enumerate(self.acts)}
        # off the support, the fallback person's events: the declared ones with fitted rates
        # (models.fallback: fitted), pooled, or per kind of a latent user (chosen at reset)
        rates = fallback_rates(domain, fitted.fallback)
        self._fallback_events, self._kind_events = None, []
        if rates is not None:
            pooled, kinds = rates
            self._fallback_events = events_with(domain, compiler, task_index, flat, pooled)
            if kinds and self._latent:
                self._kind_events = [events_with(domain, compiler, task_index, flat, r)
                                     for r in kinds]
        # off G's support (and in the declared steps), G's declared rules with probabilities
        # fitted to the corpus (models.subtask_fallback: fitted), else as declared (None)
        probabilities = fallback_rules(domain, fitted.rules)
        self._fallback_rules = None if probabilities is None else rules_with(
            domain, compiler, task_index, flat, probabilities)
        # models.initiative: events: the pure initiative acts come from the declared events
        # after every step on the support (their flags per task); the fitted user draws
        # without them, so the support options below have nothing to keep
        events = spec.initiative == "events" and self.user is not None
        self._pure = pure_acts(domain, self._act_index) if events else frozenset()
        self._fitted_events = fitted_step_events(
            domain, task_index, flat, {self.acts[j] for j in self._pure}) if events else None
        if events:
            self.user = quiet_user(self.user, self._pure, compiler.values)
        keep = not events and self.min_support
        # models.support.keep_act: the user acts a declared event says (the person's initiative),
        # kept when T lacks the evidence for them (None: every such act is undone, as before)
        self._initiative = frozenset(
            self._act_index[e.act] for ev in domain.events for e in ev.effects
            if e.act and e.act in self._act_index) if spec.keep_act and keep else None
        # models.support.keep_choice: ... and an act of no initiative T lacks the evidence for
        # keeps the declared step free of the person's initiative (QUIET), except a repeat
        # (repeat_declared) or a step that starts with the person insisting (insist_declared)
        self._quiet = bool(spec.keep_choice and keep)
        self._loud = self._repeats if spec.repeat_declared and keep else frozenset()
        self._insisting = self._unresponsive if spec.insist_declared and keep else None
        # the declared person's own state (hidden variables the fitted models do not model),
        # kept in step with what the fitted person says, for the declared steps to start from
        self._person, self._bookkeeping = person_state(domain, compiler, task_index, flat,
                                                          self.acts) \
            if self.min_support else ({}, [[] for _ in task_index])

    def replace_evidence(self, make: Callable[[Evidence], Evidence]) -> None:
        """Use ``make(evidence)`` for T's and G's evidence: one that answers ``least`` as the
        given one does, faster (the compiled loop's, engine/compiled.py)."""
        if self._t_evidence is not None:
            self._t_evidence = make(self._t_evidence)
        if self._g_evidence is not None:
            self._g_evidence = make(self._g_evidence)

    def support_tally(self) -> tuple[int, int]:
        """(steps taken, steps taken off the corpus's support) since construction or the last
        :meth:`reset_support_tally`."""
        return self._steps, self._off

    def reset_support_tally(self) -> None:
        self._steps = self._off = 0

    def reset(self, kb: KB, u: Uniform) -> None:
        super().reset(kb, u)
        if self._latent:  # this dialogue's person: one kind, kept to its end
            self.take_kind(self.user.start(u))  # type: ignore[union-attr]
        self._memory = 0
        self._declared_step = self._fresh = False
        self._kept = None

    def take_kind(self, kind: int) -> None:
        """This dialogue's kind of person (a latent user): its model answers, and off the
        support the fallback person's rates of that kind run."""
        self._kind = int(kind)
        self.user.kind = self._kind  # type: ignore[union-attr]
        if self._kind_events:
            self._events = self._kind_events[self._kind]

    def restored(self) -> None:
        """After the plain values of :data:`MUTABLE` were put back (a pickled gym env): what
        follows from them is set again."""
        if self._latent:
            self.take_kind(self._kind)

    def execute(self, action: int, kb: KB, u: Uniform, said: list | None) -> None:
        self._steps += 1
        self._declared_step, self._kept = False, None
        if self.user is None or self.t is None:  # declared by the spec, not for want of data
            super().execute(action, kb, u, said)
            return
        least = self.min_support
        if not least and action in self.declared_only:  # no support rule: as before it, the
            self._off += 1  # act's declared effects alone (no events, G not asked)
            super().execute(action, kb, u, said)
            return
        if said is not None:
            said.append(("system", self.fill(self.says[action], kb) if self.says[action] else "",
                         self.action_names[action]))
        if action in self.declared_only or (least and self.user.evidence(
                action, self._memory, kb) < least):
            self._declare(action, kb, u, said)
            return
        act = (self.user.draw(action, self._memory, u, kb) if self._sees_state else
               self.user.draw(action, self._memory, u))
        heard, _ = self.recognition.hear(act, u)
        before = kb[:] if least and self._t_evidence is not None else None
        # T draws the confidence variable too: in the corpus's world the effects set it
        self.t.step(kb, action, heard, 0, u)
        if before is not None and self._t_evidence.least(  # type: ignore[union-attr]
                before, kb, action, heard, 0) < least:
            kb[:] = before  # T has too little evidence here: the declared step instead
            loud = act in self._loud or (self._insisting is not None and self._insisting(kb))
            self._declare(action, kb, u, said)
            if self._initiative is not None and act in self._initiative:
                self._kept = self.acts[act]  # ... whose person's event says the act drawn
            elif self._quiet and not loud:
                self._kept = QUIET  # ... in which the person takes no initiative
            return
        for i, v in self._person.get(act, ()):
            kb[i] = v
        if act and act not in self._repeats:
            self._memory = act
        self._last, self._fresh = (action, heard), True
        if said is not None and act:
            text = self._texts.get(self.acts[act], "")
            said.append(("user", self.fill(text, kb) if text else f"[{self.acts[act]}]",
                         self.acts[act]))

    def _declare(self, action: int, kb: KB, u: Uniform, said: list | None) -> None:
        """Off the support: the declared world's effects of ``action`` (its person, its T), and
        after them its events and its G; the user's memory follows what its person said."""
        self._off += 1
        self._declared_step, self._fresh = True, True
        heard: list = said if said is not None else []
        start = len(heard)
        if self._unresponsive is not None and self._unresponsive(kb):
            if self._unresponsive_user or self._unresponsive_act:
                heard.append(("user", self.fill(self._unresponsive_user or "", kb),
                              self._unresponsive_act))
        else:
            run_effects(self._actions[action], kb, u, heard, self.names, self.index)
        self._remember(heard, start)

    def _remember(self, said: list, start: int) -> None:
        """The user's memory after the acts said[start:] (by the declared world's person)."""
        for entry in said[start:]:
            act = self._act_index.get(entry[2]) if entry[0] == "user" and entry[2] else None
            if act and act not in self._repeats:
                self._memory = act

    def react(self, task: int, kb: KB, u: Uniform, said: list | None) -> None:
        if self.user is None:  # the user's initiative is part of the fitted user model
            super().react(task, kb, u, said)
        elif not self._declared_step and self._fitted_events is not None:
            self._react_initiative(task, kb, u, said)  # models.initiative: events
        elif not self._declared_step:  # ... but the declared person's bookkeeping runs
            for event in self._bookkeeping[task]:
                if (event.when is None or event.when(kb)) and u() < event.probability:
                    run_effects(event.effects, kb, u)
        else:  # ... except in a declared step, where it is the YAML's
            heard: list = said if said is not None else []
            start = len(heard)
            if self._kept is None:
                super().react(task, kb, u, heard)
            else:
                self._react_kept(task, kb, u, heard)
            self._remember(heard, start)

    def _react_initiative(self, task: int, kb: KB, u: Uniform, said: list | None) -> None:
        """After a step on the support, with models.initiative: events: the bookkeeping events
        and those that say pure initiative acts, in declared order, at this world's rates (the
        kind's); the last pure act said is the act G is asked with, and the memory follows."""
        heard: list = said if said is not None else []
        start = len(heard)
        for event, runs in zip(self._events[task], self._fitted_events[task]):
            if runs and (event.when is None or event.when(kb)) and u() < event.probability:
                run_effects(event.effects, kb, u, heard, self.names, self.index)
        for entry in heard[start:]:
            act = self._act_index.get(entry[2]) if entry[0] == "user" and entry[2] else None
            if act in self._pure:
                self._last = (self._last[0], act)
        self._remember(heard, start)

    def _react_kept(self, task: int, kb: KB, u: Uniform, said: list) -> None:
        """A declared step that keeps the fitted user's act ``_kept`` (models.support.keep_act):
        the first declared event of ``task`` that says it and whose ``when`` holds fires for
        certain; the other events that say an act do not fire (the person's initiative this
        step is the act kept); those that say nothing run as declared.  No event to say it:
        the declared events as declared (the act is lost, as without the option), or, with
        models.support.keep_choice, as for ``QUIET``: no event that says an act fires (the
        fitted user chose no initiative here), those that say nothing run as declared."""
        kept, self._kept = self._kept, None
        events = self._events[task]
        if kept == QUIET or not any((e.when is None or e.when(kb)) and any(
                x.act == kept for x in e.effects) for e in events):
            if self._quiet:  # models.support.keep_choice: no initiative this step
                kept = QUIET
            else:
                DeclaredWorld.react(self, task, kb, u, said)
                return
        for event in events:  # in order, each `when` judged when its turn comes, as declared
            says = [x.act for x in event.effects if x.act]
            if not (event.when is None or event.when(kb)):
                continue
            if kept in says:
                run_effects(event.effects, kb, u, said, self.names, self.index)
                kept = None  # fired once
            elif not says and u() < event.probability:
                run_effects(event.effects, kb, u, said, self.names, self.index)

    def focus(self, task: int, kb: KB, u: Uniform) -> int:
        if self.g is None:
            return super().focus(task, kb, u)
        if not self._fresh:  # G follows a primitive act of the subtask in focus
            return task
        self._fresh = False
        if self._declared_step:
            return super().focus(task, kb, u)
        action, heard = self._last
        if self.min_support and self._g_evidence is not None and self._g_evidence.least(
                kb, kb, action, heard, task) < self.min_support:
            self._off += 1  # G has too little evidence here: the declared rules decide
            return super().focus(task, kb, u)
        return self.g.draw(kb, action, heard, task, u)[0]

