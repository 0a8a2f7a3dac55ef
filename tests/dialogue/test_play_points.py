"""Issue 21: where a person's request can still take effect (flexhrl_cli/world/points.py), on
states of the bundled domains: a request is promised only where one of its points can come."""

from __future__ import annotations

import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.world.points import Points, same_request
from flexhrl_cli.world.world import build

from .scripted import ASKS, QUIZ, TAXI


def _setup(path, replies=True):
    domain = load_domain(path)
    _, _, compiler = build(domain)
    pairs = [(a, r.act) for a, rs in domain.play.replies for r in rs] if replies else []
    tasks = {s.name: i for i, s in enumerate(domain.subtasks)}
    return domain, compiler, Points(domain, compiler, pairs), tasks


def _kb(domain, compiler, **values):
    kb = [0] * len(domain.variables)
    for v in domain.variables:
        value = values.get(v.name, v.default if v.default is not None else v.values[0])
        kb[compiler.index[v.name]] = compiler.value_index(v.name, value)
    return kb


QUIZ_SETUP = dict(Quiz="root", Salutation="regreeting", UserName="known", PlayGame="ready",
                  Instructions="provided", Asker="robot", GameInstructions="provided")


@pytest.fixture(scope="module")
def quiz():
    return _setup(QUIZ)


@pytest.fixture(scope="module")
def taxi():
    return _setup(TAXI)


@pytest.mark.parametrize("act", ["SwitchRole(Asker=user)", "Stop(Game)"])
def test_in_mid_round_a_switch_or_a_stop_can_come_at_the_rounds_end(quiz, act):
    domain, compiler, points, tasks = quiz
    kb = _kb(domain, compiler, **{**QUIZ_SETUP, "Quiz": "RobotAsks", "QuizGame": "playing",
                                  "QuestionState": "askedWithAnswers",
                                  "AnswerState": "unanswered", "MaxQuestions": "no"})
    assert points.can_come(act, kb, tasks["RobotAsks"], now=ASKS)


@pytest.mark.parametrize("act", ["SwitchRole(Asker=user)", "Stop(Game)",
                                 "Provide(Question)"])
def test_when_the_game_is_over_no_switch_or_stop_can_come(quiz, act):
    domain, compiler, points, tasks = quiz
    kb = _kb(domain, compiler, **{**QUIZ_SETUP, "QuizGame": "stopPlaying",
                                  "GlobalGameScore": "provided", "GameFun": "null"})
    assert points.points(act)  # it has points: they just cannot come any more
    assert not points.can_come(act, kb, tasks["root"], now="Request(GameFun)")


def test_before_the_game_the_askers_question_is_still_to_come(quiz):
    domain, compiler, points, tasks = quiz
    kb = _kb(domain, compiler, Quiz="root", Salutation="regreeting", UserName="known",
             PlayGame="null")
    assert points.can_come("SwitchRole(Asker=user)", kb, tasks["root"],
                           now="Request(PlayGame)")


def test_a_stop_is_taken_at_keep_playing_only_as_the_domain_declares(quiz):
    domain, _, points, _ = quiz
    names = [domain.actions[i].name for i in points.points("Stop(Game)")]
    assert sorted(names) == ["Request(Asker)", "Request(AskerAgain)", "Request(KeepPlaying)",
                             "Request(PlayGame)", "Request(PlayGameAgain)", "Stop(Game)"]
    _, _, bare, _ = _setup(QUIZ, replies=False)
    assert [domain.actions[i].name for i in bare.points("Stop(Game)")] == ["Stop(Game)"]


def test_at_the_fare_no_new_destination_can_come_but_at_the_greeting_it_can(taxi):
    domain, compiler, points, tasks = taxi
    fare = _kb(domain, compiler, taxiLoc="4,4", passengerLoc="G", passengerDest="G",
               destination="acknowledged", payment="requested", salutation="greeted",
               wantedDest="G", changedMind="no")
    assert not points.can_come("Provide(Destination)", fare, tasks["pay"], now="askPayment")
    greeting = _kb(domain, compiler, taxiLoc="2,2", passengerLoc="R", salutation="none",
                   destination="unrequested", payment="unrequested", passengerDest="unknown")
    assert points.can_come("Provide(Destination)", greeting, tasks["root"], now="hello")
    assert not points.can_come("ChangeDestination", greeting, tasks["root"])  # no point


def test_the_same_request_is_the_same_act_or_the_same_parameters():
    assert same_request("SwitchRole(Asker=user)", "Provide(Asker=user)")
    assert not same_request("SwitchRole(Asker=user)", "Provide(Asker=robot)")
    assert same_request("Stop(Game)", "Stop(Game)") and not same_request("Stop(Game)", "Stop")
