"""G's declared rules with probabilities fitted to the corpus (``models.subtask_fallback:
fitted``).

Off G's support (a G parent configuration with fewer than ``models.support.min_count`` corpus
turns), and in the declared steps off the support, the fitted world asks the YAML's G rules
(``transitions:``) where the subtask goes (docs/corpus-format.md, "The support").  Here those
rules keep their structure (``from``, ``when``, target, declared order) and take their
probabilities from the corpus (docs/corpus-format.md, "G's rules off the support"):

* **replay**: each dialogue is replayed as the fallback person's estimator replays it
  (``models/fallback.py``, ``Replay``): the turn's observed and logged variables, the focus
  variable at the turn's subtask, the person's own hidden variables carried through the system
  act's declared effects and the most probable explanation's events.  The person's rates there
  are the fitted pooled ones (``models.fallback: fitted``) or the declared ones;
* **opportunities and firings**: every turn is one G decision.  Its subtask's rules are taken
  in declared order; a rule whose target is another subtask and whose ``when`` holds in the
  replayed state after the turn has an opportunity, and it fired when the turn's
  ``next_subtask`` is its target (then the later rules have none in that turn: the first rule
  that fires decides);
* **estimate**: p = (firings + κ p_declared) / (opportunities + κ), the posterior mean under a
  Beta prior with the declared probability as its mean and κ = ``PRIOR_STRENGTH`` (the
  fallback person's) opportunities; pooled over the corpus (G is the wizard's, not the
  person's).  A rule with no opportunity keeps its declared probability.
"""

from __future__ import annotations

from typing import Any, Sequence

from ..world.fallbackrules import FILE, FORMAT, VERSION
from ..writers.files import write_json_atomic
from .fallback import PRIOR_STRENGTH, Replay, _dialogues

__all__ = ["FILE", "count_rules", "fit_rules", "rules_document"]


class _Rules:
    """The domain's G rules, compiled for the replay: per subtask, (rule index, when, target)."""

    def __init__(self, domain: Any, replay: Replay) -> None:
        c = replay.compiler
        self.declared = [float(r.probability) for r in domain.transitions]
        self.by_task: dict[str, list[tuple[int, Any, str]]] = {}
        for s in domain.subtasks:
            self.by_task[s.name] = [(i, c.predicate(r.when), r.target)
                                    for i, r in enumerate(domain.transitions)
                                    if (r.sources is None or s.name in r.sources)
                                    and r.target != s.name]


def count_rules(domain: Any, turns: Sequence[Any], person_rates: Sequence[float] | None = None,
                replay: Replay | None = None
                ) -> tuple[list[float], list[float], tuple[int, int]]:
    """(firings, opportunities) per declared G rule over the corpus ``turns``, the person's
    events at ``person_rates`` (None: their declared probabilities) in the replay; and (the
    turns whose ``next_subtask`` is another subtask, of them those no rule's firing explains:
    the replay's state says no rule to that subtask could fire)."""
    replay = replay or Replay(domain)
    rules = _Rules(domain, replay)
    rates = list(person_rates) if person_rates is not None else \
        [e.declared for e in replay.events]
    fires = [0.0] * len(rules.declared)
    chances = [0.0] * len(rules.declared)
    moved = [0, 0]  # turns whose next_subtask is another subtask; of them, no rule's firing

    def visit(turn: Any, state: list[int]) -> None:
        jumped = turn.next_subtask != turn.subtask
        moved[0] += jumped
        for i, when, target in rules.by_task.get(turn.subtask, ()):
            if when is not None and not when(state):
                continue
            chances[i] += 1.0
            if turn.next_subtask == target:
                fires[i] += 1.0
                return  # the first rule that fires decides
        moved[1] += jumped

    ignore_f, ignore_c = [0.0] * len(rates), [0.0] * len(rates)
    for dialogue in _dialogues(turns):
        replay.dialogue(dialogue, rates, ignore_f, ignore_c, 1.0, visit)
    return fires, chances, (moved[0], moved[1])


def rules_document(domain: Any, fires: Sequence[float], chances: Sequence[float],
                   person: str, moved: tuple[int, int] = (0, 0)) -> dict:
    """rules.json: per declared G rule its declared and fitted probability."""
    out = []
    for i, rule in enumerate(domain.transitions):
        p0 = float(rule.probability)
        p = (fires[i] + PRIOR_STRENGTH * p0) / (chances[i] + PRIOR_STRENGTH)
        out.append({"index": i, "from": list(rule.sources) if rule.sources is not None else None,
                    "to": rule.target, "declared": p0, "probability": round(p, 6),
                    "firings": fires[i], "opportunities": chances[i]})
    return {"format": FORMAT, "version": VERSION, "prior_strength": PRIOR_STRENGTH,
            "person_rates": person, "moves": moved[0], "moves_unexplained": moved[1],
            "rules": out}


def fit_rules(fitting: Any, person: dict | None) -> dict:
    """``flexhrl fit``'s part for ``models.subtask_fallback: fitted``: rules.json.  ``person``:
    fallback.json's document when the person's rates were fitted (its pooled rates replay the
    person's hidden variables), else None (the declared rates)."""
    domain = fitting.domain
    rates = None
    if person is not None:
        rates = [float(e["probability"]) for e in person["events"]]
    fires, chances, moved = count_rules(domain, list(fitting.corpus.turns), rates)
    doc = rules_document(domain, fires, chances, "fitted" if rates is not None else "declared",
                         moved)
    shown = ", ".join(f"{r['to']} {r['probability']:.3f} ({r['firings']:g} of "
                      f"{r['opportunities']:g})" for r in doc["rules"])
    fitting.say(f"G's rules off the support: {len(doc['rules'])} fitted to the corpus's "
                f"next_subtask (Beta prior of {PRIOR_STRENGTH:g} at the declared probability)"
                + (f": {shown}" if shown else "")
                + (f"; {moved[1]} of the corpus's {moved[0]} subtask changes no rule explains"
                   if moved[1] else ""))
    write_json_atomic(fitting.out / FILE, doc)
    fitting.manifest["parts"]["rules"] = FILE
    return doc
