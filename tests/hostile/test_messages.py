"""Messages that name the culprit and stay one safe line (issue 22): population overrides name
the population file and the entry, a newline or an escape inside a value neither splits nor
reaches the terminal, and a corpus whose user acts are all unknown is refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import FlexHRLError, SpecError
from flexhrl_cli.experiment.population import read_population
from flexhrl_cli.models.corpus_check import parse_corpus

from . import make
from .cli import invoke, one_line

QUIZ = make.ROOT / "domains" / "quiz.yaml"
CORPUS = make.ROOT / "domains" / "quiz" / "corpus.jsonl"
POPULATION = make.ROOT / "domains" / "quiz" / "population.yaml"
ESCAPES = "\x1b]0;owned\x07\x1b[2J\x1b[8m"


def one_safe_line(result, *words: str) -> str:
    text = one_line(result, *words)
    assert "\x1b" not in text and "\x07" not in text, repr(text)
    return text


@pytest.fixture(scope="module")
def quiz():
    return load_domain(QUIZ)


def _lines(count: int = 60) -> list[dict]:
    with open(CORPUS, encoding="utf-8") as handle:
        return [json.loads(next(handle)) for _ in range(count)]


def _encoded(objects: list[dict]) -> list[bytes]:
    return [json.dumps(o).encode("utf-8") for o in objects]


# -- corpus ---------------------------------------------------------------------------------------
def test_a_corpus_whose_user_acts_are_all_unknown_is_refused(quiz) -> None:
    header, *turns = _lines()
    for turn in turns:
        if turn["user_act"] != "None":
            turn["user_act"] = "Mumble(" + turn["user_act"] + ")"
    with pytest.raises(SpecError) as info:
        parse_corpus(_encoded([header, *turns]), "c.jsonl", quiz)
    line = info.value.line()
    assert "none of the corpus's user acts is known" in line and "c.jsonl:2 user_act" in line


def test_a_corpus_with_some_unknown_user_acts_is_kept(quiz) -> None:
    header, *turns = _lines()
    turns[0]["user_act"] = "Mumble(Name)"  # people say more than a domain models
    corpus = parse_corpus(_encoded([header, *turns]), "c.jsonl", quiz)
    assert "Mumble(Name)" in corpus.user_acts and len(corpus.turns) == len(turns)


def test_escapes_in_a_corpus_act_are_not_printed(tmp_path: Path) -> None:
    header, *turns = _lines()
    turns[3]["system_act"] = "Ask" + ESCAPES
    corpus = tmp_path / "corpus.jsonl"
    corpus.write_bytes(b"\n".join(_encoded([header, *turns])) + b"\n")
    one_safe_line(invoke("fit", QUIZ, "--set", f"models.corpus={corpus}", "--set",
                         f"models.output={tmp_path / 'models'}"), "corpus.jsonl:5 system_act",
                  "\\x1b")
    assert not (tmp_path / "models").exists()


# -- population overrides ----------------------------------------------------------------------
def test_a_population_override_that_does_not_apply_names_file_and_entry(quiz, tmp_path) -> None:
    path = tmp_path / "population.yaml"
    path.write_text(POPULATION.read_text().replace("events.1.probability=0.005",
                                                   "events.99.probability=0.005"))
    people = read_population(path)
    people.world("average", quiz)  # the others are unaffected
    with pytest.raises(FlexHRLError) as info:
        people.world("follower", quiz)
    line = info.value.line()
    assert line.startswith(f"{path}:") and "people.follower[1]" in line, line
    assert "events.99.probability=0.005" in line and "'quiz'" in line


def test_a_bad_common_override_names_the_set_entry(quiz, tmp_path) -> None:
    path = tmp_path / "population.yaml"
    path.write_text(POPULATION.read_text() + "set: [\"nosuch.key=1\"]\n")
    with pytest.raises(FlexHRLError) as info:
        read_population(path).world("average", quiz)
    assert "set[0]" in info.value.line() and "nosuch.key=1" in info.value.line()


@pytest.mark.parametrize("value, words", [
    ('"\\e]0;owned\\a\\e[2J"', ("wizard.follow", "\\x1b")),  # YAML's own escapes
    (f'"{ESCAPES}"', (":14", "control character")),  # raw: refused by the YAML reader
])
def test_escapes_in_a_population_file_are_not_printed(tmp_path: Path, value, words) -> None:
    path = tmp_path / "population.yaml"
    path.write_text(POPULATION.read_text().replace("follow: 0.5", f"follow: {value}"))
    with pytest.raises(FlexHRLError) as info:
        read_population(path)
    line = info.value.line()
    assert "\x1b" not in line and "\n" not in line, repr(line)
    for word in words:
        assert word in line, (word, line)


# -- one line, whatever the value holds ---------------------------------------------------------
@pytest.mark.parametrize("args, words", [
    (("states", make.ROOT / "domains" / "taxi.yaml", "--subtask", "get\nput\r\n"), ("\\n",)),
    (("info", "x\ny" + ESCAPES + ".yaml"), ("x\\ny", "not found")),
    (("train", make.ROOT / "domains" / "taxi.yaml", "--seed", "1\n2"), ("--seed", "\\n")),
    (("train", make.ROOT / "domains" / "taxi.yaml", "--control", ESCAPES), ("--control",)),
    (("train", make.ROOT / "domains" / "taxi.yaml", "--\x1b[2J"), ("unknown option",)),
])
def test_a_newline_or_an_escape_in_a_value_stays_one_safe_line(args, words) -> None:
    one_safe_line(invoke(*args), *words)
