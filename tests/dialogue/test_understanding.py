"""The choices a person reads out, self-corrections, and which choice an answer names."""

from __future__ import annotations

import pytest

from flexhrl_cli.dialogue.understanding import choices_of, corrected, their_choice


@pytest.mark.parametrize("text, choices", [
    ("How many legs does a spider have? 6, 8 or 10", ["6", "8", "10"]),
    ("What is 1+1? 1, 2 or 3", ["1", "2", "3"]),
    ("How many legs? 6 legs, 8 legs or 10 legs", ["6 legs", "8 legs", "10 legs"]),
    ("What is the capital of France? 1 Paris, 2 Rome or 3 Madrid", ["Paris", "Rome", "Madrid"]),
    ("1 condensation 2 ice 3 steam", ["condensation", "ice", "steam"]),
    ("which gas? 1. oxygen 2. carbon dioxide 3. nitrogen",
     ["oxygen", "carbon dioxide", "nitrogen"]),
    ("the choices are red, green or blue", ["red", "green", "blue"]),
    ("options: a, b or c", ["a", "b", "c"]),
    ("What is it?", []),
])
def test_choices_read_out(text, choices):
    assert choices_of(text) == choices


@pytest.mark.parametrize("text, meant", [
    ("oh wait, I changed my mind: Jupiter", "Jupiter"), ("actually Jupiter", "Jupiter"),
    ("no wait - Jupiter", "Jupiter"), ("I meant Jupiter", "Jupiter"), ("Jupiter", "Jupiter"),
    ("wait, I changed my mind, let's keep playing", "let's keep playing"),
    ("what do you mean", "what do you mean"),
])
def test_self_corrections(text, meant):
    assert corrected(text) == meant


@pytest.mark.parametrize("text", ["8", "eight", "the right answer is 8", "it was the second one",
                                  "actually 8", "number two"])
def test_their_answer_by_name_or_position(text):
    assert their_choice(["6", "8", "10"], text) == 1
