"""Issue 21, "never a wrong label": everyday replies the taxi's recogniser took for what the
context expected (domains/taxi/everyday.yaml), through a pipe.  On 123545e "no", "never mind",
"that's right" and "take me to red" at the fare were each a payment (the taxi asked "All
good?" and was paid), "take me to red" at "Did you say the blue stand?" was a yes (to the blue
stand), and "I said blue" at the greeting was the greeting."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.play import recogniser_for  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402

from .scripted import TAXI, Person, conversation, said_at, transcript  # noqa: E402
from .test_play_taxi import passenger  # noqa: E402


@pytest.fixture(scope="module")
def taxi(tmp_path_factory):
    domain = load_domain(TAXI)
    policy = train_and_save(domain, "flexible", tmp_path_factory.mktemp("taxi-policy"),
                            episodes=3000, seed=1, evaluate=0, world="declared").files[0]
    return domain, policy, recogniser_for(domain)


def ride(taxi, tmp_path, person):
    """The ride through `flexhrl play` on a pipe (and the library, for the same log)."""
    return conversation(taxi, TAXI, tmp_path, person)


@pytest.mark.parametrize("said", ["no", "never mind", "that's right", "take me to red"])
def test_what_is_no_payment_at_the_fare_is_not_taken_for_one(taxi, tmp_path, said):
    person = Person(passenger(askPayment=[said, "seven fifty, here you go"]), stop_after=60)
    log = ride(taxi, tmp_path, person)
    i = said_at(log, said)
    assert log[i - 1]["act"] == "askPayment"
    assert log[i]["act"] != "Provide(Payment)", transcript(log)
    # not paid: the taxi asks again (or says why it cannot go there now) and does not ask
    # "All good?" about a payment no one made
    assert log[i + 1]["act"] in ("Clarify", "Later", "NotNow"), transcript(log)
    assert "7.50" in log[i + 1]["text"], transcript(log)
    paid = said_at(log, "seven fifty, here you go")
    assert log[paid]["act"] == "Provide(Payment)" and paid > i


def test_take_me_to_red_is_no_yes_to_the_blue_stand(taxi, tmp_path):
    person = Person(passenger(confirmDestination=["take me to red", "yes"]), stop_after=60)
    log = ride(taxi, tmp_path, person)
    i = said_at(log, "take me to red")
    assert "blue" in log[i - 1]["text"] and log[i - 1]["act"] == "confirmDestination"
    assert log[i]["act"] != "Confirm(yes)", transcript(log)
    assert log[i + 1]["act"] != "acknowledgeDestination", transcript(log)  # "Okay, to the blue"


def test_i_said_blue_at_the_greeting_is_not_the_greeting(taxi, tmp_path):
    person = Person(passenger(hello=["I said blue", "hello"]), stop_after=60)
    log = ride(taxi, tmp_path, person)
    i = said_at(log, "I said blue")
    assert log[i - 1]["act"] == "hello"
    assert log[i]["act"] in ("Provide(Destination)", "None"), transcript(log)
    assert any(t["act"] == "putdown" for t in log), transcript(log)
