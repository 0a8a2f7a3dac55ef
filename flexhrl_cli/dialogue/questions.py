"""The quiz question bank: load and validate ``questions.yaml``, and understand typed answers.

A bank is a YAML mapping with ``questions``, a list of multiple-choice questions, and
optionally ``topics``, the topics a question may have (the bank's own, not the code's)::

    topics: [science, history]
    questions:
      - id: sci-001
        topic: science
        question: "Which planet is closest to the Sun?"
        choices: ["Venus", "Mars", "Mercury", "Earth"]
        answer: 2          # 0-based index of the correct choice

:func:`load_questions` checks every field and raises a :class:`~flexhrl_cli.errors.SpecError`
naming ``file:line questions[i].field`` on the first problem.  :func:`match_choice` maps what a
person types ("2", "the second one", "watt") to a choice index.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, NoReturn

import yaml

from ..errors import SpecError
from ..domain.yamlsource import KeyPath, SourceMap, load_yaml

FIELDS = ("id", "topic", "question", "choices", "answer")
MIN_CHOICES = 3
MAX_CHOICES = 4
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$")


@dataclass(frozen=True)
class Question:
    """One multiple-choice question; ``answer`` is the 0-based index of the correct choice."""

    id: str
    topic: str
    text: str
    choices: tuple[str, ...]
    answer: int

    @property
    def correct(self) -> str:
        """The text of the correct choice."""
        return self.choices[self.answer]


# ---------------------------------------------------------------------------------- loading

def _read(path: Path) -> tuple[Any, SourceMap]:
    """``yaml.safe_load`` the file and record the line of every key path."""
    return load_yaml(path, what="question file", loader=yaml.SafeLoader)


def load_questions(path: str | Path) -> tuple[Question, ...]:
    """Read and validate a question bank; the first problem raises :class:`SpecError`."""
    path = Path(path)
    data, source = _read(path)

    def fail(message: str, at: KeyPath, found: object = None,
             expected: str | None = None) -> NoReturn:
        raise SpecError(message, where=source.where(at), found=found, expected=expected)

    topics, items = _bank(data, fail)
    first_line: dict[str, int] = {}
    questions: list[Question] = []
    for i, item in enumerate(items):
        at: KeyPath = ("questions", i)
        qid = _question_id(item, at, first_line, fail)
        first_line[qid] = source.lines.get(at + ("id",), 0)
        questions.append(_question(qid, item, at, topics, fail))
    return tuple(questions)


def _bank(data: Any, fail: Callable[..., NoReturn]) -> tuple[list[str] | None, list]:
    """The bank's top level: its optional ``topics`` and its ``questions`` list."""
    if not isinstance(data, dict):
        fail("a question bank must be a mapping", (), found=type(data).__name__,
             expected="a mapping with a 'questions' list")
    for key in data:
        if key not in ("topics", "questions"):
            fail("unknown top-level key", (str(key),), found=str(key),
                 expected="only 'topics' and 'questions'")
    topics = data.get("topics")
    if topics is not None and (not isinstance(topics, list) or not topics or not all(
            isinstance(t, str) and t.strip() for t in topics)):
        fail("'topics' must be a non-empty list of names", ("topics",), found=topics,
             expected="e.g. [science, history]")
    if "questions" not in data:
        fail("missing key 'questions'", (), expected="a 'questions' list")
    items = data["questions"]
    if not isinstance(items, list) or not items:
        fail("'questions' must be a non-empty list", ("questions",),
             found=items if not isinstance(items, (dict, list)) else type(items).__name__,
             expected="a list of questions")
    return topics, items


def _question_id(item: Any, at: KeyPath, first_line: dict[str, int],
                 fail: Callable[..., NoReturn]) -> str:
    """A question's keys checked, and its id (new, well formed)."""
    if not isinstance(item, dict):
        fail("a question must be a mapping", at, found=item if not isinstance(item, list)
             else "list", expected=f"a mapping with {', '.join(FIELDS)}")
    for key in item:
        if key not in FIELDS:
            fail("unknown key", at + (str(key),), found=str(key),
                 expected=f"one of {', '.join(FIELDS)}")
    for key in FIELDS:
        if key not in item:
            fail(f"missing key '{key}'", at + (key,), expected=f"a value for '{key}'")
    qid = item["id"]
    if not isinstance(qid, str) or not _ID.match(qid):
        fail("bad question id", at + ("id",), found=qid,
             expected="a name of letters, digits and '-', e.g. sci-001")
    if qid in first_line:
        fail("duplicate question id", at + ("id",), found=qid,
             expected=f"a unique id (already used at line {first_line[qid]})")
    return qid


def _question(qid: str, item: dict, at: KeyPath, topics: list[str] | None,
              fail: Callable[..., NoReturn]) -> Question:
    """One question's topic, text, choices and answer, checked."""
    topic = item["topic"]
    if not isinstance(topic, str) or not topic.strip():
        fail("the topic must be a name", at + ("topic",), found=topic, expected="a name")
    if topics is not None and topic not in topics:
        fail("unknown topic", at + ("topic",), found=topic,
             expected=f"one of the bank's topics: {', '.join(topics)}")
    text = item["question"]
    if not isinstance(text, str) or not text.strip():
        fail("the question must be a non-empty string", at + ("question",), found=text,
             expected="a sentence ending in '?'")
    text = text.strip()
    if not text.endswith("?"):
        fail("the question must end with '?'", at + ("question",), found=text,
             expected="a sentence ending in '?'")
    choices = _choices(item["choices"], at + ("choices",), fail)
    answer = item["answer"]
    if isinstance(answer, bool) or not isinstance(answer, int):
        fail("the answer must be an integer", at + ("answer",), found=answer,
             expected="the 0-based index of the correct choice")
    if not 0 <= answer < len(choices):
        fail("the answer is not the index of a choice", at + ("answer",), found=answer,
             expected=f"0 to {len(choices) - 1}")
    return Question(qid, topic, text, tuple(c.strip() for c in choices), answer)


def _choices(choices: Any, at: KeyPath, fail: Callable[..., NoReturn]) -> list[str]:
    if not isinstance(choices, list) or not MIN_CHOICES <= len(choices) <= MAX_CHOICES:
        fail(f"a question needs {MIN_CHOICES} to {MAX_CHOICES} choices", at,
             found=f"{len(choices)} choices" if isinstance(choices, list) else choices,
             expected=f"a list of {MIN_CHOICES} or {MAX_CHOICES} strings")
    seen: dict[str, int] = {}
    for j, choice in enumerate(choices):
        if not isinstance(choice, str) or not choice.strip():
            fail("a choice must be a non-empty string", at + (j,), found=choice,
                 expected="a quoted string (yes/no/on/off and numbers must be quoted)")
        key = _normalize(choice)
        if not key or key in seen:
            fail("choices must be distinct", at + (j,), found=choice,
                 expected=f"a choice different from choices[{seen.get(key, 0)}]"
                 if key else "a choice with letters or digits")
        seen[key] = j
    return choices


# ------------------------------------------------------------------------ understanding answers

_CARDINALS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
              "eight": 8, "nine": 9, "ten": 10}
_ORDINALS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6,
             "seventh": 7, "eighth": 8, "ninth": 9, "tenth": 10}
_ORDINAL_DIGITS = re.compile(r"^(\d+)(st|nd|rd|th)$")
# words that may come before a number ("number two", "the second one", "option 3") ...
_NUMBER_PREFIX = {"the", "number", "option", "choice", "answer", "no", "nr"}
# ... and phrases a person may say before any answer ("i think it's the guitar")
_LEAD_INS = (("i", "think"), ("i", "guess"), ("i", "say"), ("i", "would", "say"),
             ("my", "answer", "is"), ("the", "answer", "is"), ("it", "is"), ("its",),
             ("is", "it"), ("maybe",), ("probably",), ("perhaps",))
_ARTICLES = ("the", "a", "an")
# a part of a choice made only of these words names nothing ("the", "of", "van")
_FILLERS = frozenset({"the", "a", "an", "of", "and", "in", "on", "at", "to", "de", "da", "del",
                      "van", "von", "la", "le", "el", "i", "it", "is", "its"})


def _normalize(text: str) -> str:
    """Lower case, accents and apostrophes dropped, other punctuation turned into spaces."""
    text = unicodedata.normalize("NFKD", text)
    text = "".join(c for c in text if not unicodedata.combining(c)).lower()
    text = re.sub(r"['\u2019`]", "", text)
    return " ".join(re.sub(r"[^\w]+|_", " ", text).split())


def _strip_lead_ins(tokens: list[str]) -> list[str]:
    changed = True
    while changed and tokens:
        changed = False
        for phrase in _LEAD_INS:
            if len(tokens) > len(phrase) and tuple(tokens[:len(phrase)]) == phrase:
                tokens = tokens[len(phrase):]
                changed = True
    return tokens


def _number_value(token: str, count: int) -> tuple[int, bool] | None:
    """``(n, is_ordinal)`` for a number token (1-based), ``last`` meaning ``count``."""
    if token.isdigit():
        return int(token), False
    if token in _CARDINALS:
        return _CARDINALS[token], False
    if token in _ORDINALS:
        return _ORDINALS[token], True
    if token == "last":
        return count, True
    match = _ORDINAL_DIGITS.match(token)
    return (int(match.group(1)), True) if match else None


def _parse_number(tokens: list[str], count: int) -> int | None:
    """The 0-based choice a numeric answer names, or None (not a number, or out of range)."""
    while tokens and tokens[0] in _NUMBER_PREFIX:
        tokens = tokens[1:]
    if len(tokens) == 2 and tokens[1] == "one":       # "the second one"
        value = _number_value(tokens[0], count)
        if value is None or not value[1]:
            return None
        tokens = tokens[:1]
    if len(tokens) != 1:
        return None
    value = _number_value(tokens[0], count)
    if value is None or not 1 <= value[0] <= count:
        return None
    return value[0] - 1


def _contains(words: list[str], part: list[str]) -> bool:
    n = len(part)
    return any(words[k:k + n] == part for k in range(len(words) - n + 1))


def _match_text(tokens: list[str], keys: list[list[str]]) -> int | None | str:
    """Index of the one choice the words name; ``"ambiguous"`` when several do; else None."""
    candidates = [tokens]
    if len(tokens) > 1 and tokens[0] in _ARTICLES:
        candidates.append(tokens[1:])
    for words in candidates:
        exact = [i for i, key in enumerate(keys) if key == words]
        if len(exact) == 1:
            return exact[0]
        if all(word in _FILLERS for word in words):
            continue
        partial = [i for i, key in enumerate(keys) if _contains(key, words)]
        if len(partial) == 1:
            return partial[0]
        if len(partial) > 1:
            return "ambiguous"
    return None


def match_choice(question: Question, text: str) -> int | None:
    """The 0-based choice a person's typed answer names, or None if unknown or ambiguous.

    Understands numbers ("2", "number two", "two", "the second one", "2nd", "first", "last") and
    the text of a choice, case- and accent-insensitively and ignoring punctuation; a part of a
    choice counts if it names exactly one choice ("watt" for "James Watt").  A number followed
    by the choice's text ("2 drums") is accepted when both agree.  When a number and a choice's
    text point to different choices (answering "four" to "two, three, four, five"), the answer
    is ambiguous and None is returned.
    """
    tokens = _strip_lead_ins(_normalize(text).split())
    if not tokens:
        return None
    count = len(question.choices)
    keys = [_normalize(choice).split() for choice in question.choices]
    number = _parse_number(tokens, count)
    named = _match_text(tokens, keys)
    if named == "ambiguous":
        return None
    if number is not None and named is not None:
        return number if number == named else None
    if number is not None:
        return number
    if named is not None:
        return named
    # "2 drums", "number two, the drums": a number, then the text of the same choice
    for split in range(1, len(tokens)):
        head = _parse_number(tokens[:split], count)
        if head is not None:
            rest = _match_text(tokens[split:], keys)
            return head if rest == head else None
    return None
