"""The dialogue-act recogniser: detectors, the bundled utterances, held-out accuracy, exactness
of the compiled posteriors against pgmpy, BIF round trip and odd input."""

from __future__ import annotations

import random
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.dialogue.nlu import (
    BINARY_FEATURES,
    NO_ACT,
    ActRecogniser,
    Utterance,
    detect_features,
    extract_name,
    load_utterances,
)
from flexhrl_cli.models.recording import user_acts
from flexhrl_cli.models.bayesnet import inference_engine
from flexhrl_cli.domain import load_domain

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = ROOT / "domains" / "quiz.yaml"
UTTERANCES = ROOT / "domains" / "quiz" / "utterances.yaml"
SUBTASKS = ["root", "RobotAsks", "UserAsks"]
QUESTION = "Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer)"


@pytest.fixture(scope="module")
def domain():
    return load_domain(DOMAIN)


@pytest.fixture(scope="module")
def vocab(domain):
    return [a.name for a in domain.actions], SUBTASKS, list(user_acts(domain))


@pytest.fixture(scope="module")
def utterances() -> list[Utterance]:
    return load_utterances(UTTERANCES)


@pytest.fixture(scope="module")
def split(utterances):
    idx = list(range(len(utterances)))
    random.Random(0).shuffle(idx)
    k = int(0.8 * len(idx))
    return [utterances[i] for i in idx[:k]], [utterances[i] for i in idx[k:]]


@pytest.fixture(scope="module")
def held_out_model(split, vocab) -> ActRecogniser:
    return ActRecogniser.fit(split[0], *vocab)


@pytest.fixture(scope="module")
def model(utterances, vocab) -> ActRecogniser:
    return ActRecogniser.fit(utterances, *vocab)


def on(text: str, **kw) -> set[str]:
    return {f for f, v in detect_features(text, **kw).items() if v}


# ------------------------------------------------------------------------------- detectors

@pytest.mark.parametrize("text, expected", [
    ("yep sure", {"hasYes"}),
    ("nah", {"hasNo"}),
    ("No, thanks.", {"hasNo"}),
    ("YES!!!", {"hasYes"}),
    ("That's correct, good job", {"hasCorrect"}),
    ("nope, wrong answer", {"hasNo", "hasIncorrect"}),
    ("that's not right", {"hasIncorrect", "hasNo"}),
    ("say that again?", {"hasRepeat"}),
    ("Pardon?", {"hasRepeat"}),
    ("I'd like to stop", {"hasStop"}),
    ("actually let's keep going", {"hasContinue"}),
    ("now you ask me", {"hasAskMe"}),
    ("let me ask you something", {"hasAskYou"}),
    ("my turn to ask", {"hasAskYou"}),
    ("number two", {"hasAnswer"}),
    ("the second one", {"hasAnswer"}),
    ("it's Tokyo", {"hasAnswer"}),
    ("no idea", {"hasIDontKnow"}),
    ("I dont know", {"hasIDontKnow"}),
    ("pass", {"hasIDontKnow"}),
    ("Who wrote Hamlet?", {"hasQuestion"}),
    ("1 condensation, 2 ice, 3 steam", {"hasAnswers", "hasAnswer"}),
    ("Paris, London or Berlin", {"hasAnswers"}),
    ("What is the capital of Japan? Is it Beijing, Seoul or Tokyo?",
     {"hasQuestion", "hasAnswers"}),
    ("", set()),
])
def test_detectors(text, expected):
    assert on(text) == expected


@pytest.mark.parametrize("text, expecting, name", [
    ("I'm Maria", False, "Maria"),
    ("call me Tom", False, "Tom"),
    ("my name is lucia, nice to meet you", False, "Lucia"),
    ("I am Harry.", True, "Harry"),
    ("Sofia", True, "Sofia"),
    ("hi, it's Léa here", True, "Léa"),
    ("No, it's Tom.", True, "Tom"),
    ("Sofia", False, None),
    ("I'm done", True, None),
    ("hello", True, None),
    ("I don't know", True, None),
])
def test_names(text, expecting, name):
    assert extract_name(text, expecting_name=expecting) == name
    assert ("hasName" in on(text, expecting_name=expecting)) == (name is not None)


def test_known_names_and_choices():
    assert "hasName" in on("oh it's ahmed", names=["Ahmed"])
    assert "hasAnswer" not in on("Porta Pia")
    assert "hasAnswer" in on("porta pia!", choices=["Porta Venezia", "Porta Pia"])


def test_case_and_punctuation_do_not_matter():
    for a, b in [("Let me ask YOU.", "let me ask you"), ("NO!!!", "no"),
                 ("Say... that again?!", "say that again"), ("I don’t know", "i dont know")]:
        assert detect_features(a) == detect_features(b)


# ----------------------------------------------------------------------- the utterances

def test_bundled_utterances_cover_the_domain(utterances, domain, vocab):
    system_acts, subtasks, acts = vocab
    assert len(utterances) >= 400
    assert len({u.text for u in utterances}) >= 400
    counts = Counter(u.act for u in utterances)
    assert set(counts) == set(acts)          # every user act of quiz.yaml, and "None"
    assert min(counts.values()) >= 10
    assert {u.last_system_act for u in utterances} <= set(system_acts)
    assert {u.subtask for u in utterances} == set(subtasks)
    header = UTTERANCES.read_text(encoding="utf-8").splitlines()[:12]
    assert any("written" in line.lower() and "project" in line.lower() for line in header)


def test_contexts_make_sense(utterances):
    by_act: dict[str, set[str]] = {}
    for u in utterances:
        by_act.setdefault(u.act, set()).add(u.last_system_act)
    assert by_act["Provide(Name)"] <= {"Salutation(Greet)", "Request(Name)", "Apology(Name)"}
    assert by_act["Confirm(PlayGame=yes)"] <= {"Request(PlayGame)", "Request(PlayGameAgain)"}
    assert len(by_act["SwitchRole(Asker=user)"]) >= 8
    assert len(by_act["SwitchRole(Asker=robot)"]) >= 8


# ------------------------------------------------------------------------ the classifier

def test_held_out_accuracy(split, held_out_model):
    train, test = split
    wrong = Counter()
    hits = 0
    for u in test:
        act, p = held_out_model.recognise(u.text, u.last_system_act, u.subtask)
        assert 0.0 < p <= 1.0
        hits += act == u.act
        if act != u.act:
            wrong[(u.act, act)] += 1
    accuracy = hits / len(test)
    print(f"\nheld-out accuracy: {accuracy:.3f} ({hits}/{len(test)}; trained on {len(train)})",
          file=sys.stderr)
    for (truth, guess), n in wrong.most_common(8):
        print(f"  {n} x {truth} -> {guess}", file=sys.stderr)
    assert accuracy >= 0.8


@pytest.mark.parametrize("text, last, subtask, act", [
    ("I'm Maria", "Salutation(Greet)", "root", "Provide(Name)"),
    ("yep sure", "Request(PlayGame)", "root", "Confirm(PlayGame=yes)"),
    ("nah", "Request(PlayGame)", "root", "Confirm(PlayGame=no)"),
    ("number two", QUESTION, "RobotAsks", "Provide(Answer)"),
    ("no idea", QUESTION, "RobotAsks", "Provide(IDontKnow)"),
    ("say that again?", QUESTION, "RobotAsks", "Request(Repeat)"),
    ("let me ask you something", QUESTION, "RobotAsks", "SwitchRole(Asker=user)"),
    ("now you ask me", "Request(Question)", "UserAsks", "SwitchRole(Asker=robot)"),
    ("I'd like to stop", "Request(KeepPlaying)", "root", "Provide(QuizGame=stopPlaying)"),
    ("actually let's keep going", "Provide(GlobalGameScore)", "root",
     "Provide(QuizGame=keepPlaying)"),
    ("you ask me", "Request(Asker)", "root", "Provide(Asker=robot)"),
    ("bye!", "Salutation(Closing,Fun)", "root", "Salutation(Closing)"),
    ("That is incorrect.", "Provide(Answer)", "UserAsks", "Feedback(IncorrectAnswer)"),
])
def test_recognises_typical_turns(model, text, last, subtask, act):
    assert model.recognise(text, last, subtask)[0] == act


def test_compiled_posterior_equals_pgmpy(model):
    ve = inference_engine(model.network.model, "ve")
    rng = random.Random(7)
    for k in range(20):
        evidence = {f: rng.randint(0, 1) for f in BINARY_FEATURES}
        evidence["lastSystemDialogueAct"] = rng.choice(model.system_acts)
        evidence["subtask"] = rng.choice(model.subtasks)
        if k % 5 == 4:                       # partial evidence: summed out in both
            for f in rng.sample(sorted(evidence), 4):
                del evidence[f]
        factor = ve.query(["userDialogueAct"], evidence=model.token_evidence(evidence),
                          show_progress=False)
        pgmpy = dict(zip(factor.state_names["userDialogueAct"], factor.values))
        reference = np.array([pgmpy[t] for t in model.network.states["userDialogueAct"]])
        assert np.abs(model.posterior(evidence) - reference).max() < 1e-9
        via = model.query_pgmpy(evidence)
        assert np.abs(np.array([via[a] for a in model.acts]) - reference).max() < 1e-12


def test_recognise_does_not_need_pgmpy(model):
    source = Path(sys.modules[ActRecogniser.__module__].__file__).read_text(encoding="utf-8")
    assert not [line for line in source.splitlines() if line.startswith(("import pgmpy",
                                                                         "from pgmpy"))]


def test_save_load_round_trip(model, tmp_path):
    path = tmp_path / "nlu.bif"
    model.save(path)
    assert path.exists() and (tmp_path / "nlu.bif.json").exists()
    text = path.read_text(encoding="utf-8")
    assert "Confirm_no__Provide_Name_" in text and "Confirm(no)" not in text
    back = ActRecogniser.load(path)
    assert back.acts == model.acts and back.system_acts == model.system_acts
    assert np.array_equal(back.log_prior, model.log_prior)
    assert np.array_equal(back.log_binary, model.log_binary)
    for a, b in zip(back.log_context, model.log_context):
        assert np.array_equal(a, b)
    for u in load_utterances(UTTERANCES)[::25]:
        assert back.recognise(u.text, u.last_system_act, u.subtask) == \
            model.recognise(u.text, u.last_system_act, u.subtask)


def test_load_refuses_a_missing_sidecar(model, tmp_path):
    from flexhrl_cli.errors import SpecError

    path = tmp_path / "nlu.bif"
    model.save(path)
    (tmp_path / "nlu.bif.json").unlink()
    with pytest.raises(SpecError):
        ActRecogniser.load(path)


@pytest.mark.parametrize("item, what", [
    ("{text: hi, act: Greet}", "expected exactly the keys"),
    ("{text: hi, last_system_act: A, subtask: root, act: 3}", "every value must be a string"),
])
def test_a_bad_utterance_is_one_line_naming_the_item_once(tmp_path, item, what):
    from flexhrl_cli.errors import SpecError

    path = tmp_path / "utterances.yaml"
    path.write_text(f"- {{text: ok, last_system_act: A, subtask: root, act: B}}\n- {item}\n")
    with pytest.raises(SpecError) as err:
        load_utterances(path)
    line = err.value.line()
    assert what in line and "item 1" in line and str(path) in line
    assert "found {" in line and "found '{" not in line  # the item, quoted by repr only


@pytest.mark.parametrize("text", ["", "   ", "?!?", "asdfgh", "qwerty zxcv", "jfjfjfj",
                                  "日本語のテキスト", "🙂🙂", "\x00\x01", "\n\t"])
def test_unintelligible_input_is_none(model, text):
    act, p = model.recognise(text, QUESTION, "RobotAsks")
    assert act == NO_ACT and p == 1.0


@pytest.mark.parametrize("text", ["x" * 10_000, "yes " * 2_500, "número dos, s'il vous plaît",
                                  "Ünïcödé wörds", "ДА", None, 42])
def test_odd_input_never_raises(model, text):
    act, p = model.recognise(text, "Unknown(Act)", "nowhere")   # unknown context: summed out
    assert act in model.acts and 0.0 < p <= 1.0


def test_fit_rejects_unknown_labels(vocab):
    with pytest.raises(ValueError, match="unknown act"):
        ActRecogniser.fit([Utterance("hi", "Salutation(Greet)", "root", "Dance")], *vocab)


def test_the_context_alone_does_not_choose_the_act():
    """Issue 21: "I want to stop" at "Did you like playing?" is not "I liked it" (the typed text
    must support the act, TEXT_SUPPORT), while "yes" there still is."""
    from flexhrl_cli.dialogue.play import recogniser_for
    from flexhrl_cli.domain import load_domain

    r = recogniser_for(load_domain(Path(__file__).resolve().parents[2] / "domains/quiz.yaml"))
    for text in ("I want to stop", "no more", "enough"):
        assert r.recognise(text, "Request(GameFun)", "root")[0] != "Provide(GameFun=yes)"
    assert r.recognise("yes", "Request(GameFun)", "root")[0] == "Provide(GameFun=yes)"


# -- the context's guess alone (issue 21: "banana" was a yes to "Did you say the blue stand?") --
@pytest.fixture(scope="module")
def taxi_recogniser():
    pytest.importorskip("pgmpy")
    from flexhrl_cli.dialogue.play import recogniser_for, slot_words

    taxi = load_domain(Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml")
    return recogniser_for(taxi), slot_words(taxi)


@pytest.mark.parametrize("text, last, subtask, act", [
    ("banana", "confirmDestination", "where", "None"),   # Confirm(yes) 0.62 from the context
    ("banana", "askPayment", "pay", "None"),             # Provide(Payment) 0.67, the same
    ("here you are", "askPayment", "pay", "Provide(Payment)"),  # 0.67, but words it knows
    ("sorry?", "confirmDestination", "where", "Request(Repeat)"),  # 0.81, a detector fired
    ("yup", "confirmPayment", "pay", "Confirm(yes)"),    # 0.79, a new word, but a detector fired
    ("banana", "hello", "root", "Salutation(Greet)"),     # the context is sure (0.99)
])
def test_the_contexts_guess_alone_needs_a_sure_context(taxi_recogniser, text, last, subtask,
                                                       act):
    recogniser, words = taxi_recogniser
    assert recogniser.recognise(text, last, subtask, choices=words)[0] == act


def test_a_feature_no_utterance_fired_is_not_understood_and_is_saved(taxi_recogniser, tmp_path):
    recogniser, words = taxi_recogniser
    assert "hasIDontKnow" in recogniser.unheard and "hasYes" not in recogniser.unheard
    assert recogniser.recognise("no idea", "confirmDestination", "where", choices=words) == \
        ("None", 1.0)  # was Confirm(yes) at 0.80: the taxi would have driven off
    recogniser.save(tmp_path / "taxi.bif")
    again = ActRecogniser.load(tmp_path / "taxi.bif")
    assert again.unheard == recogniser.unheard
