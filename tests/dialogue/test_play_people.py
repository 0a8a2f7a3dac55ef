"""Issue 21: `flexhrl play` never traps or misreads a participant, and knows a returning one.

Each case of the issue is played through the library with a scripted person, then the same
lines go through a pipe into `flexhrl play`, whose saved session must hold the same
conversation.  Everything is seeded, so every check holds on every run.
"""

from __future__ import annotations

import json

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.play import play, recogniser_for  # noqa: E402
from flexhrl_cli.dialogue.profile import load_profile  # noqa: E402
from flexhrl_cli.dialogue.questions import load_questions  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402

from .scripted import ASKS, QUIZ, Person, piped, quiz_answers, sessions, transcript  # noqa: E402

FAILURE = "Express(Failure)+Request(CorrectAnswer)"
SPIDER = "How many legs does a spider have? 6, 8 or 10"


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    domain = load_domain(QUIZ)
    folder = tmp_path_factory.mktemp("quiz-policies")
    policies = {c: train_and_save(domain, c, folder / c, episodes=1500, seed=1, evaluate=0,
                                  world="declared").files[0] for c in ("flexible", "strict")}
    # a policy that asks "Did you like playing?" at the end (seed 1's thank and go)
    policies["asks fun"] = train_and_save(domain, "flexible", folder / "fun", episodes=1500,
                                          seed=2, evaluate=0, world="declared").files[0]
    return domain, policies, recogniser_for(domain)


def typed(quiz, tmp_path, person, control="flexible", user=None, data=None, policy=None):
    """The library conversation, then its lines through a pipe: (result, output, saved)."""
    domain, policies, recogniser = quiz
    data = data or tmp_path
    policy = policies[policy or control]
    result = play(domain, policy=policy, control=control, user=user, seed=2,
                  data_dir=data / "lib", read=person.read, write=person.write,
                  recogniser=recogniser)
    extra = ["--user", user] if user else []
    before = {s["file"] for s in sessions(data / "cli")} if (data / "cli").exists() else set()
    code, output = piped(["play", str(QUIZ), "--policy", str(policy), "--control", control,
                          "--seed", "2", "--data-dir", str(data / "cli"), *extra], person.typed)
    assert code == 0, output
    new = [s for s in sessions(data / "cli") if s["file"] not in before]
    assert len(new) == 1
    assert transcript(new[0]["log"]) == transcript(result.session.log)
    return result, output, new[0]


def after(log, text, k=1):
    """The k-th turn after the person typed ``text`` (the first time)."""
    at = next(i for i, t in enumerate(log) if t["speaker"] == "user" and t["text"] == text)
    return log[at + k]


def no_line_four_times(log):
    robot = [t["text"] for t in log if t["speaker"] == "robot"]
    for i in range(len(robot) - 3):
        assert len(set(robot[i:i + 4])) > 1, robot[i:i + 4]


def asker(**more):
    """A person who asks the spider question and says the robot's pick is wrong."""
    return quiz_answers(**{"Request(Asker)": "I'll ask you", "Request(AskerAgain)": "me",
                           "Request(Question)": SPIDER, "Request(Answers)": "6, 8 or 10",
                           "Provide(Answer)": "no, that's wrong",
                           "Provide(Answer,Guess)": "no, that's wrong", **more})


# -- the trap: "6, 8 or 10" -----------------------------------------------------------------
@pytest.mark.parametrize("answer", ["8", "eight", "the right answer is 8",
                                    "it was the second one"])
def test_numbers_read_out_as_choices_are_choices(quiz, tmp_path, answer):
    _, _, saved = typed(quiz, tmp_path, Person(asker(**{FAILURE: answer}), stop_after=8))
    log = saved["log"]
    picks = [t["text"] for t in log if t.get("act") == "Provide(Answer)"]
    assert picks and all(any(n in p for n in ("6", "8", "10")) for p in picks)
    reply = next(t for t in log if t["speaker"] == "user" and t["text"] == answer)
    assert reply["act"] == "Provide(CorrectAnswer)"
    thanks = after(log, answer)
    assert thanks["act"] == "Acknowledgement(CorrectAnswer)", transcript(log)


@pytest.mark.parametrize("said, act", [("I want to stop playing", "Stop(Game)"),
                                       ("now you ask me", "SwitchRole(Asker=robot)")])
def test_a_request_at_what_is_the_right_answer_is_done(quiz, tmp_path, said, act):
    _, _, saved = typed(quiz, tmp_path, Person(asker(**{FAILURE: said}), stop_after=8))
    log = saved["log"]
    reply = next(t for t in log if t["speaker"] == "user" and t["text"] == said)
    assert reply["act"] == act  # labelled with what was said, not Provide(CorrectAnswer)
    nxt = after(log, said)
    assert nxt["act"] not in ("Clarify", "WayOn", FAILURE), transcript(log)
    later = [t["act"] for t in log[log.index(reply):] if t["speaker"] == "robot"]
    if act == "Stop(Game)":
        assert not any(a in (ASKS, "Request(Question)") for a in later[:4]), later
    else:
        assert ASKS in later[:4], later


def test_nothing_understood_is_labelled_none_and_a_way_on_is_offered(quiz, tmp_path):
    person = Person(asker(**{FAILURE: ["blorp", "zzkk qq", "hmm fnord", "2"]}), stop_after=14)
    _, _, saved = typed(quiz, tmp_path, person)
    log = saved["log"]
    for junk in ("blorp", "zzkk qq", "hmm fnord"):
        assert next(t for t in log if t["text"] == junk)["act"] == "None"
    way = after(log, "hmm fnord")
    assert way["act"] == "WayOn" and "1 6, 2 8, 3 10" in way["text"], transcript(log)
    assert after(log, "2")["act"] == "Acknowledgement(CorrectAnswer)"
    no_line_four_times(log)


def test_whatever_is_typed_no_robot_line_four_times_and_it_ends(quiz, tmp_path):
    person = Person(asker(**{FAILURE: "I want the answer to be purple"}), stop_after=200)
    result, output, saved = typed(quiz, tmp_path, person)
    assert result.ended == "nothing understood"
    no_line_four_times(saved["log"])
    assert "saved" in output


# -- understood means done ------------------------------------------------------------------
@pytest.mark.parametrize("said", ["let me ask you", "yes, but let me ask you this time",
                                  "I want to ask the questions now"])
def test_let_me_ask_you_at_another_round_means_yes_and_i_ask(quiz, tmp_path, said):
    person = Person(quiz_answers(**{"Request(KeepPlaying)": [said, "I want to stop"],
                                    "Request(Question)": SPIDER, "Request(Answers)": "6, 8 or 10",
                                    FAILURE: "8"}), stop_after=40)
    _, _, saved = typed(quiz, tmp_path, person)
    log = saved["log"]
    assert next(t for t in log if t["text"] == said)["act"] == "SwitchRole(Asker=user)"
    robot = [t["act"] for t in log[log.index(next(t for t in log if t["text"] == said)):]
             if t["speaker"] == "robot"]
    assert robot[0] not in ("Clarify", "WayOn"), transcript(log)
    assert "SwitchRole(Asker=user)" in robot[:3] and "Request(Question)" in robot[:5], robot


def test_i_will_ask_you_before_the_question_is_not_asked_again(quiz, tmp_path):
    person = Person(quiz_answers(**{"Provide(Instructions)": "I'll ask you",
                                    "Request(Question)": SPIDER, FAILURE: "8"}), stop_after=6)
    _, _, saved = typed(quiz, tmp_path, person)
    acts = [t.get("act") for t in saved["log"] if t["speaker"] == "robot"]
    assert "Request(Asker)" not in acts and "Request(AskerAgain)" not in acts, acts
    assert "Request(Question)" in acts


def test_enter_after_the_instructions_lets_the_robot_go_on(quiz, tmp_path):
    person = Person(quiz_answers(**{"Provide(Instructions)": ""}), stop_after=5)
    _, _, saved = typed(quiz, tmp_path, person)
    nxt = after(saved["log"], "")
    assert nxt["act"] not in ("Clarify", "WayOn"), transcript(saved["log"])


def test_the_rules_are_explained_once(quiz, tmp_path):
    person = Person(quiz_answers(), stop_after=8)
    _, _, saved = typed(quiz, tmp_path, person)
    again = [t["text"] for t in saved["log"] if t.get("act") == "Provide(GameInstructions)"]
    assert again and not any(w in a.lower() for a in again
                             for w in ("choice", "picks", "chooses", "reads")), again


def test_lets_keep_playing_is_not_i_liked_it(quiz, tmp_path):
    said = "wait, I changed my mind, let's keep playing"
    person = Person(quiz_answers(**{"Request(GameFun)": [said, "yes I liked it"],
                                    "Request(KeepPlaying)": "I want to stop"}), stop_after=40)
    _, _, saved = typed(quiz, tmp_path, person, policy="asks fun")
    log = saved["log"]
    turn = next(t for t in log if t["text"] == said)
    assert turn["act"] != "Provide(GameFun=yes)"
    assert turn["act"] == "Provide(QuizGame=keepPlaying)"
    nxt = after(log, said)
    assert not (nxt.get("act") or "").startswith("Salutation(Closing"), transcript(log)


@pytest.mark.parametrize("form", ["actually {c}", "no wait - {c}", "I meant {c}",
                                  "oh wait, I changed my mind: {c}"])
def test_self_corrections_are_understood(quiz, tmp_path, form):
    bank = load_questions(quiz[0].play.questions)

    def correct(person):
        q = next(q for q in bank if q.text in person.text)
        return form.format(c=q.correct)

    person = Person(quiz_answers(**{ASKS: correct}), stop_after=8)
    _, _, saved = typed(quiz, tmp_path, person)
    log = saved["log"]
    said = next(t for t in log if t["speaker"] == "user" and t.get("act") == "Provide(Answer)")
    assert said["text"].startswith(form.split("{")[0])
    nxt = log[log.index(said) + 1]
    assert nxt["act"] not in ("Clarify", "WayOn"), transcript(log)


# -- people ---------------------------------------------------------------------------------
def test_a_returning_person_is_known_by_the_name_they_type(quiz, tmp_path):
    first = Person(quiz_answers(**{"Salutation(Greet)": "Martina"}), stop_after=6)
    _, _, one = typed(quiz, tmp_path, first)
    asked = [t["text"] for t in one["log"] if t.get("act") == ASKS]
    second = Person(quiz_answers(**{"Salutation(Greet)": "Martina"}), stop_after=8)
    _, output, two = typed(quiz, tmp_path, second)
    robot = [t for t in two["log"] if t["speaker"] == "robot"]
    text = " ".join(t["text"] for t in robot)
    assert "Have we played" in text and "again" in text, transcript(two["log"])
    assert "nice to meet you" not in text.lower() and "pleased to meet" not in text.lower()
    again = [t["text"] for t in two["log"] if t.get("act") == ASKS]
    assert again and not set(again) & set(asked)
    assert two["meta"]["returning"] is True
    assert load_profile("Martina", tmp_path / "cli").sessions == 2


def test_a_namesake_is_told_apart_and_filed_apart(quiz, tmp_path):
    typed(quiz, tmp_path, Person(quiz_answers(**{"Salutation(Greet)": "Martina"}), stop_after=4))
    other = Person(quiz_answers(**{"Salutation(Greet)": "Martina", "Request(SamePerson)": "no"}),
                   stop_after=5)
    _, _, saved = typed(quiz, tmp_path, other)
    assert saved["user"] == "Martina 2" and saved["meta"]["returning"] is False
    assert load_profile("Martina", tmp_path / "cli").sessions == 1


def test_new_players_do_not_all_start_on_the_same_question(quiz, tmp_path):
    firsts = set()
    for name in ("Kofi", "Ama", "Lena", "Ravi"):
        person = Person(quiz_answers(**{"Salutation(Greet)": f"I'm {name}"}), stop_after=7)
        result = play(quiz[0], policy=quiz[1]["flexible"], control="flexible", user=None,
                      seed=2, data_dir=tmp_path / name, read=person.read, write=person.write,
                      recogniser=quiz[2])
        firsts.add(next(t.text for t in result.session.log if t.act == ASKS))
    assert len(firsts) >= 3


def test_a_question_read_out_before_the_robot_asks_for_it_is_answered(quiz, tmp_path):
    """Found in tmux: the question typed at "Good, let's start this round." was taken for an
    "okay", and the robot asked for a question next."""
    person = Person(asker(**{"Provide(GameInstructions)": SPIDER, FAILURE: "8"}), stop_after=8)
    _, _, saved = typed(quiz, tmp_path, person)
    nxt = after(saved["log"], SPIDER)
    assert nxt["act"] == "Provide(Answer)", transcript(saved["log"])
    assert any(n in nxt["text"] for n in ("6", "8", "10"))
