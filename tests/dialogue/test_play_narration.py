"""Issue 21: the taxi's narration says what happened when a move changed nothing (into the
edge of the town): not "[heads north from 3,4, now at 3,4]" but that it stayed put."""

from __future__ import annotations

import re

import numpy as np
import pytest

from flexhrl_cli.dialogue.nlg import Templates
from flexhrl_cli.domain import load_domain

from .scripted import TAXI, Person, transcript

pytest.importorskip("pgmpy")

from .test_play_taxi import MOVES, passenger, ride, taxi  # noqa: E402,F401

PLACE = re.compile(r"(\d,\d)")


def test_a_move_into_the_edge_says_the_taxi_stayed_put(taxi, tmp_path):  # noqa: F811
    stayed = 0
    for seed in (0, 1):  # seeded rides whose policy drives into the edge at least once
        log = ride(taxi, tmp_path / str(seed), Person(passenger(), stop_after=60), seed)
        for t in (t for t in log if t.get("act") in MOVES):
            places = PLACE.findall(t["text"])
            if places[0] != places[-1]:
                assert "now at" in t["text"] and "still" not in t["text"], t["text"]
                continue
            stayed += 1
            assert "now at" not in t["text"] and "heads" not in t["text"], transcript(log)
            assert f"still at {places[0]}" in t["text"], t["text"]
    assert stayed > 0


def test_a_move_that_changed_nothing_is_told_as_such_slipped_or_not():
    domain = load_domain(TAXI)
    templates = Templates.load(domain.play.templates, domain)
    draws = iter(np.random.default_rng(0).random(100))

    def u() -> float:
        return float(next(draws))

    wall = {"taxiLoc": "3,4", "now_taxiLoc": "3,4", "still_taxiLoc": "3,4"}
    said = [templates.say("north", wall, u) for _ in range(4)]
    assert all(s.startswith("[can't head north from 3,4") and "still at 3,4" in s
               for s in said), said
    slipped = wall | {"meant_taxiLoc": "3,3"}  # meant to go south, slipped into the edge
    said = [templates.say("south", slipped, u) for _ in range(4)]
    assert all("slipped" in s and "3,3" in s and "still at 3,4" in s for s in said), said
    moved = {"taxiLoc": "6,1", "now_taxiLoc": "5,1"}
    assert templates.say("west", moved, u) == "[heads west from 6,1, now at 5,1]"


NOT_UNDERSTOOD = ("didn't catch", "didn't understand", "didn't get", "did not catch", "pardon")


@pytest.mark.parametrize("at, said", [("confirmPayment", ["sorry, how much?", "yes"]),
                                      ("askPayment", ["sorry, how much?", "here you go"]),
                                      ("confirmDestination", ["no", "yes"])])
def test_what_was_understood_is_never_answered_as_not_understood(taxi, tmp_path,  # noqa: F811
                                                                 at, said):
    checked = 0
    for seed in range(3):
        log = ride(taxi, tmp_path / str(seed), Person(passenger(**{at: said}), stop_after=60),
                   seed)
        for you, robot in zip(log, log[1:]):
            if you["speaker"] == "user" and you["act"] not in ("None", "End") and \
                    robot["speaker"] == "robot":
                checked += you["text"] == said[0]
                assert not any(w in robot["text"].casefold() for w in NOT_UNDERSTOOD), \
                    (you, robot)
    assert checked > 0


def test_the_way_on_at_the_fare_says_how_to_pay_first_not_to_name_a_stand(taxi,  # noqa: F811
                                                                          tmp_path):
    ways = []
    for seed in range(2):  # Enter at the fare, again and again: both ways on are said
        person = Person(passenger(askPayment=["", "", "", "", "here you go"]), stop_after=60)
        log = ride(taxi, tmp_path / str(seed), person, seed)
        ways += [t["text"] for t in log if t.get("act") == "WayOn" and t["subtask"] == "pay"]
    assert len(set(ways)) == 2, ways
    for text in ways:
        said = text.casefold()
        assert said.index("here you go") < said.index("stand"), text
