"""G's declared rules with probabilities fitted to the corpus (``models.subtask_fallback:
fitted``, models/rules.py): the counts by hand on a tiny corpus, then end to end on the quiz
(the spec key, ``flexhrl fit``'s rules.json, the learnt world asking the fitted rules off G's
support, the compiled loop identical to the reference, bad files and values)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.domain import load_domain
from flexhrl_cli.models.corpus_format import Turn
from flexhrl_cli.models.fallback import PRIOR_STRENGTH
from flexhrl_cli.models.rules import count_rules, rules_document

TINY = """\
format: 1
name: tinyg
discount: 0.9
variables:
  hotel: [todo, done]
  cab: [todo, done]
  wants: {values: [none, ride], hidden: true}
start:
  - set: {hotel: todo, cab: todo, wants: none}
actions:
  book: {effects: [{set: {hotel: done}}]}
  wait: {effects: [{set: {hotel: todo}}]}
  call: {effects: [{set: {cab: done}}]}
subtasks:
  root:
    variables: [hotel, cab]
    actions: [Hotel, Cab]
    goal: "hotel == done and cab == done"
  Hotel: {variables: [hotel], actions: [book, wait], goal: "hotel == done"}
  Cab: {variables: [cab], actions: [call], goal: "cab == done"}
transitions:
  - {from: [Hotel], when: "wants == ride", to: Cab, probability: 0.8}
  - {from: [Hotel], when: "hotel == todo", to: root, probability: 0.5}
  - {from: [Cab, Hotel], when: "hotel == todo", to: Hotel, probability: 0.3}  # in Hotel: none
events:
  - name: ask
    probability: 0.2
    subtasks: [Hotel]
    when: "wants == none"
    effects: [{set: {wants: ride}, user: "A cab first!", act: AskCab}]
  - {name: met, probability: 1.0, subtasks: [Cab], when: "wants == ride",
     effects: [{set: {wants: none}}]}
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = Path(tmp_path_factory.mktemp("tinyg")) / "tinyg.yaml"
    path.write_text(TINY, encoding="utf-8")
    return load_domain(path)


def turns(*rows: tuple[str, str, str, str], dialogue: str = "d1") -> list[Turn]:
    """(system act, user act, subtask, next subtask) per turn; the hotel stays to do."""
    state = (("hotel", "todo"), ("cab", "todo"))
    return [Turn(dialogue, i + 1, m, a, "", w, "", w, None if w == "None" else "1.0",
                 state, state, nxt)
            for i, (a, w, m, nxt) in enumerate(rows)]


def by_prior(fires: float, chances: float, declared: float) -> float:
    return (fires + PRIOR_STRENGTH * declared) / (chances + PRIOR_STRENGTH)


def test_opportunities_and_firings_by_hand(tiny):
    """Turn 1: nothing pending, only the rule to root may fire (not taken). Turn 2: the
    person asks for a cab, so both rules of Hotel may fire (neither taken). Turn 3: the request
    is still pending (carried in the replay), the rule to Cab fires, and the rule to root after
    it has no opportunity (the first rule that fires decides). The rule to Hotel: no Cab turn,
    and in Hotel a rule to Hotel itself is never an opportunity (G stays where it is)."""
    corpus = turns(("wait", "None", "Hotel", "Hotel"), ("wait", "AskCab", "Hotel", "Hotel"),
                   ("wait", "None", "Hotel", "Cab"))
    fires, chances, moved = count_rules(tiny, corpus)
    assert fires == [1.0, 0.0, 0.0] and chances == [2.0, 2.0, 0.0]
    assert moved == (1, 0)
    doc = rules_document(tiny, fires, chances, "declared", moved)
    probabilities = [r["probability"] for r in doc["rules"]]
    assert probabilities[0] == pytest.approx(by_prior(1, 2, 0.8), abs=1e-6)  # 9/12
    assert probabilities[1] == pytest.approx(by_prior(0, 2, 0.5), abs=1e-6)  # 5/12
    assert probabilities[2] == 0.3  # no opportunity: the declared probability
    assert [r["to"] for r in doc["rules"]] == ["Cab", "root", "Hotel"]
    assert doc["format"] == "flexhrl-rules" and doc["moves"] == 1


def test_a_strict_wizard_counts_opportunities_not_taken(tiny):
    """Under a wizard who never follows, next_subtask stays the turn's own: every turn with the
    request pending is an opportunity of the rule to Cab, none a firing."""
    corpus = turns(("wait", "AskCab", "Hotel", "Hotel"), ("wait", "None", "Hotel", "Hotel"),
                   ("wait", "None", "Hotel", "Hotel"))
    fires, chances, _ = count_rules(tiny, corpus)
    assert fires[0] == 0.0 and chances[0] == 3.0


def test_a_move_no_rule_explains_counts_nothing_for_the_rules_that_could_not_fire(tiny):
    """Nothing pending, yet the corpus moved to Cab: the rule to Cab had no opportunity (its
    `when` fails in the replay), the rule to root had one and was not taken; the move is
    counted as unexplained."""
    fires, chances, moved = count_rules(tiny, turns(("wait", "None", "Hotel", "Cab")))
    assert fires == [0.0, 0.0, 0.0] and chances == [0.0, 1.0, 0.0] and moved == (1, 1)


def test_the_request_met_in_another_subtask_is_forgotten(tiny):
    """After the move to Cab the bookkeeping event 'met' runs there: back in Hotel nothing is
    pending, so the rule to Cab has no opportunity, and Cab's own rule had one."""
    corpus = turns(("wait", "AskCab", "Hotel", "Cab"), ("call", "None", "Cab", "Hotel"),
                   ("wait", "None", "Hotel", "Hotel"))
    fires, chances, _ = count_rules(tiny, corpus)
    assert chances == [1.0, 1.0, 1.0] and fires == [1.0, 0.0, 1.0]


def test_each_dialogue_starts_afresh(tiny):
    """The request of one dialogue is not carried into the next."""
    corpus = turns(("wait", "AskCab", "Hotel", "Hotel")) + \
        turns(("wait", "None", "Hotel", "Hotel"), dialogue="d2")
    _, chances, _ = count_rules(tiny, corpus)
    assert chances[0] == 1.0
