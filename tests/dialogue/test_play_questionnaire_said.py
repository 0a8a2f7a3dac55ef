"""Issue 21: the questionnaire as a participant reads it, through a pipe: "no" to "(Q4) Was it
easy to answer questions?" is not "skip the rest"; the robot asks for a number (1: not at all)."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from .scripted import QUIZ, piped, sessions  # noqa: E402
from .test_play_questions_said import quiz  # noqa: E402,F401


@pytest.mark.parametrize("said", ["no", "yes", "not really"])
def test_yes_or_no_to_a_rating_asks_for_a_number_and_keeps_the_rest(quiz, tmp_path,  # noqa: F811
                                                                    said):
    policy = quiz[1]
    lines = ["I'm Ola", "bye", "4", "4", "4", said, "2", "3", "3", "3", "3", "3"]
    code, output = piped(["play", str(QUIZ), "--policy", str(policy),
                          "--data-dir", str(tmp_path)], lines)
    assert code == 0, output
    answers = sessions(tmp_path)[0]["answers"]
    assert answers == {"Q1": 4, "Q2": 4, "Q3": 4, "Q4": 2, "Q5": 3, "Q6": 3, "Q7": 3, "Q8": 3,
                       "Q9": 3}, output
    assert "answer with a number from 1 to 5" in output


def test_skip_still_skips_the_rest_and_keeps_what_was_given(quiz, tmp_path):  # noqa: F811
    lines = ["I'm Ola", "bye", "4", "5", "skip"]
    code, output = piped(["play", str(QUIZ), "--policy", str(quiz[1]),
                          "--data-dir", str(tmp_path)], lines)
    assert code == 0, output
    assert sessions(tmp_path)[0]["answers"] == {"Q1": 4, "Q2": 5}
