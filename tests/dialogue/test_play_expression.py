"""Issue 21: the quiz robot's feeling follows the round's score. Express(Pride) and
Express(Sadness) are both allowed after any round and the reward does not tell them apart, so a
policy may pick "Oh, that was a bit sad." right before "Well done, you got 3 questions out of 3
right." Only what play says changes (the learning figures stay as they are): the templates'
``"ACTION Var=value"`` variations are said while Var has that value."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexhrl_cli.dialogue.nlg import Templates
from flexhrl_cli.dialogue.questions import load_questions
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import SpecError

from .scripted import ASKS, QUIZ

pytest.importorskip("pgmpy")

from .test_play_stdin import Person, quiz, quiz_answers, run  # noqa: E402,F401

BUNDLED = Templates.load(QUIZ.parent / "quiz" / "nlg.yaml", load_domain(QUIZ))
SAD = set(BUNDLED.variations["Express(Sadness)"]) | set(BUNDLED.when[
    "Express(Pride) GameScore=bad"])
GLAD = set(BUNDLED.variations["Express(Pride)"]) | set(BUNDLED.when[
    "Express(Sadness) GameScore=good"])


@pytest.mark.parametrize("seed", [0, 1])
def test_after_a_round_all_right_the_robot_is_never_sad(quiz, tmp_path, seed):
    bank = load_questions(quiz[0].play.questions)

    def right(p):
        return next(q.correct for q in bank if q.text in p.text)

    answers = quiz_answers(**{ASKS: right, "Provide(Question,Again)": right,
                              "Request(KeepPlaying)": "yes"})
    result = run(quiz, "flexible", tmp_path, Person(answers, stop_after=30), seed=seed)
    said = [t.text for t in result.session.log if t.act.startswith("Express(")
            and t.act in ("Express(Pride)", "Express(Sadness)")]
    rounds = [t.text for t in result.session.log if t.act == "Provide(GamePerformance,you)"]
    assert said and rounds and all("3" in r for r in rounds)  # every round: 3 out of 3
    assert not SAD & set(said), said
    assert set(said) <= GLAD


@pytest.mark.parametrize("action, score, feeling", [
    ("Express(Pride)", "good", GLAD), ("Express(Pride)", "bad", SAD),
    ("Express(Sadness)", "good", GLAD), ("Express(Sadness)", "bad", SAD)])
def test_the_expression_said_is_the_scores_whichever_act(action, score, feeling):
    for k in range(6):
        text = BUNDLED.say(action, {}, lambda k=k: k / 6, {"GameScore": score})
        assert text in feeling, (action, score, text)


def test_a_variation_for_a_value_names_an_action_a_variable_and_one_of_its_values(tmp_path):
    domain = load_domain(QUIZ)
    for key in ["Express(Pride) GameScore=great", "Express(Joy) GameScore=bad",
                "Express(Pride) Score=bad"]:
        path = Path(tmp_path) / "nlg.yaml"
        path.write_text(f'format: 1\ntemplates:\n  "{key}": ["Hm."]\n', encoding="utf-8")
        with pytest.raises(SpecError) as caught:
            Templates.load(path, domain)
        assert key in caught.value.line() and "nlg.yaml" in caught.value.line()
