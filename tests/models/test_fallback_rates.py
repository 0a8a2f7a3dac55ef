"""The fallback person's event rates fitted to a corpus (models/fallback.py), by hand."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.models.corpus_format import Turn
from flexhrl_cli.models.fallback import PRIOR_STRENGTH, Replay, fit_rates

TINY = """\
format: 1
name: tiny
discount: 0.9
variables:
  phase: [a, b]
  wants: {values: [none, help], hidden: true}
start:
  - set: {phase: a, wants: none}
success: "phase == b"
unresponsive:
  when: "wants == help"
  user: "Help!"
  act: Insist
actions:
  go: {effects: [{set: {phase: b}, user: "Okay.", act: Ack}]}
  wait: {effects: [{set: {phase: a}}]}
  offer: {effects: [{set: {phase: a}, user: "Help me.", act: Ask}]}
subtasks:
  root:
    variables: [phase]
    actions: [go, wait, offer]
    goal: "phase == b"
    rewards: {step: -1}
events:
  - name: ask
    probability: 0.2
    when: "wants == none and phase == a"
    effects: [{set: {wants: help}, user: "Help me.", act: Ask}]
  - name: give up
    probability: 0.5
    when: "wants == help"
    effects: [{set: {wants: none}, user: "Fine.", act: Accept}]
  - {name: quiet, probability: 1.0, when: "phase == b", effects: [{set: {wants: none}}]}
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Replay:
    path = Path(tmp_path_factory.mktemp("tiny")) / "tiny.yaml"
    path.write_text(TINY, encoding="utf-8")
    return Replay(load_domain(path))


def turns(*rows: tuple[str, str, str, str], dialogue: str = "d1") -> list[Turn]:
    """(system act, user act, phase before, phase after) per turn, all in root."""
    return [Turn(dialogue, i + 1, "root", a, "", w, "", w, None if w == "None" else "1.0",
                 (("phase", x),), (("phase", y),), "root")
            for i, (a, w, x, y) in enumerate(rows)]


def by_prior(fires: float, chances: float, declared: float) -> float:
    return (fires + PRIOR_STRENGTH * declared) / (chances + PRIOR_STRENGTH)


def test_the_fitted_events_are_those_that_say_an_act(tiny):
    assert tiny.fitted == [0, 1]  # 'quiet' says nothing: its declared probability stays


def test_firings_and_opportunities_by_hand(tiny):
    """wait/None: ask could fire (1 opportunity); wait/Ask: ask fired, and give up could (the
    person says Ask last); wait/Insist (wants help: the insisting rule): give up could;
    wait/Accept: give up fired; go/Ack: phase b, nothing could."""
    corpus = turns(("wait", "None", "a", "a"), ("wait", "Ask", "a", "a"),
                   ("wait", "Insist", "a", "a"), ("wait", "Accept", "a", "a"),
                   ("go", "Ack", "a", "b"))
    fit = fit_rates(tiny, corpus)
    assert fit["fires"][:2] == [1.0, 1.0] and fit["opportunities"][:2] == [2.0, 3.0]
    assert fit["rates"][0] == pytest.approx(by_prior(1, 2, 0.2))  # 3/12
    assert fit["rates"][1] == pytest.approx(by_prior(1, 3, 0.5))  # 6/13
    assert fit["rates"][2] == 1.0 and fit["unexplained"] == 0


def test_an_act_masked_by_a_later_event_is_explained_by_both(tiny):
    """Accept with nothing pending: give up cannot have fired alone, so ask fired first and
    give up at once after it (its Ask is not the last act said)."""
    fit = fit_rates(tiny, turns(("wait", "Accept", "a", "a")))
    assert fit["fires"][:2] == [1.0, 1.0] and fit["opportunities"][:2] == [1.0, 1.0]


def test_an_event_whose_act_the_system_act_says_is_left_out(tiny):
    """After 'offer' (whose effect says Ask) the corpus cannot tell who said Ask: 'ask' counts
    neither an opportunity nor a firing there, whatever was said."""
    fit = fit_rates(tiny, turns(("offer", "Ask", "a", "a"), ("offer", "None", "a", "a")))
    assert fit["fires"][0] == 0.0 and fit["opportunities"][0] == 0.0
    assert fit["rates"][0] == pytest.approx(0.2)  # the prior alone


def test_the_hidden_request_is_carried_between_turns(tiny):
    """Ask sets what the person wants: the next turns are insisting ones (give up could fire),
    until the person gives up; a bookkeeping event ('quiet', phase b) forgets it too."""
    fit = fit_rates(tiny, turns(("wait", "Ask", "a", "a"), ("wait", "Insist", "a", "a"),
                                ("go", "Insist", "a", "a")))
    assert fit["opportunities"][1] == 3.0 and fit["fires"][1] == 0.0
    fit = fit_rates(tiny, turns(("wait", "Ask", "a", "a"), ("wait", "Insist", "b", "b"),
                                ("wait", "None", "a", "a")))
    # after 'quiet' ran at phase b nothing is pending: the last turn is ask's opportunity,
    # not give up's
    assert fit["opportunities"][0] == 2.0 and fit["opportunities"][1] == 2.0


def test_two_explanations_share_a_turn_by_their_rates(tiny):
    """A second event saying Accept: Accept with a request pending is give up's (0.5) or
    again's (0.1) firing; EM splits it by the rates, the shares summing to one firing."""
    path = Path(tiny.compiler.domain.source).with_name("two.yaml")
    path.write_text(TINY + """\
  - name: again
    probability: 0.1
    when: "wants == help"
    effects: [{set: {wants: none}, user: "Fine.", act: Accept}]
""", encoding="utf-8")
    replay = Replay(load_domain(path))
    corpus = turns(("wait", "Ask", "a", "a"), ("wait", "Accept", "a", "a"))
    fires, chances = [0.0] * 4, [0.0] * 4
    replay.dialogue(corpus, [0.2, 0.5, 1.0, 0.1], fires, chances)
    # give up first, then again: {give up} weighs 0.5; {again} 0.5 (give up not) x 0.1
    share = 0.5 / (0.5 + 0.5 * 0.1)
    assert fires[1] == pytest.approx(share) and fires[3] == pytest.approx(1 - share)
    assert chances[1] == pytest.approx(2.0)  # the Ask turn's and this one's
    assert chances[3] == pytest.approx(1.0 + (1 - share))  # after Ask; here only if give up did not


def test_dialogue_weights_scale_the_counts(tiny):
    corpus = turns(("wait", "Ask", "a", "a")) + turns(("wait", "None", "a", "a"), dialogue="d2")
    fit = fit_rates(tiny, corpus, [0.25, 1.0])
    assert fit["fires"][0] == pytest.approx(0.25) and fit["opportunities"][0] == 1.25
    with pytest.raises(ValueError):
        fit_rates(tiny, corpus, [1.0])


def test_a_fired_events_condition_is_judged_before_its_own_effects(tiny):
    """'leave' needs phase a and sets phase b: the turn's `after` shows b, so its condition is
    judged with phase unknown (it set it); the after state must be what its effects give."""
    path = Path(tiny.compiler.domain.source).with_name("leave.yaml")
    path.write_text(TINY + """\
  - name: leave
    probability: 0.3
    when: "phase == a and wants == none"
    effects: [{set: {phase: b}, user: "Bye.", act: Bye}]
""", encoding="utf-8")
    replay = Replay(load_domain(path))
    fires, chances = [0.0] * 4, [0.0] * 4
    replay.dialogue(turns(("wait", "Bye", "a", "b")), [0.2, 0.5, 1.0, 0.3], fires, chances)
    assert fires[3] == 1.0 and chances[3] == 1.0
    fires, chances = [0.0] * 4, [0.0] * 4  # after it the phase cannot be a: no explanation
    assert replay.dialogue(turns(("wait", "Bye", "a", "a")), [0.2, 0.5, 1.0, 0.3], fires,
                           chances) == 1
    assert fires == [0.0] * 4 and chances == [0.0] * 4


def test_the_act_heard_is_the_last_one_said(tiny):
    """'mumble' says Hm, and Hey only at phase b: at phase a a Hey cannot be its firing."""
    path = Path(tiny.compiler.domain.source).with_name("mumble.yaml")
    path.write_text(TINY + """\
  - name: mumble
    probability: 0.3
    when: "wants == none"
    effects: [{set: {wants: none}, user: "Hm.", act: Hm},
              {set: {wants: none}, when: "phase == b", user: "Hey!", act: Hey}]
""", encoding="utf-8")
    replay = Replay(load_domain(path))
    fires, chances = [0.0] * 4, [0.0] * 4
    assert replay.dialogue(turns(("wait", "Hey", "a", "a")), [0.2, 0.5, 1.0, 0.3], fires,
                           chances) == 1 and fires == [0.0] * 4
    assert replay.dialogue(turns(("wait", "Hey", "b", "b")), [0.2, 0.5, 1.0, 0.3], fires,
                           chances) == 0 and fires[3] == 1.0


def with_act(tiny: Replay, name: str, sets: str) -> Replay:
    """The tiny domain's replay with one more root action ``name`` that sets ``sets``."""
    path = Path(tiny.compiler.domain.source).with_name(f"{name}.yaml")
    path.write_text(TINY.replace(
        "  offer: {effects:", f"  {name}: {{effects: [{{set: {{{sets}}}}}]}}\n  offer: {{effects:")
        .replace("actions: [go, wait, offer]", f"actions: [go, wait, offer, {name}]"),
        encoding="utf-8")
    return Replay(load_domain(path))


def test_an_act_the_insisting_person_ignores_changes_nothing_of_theirs(tiny):
    """'calm' would settle what the person wants; on a turn where the insisting rule holds the
    person ignores it, so their request is still pending there: give up's opportunity, not
    ask's."""
    replay = with_act(tiny, "calm", "wants: none")
    fit = fit_rates(replay, turns(("wait", "Ask", "a", "a"), ("calm", "Insist", "a", "a")))
    assert fit["opportunities"][:2] == [1.0, 2.0] and fit["fires"][:2] == [1.0, 0.0]
    assert fit["unexplained"] == 0


def test_an_act_the_person_hears_changes_what_they_want(tiny):
    """'tease' makes the person want help when they hear it (the insisting rule does not hold
    before it): that turn and the next are give up's opportunities, and the next turn's Insist
    is the insisting rule's, not an unexplained act."""
    replay = with_act(tiny, "tease", "wants: help")
    fit = fit_rates(replay, turns(("tease", "None", "a", "a"), ("wait", "Insist", "a", "a")))
    assert fit["opportunities"][:2] == [0.0, 2.0] and fit["fires"][:2] == [0.0, 0.0]
    assert fit["unexplained"] == 0
