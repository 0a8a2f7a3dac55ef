"""The quiz question bank: the bundled file, every way a bank can be wrong, and typed answers.

Each bad-input test starts from ``VALID`` (a small bank that loads), breaks one thing and checks
that the :class:`SpecError` names the file, the line and the field of the problem.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

import yaml

from flexhrl_cli.dialogue.questions import Question, load_questions, match_choice
from flexhrl_cli.errors import SpecError

ROOT = Path(__file__).resolve().parents[2]
# the bank's own topics (the code holds none)
TOPICS = yaml.safe_load((ROOT / "domains" / "quiz" / "questions.yaml").read_text())["topics"]
BANK = ROOT / "domains" / "quiz" / "questions.yaml"


# ------------------------------------------------------------------------- the bundled bank

@pytest.fixture(scope="module")
def bank() -> tuple[Question, ...]:
    return load_questions(BANK)


def test_bundled_bank_loads(bank: tuple[Question, ...]) -> None:
    assert len(bank) >= 135
    assert all(isinstance(q, Question) for q in bank)


def test_every_topic_has_at_least_14_questions(bank: tuple[Question, ...]) -> None:
    counts = Counter(q.topic for q in bank)
    assert set(counts) == set(TOPICS)
    assert all(counts[topic] >= 14 for topic in TOPICS), counts


def test_ids_are_unique_and_follow_the_topic(bank: tuple[Question, ...]) -> None:
    ids = [q.id for q in bank]
    assert len(ids) == len(set(ids))
    for q in bank:
        assert re.fullmatch(r"[a-z]{3}-\d{3}", q.id), q.id
        assert q.id[:3] == q.topic[:3], q.id


def test_no_duplicate_question_texts(bank: tuple[Question, ...]) -> None:
    texts = [" ".join(q.text.lower().split()) for q in bank]
    assert len(texts) == len(set(texts))


def test_questions_and_choices_are_well_formed(bank: tuple[Question, ...]) -> None:
    for q in bank:
        assert q.text.endswith("?") and q.text.count("?") == 1, q.id
        assert 3 <= len(q.choices) <= 4, q.id
        assert len({c.lower() for c in q.choices}) == len(q.choices), q.id
        assert all(isinstance(c, str) and c.strip() for c in q.choices), q.id
        assert q.correct == q.choices[q.answer]


def test_both_choice_counts_are_used(bank: tuple[Question, ...]) -> None:
    sizes = Counter(len(q.choices) for q in bank)
    assert sizes[3] >= 20 and sizes[4] >= 20, sizes


def test_answer_positions_are_varied(bank: tuple[Question, ...]) -> None:
    positions = Counter(q.answer for q in bank)
    assert set(positions) == {0, 1, 2, 3}
    assert max(positions.values()) <= 0.45 * len(bank), positions
    for size in (3, 4):
        sized = [q.answer for q in bank if len(q.choices) == size]
        assert max(Counter(sized).values()) <= 0.45 * len(sized)


def test_every_correct_choice_is_understood_by_its_text(bank: tuple[Question, ...]) -> None:
    for q in bank:
        if match_choice(q, q.correct) is None:
            # only a choice that is itself a number word may clash with a choice's position
            assert q.correct.lower() in {"one", "two", "three", "four", "five", "six", "seven",
                                         "eight", "nine", "ten"}, q.id
        else:
            assert match_choice(q, q.correct) == q.answer, q.id


def test_every_position_is_understood(bank: tuple[Question, ...]) -> None:
    for q in bank:
        for i in range(len(q.choices)):
            assert match_choice(q, f"number {i + 1}") == i, q.id


# --------------------------------------------------------------------------- the loader

VALID = """\
topics: [science, music, cinema]
questions:
  - id: sci-001
    topic: science
    question: "Which planet is closest to the Sun?"
    choices: ["Venus", "Mars", "Mercury", "Earth"]
    answer: 2
  - id: mus-001
    topic: music
    question: "How many lines does a musical staff have?"
    choices: ["Four", "Five", "Six"]
    answer: 1
  - id: cin-001
    topic: cinema
    question: "In which country is the Cannes Film Festival held?"
    choices:
      - "Italy"
      - "France"
      - "Spain"
    answer: 1
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bank.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def broken(tmp_path: Path, old: str, new: str, count: int = 1) -> Path:
    assert VALID.count(old) >= count, old
    return write(tmp_path, VALID.replace(old, new, count))


def error_of(path: Path) -> SpecError:
    with pytest.raises(SpecError) as info:
        load_questions(path)
    return info.value


def test_valid_bank_loads(tmp_path: Path) -> None:
    questions = load_questions(write(tmp_path, VALID))
    assert [q.id for q in questions] == ["sci-001", "mus-001", "cin-001"]
    first = questions[0]
    assert first == Question("sci-001", "science", "Which planet is closest to the Sun?",
                             ("Venus", "Mars", "Mercury", "Earth"), 2)
    assert first.correct == "Mercury"
    assert questions[2].choices == ("Italy", "France", "Spain")
    with pytest.raises(AttributeError):
        first.answer = 0  # type: ignore[misc]


def test_load_accepts_a_string_path(tmp_path: Path) -> None:
    assert len(load_questions(str(write(tmp_path, VALID)))) == 3


# (old text, new text, line, field, words in the message)
BAD = [
    ("  - id: mus-001", "  - id: sci-001", 8, "questions[1].id", "duplicate"),
    ("  - id: mus-001", "  - id: 'bad id'", 8, "questions[1].id", "bad question id"),
    ("  - id: mus-001", "  - id: 17", 8, "questions[1].id", "bad question id"),
    ("    topic: music", "    topic: cooking", 9, "questions[1].topic", "unknown topic"),
    ("    topic: music", "    topic: Music", 9, "questions[1].topic", "unknown topic"),
    ('    question: "How many lines does a musical staff have?"',
     '    question: "How many lines does a musical staff have."', 10, "questions[1].question",
     "end with '?'"),
    ('    question: "How many lines does a musical staff have?"', '    question: ""', 10,
     "questions[1].question", "non-empty"),
    ('    question: "How many lines does a musical staff have?"', "    question: 42", 10,
     "questions[1].question", "non-empty"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: ["Four", "Five"]', 11,
     "questions[1].choices", "3 to 4 choices"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: ["A", "B", "C", "D", "E"]', 11,
     "questions[1].choices", "3 to 4 choices"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: "Four, Five, Six"', 11,
     "questions[1].choices", "3 to 4 choices"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: ["Four", "Five", "four"]', 11,
     "questions[1].choices[2]", "distinct"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: ["Four", "  ", "Six"]', 11,
     "questions[1].choices[1]", "non-empty string"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: ["Four", yes, "Six"]', 11,
     "questions[1].choices[1]", "non-empty string"),
    ('    choices: ["Four", "Five", "Six"]', '    choices: ["Four", 5, "Six"]', 11,
     "questions[1].choices[1]", "non-empty string"),
    ('      - "Spain"', "      - null", 19, "questions[2].choices[2]", "non-empty string"),
    ("    answer: 1\n  - id: cin-001", "    answer: 3\n  - id: cin-001", 12,
     "questions[1].answer", "not the index"),
    ("    answer: 1\n  - id: cin-001", "    answer: -1\n  - id: cin-001", 12,
     "questions[1].answer", "not the index"),
    ("    answer: 1\n  - id: cin-001", "    answer: '1'\n  - id: cin-001", 12,
     "questions[1].answer", "integer"),
    ("    answer: 1\n  - id: cin-001", "    answer: true\n  - id: cin-001", 12,
     "questions[1].answer", "integer"),
    ("    answer: 1\n  - id: cin-001", "    answer: 1.0\n  - id: cin-001", 12,
     "questions[1].answer", "integer"),
    ("    answer: 1\n  - id: cin-001", "  - id: cin-001", 8, "questions[1].answer",
     "missing key 'answer'"),
    ("    topic: music\n", "", 8, "questions[1].topic", "missing key 'topic'"),
    ("    topic: music\n", "    topic: music\n    hint: lines\n", 10, "questions[1].hint",
     "unknown key"),
]


@pytest.mark.parametrize(("old", "new", "line", "field", "words"), BAD,
                         ids=[f"{b[3]}-{i}" for i, b in enumerate(BAD)])
def test_bad_question_names_file_line_and_field(tmp_path: Path, old: str, new: str, line: int,
                                                field: str, words: str) -> None:
    path = broken(tmp_path, old, new)
    error = error_of(path)
    assert error.where == f"{path}:{line} {field}"
    assert words in error.message
    assert str(error).startswith(f"{path}:{line} {field}: ")


def test_duplicate_id_says_where_it_was_first_used(tmp_path: Path) -> None:
    error = error_of(broken(tmp_path, "  - id: cin-001", "  - id: sci-001"))
    assert error.where.endswith(":13 questions[2].id")
    assert error.found == "sci-001"
    assert "line 3" in (error.expected or "")


def test_topics_are_optional_and_any_name_then(tmp_path: Path) -> None:
    path = tmp_path / "bank.yaml"
    path.write_text('questions:\n  - {id: c-1, topic: cooking, question: "Which?", '
                    'choices: ["a", "b", "c"], answer: 0}\n')
    assert load_questions(path)[0].topic == "cooking"


def test_unknown_topic_lists_the_topics(tmp_path: Path) -> None:
    error = error_of(broken(tmp_path, "    topic: music", "    topic: cooking"))
    assert error.found == "cooking"
    assert all(topic in (error.expected or "") for topic in ("science", "music", "cinema"))


def test_unquoted_yes_choice_hints_at_quoting(tmp_path: Path) -> None:
    error = error_of(broken(tmp_path, '["Four", "Five", "Six"]', '["Four", yes, "Six"]'))
    assert error.found is True
    assert "quoted" in (error.expected or "")


def test_question_that_is_not_a_mapping(tmp_path: Path) -> None:
    path = write(tmp_path, VALID + '  - "Just a string?"\n')
    error = error_of(path)
    assert error.where == f"{path}:21 questions[3]"
    assert "mapping" in error.message


@pytest.mark.parametrize(("text", "where", "words"), [
    ("- id: sci-001\n", ":1", "mapping"),
    ("", "", "mapping"),
    ("title: quiz\nquestions: []\n", ":1 title", "unknown top-level key"),
    ("# nothing but\nquizzes: []\n", ":2 quizzes", "unknown top-level key"),
    ("questions: []\n", ":1 questions", "non-empty list"),
    ("questions: {id: sci-001}\n", ":1 questions", "non-empty list"),
    ("questions:\n", ":1 questions", "non-empty list"),
    ("{}\n", ":1", "missing key 'questions'"),
])
def test_bad_top_level(tmp_path: Path, text: str, where: str, words: str) -> None:
    path = write(tmp_path, text)
    error = error_of(path)
    assert error.where == f"{path}{where}"
    assert words in error.message


def test_yaml_syntax_error_names_line_and_column(tmp_path: Path) -> None:
    path = broken(tmp_path, '    choices: ["Four", "Five", "Six"]', '    choices: ["Four", "Five"')
    error = error_of(path)
    assert re.fullmatch(rf"{re.escape(str(path))}:\d+:\d+", error.where or "")
    assert "YAML does not parse" in error.message


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.yaml"
    error = error_of(path)
    assert error.where == str(path)
    assert "not found" in error.message


def test_first_problem_is_reported(tmp_path: Path) -> None:
    text = VALID.replace("topic: music", "topic: cooking").replace("answer: 2", "answer: 9")
    error = error_of(write(tmp_path, text))
    assert error.where.endswith(":7 questions[0].answer")


# ------------------------------------------------------------------------- typed answers

INVENTORS = Question("sci-900", "science", "Who improved the steam engine?",
                     ("James Watt", "Thomas Edison", "Nikola Tesla", "Michael Faraday"), 0)
HEART = Question("hea-900", "health", "How many chambers does the human heart have?",
                 ("Two", "Three", "Four", "Five"), 2)
ACTRESS = Question("cin-900", "cinema", "Who played Holly Golightly?",
                   ("Audrey Hepburn", "Marilyn Monroe", "Grace Kelly", "Katharine Hepburn"), 0)
BANDS = Question("mus-900", "music", "Which band was John Lennon in?",
                 ("The Rolling Stones", "Queen", "The Beatles"), 2)
HOLES = Question("spo-900", "sports", "How many holes are in a round of golf?",
                 ("9", "12", "18", "21"), 2)
PAINTERS = Question("art-900", "art", "Who painted The Starry Night?",
                    ("Claude Monet", "Paul Cézanne", "Vincent van Gogh", "Paul Gauguin"), 2)


@pytest.mark.parametrize(("text", "expected"), [
    ("1", 0), ("2", 1), (" 3 ", 2), ("4.", 3), ("4!", 3),
    ("one", 0), ("two", 1), ("Three", 2), ("FOUR", 3),
    ("number two", 1), ("Number 3", 2), ("option 4", 3), ("choice one", 0), ("no. 2", 1),
    ("first", 0), ("second", 1), ("the third", 2), ("the fourth one", 3), ("the second one", 1),
    ("2nd", 1), ("the 3rd one", 2), ("last", 3), ("the last one", 3),
    ("I think two", 1), ("it's number 3", 2),
])
def test_numbers_and_ordinals(text: str, expected: int) -> None:
    assert match_choice(INVENTORS, text) == expected


@pytest.mark.parametrize("text", ["5", "0", "five", "fifth", "number 12", "the fifth one",
                                  "two three", "one two", "number", "first second"])
def test_numbers_out_of_range_or_garbled(text: str) -> None:
    assert match_choice(INVENTORS, text) is None


@pytest.mark.parametrize(("text", "expected"), [
    ("James Watt", 0), ("james watt", 0), ("JAMES WATT!", 0), ("  James   Watt. ", 0),
    ("watt", 0), ("Watt", 0), ("james", 0), ("edison", 1), ("Thomas", 1), ("tesla", 2),
    ("nikola tesla", 2), ("faraday", 3), ("Michael Faraday?", 3),
    ("I think it's Faraday", 3), ("maybe tesla", 2), ("the answer is edison", 1),
    ("2 edison", 1), ("number 3, tesla", 2),
])
def test_choice_text_and_parts(text: str, expected: int) -> None:
    assert match_choice(INVENTORS, text) == expected


@pytest.mark.parametrize("text", ["", "   ", "?!", "Newton", "watt edison", "james tesla",
                                  "tesla watt", "2 watt", "the", "i think", "wat"])
def test_unknown_text(text: str) -> None:
    assert match_choice(INVENTORS, text) is None


def test_ambiguous_partial_names() -> None:
    assert match_choice(ACTRESS, "hepburn") is None
    assert match_choice(ACTRESS, "Audrey Hepburn") == 0
    assert match_choice(ACTRESS, "katharine") == 3
    assert match_choice(PAINTERS, "paul") is None
    assert match_choice(PAINTERS, "van gogh") == 2
    assert match_choice(PAINTERS, "Gogh") == 2


def test_accents_and_articles() -> None:
    assert match_choice(PAINTERS, "cezanne") == 1
    assert match_choice(PAINTERS, "Paul Cézanne") == 1
    assert match_choice(BANDS, "the beatles") == 2
    assert match_choice(BANDS, "beatles") == 2
    assert match_choice(BANDS, "the queen") == 1
    assert match_choice(BANDS, "the") is None          # only a filler word
    assert match_choice(BANDS, "rolling stones") == 0


def test_number_words_that_are_also_choices_are_ambiguous() -> None:
    # "four" could be the text of choice 3 or the fourth position: ask again
    assert match_choice(HEART, "four") is None
    assert match_choice(HEART, "two") is None
    # explicit positions and agreeing readings are fine
    assert match_choice(HEART, "number four") == 3
    assert match_choice(HEART, "the fourth one") == 3
    assert match_choice(HEART, "five") == 3            # only the text "Five" fits
    assert match_choice(HEART, "three four") == 2      # "3: Four", as the robot reads it
    assert match_choice(HEART, "four three") is None   # position 4 is not "Three"


def test_digit_choices() -> None:
    assert match_choice(HOLES, "18") == 2              # the text; 18 is no position
    assert match_choice(HOLES, "2") == 1               # the position; "2" is no choice
    assert match_choice(HOLES, "number 3") == 2
    assert match_choice(HOLES, "9") == 0
    assert match_choice(HOLES, "1") == 0
