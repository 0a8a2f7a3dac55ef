"""NLG templates: the bundled file covers the quiz, choices are seeded and never repeat in a row,
placeholders are filled (or stay visible), and every way a template file can be wrong is
reported with ``file:line``."""

from __future__ import annotations

import re
from collections.abc import Callable
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.dialogue.nlg import PLACEHOLDERS, Templates, fill, placeholders
from flexhrl_cli.engine.randomness import RandomStream
from flexhrl_cli.errors import SpecError, UsageError
from flexhrl_cli.writers.files import write_text_atomic
from flexhrl_cli.domain import Domain, load_domain

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
NLG = ROOT / "domains" / "quiz" / "nlg.yaml"
ASK = "Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer)"


@pytest.fixture(scope="module")
def quiz() -> Domain:
    return load_domain(QUIZ)


@pytest.fixture(scope="module")
def bundled(quiz: Domain) -> Templates:
    return Templates.load(NLG, quiz)


def stream(seed: int) -> RandomStream:
    return RandomStream(np.random.default_rng(seed))


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "nlg.yaml"
    write_text_atomic(path, text)
    return path


# --------------------------------------------------------------------------- the bundled file

def test_every_action_has_three_to_five_own_variations(quiz: Domain, bundled: Templates) -> None:
    names = [a.name for a in quiz.actions]
    assert list(bundled.variations) == names
    assert bundled.fallbacks == ()
    for name in names:
        assert 3 <= len(bundled.variations[name]) <= 5, name
        assert len(set(bundled.variations[name])) == len(bundled.variations[name])


def test_bundled_texts_are_spoken_sentences(bundled: Templates) -> None:
    for name, texts in bundled.variations.items():
        for text in texts:
            assert "[" not in text, (name, text)  # no stage directions like "[checks]"
            assert text[-1] in ".?!", (name, text)
            assert set(placeholders(text)) <= set(PLACEHOLDERS)


def test_table_v_utterances_are_among_the_variations(bundled: Templates) -> None:
    assert "Hi, my name is NAO. What's your name?" in bundled.variations["Salutation(Greet)"]
    assert "Hello there! I'm NAO, and you are?" in bundled.variations["Salutation(Greet)"]
    assert "Okay, I'll ask you." in bundled.variations["SwitchRole(Asker=robot)"]
    assert "Shall we keep playing?" in bundled.variations["Request(KeepPlaying)"]


def test_the_question_act_reads_the_question_and_its_choices(bundled: Templates) -> None:
    for text in bundled.variations[ASK]:
        assert "{question}" in text and "{choices}" in text, text


# ------------------------------------------------------------------------------ choosing

def test_choice_is_a_function_of_the_seed(quiz: Domain) -> None:
    def run(seed: int) -> list[str]:
        templates = Templates.load(NLG, quiz)
        u = stream(seed)
        return [templates.say(a.name, {"name": "Harry"}, u) for a in quiz.actions for _ in range(3)]

    assert run(7) == run(7)
    assert run(7) != run(8)


def test_one_draw_per_utterance(bundled: Templates) -> None:
    draws = []

    def u() -> float:
        draws.append(1)
        return 0.5

    bundled.reset()
    for _ in range(10):
        bundled.say("Salutation(Greet)", {}, u)
    bundled.say("Salutation(WithName)", {"name": "Ana"}, u)
    assert len(draws) == 11


def test_never_the_same_variation_twice_in_a_row(quiz: Domain) -> None:
    templates = Templates.load(NLG, quiz)
    u = stream(3)
    for action in ("Salutation(Greet)", "Feedback(CorrectAnswer)", "Provide(Answer)"):
        said = [templates.say(action, {"choice": "Tokyo"}, u) for _ in range(400)]
        assert all(a != b for a, b in pairwise(said)), action
        assert set(said) == {fill(t, {"choice": "Tokyo"}) for t in templates.variations[action]
                             if set(placeholders(t)) <= {"choice"}}  # every one that can be


def test_no_repeat_is_per_act_and_uniform_over_the_others(tmp_path: Path, quiz: Domain) -> None:
    templates = Templates.load(write(tmp_path, """format: 1
templates:
  Request(KeepPlaying): ["A.", "B.", "C.", "D."]
  Stop(Game): ["X.", "Y."]
"""), quiz)
    def fixed(value: float) -> Callable[[], float]:
        return lambda: value

    assert templates.say("Request(KeepPlaying)", {}, fixed(0.0)) == "A."
    assert templates.say("Stop(Game)", {}, fixed(0.0)) == "X."  # other acts do not interfere
    # after A, a draw in [0, 1) picks among B, C, D uniformly
    assert templates.say("Request(KeepPlaying)", {}, fixed(0.0)) == "B."
    assert templates.say("Request(KeepPlaying)", {}, fixed(0.0)) == "A."
    assert templates.say("Request(KeepPlaying)", {}, fixed(0.999)) == "D."
    assert templates.say("Request(KeepPlaying)", {}, fixed(0.5)) == "B."
    assert templates.say("Stop(Game)", {}, fixed(0.0)) == "Y."
    templates.reset()
    assert templates.say("Request(KeepPlaying)", {}, fixed(0.0)) == "A."


def test_a_single_variation_is_said_every_time(tmp_path: Path, quiz: Domain) -> None:
    templates = Templates.load(write(tmp_path, "format: 1\ntemplates:\n  Stop(Game): Enough.\n"),
                               quiz)
    u = stream(1)
    assert [templates.say("Stop(Game)", {}, u) for _ in range(3)] == ["Enough."] * 3


def test_an_unknown_act_is_a_usage_error(bundled: Templates) -> None:
    with pytest.raises(UsageError, match="no text for this dialogue act") as info:
        bundled.say("Salutation(Greeet)", {}, stream(0))
    assert "Salutation(Greet)" in str(info.value)


# ---------------------------------------------------------------------------- placeholders

def test_placeholders_are_filled(bundled: Templates) -> None:
    values = {"question": "What is a typical magic instrument?",
              "choices": "1 guitar, 2 drums, 3 violin, 4 flute"}
    u = stream(0)
    for _ in range(10):
        text = bundled.say(ASK, values, u)
        assert "What is a typical magic instrument?" in text
        assert "1 guitar, 2 drums, 3 violin, 4 flute" in text
        assert "{" not in text


def test_missing_values_stay_visible_and_values_are_not_expanded_again() -> None:
    assert fill("Nice to meet you, {name}. {rounds}", {"name": "Harry"}) == \
        "Nice to meet you, Harry. {rounds}"
    assert fill("Hi {name}!", {"name": "{score}", "score": "no"}) == "Hi {score}!"
    assert fill("{right} of {asked}", {"right": 2, "asked": 3}) == "2 of 3"


def test_actions_left_out_fall_back_to_their_say(tmp_path: Path, quiz: Domain) -> None:
    templates = Templates.load(write(tmp_path, """format: 1
templates:
  Salutation(Greet):
    - "Hello!"
    - "Hi!"
"""), quiz)
    assert "Salutation(Greet)" not in templates.fallbacks
    assert len(templates.fallbacks) == len(quiz.actions) - 1
    say = {a.name: a.say for a in quiz.actions}
    assert templates.variations["Salutation(WithName)"] == (say["Salutation(WithName)"],)
    assert templates.say("Salutation(WithName)", {"name": "Chen"}, stream(0)) == \
        "Nice to meet you, Chen."


# ------------------------------------------------------------------------------ validation

BAD = [
    # (file text, message, line)
    ("format: 1\ntemplates:\n  Salutation(Greet): [Hi.]\n  Salutation(Greeting):\n    - Hi.\n",
     "unknown action", 4),
    ("format: 1\ntemplates:\n  Stop(Game):\n    - Bye.\n    - Bye {nmae}.\n",
     "unknown placeholder", 5),
    ("format: 1\ntemplates:\n  Stop(Game):\n    - Bye.\n    - \"Bye { name }.\"\n",
     "stray brace", 5),
    ("format: 1\ntemplates:\n  Stop(Game):\n    - Bye.\n    - \"Bye {name.\"\n",
     "stray brace", 5),
    ("format: 1\ntemplates:\n  Stop(Game): []\n", "non-empty list", 3),
    ("format: 1\ntemplates:\n  Stop(Game):\n    - Bye.\n    - \"  \"\n",
     "non-empty string", 5),
    ("format: 1\ntemplates:\n  Stop(Game):\n    - Bye.\n    - 42\n", "non-empty string", 5),
    ("format: 1\ntemplates:\n  Stop(Game):\n    - Bye.\n    - Bye.\n",
     "duplicate variation", 5),
    (("format: 1\ntemplates:\n  Stop(Game): [Bye.]\n  Request(GameFun): [Fun?]\n"
      "  Stop(Game): [Ciao.]\n"), "action listed twice", 5),
    ("format: 2\ntemplates: {}\n", "unsupported NLG template format", 1),
    ("format: 1\ntemplate: {}\n", "unknown top-level key", 2),
    ("templates: {}\n", "missing key 'format'", None),
    ("format: 1\ntemplates: [a, b]\n", "must be a mapping", 2),
    ("format: 1\ntemplates:\n  Stop(Game): [\"Bye.\"\n", "YAML does not parse", None),
]


@pytest.mark.parametrize("text, message, line", BAD, ids=[b[1] for b in BAD])
def test_bad_files_name_the_file_and_line(tmp_path: Path, quiz: Domain, text: str,
                                          message: str, line: int | None) -> None:
    path = write(tmp_path, text)
    with pytest.raises(SpecError, match=re.escape(message)) as info:
        Templates.load(path, quiz)
    where = info.value.where or ""
    assert where.startswith(str(path))
    if line is not None:
        assert where.startswith(f"{path}:{line}"), where
    assert "\n" not in str(info.value)


def test_unknown_action_suggests_the_closest(tmp_path: Path, quiz: Domain) -> None:
    path = write(tmp_path, "format: 1\ntemplates:\n  Salutation(Greeting): [Hi.]\n")
    with pytest.raises(SpecError) as info:
        Templates.load(path, quiz)
    assert info.value.expected == "'Salutation(Greet)'"


def test_missing_file(tmp_path: Path, quiz: Domain) -> None:
    with pytest.raises(SpecError, match="not found"):
        Templates.load(tmp_path / "nope.yaml", quiz)
