"""Whole conversations with the quiz robot, the person scripted through the play callbacks.

The person greets, gives a name, agrees to play, lets the robot ask, switches roles in the middle
of a question, asks a question, stops, says it was fun, says goodbye and fills the questionnaire.
Under flexible control the robot follows the switch; under strict control it does not.
"""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.play import play, recogniser_for  # noqa: E402
from flexhrl_cli.dialogue.profile import load_profile  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402

QUIZ = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
ASKS = "Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer)"


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    domain = load_domain(QUIZ)
    folder = tmp_path_factory.mktemp("policies")
    policies = {}
    for control in ("flexible", "strict"):
        report = train_and_save(domain, control, folder / control, episodes=1500, seed=1,
                                evaluate=0, world="declared")
        policies[control] = report.files[0]
    return domain, policies, recogniser_for(domain)


class ScriptedPerson:
    """Answers what the robot last said; switches roles the first time the robot asks."""

    def __init__(self, limit: int = 120) -> None:
        self.last = ""
        self.switched = False
        self.turns = 0
        self.limit = limit
        self.robot: list[str] = []

    def write(self, speaker: str, text: str, act: str = "") -> None:
        self.last = act
        self.robot.append(act)

    def read(self) -> str | None:
        self.turns += 1
        if self.turns > self.limit:
            return None
        act = self.last
        if act.startswith("Request(Q") and act[9:10].isdigit() or act == "Request(Rating)":
            return "4"
        if act == "Request(Questionnaire)":
            return "ok"
        if act in ("Salutation(Greet)", "Request(Name)", "Apology(Name)"):
            return "Hi, I am Harry"
        if act == "Confirm(Name)":
            return "yes"
        if act in ("Request(PlayGame)", "Request(PlayGameAgain)"):
            return "sure, let's play"
        if act in ("Request(Asker)", "Request(AskerAgain)"):
            return "you ask me"
        if act == ASKS:
            if not self.switched:
                self.switched = True
                return "wait, let me ask you a question now"
            return "number two"
        if act == "Request(Question)":
            return "What is the capital of France?"
        if act == "Request(Answers)":
            return "1 Paris, 2 Rome, 3 Madrid"
        if act.startswith("Provide(Answer"):
            return "yes, that's right"
        if act == "Request(KeepPlaying)":
            return "I want to stop"
        if act == "Request(GameFun)":
            return "yes I liked it"
        return "ok"


def converse(setup, control: str, tmp_path: Path, person: ScriptedPerson | None = None):
    domain, policies, recogniser = setup
    person = person or ScriptedPerson()
    result = play(domain, policy=policies[control], control=control, user="Harry", seed=2,
                  data_dir=tmp_path, read=person.read, write=person.write,
                  recogniser=recogniser)
    return result, person


def _after_switch(result) -> list[str]:
    log = result.session.log
    at = next(i for i, t in enumerate(log) if t.act == "SwitchRole(Asker=user)")
    return [t.act for t in log[at + 1:] if t.speaker == "robot"]


def test_flexible_robot_follows_the_switch_and_strict_does_not(setup, tmp_path):
    flexible, _ = converse(setup, "flexible", tmp_path / "f")
    acts = _after_switch(flexible)
    assert acts and acts[0] == "Request(Question)"  # the robot now lets the person ask
    strict, _ = converse(setup, "strict", tmp_path / "s")
    acts = _after_switch(strict)
    assert acts and "Request(Question)" not in acts[:3]  # it keeps asking its own questions
    assert ASKS in acts[:3] or acts[0] in ("Classify(Answer)", "Provide(Question,Again)")


def test_whole_conversation_is_saved_with_the_questionnaire(setup, tmp_path):
    result, _ = converse(setup, "flexible", tmp_path)
    assert result.ended == "goodbye"
    assert result.session_file.is_file() and result.profile_file.is_file()
    assert sorted(result.session.answers) == [f"Q{i}" for i in range(1, 10)]
    acts = [t.act for t in result.session.log]
    assert "Provide(Name)" in acts
    assert "Stop(Game)" in acts or "Provide(QuizGame=stopPlaying)" in acts


def test_returning_user_is_regreeted_by_name(setup, tmp_path):
    converse(setup, "flexible", tmp_path)
    assert load_profile("Harry", tmp_path).sessions == 1
    second, person = converse(setup, "flexible", tmp_path)
    first = next(t for t in second.session.log if t.speaker == "robot")
    assert first.act == "Salutation(Regreet)" and "Harry" in first.text
    assert load_profile("Harry", tmp_path).sessions == 2
    asked = load_profile("Harry", tmp_path).questions_asked
    assert len(asked) == len(set(asked))  # no question asked twice across the sessions


def test_end_of_input_saves_the_profile_and_the_log(setup, tmp_path):
    result, _ = converse(setup, "flexible", tmp_path, ScriptedPerson(limit=3))
    assert result.ended == "end of input"
    assert result.session_file.is_file() and result.profile_file.is_file()


def test_whole_conversations_through_standard_input(setup, tmp_path):
    """The same conversations typed into `flexhrl play` on stdin, checked in the saved logs."""
    import json

    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    domain, policies, _ = setup
    for control in ("flexible", "strict"):
        scripted = ScriptedPerson()
        lines = []
        original = scripted.read

        def record() -> str | None:
            line = original()
            if line is not None:
                lines.append(line)
            return line

        scripted.read = record
        converse(setup, control, tmp_path / f"lib-{control}", scripted)
        data = tmp_path / f"cli-{control}"
        for _ in range(2):  # the second session: a returning user
            result = CliRunner().invoke(app, [
                "play", str(QUIZ), "--policy", str(policies[control]), "--control", control,
                "--user", "Harry", "--seed", "2", "--data-dir", str(data)],
                input="\n".join(lines) + "\n")
            assert result.exit_code == 0, result.output
        files = sorted((data / "sessions").glob("*.json"))
        assert len(files) == 2
        first, second = (json.loads(f.read_text()) for f in files)
        acts = [t["act"] for t in first["log"]]
        at = acts.index("SwitchRole(Asker=user)")
        robot_after = [t["act"] for t in first["log"][at + 1:] if t["speaker"] == "robot"]
        if control == "flexible":
            assert robot_after[0] == "Request(Question)"
        else:
            assert "Request(Question)" not in robot_after[:3]
        greeting = next(t for t in second["log"] if t["speaker"] == "robot")
        assert greeting["act"] == "Salutation(Regreet)" and "Harry" in greeting["text"]
