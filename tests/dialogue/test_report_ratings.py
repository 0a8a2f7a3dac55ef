"""Issue 21: `flexhrl report` keeps every rating: each user's latest *rated* session per
control, one table per domain with the domain's own questions, the sessions used listed,
``--json`` and ``--domain``."""

from __future__ import annotations

import json
from datetime import datetime, timedelta, timezone

from flexhrl_cli.dialogue.questionnaire import Item, Session, save_session

from .scripted import piped

T0 = datetime(2024, 5, 1, 10, 0, tzinfo=timezone.utc)


def rated(user, control, value, minutes, domain="quiz", questions=None, answers=True):
    session = Session(user, control, (T0 + timedelta(minutes=minutes)).isoformat(),
                      meta={"domain": domain})
    if questions:
        session.questions = tuple(Item(f"Q{i + 1}", q) for i, q in enumerate(questions))
    if answers:
        for i in range(len(questions) if questions else 9):
            session.set_answer(f"Q{i + 1}", value)
    return session


def test_a_later_skipped_questionnaire_loses_no_rating(tmp_path):
    folder = tmp_path / "sessions"
    for minutes, (user, control, value) in enumerate([
            ("Ana", "flexible", 5), ("Ana", "strict", 2), ("Ben", "flexible", 4),
            ("Ben", "strict", 1)]):
        save_session(rated(user, control, value, minutes), folder)
    save_session(rated("Ana", "flexible", 0, 60, answers=False), folder)  # skipped
    code, output = piped(["report", str(folder)], [])
    assert code == 0 and "(2 paired)" in output and "fewer than 2 pairs" not in output
    assert "skipped" in output
    table = json.loads(piped(["report", str(folder), "--json"], [])[1])["quiz"]
    assert table["rows"][0]["flexible"]["mean"] == 4.5 and table["rows"][0]["test"]["n_pairs"] == 2


def test_domains_are_reported_apart_with_their_own_questions(tmp_path):
    folder = tmp_path / "sessions"
    taxi_q = ["Was it easy to tell the taxi where to go?", "Would you take this taxi again?"]
    for i, user in enumerate(["Ana", "Ben"]):
        save_session(rated(user, "flexible", 5, i), folder)
        save_session(rated(user, "strict", 3, i + 10), folder)
        save_session(rated(user, "flexible", 1, i + 20, "taxi", taxi_q), folder)
        save_session(rated(user, "strict", 4, i + 30, "taxi", taxi_q), folder)
    tables = json.loads(piped(["report", str(folder), "--json"], [])[1])
    assert set(tables) == {"quiz", "taxi"}
    assert [r["text"] for r in tables["taxi"]["rows"]] == taxi_q
    assert tables["taxi"]["rows"][0]["flexible"]["mean"] == 1.0  # not pooled with the quiz
    assert tables["quiz"]["rows"][0]["flexible"]["mean"] == 5.0
    code, output = piped(["report", str(folder), "--domain", "taxi"], [])
    assert code == 0 and "taxi where to go" in output and "easy to ask questions" not in output
    code, output = piped(["report", str(folder), "--domain", "chess"], [])
    assert code == 2 and "no session of this domain" in output
