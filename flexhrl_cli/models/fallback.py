"""The fallback person's event rates, fitted to the corpus (``models.fallback: fitted``).

Off the corpus's support the fitted world runs the declared world's step: the YAML's person,
with the YAML's events (docs/corpus-format.md, "The support").  Here that person keeps the
author's structure (the events' ``when``, subtasks and effects, the insisting rule) and takes
the events' probabilities from the corpus by maximum likelihood (docs/corpus-format.md, "The
fallback person"):

* **fitted events**: every declared event one of whose effects says a user act (its firing
  shows in the corpus); an event that says nothing keeps its declared probability;
* **replay**: each dialogue is replayed turn by turn.  The state the events see is the turn's
  ``after`` (observed and logged variables), the focus variable at the value of the turn's
  subtask, and the person's own variables (hidden, neither observed nor logged) carried from
  turn to turn: the system act's declared effects (unless the insisting rule holds) and the
  fired events' effects change them; draws inside effects take u = 0;
* **explanations**: the turn's user act is the last act said.  If no event of the subtask can
  say it, no event fired (each event whose ``when`` holds had an opportunity); otherwise one
  event c saying it fired, or an earlier event e and then c (at most ``MAX_FIRINGS``).  Events
  run in declared order: a bookkeeping event (says nothing) runs when its ``when`` holds and
  its probability is at least 0.5; a fired event's ``when`` must be satisfiable with the
  observed variables the explanation's effects set still unknown; the observed variables they
  set must end at the turn's ``after`` (with ``models.fallback_check: changes``, also: every
  observed variable the turn changes that no effect of its system act can set, or any when the
  insisting rule held, must be set by a fired event; the empty explanation included).  An
  event is left out of a turn (neither opportunity
  nor firing) when the system act's own effects, or the insisting rule, can say one of its
  acts: there the corpus cannot tell who spoke, and leaving it out depends on the system act
  only, not on what the person did;
* **EM**: an explanation's weight is the product over its opportunities of p (fired) or 1 − p;
  the counts are the explanations' expected firings and opportunities; the person's own
  variables carry the most probable explanation's values.  M step: the posterior mean under a
  Beta prior with the declared probability as its mean and ``PRIOR_STRENGTH`` opportunities,
  p = (firings + κ p_declared) / (opportunities + κ).  From the declared rates, until no rate
  moves by ``TOLERANCE`` or ``ITERATIONS`` rounds.

With dialogue weights (the latent user model's responsibilities of one kind) the counts are
weighted, which gives each kind its own rates.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from ..domain.conditions import And, Compare, Lookup, Member, Not, Or, VarRef
from ..domain.model import Domain
from ..world.compile import CompiledEffect, Compiler, run_effects
from ..world.fallbackperson import FILE, FORMAT, VERSION
from ..writers.files import write_json_atomic
from .corpus import corpus_variables

PRIOR_STRENGTH = 10.0  # opportunities the declared probability is worth
FEW_FIRINGS = 10.0  # a rate on fewer firings is uncertain by over about 1/sqrt(10) of itself
ITERATIONS = 50
TOLERANCE = 1e-6
MAX_FIRINGS = 2
BOOKKEEPING_RUNS = 0.5  # a bookkeeping event of at least this probability runs in the replay
EXISTS_LIMIT = 4096  # unknown values tried for a `when`; beyond, it counts as satisfiable

__all__ = ["FILE", "PRIOR_STRENGTH", "Replay", "fit_rates", "document", "fit_fallback"]


def _zero() -> float:
    return 0.0


@dataclass(frozen=True)
class _Ev:
    index: int  # its place in the domain's events
    name: str
    declared: float
    when: Any
    effects: tuple[CompiledEffect, ...]
    acts: frozenset[str]  # the user acts its effects may say
    touched: frozenset[int]  # the variables its effects set
    reads: frozenset[int]  # the variables its `when` reads


def _reads(expr: Any, out: set[str]) -> None:
    if isinstance(expr, VarRef):
        out.add(expr.name)
    elif isinstance(expr, Lookup):
        _reads(expr.key, out)
    elif isinstance(expr, Not):
        _reads(expr.item, out)
    elif isinstance(expr, (And, Or)):
        for item in expr.items:
            _reads(item, out)
    elif isinstance(expr, Compare):
        _reads(expr.left, out)
        _reads(expr.right, out)
    elif isinstance(expr, Member):
        _reads(expr.operand, out)
        for option in expr.options:
            _reads(option, out)


def _targets(effect: Any) -> set[str]:
    names = {n for n, _ in getattr(effect, "assignments", ())}
    target = getattr(effect, "target", None)
    if isinstance(target, str):
        names.add(target)
    return names


class Replay:
    """A domain's events and effects, compiled for replaying corpus dialogues."""

    def __init__(self, domain: Domain) -> None:
        c = Compiler(domain)
        self.compiler, self.values = c, c.values
        self.events: list[_Ev] = []
        for i, event in enumerate(domain.events):
            reads: set[str] = set()
            if event.when is not None:
                _reads(event.when.expr, reads)
            touched = set().union(*(_targets(e) for e in event.effects)) if event.effects \
                else set()
            self.events.append(_Ev(i, event.name, float(event.probability),
                                   c.predicate(event.when), c.effects(event.effects),
                                   frozenset(e.act for e in event.effects if e.act),
                                   frozenset(c.index[n] for n in touched),
                                   frozenset(c.index[n] for n in reads if n in c.index)))
        self.fitted = [e.index for e in self.events if e.acts]
        self.by_task = {s.name: [e for e in self.events
                                 if event_in(domain.events[e.index].subtasks, s.name)]
                        for s in domain.subtasks}
        self.corpus_vars = [(c.index[n], n) for n in corpus_variables(domain)]
        self.corpus_ix = frozenset(i for i, _ in self.corpus_vars)
        self.own = [i for i, v in enumerate(domain.variables)
                    if v.hidden and i not in self.corpus_ix]
        self.focus = c.index.get(domain.focus_variable) if domain.focus_variable else None
        self.focus_of = {s.name: domain.focus_value(s.name) for s in domain.subtasks}
        self.start = [0] * len(domain.variables)
        run_effects(c.effects(domain.start), self.start, _zero)
        self.actions = {a.name: c.effects(a.effects) for a in domain.actions}
        self.unresponsive = c.predicate(domain.unresponsive)
        # models.fallback_check: changes: per system act, the observed variables any of its
        # effects may set (a draw's included); a turn's other observed changes need an event
        self.check_changes = domain.models is not None and \
            domain.models.fallback_check == "changes"
        self.may_set = {a.name: frozenset(c.index[n] for e in a.effects for n in _targets(e)
                                          if n in c.index) & self.corpus_ix
                        for a in domain.actions}
        insisting = {domain.unresponsive_act} if domain.unresponsive_act else set()
        # per system act: the events left out (the act's effects or insisting can say theirs)
        self.left_out = {a.name: frozenset(e.index for e in self.events if e.acts & (
            {x.act for x in a.effects if x.act} | insisting)) for a in domain.actions}

    def _kb(self, state: Sequence[tuple[str, str]], own: list[int]) -> list[int]:
        kb = list(self.start)
        values = dict(state)
        for i, name in self.corpus_vars:
            kb[i] = self.values[i].index(values[name])
        for i in self.own:
            kb[i] = own[i]
        return kb

    def _exists(self, ev: _Ev, kb: list[int], unknown: set[int]) -> bool:
        """Whether ``ev``'s `when` holds for some values of the ``unknown`` variables it reads."""
        if ev.when is None:
            return True
        free = sorted(ev.reads & unknown)
        if not free:
            return bool(ev.when(kb))
        sizes = [len(self.values[i]) for i in free]
        total = 1
        for s in sizes:
            total *= s
        if total > EXISTS_LIMIT:
            return True
        trial = list(kb)
        for combo in itertools.product(*(range(s) for s in sizes)):
            for i, v in zip(free, combo):
                trial[i] = v
            if ev.when(trial):
                return True
        return False

    def _walk(self, events: list[_Ev], left: frozenset[int], kb: list[int], fired: tuple,
              rates: Sequence[float], act: str, need: frozenset[int] = frozenset()
              ) -> tuple[float, list, list[int]] | None:
        """One explanation: (weight, [(event, fired)], the state after), or None.  ``need``:
        the observed variables its fired events must set (``models.fallback_check``)."""
        sets = set().union(*(e.touched for e in fired))  # what the fired events' effects set
        if not need <= sets:
            return None
        state = list(kb)
        hits = {e.index for e in fired}
        unknown = sets & self.corpus_ix
        weight, chances, said = 1.0, [], []
        for ev in events:
            if not ev.acts:  # bookkeeping: says nothing, not fitted
                if ev.declared >= BOOKKEEPING_RUNS and (ev.when is None or ev.when(state)):
                    run_effects(ev.effects, state, _zero)
                    unknown -= ev.touched
                continue
            if ev.index in left:
                continue
            if ev.index in hits:
                if not self._exists(ev, state, unknown):
                    return None
                weight *= rates[ev.index]
                chances.append((ev.index, True))
                run_effects(ev.effects, state, _zero, said)
                unknown -= ev.touched
            elif ev.when is None or ev.when(state):
                weight *= 1.0 - rates[ev.index]
                chances.append((ev.index, False))
        if fired:
            acts = [a for _, _, a in said if a]
            if not acts or acts[-1] != act:
                return None
            if any(state[i] != kb[i] for i in sets & self.corpus_ix if i != self.focus):
                return None
        return weight, chances, state

    def _unexplained(self, turn: Any, ignored: bool) -> frozenset[int]:
        """The observed variables ``turn`` changes (not the focus) that no effect of its system
        act can set (any of them, when the person ignored the act)."""
        before, after = dict(turn.before), dict(turn.after)
        changed = frozenset(i for i, name in self.corpus_vars
                            if before[name] != after[name] and i != self.focus)
        return changed if ignored else changed - self.may_set[turn.system_act]

    def dialogue(self, turns: Sequence[Any], rates: Sequence[float], fires: list[float],
                 chances: list[float], weight: float = 1.0,
                 visit: Callable[[Any, list[int]], None] | None = None) -> int:
        """Add one dialogue's expected firings and opportunities (times ``weight``); return the
        turns no explanation fits (they count nothing).  ``visit(turn, state)``, if given, sees
        each turn with the replayed state after it (after its events: the most probable
        explanation's; ``models/rules.py`` counts G's opportunities there)."""
        own = list(self.start)
        unexplained = 0
        for turn in turns:
            before = self._kb(turn.before, own)
            ignored = self.unresponsive is not None and self.unresponsive(before)
            if not ignored:  # the person heard the act: its effects change their variables
                run_effects(self.actions[turn.system_act], before, _zero)
            own = before  # the own variables after the system act
            kb = self._kb(turn.after, own)
            if self.focus is not None:
                kb[self.focus] = self.values[self.focus].index(self.focus_of[turn.subtask])
            events = self.by_task.get(turn.subtask, [])
            left = self.left_out.get(turn.system_act, frozenset())
            act = turn.user_act
            sayers = [e for e in events if e.acts and e.index not in left and act in e.acts]
            options: list[tuple] = [()] if not sayers else []
            for c in sayers:
                options.append((c,))
                if MAX_FIRINGS >= 2:
                    options += [(e, c) for e in events[:events.index(c)]
                                if e.acts and e.index not in left]
            need = self._unexplained(turn, ignored) if self.check_changes else frozenset()
            found = [w for w in (self._walk(events, left, kb, f, rates, act, need)
                                 for f in options)
                     if w is not None and w[0] > 0.0]
            if not found:
                unexplained += 1
                empty = self._walk(events, left, kb, (), rates, act) if sayers else None
                own = empty[2] if empty is not None else kb
            else:
                total = sum(w for w, _, _ in found)
                for w, seen, _ in found:
                    share = weight * w / total
                    for index, hit in seen:
                        chances[index] += share
                        if hit:
                            fires[index] += share
                own = max(found, key=lambda x: x[0])[2]
            if visit is not None:
                visit(turn, own)
        return unexplained


def event_in(subtasks: Sequence[str] | None, name: str) -> bool:
    return subtasks is None or name in subtasks


def _dialogues(turns: Sequence[Any]) -> list[list[Any]]:
    out: list[list[Any]] = []
    last = None
    for turn in turns:
        if turn.dialogue != last:
            out.append([])
            last = turn.dialogue
        out[-1].append(turn)
    return out


def fit_rates(replay: Replay, turns: Sequence[Any], weights: Sequence[float] | None = None
              ) -> dict:
    """EM for the fitted events' rates over the corpus ``turns`` (dialogue d's counts times
    ``weights[d]``): {"rates", "fires", "opportunities", "unexplained", "rounds"}."""
    dialogues = _dialogues(turns)
    weights = [1.0] * len(dialogues) if weights is None else list(weights)
    if len(weights) != len(dialogues):
        raise ValueError("one weight per dialogue expected")
    rates = [e.declared for e in replay.events]
    fires = chances = [0.0] * len(rates)
    unexplained, rounds = 0, 0
    for rounds in range(1, ITERATIONS + 1):
        fires, chances = [0.0] * len(rates), [0.0] * len(rates)
        unexplained = sum(replay.dialogue(d, rates, fires, chances, w)
                          for d, w in zip(dialogues, weights) if w > 0.0)
        new = list(rates)
        for i in replay.fitted:
            p0 = replay.events[i].declared
            new[i] = (fires[i] + PRIOR_STRENGTH * p0) / (chances[i] + PRIOR_STRENGTH)
        moved = max((abs(a - b) for a, b in zip(new, rates)), default=0.0)
        rates = new
        if moved < TOLERANCE:
            break
    return {"rates": rates, "fires": fires, "opportunities": chances,
            "unexplained": unexplained, "rounds": rounds}


def document(replay: Replay, pooled: dict, kinds: Sequence[dict] | None = None,
             kind_weights: Sequence[float] | None = None) -> dict:
    """fallback.json: per event its declared and fitted probability (None: not fitted)."""
    def events(fit: dict) -> list[dict]:
        return [{"index": e.index, "name": e.name, "declared": e.declared,
                 "fitted": bool(e.acts),
                 "probability": round(fit["rates"][e.index], 6) if e.acts else e.declared,
                 "firings": round(fit["fires"][e.index], 4),
                 "opportunities": round(fit["opportunities"][e.index], 4)}
                for e in replay.events]
    doc = {"format": FORMAT, "version": VERSION, "prior_strength": PRIOR_STRENGTH,
           "events": events(pooled), "unexplained_turns": pooled["unexplained"],
           "rounds": pooled["rounds"], "kinds": None}
    if kinds is not None:
        doc["kinds"] = [{"weight": round(float(w), 6), "events": events(k),
                         "unexplained_turns": k["unexplained"], "rounds": k["rounds"]}
                        for w, k in zip(kind_weights or [], kinds)]
    return doc


def few_firings(doc: dict, below: float = FEW_FIRINGS) -> tuple[list[dict], int]:
    """The fitted rates of fallback.json ``doc`` that rest on fewer than ``below`` firings (per
    kind when it has kinds, else pooled), fewest first, and how many fitted rates there are:
    ([{"kind": k (from 1) or None, "index" (in the YAML's events), "name", "firings",
    "opportunities"}], count)."""
    groups = ([(None, doc["events"])] if not doc.get("kinds") else
              [(k + 1, kind["events"]) for k, kind in enumerate(doc["kinds"])])
    rates = [(k, e) for k, events in groups for e in events if e["fitted"]]
    few = [{"kind": k, "index": e["index"], "name": e["name"], "firings": e["firings"],
            "opportunities": e["opportunities"]} for k, e in rates if e["firings"] < below]
    few.sort(key=lambda r: (r["firings"], r["kind"] or 0, r["name"]))
    return few, len(rates)


def fit_fallback(fitting: Any) -> dict:
    """``flexhrl fit``'s part for ``models.fallback: fitted``: fallback.json (pooled rates, and
    per kind when the user model is latent: ``fitting.responsibilities``, dialogues x kinds)."""
    replay = Replay(fitting.domain)
    turns = list(fitting.corpus.turns)
    pooled = fit_rates(replay, turns)
    kinds, weights = None, None
    resp = getattr(fitting, "responsibilities", None)
    if resp is not None:
        kinds = [fit_rates(replay, turns, [float(r) for r in resp[:, k]])
                 for k in range(resp.shape[1])]
        weights = [float(resp[:, k].mean()) for k in range(resp.shape[1])]
    doc = document(replay, pooled, kinds, weights)
    fitting.say(f"fallback person: {len(replay.fitted)} of {len(replay.events)} declared "
                f"events fitted (EM over the turns' firings, Beta prior of {PRIOR_STRENGTH:g} "
                f"opportunities at the declared rate)"
                + (f", per kind of {len(kinds)}" if kinds else ""))
    write_json_atomic(fitting.out / FILE, doc)
    fitting.manifest["parts"]["fallback"] = FILE
    return doc
