"""Issue 21, "never a wrong label", in the recogniser: the detectors' false "no" and "stop",
the words' support bar a domain declares (`play: text_support`), what the words alone say
where the context chose what they do not, go-on acts, and the new fields saved and loaded."""

from __future__ import annotations

import pytest

from flexhrl_cli.dialogue.detectors import detect_features
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import SpecError

from .scripted import TAXI


def fired(text):
    return {f for f, v in detect_features(text).items() if v}


@pytest.mark.parametrize("text, on, off", [
    ("no problem, here you go", set(), {"hasNo"}),
    ("no worries", set(), {"hasNo"}),
    ("sorry, I didn't catch that", {"hasRepeat"}, {"hasNo"}),
    ("I need to go to the yellow stand", set(), {"hasStop"}),
    ("I have to go", {"hasStop"}, set()),
    ("no", {"hasNo"}, set()),
    ("I didn't like it", {"hasNo"}, set()),
])
def test_what_says_no_and_stop(text, on, off):
    assert on <= fired(text) and not off & fired(text), fired(text)


def test_the_bar_is_the_domains_and_checked():
    assert load_domain(TAXI).play.text_support == 0.1
    with pytest.raises(SpecError, match="text_support"):
        load_domain(TAXI, overrides=["play.text_support=2"])


pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.nlu import ActRecogniser  # noqa: E402
from flexhrl_cli.dialogue.play import recogniser_for, slot_words  # noqa: E402


@pytest.fixture(scope="module")
def taxi():
    domain = load_domain(TAXI)
    recogniser = recogniser_for(domain)
    return recogniser, lambda text, at, sub: recogniser.recognise(
        text, at, sub, choices=slot_words(domain))[0]


def test_the_taxi_recogniser_has_the_domains_roles(taxi):
    r, _ = taxi
    assert r.text_support == 0.1 and r.words_alone == 0.9
    assert r.words_acts == {"Provide(Destination)", "Request(Repeat)"}
    assert r.acknowledge == {"Salutation(Greet)"}


@pytest.mark.parametrize("text", ["no", "never mind", "that's right", "take me to red"])
def test_at_the_fare_what_is_no_payment_is_none_or_what_the_words_say(taxi, text):
    r, act = taxi
    assert act(text, "askPayment", "pay") != "Provide(Payment)"
    assert act("seven fifty, here you go", "askPayment", "pay") == "Provide(Payment)"


def test_the_words_alone_say_a_place_or_a_no(taxi):
    _, act = taxi
    assert act("take me to red", "askPayment", "pay") == "Provide(Destination)"  # words_acts
    assert act("no", "askPayment", "pay") == "Confirm(no)"  # the words alone, 0.93 >= 0.9
    assert act("that's right", "askPayment", "pay") == "None"  # Confirm(yes) 0.80 < 0.9


def test_a_go_on_act_is_kept_where_the_words_say_an_act(taxi):
    r, act = taxi
    # the greeting reads the words alone itself (conversation's go-on points): the recogniser
    # keeps the greeting there, and words_say gives what they say
    assert act("here you go", "hello", "root") == "Salutation(Greet)"
    assert r.words_say("here you go", choices=("red",))[0] == "Provide(Payment)"
    assert act("I said blue", "hello", "root") == "None"  # the words say no act clearly


def test_the_new_fields_are_saved_and_loaded(taxi, tmp_path):
    r, _ = taxi
    r.save(tmp_path / "taxi.bif")
    back = ActRecogniser.load(tmp_path / "taxi.bif")
    for name in ("text_support", "words_acts", "words_alone", "acknowledge"):
        assert getattr(back, name) == getattr(r, name), name
    assert back.recognise("no", "askPayment", "pay") == r.recognise("no", "askPayment", "pay")
