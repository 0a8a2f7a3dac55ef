"""Issue 21, "never a wrong label": replies whose words say something else, which the context
alone made an act on 1f75653, through a pipe.  The word model beside the network (words.py;
``play: off_topic``, ``word_support``) now makes them "not understood", and the person is asked
again.  On 1f75653: "five pounds" at the taxi's fare and at "Did you say the blue stand?" was
``Provide(Destination)``, "can you hurry" and "here you are" at "Did you say the blue stand?"
were a yes ("Okay, to the blue stand"), "can you hurry" at the quiz's "Did you like playing?"
was a yes (the game ended), and at "So what is the right answer?" and at a question the
recogniser's label was the answer (play asked again: it names no choice)."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.play import recogniser_for  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402

from .scripted import ASKS, QUIZ, TAXI, Person, conversation, quiz_answers  # noqa: E402
from .scripted import said_at, transcript  # noqa: E402
from .test_play_taxi import passenger  # noqa: E402

WRONG_ANSWER = "Express(Failure)+Request(CorrectAnswer)"


def _policy(domain, folder, episodes):
    return train_and_save(domain, "flexible", folder, episodes=episodes, seed=1, evaluate=0,
                          world="declared").files[0]


@pytest.fixture(scope="module")
def taxi(tmp_path_factory):
    domain = load_domain(TAXI)
    return domain, _policy(domain, tmp_path_factory.mktemp("taxi"), 3000), recogniser_for(domain)


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    domain = load_domain(QUIZ)
    return domain, _policy(domain, tmp_path_factory.mktemp("quiz"), 1500), recogniser_for(domain)


def test_five_pounds_at_the_fare_is_not_a_place(taxi, tmp_path):
    person = Person(passenger(askPayment=["five pounds", "seven fifty, here you go"]),
                    stop_after=60)
    log = conversation(taxi, TAXI, tmp_path, person)
    i = said_at(log, "five pounds")
    assert log[i - 1]["act"] == "askPayment"
    assert log[i]["act"] == "None", transcript(log)
    assert log[i + 1]["act"] == "Clarify" and "7.50" in log[i + 1]["text"], transcript(log)
    paid = said_at(log, "seven fifty, here you go")
    assert log[paid]["act"] == "Provide(Payment)" and paid > i


@pytest.mark.parametrize("said", ["five pounds", "can you hurry", "here you are"])
def test_what_says_something_else_is_no_yes_to_the_blue_stand(taxi, tmp_path, said):
    person = Person(passenger(askDestination="to the blue stand please",
                              confirmDestination=[said, "yes"]), stop_after=60)
    log = conversation(taxi, TAXI, tmp_path, person)
    i = said_at(log, said)
    assert log[i - 1]["act"] == "confirmDestination" and "blue" in log[i - 1]["text"]
    assert log[i]["act"] == "None", transcript(log)
    assert log[i + 1]["act"] == "Clarify", transcript(log)  # not "Okay, to the blue stand"
    yes = said_at(log, "yes")
    assert log[yes]["act"] == "Confirm(yes)" and yes > i


def test_can_you_hurry_is_not_having_liked_the_game(quiz, tmp_path):
    person = Person(quiz_answers(**{"Request(GameFun)": ["can you hurry", "yes I liked it"]}),
                    stop_after=30)
    log = conversation(quiz, QUIZ, tmp_path, person)
    i = said_at(log, "can you hurry")
    assert log[i - 1]["act"] == "Request(GameFun)", transcript(log)
    assert log[i]["act"] == "None", transcript(log)
    assert log[i + 1]["act"] == "Clarify", transcript(log)
    liked = said_at(log, "yes I liked it")
    assert log[liked]["act"] == "Provide(GameFun=yes)" and liked > i


@pytest.mark.parametrize("at, subtask", [(WRONG_ANSWER, "UserAsks"), (ASKS, "RobotAsks")])
def test_the_recogniser_takes_can_you_hurry_for_no_answer(quiz, at, subtask):
    # play asks again here on 1f75653 too (the answer names no choice), but the recogniser's
    # label was the answer (Provide(CorrectAnswer) 0.99, Provide(Answer) 0.83)
    assert quiz[2].recognise("can you hurry", at, subtask, choices=["6", "8", "10"]) == \
        ("None", 1.0)
