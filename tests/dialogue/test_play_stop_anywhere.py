"""Issue 21: "I want to stop playing" is understood at every point of the quiz (play's `acts:
anywhere`): at "Shall we play?" it is no, at "Who asks first?" and at "Try again" the game
stops (under strict control, in mid-round, it waits for the round's end), and at "Did you like
it?" the robot says why it asks on, never that it did not understand.  Each case is typed
through a pipe as well (``typed``: the library conversation, then the same lines on `flexhrl
play`'s stdin).
"""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from .test_play_stdin import Person, quiz, quiz_answers, robot, typed  # noqa: F401,E402

STOP = "I want to stop playing"
NOT_UNDERSTOOD = ("didn't understand", "did not catch", "not sure what you mean", "pardon",
                  "didn't catch", "didn't get", "did not understand", "did not get")
AGAIN = "Feedback(IncorrectAnswer)+Request(AnswerAgain)"
TRIES = ["number one", "number two", "number three", "number four"]  # one is wrong
ROUND = ("Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer)", AGAIN)


def _after(log, text):
    """The turns after the person's first line ``text``, and that line's turn."""
    at = next(i for i, t in enumerate(log) if t["speaker"] == "user" and t["text"] == text)
    return log[at], log[at + 1:]


def _understood(turn, after):
    assert turn["act"] == "Stop(Game)", turn
    said = robot(after)[0]["text"]
    assert not any(w in said.lower() for w in NOT_UNDERSTOOD), said
    return said


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_stop_at_shall_we_play_is_no(quiz, tmp_path, control):
    person = Person(quiz_answers(**{"Request(PlayGame)": STOP,
                                    "Request(PlayGameAgain)": "no thanks"}))
    _, _, saved = typed(quiz, control, tmp_path, person)
    turn, after = _after(saved["log"], STOP)
    _understood(turn, after)
    acts = [t["act"] for t in robot(after)]
    assert acts[0] in ("Request(PlayGameAgain)", "Salutation(Closing,NoPlay)"), acts
    assert not any(a in ROUND for a in acts)  # no game is played


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_stop_at_who_asks_first_ends_the_game(quiz, tmp_path, control):
    person = Person(quiz_answers(**{"Request(Asker)": STOP, "Request(AskerAgain)": STOP,
                                    "Request(GameFun)": "yes"}))
    result, _, saved = typed(quiz, control, tmp_path, person)
    turn, after = _after(saved["log"], STOP)
    _understood(turn, after)
    acts = [t["act"] for t in robot(after)]
    assert acts[0].startswith("Provide(GlobalGameScore"), acts  # the game is over at once
    assert not any(a in ROUND or a == "Request(Question)" for a in acts)
    assert acts[-1].startswith("Salutation(Closing") and result.ended == "goodbye"


def test_stop_at_try_again_ends_the_game(quiz, tmp_path):
    person = Person(quiz_answers(**{ROUND[0]: TRIES, AGAIN: STOP,
                                    "Request(GameFun)": "yes"}))
    result, _, saved = typed(quiz, "flexible", tmp_path, person)
    turn, after = _after(saved["log"], STOP)
    _understood(turn, after)
    acts = [t["act"] for t in robot(after)]
    assert acts[0].startswith("Provide(GlobalGameScore"), acts
    assert not any(a in ROUND for a in acts) and result.ended == "goodbye"


def test_strict_stop_at_try_again_waits_for_the_round(quiz, tmp_path):
    person = Person(quiz_answers(**{ROUND[0]: TRIES, AGAIN: [STOP, "number two"]}))
    _, _, saved = typed(quiz, "strict", tmp_path, person)
    turn, after = _after(saved["log"], STOP)
    said = _understood(turn, after)
    assert "finish this round" in said or "this round is over" in said, said
    acts = [t["act"] for t in robot(after)]
    assert "Request(KeepPlaying)" not in acts  # the kept stop answers "keep playing?" as no
    assert acts[-1].startswith("Salutation(Closing")


def test_stop_at_did_you_like_it_is_no_answer_and_says_why_it_asks_on(quiz, tmp_path):
    control = "flexible"  # (the strict test policy closes without asking it)
    person = Person(quiz_answers(**{"Request(GameFun)": [STOP, "yes"]}))
    result, output, saved = typed(quiz, control, tmp_path, person)
    turn, after = _after(saved["log"], STOP)
    said = _understood(turn, after)
    assert said.startswith("Okay, we'll keep it short.") and said.endswith("?"), said
    nxt = next(t for t in saved["log"][saved["log"].index(turn) + 1:] if t["speaker"] == "user")
    assert nxt["text"] == "yes" and nxt["act"] == "Provide(GameFun=yes)"
    assert result.ended == "goodbye" and "keep it short" in output


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_yes_after_the_robots_answer_means_it_was_right(quiz, tmp_path, control):
    person = Person(quiz_answers(**{"Request(Asker)": "I will ask",
                                    "Request(AskerAgain)": "I will ask",
                                    "Provide(Answer)": "yes", "Provide(Answer,Guess)": "yes"}),
                    stop_after=30)
    _, output, saved = typed(quiz, control, tmp_path, person)
    log = saved["log"]
    said = [i for i, t in enumerate(log) if t["speaker"] == "robot" and
            t["act"].startswith("Provide(Answer")]
    assert said, [t["act"] for t in robot(log)]
    for i in said:  # "My answer is Paris." - "yes" - "Yay, I got it!"
        reply = log[i + 1]
        assert reply["speaker"] == "user" and reply["text"] == "yes"
        assert reply["act"] == "Confirm(yes)", reply
        assert log[i + 2]["act"] == "Express(Success)", log[i + 2]
    assert not any(w in output.lower() for w in NOT_UNDERSTOOD)
