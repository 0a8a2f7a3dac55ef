"""The word model beside the recogniser's network (dialogue/words.py), by hand on tiny data:
its counts, its unknown-word shares, its likelihoods and support, its file, the gate it puts
on the recogniser (``word_support``), and the domains' keys (issue 21)."""

from __future__ import annotations

import math

import pytest

from flexhrl_cli.dialogue.words import WordModel, load_off_topic
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import SpecError

from .scripted import QUIZ, TAXI

EXAMPLES = [("yes please", "Yes"), ("Yes!", "Yes"), ("blue stand", "Dest")]
OFF = ["nice weather"]


@pytest.fixture()
def model():
    return WordModel.fit(EXAMPLES, OFF, alpha=0.1)


def test_the_counts_and_the_words_in_one_utterance(model):
    assert model.counts == {"Yes": {"yes": 2, "please": 1}, "Dest": {"blue": 1, "stand": 1},
                            "None": {"nice": 1, "weather": 1}}
    # "yes" is in two utterances; every other word in one
    assert model.novel == {"Yes": 1, "Dest": 2, "None": 2}


def test_the_likelihoods_by_hand(model):
    vocabulary = 6
    u_yes, u_none = (1 + 1) / (3 + 2), (2 + 1) / (2 + 2)  # (h_c + 1) / (N_c + 2)
    p_yes = (1 - u_yes) * (2 + 0.1) / (3 + 0.1 * vocabulary)
    p_yes_none = (1 - u_none) * 0.1 / (2 + 0.1 * vocabulary)
    assert model.log_likelihood(["yes"], "Yes") == pytest.approx(math.log(p_yes))
    assert model.log_likelihood(["yes"], "None") == pytest.approx(math.log(p_yes_none))
    assert model.log_likelihood(["zebra"], "Yes") == pytest.approx(math.log(u_yes))
    assert model.log_likelihood(["yes", "zebra"], "None") == pytest.approx(
        math.log(p_yes_none) + math.log(u_none))
    # a class never trained on: the same estimates with N_c = 0
    assert model.log_likelihood(["zebra", "yes"], "Other") == pytest.approx(
        math.log(0.5) + math.log(0.5 / vocabulary))


def test_the_support_against_none_by_hand(model):
    p_yes = 0.6 * 2.1 / 3.6
    p_none = 0.25 * 0.1 / 2.6
    assert model.support("yes", "Yes") == pytest.approx(p_yes / (p_yes + p_none))
    nice_yes, nice_none = 0.6 * 0.1 / 3.6, 0.25 * 1.1 / 2.6
    assert model.support("nice", "Yes") == pytest.approx(nice_yes / (nice_yes + nice_none))
    assert model.support("zebra", "Yes") == pytest.approx(0.4 / (0.4 + 0.75))
    assert model.support("", "Yes") == 0.5 and model.support("?!", "Dest") == 0.5
    # no class prior: more off-topic lines of other words change no likelihood ratio's sign
    assert model.support("nice weather", "Dest") < 0.5 < model.support("blue stand", "Dest")


def test_add_one_is_the_other_smoothing():
    one = WordModel.fit(EXAMPLES, OFF, alpha=1.0)
    p_yes, p_none = 0.6 * 3 / 9, 0.25 * 1 / 8
    assert one.support("yes", "Yes") == pytest.approx(p_yes / (p_yes + p_none))


def test_the_model_round_trips_and_bad_shapes_are_refused(model):
    again = WordModel.from_json(model.to_json())
    assert again == model and again.alpha == 0.1
    assert again.support("nice", "Yes") == model.support("nice", "Yes")
    for bad in ([], {"counts": []}, {"counts": {"Yes": {"yes": -1}}},
                {"counts": {}, "novel": {"Yes": "x"}}, {"counts": {}, "alpha": 0}):
        with pytest.raises(ValueError):
            WordModel.from_json(bad)


def test_an_off_topic_file_is_a_list_of_strings(tmp_path):
    good = tmp_path / "off.yaml"
    good.write_text('- "nice weather"\n- tell me a joke\n')
    assert load_off_topic(good) == ("nice weather", "tell me a joke")
    for text, where in (("{a: 1}\n", "off.yaml"), ("- fine\n- [1, 2]\n", r"off.yaml:2 \[1\]"),
                        ("- fine\n- ''\n", r"off.yaml:2 \[1\]"), ("[]\n", "off.yaml")):
        good.write_text(text)
        with pytest.raises(SpecError, match=where):
            load_off_topic(good)
    with pytest.raises(SpecError):
        load_off_topic(tmp_path / "missing.yaml")


def test_the_domains_declare_their_files_and_bars():
    taxi, quiz = load_domain(TAXI).play, load_domain(QUIZ).play
    assert taxi.word_support == 0.1 and taxi.off_topic.endswith("taxi/off_topic.yaml")
    assert quiz.word_support == 0.003 and quiz.off_topic.endswith("quiz/off_topic.yaml")
    assert load_off_topic(taxi.off_topic) and load_off_topic(quiz.off_topic)
    with pytest.raises(SpecError, match="word_support"):
        load_domain(TAXI, overrides=["play.word_support=2"])


pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.nlu import ActRecogniser  # noqa: E402

TINY = [{"text": t, "last_system_act": "ask", "subtask": "root", "act": a}
        for t, a in (("yes", "Yes"), ("yes please", "Yes"), ("sure", "Yes"), ("no", "No"),
                     ("nope", "No"), ("no thanks", "No"))]
CHAT = ["the weather is nice today", "is it nice out", "what nice weather"]


def tiny(bar):
    return ActRecogniser.fit(TINY, ["ask"], ["root"], ["Yes", "No"], off_topic=CHAT,
                             word_support=bar)


def test_the_gate_takes_no_act_the_words_do_not_support_against_none():
    said = "yes the weather is nice"
    assert tiny(0.0).recognise(said, "ask", "root")[0] == "Yes"  # hasYes: the network's act
    gated = tiny(0.1)
    assert gated.words.support(said, "Yes") < 0.1
    assert gated.recognise(said, "ask", "root") == ("None", 1.0)
    assert gated.recognise("yes please", "ask", "root")[0] == "Yes"
    assert gated.recognise("no thanks", "ask", "root")[0] == "No"


def test_no_off_topic_lines_or_no_bar_is_no_word_model():
    assert ActRecogniser.fit(TINY, ["ask"], ["root"], ["Yes", "No"]).words is None
    assert ActRecogniser.fit(TINY, ["ask"], ["root"], ["Yes", "No"],
                             off_topic=CHAT).words is None


def test_the_word_model_is_saved_and_loaded(tmp_path):
    r = tiny(0.1)
    r.save(tmp_path / "nlu.bif")
    again = ActRecogniser.load(tmp_path / "nlu.bif")
    assert again.word_support == 0.1 and again.words == r.words
    assert again.recognise("yes the weather is nice", "ask", "root") == ("None", 1.0)


def test_a_bad_off_topic_file_through_play_is_one_line_and_exit_2(tmp_path):
    from .scripted import piped

    bad = tmp_path / "off.yaml"
    bad.write_text("- fine\n- [1, 2]\n")
    code, output = piped(["play", str(TAXI), "--recogniser-report", "--set",
                          f"play.off_topic={bad}"], [])
    assert code == 2 and "off.yaml:2 [1]: every item must be a non-empty string" in output
    assert "Traceback" not in output
