"""Issue 21: a user study you can run, and a report that keeps every rating.

`flexhrl study` through a pipe: two people play both robots in counterbalanced orders and rate
them; one comes back under the same typed name and skips the questionnaire.  `flexhrl report`
still pairs both people's rated sessions (tests/dialogue/test_report_ratings.py: per domain).
"""

from __future__ import annotations

import json
import re

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.study import run_study  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402

from .scripted import ASKS, QUIZ, Person, piped, quiz_answers, sessions  # noqa: E402

QUESTIONS = [f"Request(Q{i})" for i in range(1, 10)]


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    domain = load_domain(QUIZ)
    folder = tmp_path_factory.mktemp("quiz-policies")
    return domain, {c: train_and_save(domain, c, folder / c, episodes=1500, seed=1, evaluate=0,
                                      world="declared").files[0] for c in ("flexible", "strict")}


def participant(quiz, tmp_path, name, first, second):
    """One participant through `flexhrl study`: rates the first robot ``first``, the second
    ``second`` (the library's run gives the lines; the command gets them on a pipe)."""
    domain, policies = quiz
    person = Person(quiz_answers(**{"Salutation(Greet)": f"hi, I'm {name}",
                                    **{q: [first, second] for q in QUESTIONS},
                                    ASKS: "bye"}),  # each robot: greeting, set-up, one question
                    stop_after=10**6)
    results = run_study(domain, [policies["flexible"], policies["strict"]], name, seed=0,
                        data_dir=tmp_path / "lib", read=person.read, write=person.write)
    assert len(results) == 2
    code, output = piped(["study", str(QUIZ), "--policy", str(policies["flexible"]),
                          "--policy", str(policies["strict"]), "--participant", name,
                          "--data-dir", str(tmp_path / "cli")], person.typed)
    assert code == 0, output
    return output


def test_a_scripted_study_keeps_every_rating(quiz, tmp_path):
    participant(quiz, tmp_path, "Martina", "5", "2")
    participant(quiz, tmp_path, "Kofi", "4", "3")
    saved = sessions(tmp_path / "cli")
    assert len(saved) == 4
    study = {(s["user"], s["meta"]["study"]["position"]): s for s in saved}
    assert study[("Martina", 1)]["meta"]["study"]["order"] == "AB"   # counterbalanced
    assert study[("Kofi", 1)]["meta"]["study"]["order"] == "BA"
    assert study[("Martina", 1)]["control"] == "flexible"           # A = the first --policy
    assert study[("Kofi", 1)]["control"] == "strict"
    for s in saved:
        assert s["meta"]["study"]["condition"] == ("A" if s["control"] == "flexible" else "B")
        assert len(s["answers"]) == 9
    # Martina comes back, typing her name, and skips the questionnaire
    code, output = piped(["play", str(QUIZ), "--policy", str(quiz[1]["flexible"]),
                          "--seed", "2", "--data-dir", str(tmp_path / "cli")],
                         ["Martina", "yes", "ok", "you ask me", "ok", "2", "bye", "skip"])
    assert code == 0, output
    text = " ".join(output.split())
    assert "Have we played" in text and re.search(r"(Good to see you|Welcome back).{0,9}Martina",
                                                  text), text
    latest = [s for s in sessions(tmp_path / "cli") if not s.get("meta", {}).get("study")]
    assert len(latest) == 1 and latest[0]["answers"] == {} and latest[0]["user"] == "Martina"
    code, output = piped(["report", str(tmp_path / "cli" / "sessions"), "--json"], [])
    assert code == 0, output
    table = json.loads(output)["quiz"]
    assert sorted(table["pairs"]) == ["Kofi", "Martina"] and table["unrated"] == 1
    assert len(table["files"]) == 4
    q1 = table["rows"][0]
    # Martina (AB) rated flexible 5, strict 2; Kofi (BA) rated strict 4, then flexible 3
    assert q1["flexible"]["mean"] == 4.0 and q1["strict"]["mean"] == 3.0
    assert q1["test"]["n_pairs"] == 2
    code, output = piped(["report", str(tmp_path / "cli" / "sessions")], [])
    assert "(2 paired)" in output and "fewer than 2 pairs" not in output


def test_a_study_needs_a_flexible_and_a_strict_policy(quiz, tmp_path):
    code, output = piped(["study", str(QUIZ), "--policy", str(quiz[1]["flexible"]), "--policy",
                          str(quiz[1]["flexible"]), "--participant", "Ana", "--data-dir",
                          str(tmp_path)], [])
    assert code == 2 and "one flexible and one strict" in output
