"""Issue 22, play's part: a bounded run of empty lines ends (and saves) the conversation, a huge
profile does not hang play, an unreadable profile loses nothing the person said, and escapes
typed or stored are printed escaped (all through a pipe)."""

from __future__ import annotations

import json
import os

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.profile import Profile, profile_path, save_profile  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402

from .scripted import QUIZ, piped, sessions  # noqa: E402

ESC = "\x1b]0;pwned\x07\x1b[2J"


@pytest.fixture(scope="module")
def policy(tmp_path_factory):
    domain = load_domain(QUIZ)
    return train_and_save(domain, "flexible", tmp_path_factory.mktemp("quiz-policy"),
                          episodes=1500, seed=1, evaluate=0, world="declared").files[0]


def play(policy, data, lines, *extra):
    return piped(["play", str(QUIZ), "--policy", str(policy), "--seed", "2", "--data-dir",
                  str(data), *extra], lines)


def test_a_run_of_empty_lines_ends_the_conversation_and_saves_it(policy, tmp_path):
    code, output = play(policy, tmp_path, ["hi, I'm Kofi", "yes"] + [""] * 2000)
    assert code == 0, output
    saved = sessions(tmp_path)
    assert len(saved) == 1 and saved[0]["meta"]["ended"] == "nothing understood"
    typed = [t for t in saved[0]["log"] if t["speaker"] == "user"]
    assert len(typed) <= 30  # stopped after a bounded run, not at the end of 2,000 lines
    assert "trouble understanding" in output and "saved" in output


def test_a_profile_with_60000_questions_asked_plays_and_is_kept(policy, tmp_path):
    ids = [f"bulk-{i:05d}" for i in range(60_000)]
    save_profile(Profile("Kofi", sessions=3, questions_asked=ids), tmp_path)
    code, output = play(policy, tmp_path, ["hi", "yes", "ok", "you ask me", "ok", "2", "bye",
                                           "skip"], "--user", "Kofi")
    assert code == 0, output
    kept = json.loads(profile_path("Kofi", tmp_path).read_text(encoding="utf-8"))
    assert kept["sessions"] == 4 and kept["questions_asked"][:60_000] == ids
    assert len(kept["questions_asked"]) == 60_001  # and the one asked now


def test_an_unreadable_profile_for_a_typed_name_loses_nothing(policy, tmp_path):
    bad = profile_path("Martina", tmp_path)
    bad.parent.mkdir(parents=True)
    bad.write_text("{not json", encoding="utf-8")
    lines = ["Martina", "yes", "ok", "you ask me", "ok", "2", "bye"] + ["4"] * 9
    code, output = play(policy, tmp_path, lines)
    assert code == 0, output
    saved = sessions(tmp_path)
    assert len(saved) == 1 and saved[0]["user"] == "Martina"
    assert len(saved[0]["answers"]) == 9  # the questionnaire's answers too
    flat = "".join(output.split())  # the console wraps long paths
    assert "leftasitwas" in flat and str(bad) in flat
    assert saved[0]["file"] in flat
    assert bad.read_text(encoding="utf-8") == "{not json"  # left alone


def test_a_fifo_as_the_profile_is_refused_in_one_line(policy, tmp_path):
    fifo = profile_path("Kofi", tmp_path)
    fifo.parent.mkdir(parents=True)
    os.mkfifo(fifo)
    code, output = play(policy, tmp_path, ["hi"], "--user", "Kofi")
    assert code == 2 and "not a regular file" in output and "Traceback" not in output


def test_escapes_typed_and_in_a_name_are_printed_escaped(policy, tmp_path):
    lines = [f"I am Eve{ESC}", "yes", f"ok {ESC}", "bye", "skip"]
    code, output = play(policy, tmp_path, lines)
    assert code == 0
    assert "\x1b" not in output and "\x07" not in output
    assert "\\x1b]0;pwned\\x07" in output
    saved = sessions(tmp_path)[0]
    assert any(ESC in t["text"] for t in saved["log"])  # the data itself is kept as typed


def test_escapes_held_in_a_profile_are_printed_escaped(policy, tmp_path):
    save_profile(Profile(f"Eve{ESC}", sessions=1), tmp_path)
    code, output = play(policy, tmp_path, ["hi", "bye", "skip"], "--user", f"Eve{ESC}")
    assert code == 0, output
    assert "\x1b" not in output and "\\x1b" in output
