"""A scripted person for play tests: answers the robot's last act from a table, and the same
typed lines fed to `flexhrl play` (or `flexhrl study`) through a pipe (issue 21)."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from flexhrl_cli.cli.main import app

#: The domains of the checkout these tests belong to (the package may be installed elsewhere).
ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
TAXI = ROOT / "domains" / "taxi.yaml"
ASKS = "Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer)"
#: The robot's words outside its acts: the act asked before them still stands.
OWN = {"Clarify", "Repeat", "Interject", "Closing", "WayOn", "Later", "NotNow",
       "Request(SamePerson)", "Inform(Namesake)"}


class Person:
    """Types ``answers[act]`` for the robot's last act (a string, a list used in turn, or a
    callable of the person); ``"*"`` for any other act; then ``last``, then nothing."""

    def __init__(self, answers, stop_after: int = 120, last: str | None = "bye") -> None:
        self.answers, self.stop_after, self.last = answers, stop_after, last
        self.act, self.text, self.said = "", "", ""
        self.typed: list[str] = []
        self.used: dict[str, int] = {}
        self.heard: list[tuple[str, str]] = []  # (act, text) of every robot line

    def write(self, speaker: str, text: str, act: str = "") -> None:
        self.heard.append((act, text))
        self.said = act
        if act not in OWN:
            self.act, self.text = act, text

    def read(self) -> str | None:
        rating = self.said.startswith("Request(Q") and self.said[9:10].isdigit() or \
            self.said == "Request(Rating)"
        if len(self.typed) > self.stop_after + 1:
            return None
        if len(self.typed) >= self.stop_after and not rating:
            line = self.last
            self.stop_after = -10  # then the end of input
        else:
            line = self.answer(rating)
        if line is not None:
            self.typed.append(line)
        return line

    def answer(self, rating: bool) -> str | None:
        key = next((k for k in (self.said, self.act, "*") if k in self.answers), None)
        if key is None:
            return "4" if rating else "ok"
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
        "Provide(Answer,Guess)": "yes, that's right",
        "Express(Failure)+Request(CorrectAnswer)": "Paris", "Request(SamePerson)": "yes",
    }
    answers.update(more)
    return answers


def piped(command: list[str], lines: list[str]):
    """``flexhrl COMMAND`` with ``lines`` on its standard input: (exit code, output)."""
    result = CliRunner().invoke(app, command, input="".join(f"{line}\n" for line in lines))
    return result.exit_code, result.output


def sessions(folder: Path) -> list[dict]:
    files = sorted((folder / "sessions").glob("*.json"))
    return [json.loads(f.read_text(encoding="utf-8")) | {"file": f.name} for f in files]


def transcript(log) -> list[str]:
    """A session log as a person reads it: 'robot: ...' and 'you: ...' lines."""
    return [f"{t['speaker'] if isinstance(t, dict) else t.speaker}: "
            f"{t['text'] if isinstance(t, dict) else t.text}" for t in log]


def conversation(game, path, tmp_path, person, seed=0):
    """The conversation of ``game`` (domain, policy, recogniser; the domain read from ``path``)
    through `flexhrl play` on a pipe, checked against the library's log of the same; the log."""
    from flexhrl_cli.dialogue.play import play

    domain, policy, recogniser = game
    result = play(domain, policy=policy, control="flexible", user=None, seed=seed,
                  data_dir=tmp_path / "lib", read=person.read, write=person.write,
                  recogniser=recogniser)
    code, output = piped(["play", str(path), "--policy", str(policy), "--seed", str(seed),
                          "--data-dir", str(tmp_path / "cli")], person.typed)
    assert code == 0, output
    log = sessions(tmp_path / "cli")[0]["log"]
    assert transcript(log) == transcript(result.session.log)
    return log


def said_at(log, text):
    """Where in ``log`` the person said ``text``."""
    return next(i for i, t in enumerate(log) if t["speaker"] == "user" and t["text"] == text)
