"""Issue 21, "understood means done": a request understood where it cannot take effect now is
done at the next point where it can, or the robot says why not; never "I didn't understand".

Under strict control (the paper's baseline) the robot cannot leave a subtask before it ends:
"I want to stop playing" or "let me ask you" in the middle of a round is said to wait for the
round's end, and is done then; the taxi's passenger who changes their destination on the way is
told that the route stays.  At the taxi's fare, "take me to red" is no promise ("as soon as we
get there": they are there) but why not.  Each case is typed through a pipe as well
(``typed``: the library conversation, then the same lines on `flexhrl play`'s stdin).
"""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from .test_play_stdin import (ASKS, OWN_LINES, TAXI, Person, quiz,  # noqa: F401,E402
                              quiz_answers, robot, taxi, typed)
from .test_play_stdin_taxi import passenger  # noqa: E402

NOT_UNDERSTOOD = ("didn't understand", "did not catch", "not sure what you mean", "pardon",
                  "didn't catch", "didn't get")
ROUND_END = ("Provide(GamePerformance,you)", "Provide(GamePerformance,I)")


def _after(log, text):
    """The turns after the person's line ``text`` (the first time they typed it)."""
    at = next(i for i, t in enumerate(log) if t["speaker"] == "user" and t["text"] == text)
    return log[at + 1:]


def _acts(turns):
    return [t["act"] for t in robot(turns) if t["act"] not in OWN_LINES | {"NotNow"}]


@pytest.mark.parametrize("wait", [None, 1])
def test_strict_a_stop_in_mid_round_waits_for_the_round_and_ends_the_game(quiz, tmp_path,
                                                                          monkeypatch, wait):
    if wait is not None:  # a kept request that ages at every step: held, it does not meanwhile
        monkeypatch.setattr("flexhrl_cli.dialogue.conversation.PENDING_STEPS", wait)
    stop = "I want to stop playing"
    person = Person(quiz_answers(**{ASKS: [stop, "number two"]}))
    result, output, saved = typed(quiz, "strict", tmp_path, person)
    after = _after(saved["log"], stop)
    said = after[0]["text"]
    assert after[0]["speaker"] == "robot" and ("finish this round" in said or
                                               "this round is over" in said), said
    assert not any(w in said.lower() for w in NOT_UNDERSTOOD)
    acts = _acts(after)
    end = next(i for i, a in enumerate(acts) if a in ROUND_END)  # the round is finished ...
    assert ASKS in acts[:end]
    rest = acts[end + 1:]  # ... then the game ends: no other round, no "keep playing?"
    assert ASKS not in rest and "Request(KeepPlaying)" not in rest, rest
    assert "Provide(NewRound)" not in rest and "Offer(SwitchRole)" not in rest
    assert any(a.startswith("Provide(GlobalGameScore") for a in rest)
    told = [t["text"] for t in robot(after)]
    assert told.index("As you asked, let's stop here.") > told.index(  # said once it is done
        next(t["text"] for t in robot(after) if t["act"] in ROUND_END))
    assert rest[-1].startswith("Salutation(Closing")
    assert result.ended == "goodbye"
    assert "NAO: Let's finish this round first, then we can stop." in output or \
        "We can stop as soon as this round is over." in output


@pytest.mark.parametrize("switch, first, then", [
    ("let me ask you a question now", "you ask me", "Request(Question)"),
    ("now you ask me a question", "I will ask you", ASKS)])
def test_strict_a_role_switch_in_mid_round_waits_for_the_round_and_is_done(
        quiz, tmp_path, switch, first, then):
    asks = "What is the capital of France? 1 Paris, 2 Rome or 3 Madrid"
    answers = quiz_answers(**{ASKS: [switch, "number two"], "Request(Asker)": first,
                              "Request(AskerAgain)": first, "Request(Question)": [switch, asks],
                              "Request(KeepPlaying)": "yes", "Provide(Answer)": "yes, that's right",
                              "Provide(Answer,Guess)": "yes, that's right",
                              "Express(Failure)+Request(CorrectAnswer)": "Paris"})
    person = Person(answers, stop_after=60)
    _, _, saved = typed(quiz, "strict", tmp_path, person)
    after = _after(saved["log"], switch)
    said = after[0]["text"]
    assert after[0]["speaker"] == "robot" and "this round" in said, said
    assert not any(w in said.lower() for w in NOT_UNDERSTOOD)
    acts = _acts(after)
    end = next(i for i, a in enumerate(acts) if a in ROUND_END)
    rest = acts[end + 1:]
    switched = next(i for i, a in enumerate(rest) if a.startswith("SwitchRole"))
    asked = rest.index(then)  # the other one asks now, as the person wanted
    assert switched < asked and ASKS not in rest[:asked] and "Request(Question)" not in \
        rest[:asked], rest
    assert "Request(KeepPlaying)" not in rest[:asked]  # "yes, and I ask": not asked again


def test_strict_a_change_of_destination_on_the_way_is_declined_with_a_reason(taxi, tmp_path):
    person, state = passenger()
    _, output, saved = typed(taxi, "strict", tmp_path, person, domain_file=TAXI, user="Kofi")
    log = saved["log"]
    change = next(i for i, t in enumerate(log) if t["act"] == "ChangeDestination")
    said = log[change + 1]
    assert said["speaker"] == "robot" and "can't change the route" in said["text"], said
    first, second = state["went"][0], state["went"][1]
    out = next(t for t in log if t["act"] == "putdown")
    assert first in out["text"] and second not in out["text"]  # it kept to the route, as said
    assert "TAXI: Sorry, I can't change the route" in output


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_at_the_fare_a_new_destination_gets_why_not_and_no_promise(taxi, tmp_path, control):
    person, _ = passenger(change_at=99)
    person.answers["askPayment"] = ["take me to the red stand", "here you go"]
    _, _, saved = typed(taxi, control, tmp_path, person,
                        domain_file=TAXI, user="Kofi")
    after = _after(saved["log"], "take me to the red stand")
    said = after[0]["text"]
    assert after[0]["speaker"] == "robot" and "as soon as" not in said, said
    assert "already here" in said and "can't" in said
    assert not any(w in said.lower() for w in NOT_UNDERSTOOD)
    assert _acts(after)[-1] == "bye"  # and the ride ends as it would have


@pytest.mark.parametrize("control", ["flexible", "strict"])
@pytest.mark.parametrize("said, then", [("I'll ask", "Request(Question)"),
                                        ("you ask me", ASKS)])
def test_who_asks_said_to_shall_we_play_is_yes_and_that_one_asks(quiz, tmp_path, control,
                                                                 said, then):
    answers = quiz_answers(**{"Request(PlayGame)": said, "Request(PlayGameAgain)": said,
                              "Request(Asker)": "I don't know", "Request(AskerAgain)": "hmm",
                              "Request(Question)": "What is the capital of France? 1 Paris, "
                                                   "2 Rome or 3 Madrid"})
    person = Person(answers, stop_after=12)
    _, _, saved = typed(quiz, control, tmp_path, person)
    after = _after(saved["log"], said)
    assert after[0]["speaker"] == "robot" and after[0]["act"] != "Later", after[0]
    assert not any(w in after[0]["text"].lower() for w in NOT_UNDERSTOOD)
    acts = _acts(after)
    assert "Request(PlayGame)" not in acts and "Request(PlayGameAgain)" not in acts  # yes
    asked = acts.index(then)  # and the one they said asks, without "Who asks first?"
    assert "Request(Asker)" not in acts[:asked] and "Request(AskerAgain)" not in acts[:asked]
