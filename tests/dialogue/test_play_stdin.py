"""Whole conversations typed into `flexhrl play` on standard input (issue 10).

Each conversation is first played through the library with a scripted person who answers what
the robot last said; the lines it typed are then fed to the command on stdin, and what the
command printed and saved is checked.  Everything is seeded: the same lines give the same
conversation, so every check holds on every run.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import pytest

pytest.importorskip("pgmpy")

from typer.testing import CliRunner  # noqa: E402

from flexhrl_cli.cli.main import app  # noqa: E402
from flexhrl_cli.dialogue import profile as profiles  # noqa: E402
from flexhrl_cli.dialogue.play import play, recogniser_for  # noqa: E402
from flexhrl_cli.dialogue.profile import Profile, load_profile, merge_profile  # noqa: E402
from flexhrl_cli.dialogue.questions import load_questions  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
TAXI = ROOT / "domains" / "taxi.yaml"
ASKS = "Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer)"
OWN_LINES = {"Clarify", "Repeat", "Interject", "Closing", "WayOn", "Later", "NotNow",
             "Inform(Namesake)"}  # the robot's words outside its acts
MOVES = {"north", "south", "east", "west"}


def _setup(path: Path, episodes: int, folder: Path):
    """The domain, a policy per control trained in its declared world, and its recogniser."""
    domain = load_domain(path)
    policies = {c: train_and_save(domain, c, folder / c, episodes=episodes, seed=1, evaluate=0,
                                  world="declared").files[0] for c in ("flexible", "strict")}
    return domain, policies, recogniser_for(domain)


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    return _setup(QUIZ, 1500, tmp_path_factory.mktemp("quiz-policies"))


@pytest.fixture(scope="module")
def taxi(tmp_path_factory):
    return _setup(TAXI, 3000, tmp_path_factory.mktemp("taxi-policies"))


class Person:
    """Answers the robot's last act with ``answers[act]`` (a string, a list used in turn, or a
    callable); after ``stop_after`` replies it types ``last``, then nothing (end of input)."""

    def __init__(self, answers, stop_after: int = 200, last: str | None = "bye") -> None:
        self.answers = answers
        self.stop_after = stop_after
        self.last = last
        self.act, self.text = "", ""
        self.typed: list[str] = []
        self.used: dict[str, int] = {}
        self.ended_at: set[int] = set()

    def write(self, speaker: str, text: str, act: str = "") -> None:
        if act not in OWN_LINES:  # asked again: the same question stands
            self.act, self.text = act, text

    def read(self) -> str | None:
        questionnaire = self.act.startswith("Request(Q") and self.act[9:10].isdigit()
        if len(self.typed) >= self.stop_after and not questionnaire:
            if len(self.typed) > self.stop_after or self.stop_after in self.ended_at:
                return None
            self.ended_at.add(self.stop_after)
            line = self.last
        else:
            line = self.answer()
        if line is not None:
            self.typed.append(line)
        return line

    def answer(self) -> str:
        if self.act not in self.answers and (self.act.startswith("Request(Q") and
                                             self.act[9:10].isdigit()
                                             or self.act == "Request(Rating)"):
            return "4"  # the questionnaire
        key = next((k for k in (self.act, "*") if k in self.answers), None)
        if key is None:
            return "ok"
        given = self.answers[key]
        if callable(given):
            return given(self)
        if isinstance(given, list):
            n = self.used.get(key, 0)
            self.used[key] = n + 1
            return given[min(n, len(given) - 1)]
        return given


def quiz_answers(**more):
    answers = {
        "Salutation(Greet)": "hi, my name is Kofi", "Request(Name)": "Kofi",
        "Apology(Name)": "Kofi", "Confirm(Name)": "yes",
        "Request(PlayGame)": "yes", "Request(PlayGameAgain)": "yes",
        "Request(Asker)": "you ask me", "Request(AskerAgain)": "you ask me",
        "Request(KeepPlaying)": "I want to stop", "Request(GameFun)": "yes I liked it",
        ASKS: "number two", "Feedback(IncorrectAnswer)+Request(AnswerAgain)": "number three",
        "Request(AnswerAgain)": "number one", "Provide(Hint)": "number three",
        "Request(Question)": "What is the capital of France? 1 Paris, 2 Rome or 3 Madrid",
        "Request(Answers)": "1 Paris, 2 Rome, 3 Madrid", "Provide(Answer)": "yes, that's right",
        "Express(Failure)+Request(CorrectAnswer)": "Paris", "Request(SamePerson)": "yes",
    }
    answers.update(more)
    return answers


def run(setup, control, tmp_path, person, user=None, seed=2):
    domain, policies, recogniser = setup
    return play(domain, policy=policies[control], control=control, user=user, seed=seed,
                data_dir=tmp_path, read=person.read, write=person.write, recogniser=recogniser)


def cli(domain_file, policy, lines, data, *extra):
    result = CliRunner().invoke(app, ["play", str(domain_file), "--policy", str(policy),
                                      "--seed", "2", "--data-dir", str(data), *extra],
                                input="".join(f"{line}\n" for line in lines))
    return result


def typed(setup, control, tmp_path, person, domain_file=QUIZ, user=None):
    """The library conversation, then the same lines on the command's stdin: (result, output,
    saved session)."""
    result = run(setup, control, tmp_path / "lib", person, user=user)
    extra = ["--control", control] + (["--user", user] if user else [])
    out = cli(domain_file, setup[1][control], person.typed, tmp_path / "cli", *extra)
    assert out.exit_code == 0, out.output
    files = sorted((tmp_path / "cli" / "sessions").glob("*.json"))
    assert len(files) == 1
    saved = json.loads(files[0].read_text(encoding="utf-8"))
    assert [t["text"] for t in saved["log"]] == [t.text for t in result.session.log]
    return result, out.output, saved


def robot(log):
    return [t for t in log if t["speaker"] == "robot"]


# -- 1. only what was understood has effects ---------------------------------------------------
@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_gibberish_to_a_question_gets_a_clarification_and_no_judgement(quiz, tmp_path, control):
    person = Person(quiz_answers(**{ASKS: ["asdf qwerty zzz", "", "number two"]}))
    _, output, saved = typed(quiz, control, tmp_path, person)
    log = saved["log"]
    at = next(i for i, t in enumerate(log) if t["text"] == "asdf qwerty zzz")
    question = log[at - 1]
    assert question["act"] == ASKS
    after = log[at + 1]
    asked = question["text"].split(": ", 1)[1].split("?")[0]  # the question, asked again
    assert after["act"] == "Clarify" and asked in after["text"]  # (as the same one)
    assert log[at + 2]["text"] == "" and log[at + 3]["act"] == "Clarify"  # empty: the same
    assert log[at + 4]["text"] == "number two"  # only then is the answer judged
    judged = [t["act"] for t in log[at + 1:at + 4] if t["speaker"] == "robot"]
    assert not any(a.startswith(("Feedback", "Classify", "Provide(Hint)")) for a in judged)
    assert "Sorry" in output or "understand" in output or "catch" in output


def test_an_answer_naming_no_choice_is_not_judged(quiz, tmp_path):
    person = Person(quiz_answers(**{ASKS: ["maybe the blue one", "number two"]}))
    result = run(quiz, "flexible", tmp_path, person)
    log = result.session.log
    at = next(i for i, t in enumerate(log) if t.text == "maybe the blue one")
    assert log[at + 1].act == "Clarify"


def test_no_robot_line_names_a_choice_the_person_did_not_say(quiz, tmp_path):
    """'I don't know' twice: the hint names a wrong choice, the answer is revealed, and no
    line names a choice out of nowhere (the old 'Okay, number two')."""
    person = Person(quiz_answers(**{ASKS: "I don't know", "Request(AnswerAgain)": "no idea",
                                    "Provide(Hint)": "I don't know",
                                    "Feedback(IncorrectAnswer)+Request(AnswerAgain)": "no idea"}),
                    stop_after=30)
    result = run(quiz, "flexible", tmp_path, person)
    bank = {q.text: q for q in load_questions(quiz[0].play.questions)}
    question = None
    for turn in result.session.log:
        if turn.speaker != "robot":
            continue
        question = next((q for text, q in bank.items() if text in turn.text), question)
        if question is None or turn.act in (ASKS, "Provide(Question,Again)"):
            continue
        named = [c for c in question.choices if c in turn.text]
        if turn.act == "Provide(Hint)":
            assert named and question.correct not in named, turn.text
        elif turn.act == "Provide(CorrectAnswer)":
            assert named == [question.correct], turn.text
        else:
            assert not named, (turn.act, turn.text)
    assert "number two" not in " ".join(t.text for t in result.session.log
                                        if t.speaker == "robot")


def test_a_repeat_request_is_answered_by_saying_it_again(quiz, tmp_path):
    person = Person(quiz_answers(**{"Provide(GameInstructions)": ["can you repeat that please?",
                                                                   "ok"]}))
    result = run(quiz, "flexible", tmp_path, person)
    log = result.session.log
    at = next(i for i, t in enumerate(log) if t.text == "can you repeat that please?")
    assert log[at].act == "Request(Repeat)"
    assert log[at + 1].speaker == "robot" and log[at - 1].text in log[at + 1].text


# -- 2. ending --------------------------------------------------------------------------------
@pytest.mark.parametrize("word", ["bye", "goodbye", "Quit", "exit", "stop."])
def test_a_farewell_ends_with_a_closing_and_a_session_filed_under_the_name(quiz, tmp_path, word):
    person = Person(quiz_answers(), stop_after=6, last=word)
    result, output, saved = typed(quiz, "flexible", tmp_path, person)
    assert result.ended == "asked"
    log = saved["log"]
    end = next(i for i, t in enumerate(log) if t["text"] == word)
    assert log[end + 1]["act"] == "Closing"
    assert saved["user"] == "Kofi" and "filed under Kofi" in output
    assert (tmp_path / "cli" / "profiles" / "kofi.json").is_file()
    assert json.loads((tmp_path / "cli" / "profiles" / "kofi.json").read_text())["sessions"] == 1
    assert saved["answers"]  # the questionnaire came after the closing


def test_the_questionnaire_can_be_skipped(quiz, tmp_path):
    person = Person(quiz_answers(**{"Request(Q1)": "skip"}), stop_after=4, last="bye")
    result = run(quiz, "flexible", tmp_path, person)
    assert result.session.answers == {} and result.session.meta["questionnaire"] == "skipped"
    assert result.session_file.is_file()


def test_ctrl_c_ends_politely_and_saves(quiz, tmp_path):
    person = Person(quiz_answers(), stop_after=3)

    def read():
        if len(person.typed) == 3:
            person.typed.append("^C")
            raise KeyboardInterrupt
        return Person.read(person)

    person.read = read
    result = run(quiz, "flexible", tmp_path, person)
    assert result.ended == "interrupted"
    acts = [t.act for t in result.session.log]
    assert "Closing" in acts and result.session_file.is_file() and result.profile_file.is_file()


def test_end_of_input_and_closed_stdin_end_and_save(quiz, tmp_path):
    out = cli(QUIZ, quiz[1]["flexible"], ["hi, I'm Kofi", "yes"], tmp_path / "eof")
    assert out.exit_code == 0 and "end of input" in out.output
    assert len(list((tmp_path / "eof" / "sessions").glob("*.json"))) == 1
    closed = subprocess.run(
        ["bash", "-c", f'"{sys.executable}" -c "from flexhrl_cli.cli.main import run; run()" '
         f'play "{QUIZ}" --policy "{quiz[1]["flexible"]}" --data-dir "{tmp_path / "closed"}" <&-'],
        capture_output=True, text=True, timeout=300)
    assert closed.returncode == 0, closed.stderr
    assert "Traceback" not in closed.stderr and "end of input" in closed.stderr
    assert len(list((tmp_path / "closed" / "sessions").glob("*.json"))) == 1


def test_the_robots_own_goodbye_awaits_no_reply(quiz, tmp_path):
    person = Person(quiz_answers())
    result, _, saved = typed(quiz, "flexible", tmp_path, person)
    assert result.ended == "goodbye"
    log = saved["log"]
    close = max(i for i, t in enumerate(log) if t["act"].startswith("Salutation(Closing"))
    assert close == len(log) - 1  # no reply awaited: the questionnaire came next
    assert len(saved["answers"]) == 9


# -- 3. filing --------------------------------------------------------------------------------
def test_report_pairs_one_persons_sessions_across_controls(quiz, tmp_path):
    for control in ("flexible", "strict"):
        person = Person(quiz_answers(), stop_after=8)
        run(quiz, control, tmp_path, person)
    out = CliRunner().invoke(app, ["report", str(tmp_path / "sessions")])
    assert out.exit_code == 0, out.output
    assert "1 paired" in out.output
    assert load_profile("Kofi", tmp_path).sessions == 2


def test_user_option_overrides_the_name_given(quiz, tmp_path):
    result = run(quiz, "flexible", tmp_path, Person(quiz_answers(), stop_after=3), user="Ama")
    assert result.session.user == "Ama" and result.profile_file.name == "ama.json"


# -- 5. no loops ------------------------------------------------------------------------------
@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_no_system_act_is_repeated_beyond_the_limit(quiz, tmp_path, control):
    """A person who answers everything wrongly and never wants to stop."""
    person = Person(quiz_answers(**{"*": "no", ASKS: "number one",
                                    "Request(KeepPlaying)": "let's keep playing",
                                    "Feedback(IncorrectAnswer)+Request(AnswerAgain)": "number one",
                                    "Provide(Hint)": "number one"}), stop_after=80)
    result = run(quiz, control, tmp_path, person)
    limit = quiz[0].play.repeat_limit
    acts = [t.act for t in result.session.log if t.speaker == "robot" and
            t.act not in OWN_LINES]
    runs = [1]
    for a, b in zip(acts, acts[1:]):
        runs.append(runs[-1] + 1 if a == b else 1)
    assert max(runs) <= limit, acts


def test_the_answer_is_revealed_after_the_declared_wrong_tries(quiz, tmp_path):
    person = Person(quiz_answers(**{ASKS: "I don't know", "*": "no idea"}), stop_after=20)
    result = run(quiz, "strict", tmp_path, person)
    acts = [t.act for t in result.session.log]
    assert "Provide(CorrectAnswer)" in acts
    reveal = acts.index("Provide(CorrectAnswer)")
    first = max(i for i, a in enumerate(acts[:reveal]) if a == ASKS)  # the revealed question
    tries = [t for t in result.session.log[first:reveal] if t.speaker == "user"]
    assert len(tries) <= quiz[0].play.reveal[1] + 2  # clarifications of "no idea" aside


def test_the_rules_pick_another_act_at_the_repeat_limit(quiz, tmp_path):
    """At every decision of a conversation: with the last act said ``repeat_limit`` times, the
    rules pick another one (when there is another); below the limit, the greedy one."""
    import numpy as np

    from flexhrl_cli.dialogue import play as play_module
    from flexhrl_cli.dialogue.conversation import EndOfConversation

    domain, policies, recogniser = quiz
    person = Person(quiz_answers(), stop_after=25, last=None)
    learner, terminal, world = play_module._learner(
        domain, policies["strict"], "strict", np.random.default_rng(0),
        play_module.Templates.load(domain.play.templates, domain), recogniser, (),
        Profile("x"), play_module.Session.new("x", "strict"), person.read, person.write)
    rules = learner.policy
    checked = [0]
    names = [a.name for a in domain.actions]

    def spy(m, available, kb, u):
        task = learner.tasks[m]
        here = [names[task.primitives[a]] if task.primitives[a] >= 0 else "" for a in available]
        last, run = world.last_action, world.run
        world.run = 1
        greedy = rules(m, available, kb, u)
        world.last_action, world.run = here[available.index(greedy)], domain.play.repeat_limit
        limited = rules(m, available, kb, u)
        if here[available.index(greedy)] and len(set(here)) > 1:
            assert limited != greedy
            checked[0] += 1
        world.last_action, world.run = last, run
        return rules(m, available, kb, u)

    learner.policy = spy
    with pytest.raises(EndOfConversation):
        learner.run_episode(0.0, learn=False)
    assert checked[0] >= 3


# -- 6. files ---------------------------------------------------------------------------------
def test_an_unwritable_data_folder_is_one_line_and_exit_2_before_anything_is_said(quiz,
                                                                                   tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    out = cli(QUIZ, quiz[1]["flexible"], ["hi"], blocker / "data")
    assert out.exit_code == 2
    assert "NAO:" not in out.output and "data folder" in out.output
    assert "Traceback" not in out.output
    assert len(out.output.strip().splitlines()) == 1, out.output


def test_two_sessions_of_one_person_at_once_both_count(tmp_path, monkeypatch):
    """Session A has read the profile and is about to write it when B merges: B waits for
    the lock, so neither update is lost."""
    merge_profile(Profile("kofi"), Profile("kofi"), "Kofi", tmp_path)  # an empty record
    read_by_a, go = threading.Event(), threading.Event()
    original = profiles.load_profile
    first = [True]

    def slow_load(name, data_dir=None):
        saved = original(name, data_dir)
        if threading.current_thread().name == "A" and first[0]:
            first[0] = False
            read_by_a.set()
            go.wait(10)
        return saved

    monkeypatch.setattr(profiles, "load_profile", slow_load)
    after = Profile("Kofi", sessions=1, questions_asked=["q1"])
    a = threading.Thread(target=merge_profile, args=(Profile("Kofi"), after, "Kofi", tmp_path),
                         name="A")
    b = threading.Thread(target=merge_profile, args=(Profile("Kofi"), Profile(
        "Kofi", sessions=1, questions_asked=["q2"]), "Kofi", tmp_path), name="B")
    a.start()
    assert read_by_a.wait(10)
    b.start()
    b.join(2)  # without the lock, B would now read, write and finish
    go.set()
    a.join(10)
    b.join(10)
    saved = original("Kofi", tmp_path)
    assert saved.sessions == 2 and sorted(saved.questions_asked) == ["q1", "q2"]
