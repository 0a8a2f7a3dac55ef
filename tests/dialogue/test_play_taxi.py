"""Issue 21: the taxi as a passenger would see it, through a pipe: the narration says what
happened (a slip in words too), "sorry, how much?" gets the fare again, "no, the red one"
corrects; at the greeting Enter goes on and a destination said there is the destination."""

from __future__ import annotations

import re

import pytest

pytest.importorskip("pgmpy")

import numpy as np  # noqa: E402

from flexhrl_cli.dialogue.conversation import Reply  # noqa: E402
from flexhrl_cli.dialogue.nlg import Templates  # noqa: E402
from flexhrl_cli.dialogue.play import recogniser_for  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402
from flexhrl_cli.world.human import HumanWorld  # noqa: E402
from flexhrl_cli.world.world import build  # noqa: E402

from .scripted import TAXI, Person, conversation, piped, sessions, transcript  # noqa: E402

MOVES = ("north", "south", "east", "west")
MOVE = re.compile(r"from (\d,\d)\b.*?(?:now|still) at (\d,\d)")


@pytest.fixture(scope="module")
def taxi(tmp_path_factory):
    domain = load_domain(TAXI)
    policy = train_and_save(domain, "flexible", tmp_path_factory.mktemp("taxi-policy"),
                            episodes=3000, seed=1, evaluate=0, world="declared").files[0]
    return domain, policy, recogniser_for(domain)


def passenger(**more):
    return {"hello": "hello", "askDestination": "to the blue stand please",
            "rejectDestination": "the blue stand", "confirmDestination": "yes",
            "askPayment": "seven fifty, here you go", "rejectPayment": "here you go",
            "confirmPayment": "yes", **{m: "" for m in MOVES},
            "pickup": "", "putdown": "", "acknowledgeDestination": "", **more}


def ride(taxi, tmp_path, person, seed):
    return conversation(taxi, TAXI, tmp_path, person, seed)


def test_the_narration_says_where_the_taxi_went_slips_too(taxi, tmp_path):
    slips = 0
    for seed in range(4):
        log = ride(taxi, tmp_path / str(seed), Person(passenger(), stop_after=60), seed)
        moves = [t for t in log if t.get("act") in MOVES]
        assert moves, transcript(log)
        where = [MOVE.search(t["text"]) for t in moves]
        assert all(where), [t["text"] for t in moves]
        for a, b in zip(where, where[1:]):
            assert b.group(1) == a.group(2)  # each move starts where the last one ended
        for t, w in zip(moves, where):
            (x0, y0), (x1, y1) = (map(int, w.group(k).split(",")) for k in (1, 2))
            step = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
            slips += (x1 - x0, y1 - y0) not in (step[t["act"]], (0, 0))
    assert slips > 0  # the seeded rides include a slip, and it is told as it happened


def test_sorry_how_much_gets_the_fare_again(taxi, tmp_path):
    person = Person(passenger(askPayment="sorry, how much?"), stop_after=60)
    log = ride(taxi, tmp_path, person, 0)
    at = next(i for i, t in enumerate(log) if t["text"] == "sorry, how much?")
    answer = log[at + 1]
    assert answer["speaker"] == "robot" and re.search(r"7\.50|seven (pounds )?fifty",
                                                      answer["text"]), transcript(log)
    assert "That's right" not in answer["text"]


def test_no_the_red_one_corrects_the_destination(taxi, tmp_path):
    person = Person(passenger(confirmDestination=["no, the red one", "yes"]), stop_after=60)
    log = ride(taxi, tmp_path, person, 1)
    at = next(i for i, t in enumerate(log) if t["text"] == "no, the red one")
    assert log[at]["act"] == "Confirm(no)+Provide(Destination)"
    nxt = log[at + 1]
    assert "didn't get" not in nxt["text"] and nxt["act"] not in ("Clarify", "WayOn")
    assert "red" in nxt["text"], transcript(log)
    out = next(t for t in log if t.get("act") == "putdown")
    assert "red stand" in out["text"]


@pytest.mark.parametrize("at, first", [("confirmDestination", "banana"),
                                       ("askPayment", "whatever"), ("confirmPayment", "hmm"),
                                       ("confirmDestination", "no idea"),
                                       ("askPayment", "I don't know")])
def test_a_word_that_says_nothing_is_not_understood(taxi, tmp_path, at, first):
    # found in tmux and probed: "banana" at "Did you say the blue stand?" was Confirm(yes)
    # (0.622), "whatever" at the fare Provide(Payment): the context's guess, not the words';
    # "no idea" there was a yes too (0.799) and "I don't know" at the fare a payment (0.706):
    # hasIDontKnow fired, which no taxi utterance fires'
    person = Person(passenger(**{at: [first, passenger()[at]]}), stop_after=60)
    log = ride(taxi, tmp_path, person, 0)
    i = next(i for i, t in enumerate(log) if t["text"] == first)
    assert log[i]["act"] == "None", transcript(log)
    assert log[i + 1]["act"] == "Clarify", transcript(log)


def test_the_taxi_asks_its_own_questionnaire(taxi, tmp_path):
    log = ride(taxi, tmp_path, Person(passenger(), stop_after=60), 0)
    code, output = piped(["report", str(tmp_path / "cli" / "sessions"), "--domain", "taxi"], [])
    asked = [t["text"] for t in sessions(tmp_path / "cli")[0]["log"]] or log
    assert code == 0 and "taxi" in sessions(tmp_path / "cli")[0]["questions"]["Q1"]
    assert not any("ask questions" in a for a in asked)
    assert "Was it easy to tell the taxi where to go?" in output


def test_junk_at_the_fare_never_gets_one_line_four_times(taxi, tmp_path):
    person = Person(passenger(askPayment="qwpr zzxv"), stop_after=80)
    log = ride(taxi, tmp_path, person, 0)
    robot = [t["text"] for t in log if t["speaker"] == "robot"]
    for i in range(len(robot) - 3):
        assert len(set(robot[i:i + 4])) > 1, robot[i:i + 4]
    assert any(t.get("act") == "WayOn" for t in log)


# -- the taxi's greeting (found in tmux on e9aa906) -------------------------------------------
def _greeting(log) -> int:
    return next(i for i, t in enumerate(log) if t["act"] == "hello")


def test_enter_at_the_greeting_lets_the_taxi_go_on(taxi, tmp_path):
    log = ride(taxi, tmp_path, Person(passenger(hello=""), stop_after=60), 0)
    at = _greeting(log)
    reply = log[at + 1]
    assert (reply["speaker"], reply["text"]) == ("user", ""), transcript(log)
    assert reply["act"] == "Salutation(Greet)"  # Enter is the acknowledgement expected here
    assert not any(t["act"] in ("Clarify", "WayOn", "Later", "NotNow") for t in log), \
        transcript(log)
    assert any(t["act"] == "putdown" for t in log), transcript(log)


@pytest.mark.parametrize("said", ["take me to the blue stand", "blue"])
def test_a_destination_said_at_the_greeting_is_the_destination(taxi, tmp_path, said):
    person = Person(passenger(hello=said, askDestination="to the red stand please",
                              rejectDestination="the red stand"), stop_after=60)
    log = ride(taxi, tmp_path, person, 0)
    at = _greeting(log)
    assert "blue" not in log[at]["text"]  # the passenger waits elsewhere
    assert (log[at + 1]["text"], log[at + 1]["act"]) == (said, "Provide(Destination)"), \
        transcript(log)
    assert not any(t["act"] == "Salutation(Greet)" for t in log)  # never a wrong label
    # the taxi goes on (no clarification, no second greeting, no "why not") and never asks
    assert not any(t["act"] in ("Clarify", "WayOn", "hello", "NotNow") for t in log[at + 1:]), \
        transcript(log)
    assert not any(t["act"] in ("askDestination", "rejectDestination") for t in log), \
        transcript(log)
    if log[at + 2]["act"] == "Later":  # "I'll do that when we get there": not if done at once
        assert log[at + 3]["act"] not in ("confirmDestination", "acknowledgeDestination")
    heard = [t for t in log if t["act"] in ("confirmDestination", "acknowledgeDestination")]
    assert heard and all("blue stand" in t["text"] for t in heard), transcript(log)
    out = next(t for t in log if t.get("act") == "putdown")
    assert "blue stand" in out["text"], transcript(log)


def test_here_you_go_at_the_greeting_is_a_payment_and_the_taxi_says_why_not(taxi, tmp_path):
    # "here you go" is Provide(Payment) from the words alone (0.914 >= the taxi's declared
    # play: words_alone 0.9); before any ride it has no effect, and the taxi says why not
    person = Person(passenger(hello="here you go"), stop_after=60)
    log = ride(taxi, tmp_path, person, 0)
    at = _greeting(log)
    assert (log[at + 1]["text"], log[at + 1]["act"]) == ("here you go", "Provide(Payment)"), \
        transcript(log)
    assert not any(t["act"] == "Salutation(Greet)" for t in log)  # never a wrong label
    why = log[at + 2]
    assert why["speaker"] == "robot" and why["act"] == "NotNow", transcript(log)
    assert re.search(r"\bpay", why["text"]) and "understand" not in why["text"]
    # no clarification, no second greeting: the taxi goes on, and the fare is asked at the end
    assert not any(t["act"] in ("Clarify", "WayOn", "hello") for t in log[at + 1:]), \
        transcript(log)
    out = next(i for i, t in enumerate(log) if t.get("act") == "putdown")
    assert any(t["act"] == "askPayment" for t in log[out:]), transcript(log)
    assert not any(t["act"] == "askPayment" for t in log[:out])


@pytest.mark.parametrize("said, act", [("hi", "Salutation(Greet)"),
                                       ("ok, thanks", "Salutation(Greet)"),  # 0.812: under 0.9
                                       ("yes, that's right", "Confirm(yes)")])  # 0.981
def test_other_words_at_the_greeting_let_the_taxi_go_on(taxi, tmp_path, said, act):
    log = ride(taxi, tmp_path, Person(passenger(hello=said), stop_after=60), 0)
    at = _greeting(log)
    assert (log[at + 1]["text"], log[at + 1]["act"]) == (said, act), transcript(log)
    # no clarification, no second greeting, no "no need to pay yet": the taxi just goes on
    assert log[at + 2]["act"] not in ("Clarify", "WayOn", "NotNow", "hello"), transcript(log)


def test_the_way_on_at_the_greeting_says_how_to_go_on(taxi, tmp_path):
    junk = ["qwpr zzxv"] * 3
    person = Person(passenger(hello=[*junk, ""]), stop_after=60)
    log = ride(taxi, tmp_path, person, 0)
    at = _greeting(log)
    way = next(t for t in log[at:] if t["act"] == "WayOn")
    assert "Enter" in way["text"] and "pay" not in way["text"], transcript(log)
    went_on = next(i for i, t in enumerate(log) if t["speaker"] == "user" and t["text"] == "")
    assert log[went_on]["act"] == "Salutation(Greet)"
    assert log[went_on + 1]["act"] not in ("Clarify", "WayOn"), transcript(log)


def test_a_slip_is_told_in_words(taxi, tmp_path):
    slips = 0
    step = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
    for seed in range(4):
        log = ride(taxi, tmp_path / str(seed), Person(passenger(), stop_after=60), seed)
        for t in (t for t in log if t.get("act") in MOVES):
            w = MOVE.search(t["text"])
            assert w, t["text"]
            (x0, y0), (x1, y1) = (map(int, w.group(k).split(",")) for k in (1, 2))
            dx, dy = step[t["act"]]
            meant = (min(max(x0 + dx, 0), 9), min(max(y0 + dy, 0), 4))
            slipped = (x1, y1) != meant
            slips += slipped
            assert ("slipped" in t["text"]) == slipped, t["text"]
    assert slips > 0


def test_a_slip_is_told_every_time_not_in_turn_with_the_plain_line():
    domain = load_domain(TAXI)
    templates = Templates.load(domain.play.templates, domain)
    draws = iter(np.random.default_rng(0).random(100))
    slipped = {"taxiLoc": "6,1", "now_taxiLoc": "7,1", "meant_taxiLoc": "5,1"}
    said = [templates.say("west", slipped, lambda: float(next(draws))) for _ in range(6)]
    assert all("slipped" in s and "5,1" in s for s in said), said
    plain = templates.say("west", {"taxiLoc": "6,1", "now_taxiLoc": "5,1"}, lambda: 0.5)
    assert plain == "[heads west from 6,1, now at 5,1]"


class _Counting:
    """A person who counts the steps that age a kept request."""

    def __init__(self) -> None:
        self.steps = 0

    def step(self) -> None:
        self.steps += 1

    def speak(self, *args) -> None:
        pass

    def narrate(self, *args) -> None:
        pass

    def reply(self, *args, **kw) -> Reply:
        return Reply("Salutation(Greet)", 1.0)


def test_the_taxis_own_moves_do_not_age_a_kept_request():
    domain = load_domain(TAXI)
    _, _, compiler = build(domain)
    person = _Counting()
    world = HumanWorld(domain, compiler, {s.name: i for i, s in enumerate(domain.subtasks)},
                       person)
    kb = [0] * len(domain.variables)
    u = np.random.default_rng(0).random
    world.reset(kb, lambda: float(u()))
    names = [a.name for a in domain.actions]
    for move in ("west", "north", "east", "south") * 3:  # a long drive to the passenger
        world.execute(names.index(move), kb, lambda: float(u()), None)
    assert person.steps == 0
    world.execute(names.index("hello"), kb, lambda: float(u()), None)  # a turn of the person's
    assert person.steps == 1


def test_here_you_go_at_where_to_is_not_understood_never_a_repeat(taxi, tmp_path):
    # "here you go" at "Where are you going?": the network with its context finds no act of
    # that point in it (P(None) 0.82), so it is not understood; it was Request(Repeat) (0.64,
    # "None" ruled out because a detector fired) and the taxi said its question again
    said = ["here you go", "to the blue stand please"]
    person = Person(passenger(askDestination=said), stop_after=60)
    log = ride(taxi, tmp_path, person, 0)
    at = next(i for i, t in enumerate(log) if t["text"] == "here you go")
    assert log[at]["act"] == "None", transcript(log)
    assert log[at + 1]["act"] == "Clarify", transcript(log)
    assert not any(t["act"] == "Request(Repeat)" for t in log), transcript(log)


def test_a_confident_none_of_the_network_is_not_understood(taxi):
    # the recogniser itself: the network's "None" at 0.5 or more is "None", even where a
    # detector fired; "here you go" at the fare stays a payment
    recogniser = taxi[2]
    assert recogniser.recognise("here you go", "askDestination", "where")[0] == "None"
    assert recogniser.recognise("here you go", "askPayment", "pay")[0] == "Provide(Payment)"
    assert recogniser.recognise("sorry, how much?", "askPayment", "pay")[0] == "Request(Repeat)"
