"""The user-study questionnaire of the paper's Table VI, session records and the report's data.

At the end of a session the person rates nine statements on a 1–5 scale (5 is best), exactly the
questions of Table VI.  A :class:`Session` (user, control, start time, answers, the log of turns)
is saved as one JSON file in a sessions folder (by default ``<data dir>/sessions``, the data
directory of :mod:`flexhrl_cli.dialogue.profile`).

The report (Table VI's numbers, pairing, the Wilcoxon test) is :mod:`.table`.  A domain may
declare its own questionnaire (``play: questionnaire``); a session keeps the questions it asked.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from ..errors import SpecError, UsageError
from ..readers import read_text
from ..writers.files import write_json_atomic
from .profile import resolve_data_dir, safe_file_name, user_key
from .records import failer, read_record

FORMAT = "flexhrl-session"
VERSION = 1
CONTROLS = ("flexible", "strict")
SCALE = (1, 5)
SPEAKERS = ("robot", "user")
SESSIONS = "sessions"


@dataclass(frozen=True)
class Item:
    """One statement of the questionnaire."""

    id: str
    text: str


#: The nine questions of Table VI, verbatim.
QUESTIONNAIRE: tuple[Item, ...] = (
    Item("Q1", "Was the robot easy to understand?"),
    Item("Q2", "Did the robot understand what you said?"),
    Item("Q3", "Was it easy to ask questions?"),
    Item("Q4", "Was it easy to answer questions?"),
    Item("Q5", "Was the pace of the interaction with the robot appropriate?"),
    Item("Q6", "Did you know what you could say at each point?"),
    Item("Q7", "Was the robot fast and quick to reply to you?"),
    Item("Q8", "Did the robot work the way you expected it?"),
    Item("Q9", "Do you think you would use the robot in the future?"),
)
QUESTION_IDS: tuple[str, ...] = tuple(item.id for item in QUESTIONNAIRE)
QUESTION_ID = re.compile(r"Q(?:[1-9]|1[0-9]|20)")  # a domain's own questionnaire: Q1 .. Q20
MAX_QUESTIONS = 20
MAX_SESSION_BYTES = 4 * 2**20  # one session file (a long conversation is a few hundred KB)



def sessions_dir(data_dir: str | Path | None = None) -> Path:
    """The default sessions folder: ``<data dir>/sessions``."""
    return resolve_data_dir(data_dir) / SESSIONS


_WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5}


def parse_rating(text: str) -> int | None:
    """A typed rating (``"4"``, ``" four."``, ``"4/5"``) as 1..5, or None if it is not one."""
    words = re.findall(r"[a-z]+|\d+", text.lower())
    if not words or len(words) > 2 or (len(words) == 2 and words[1] != "5"):
        return None
    value = _WORDS.get(words[0]) if not words[0].isdigit() else int(words[0])
    return value if value is not None and SCALE[0] <= value <= SCALE[1] else None


# --------------------------------------------------------------------------- the record

@dataclass(frozen=True)
class Turn:
    """One turn of the conversation log."""

    speaker: str  # robot | user
    text: str
    act: str | None = None  # the dialogue act (the robot's action, or the recognised user act)
    subtask: str | None = None

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"speaker": self.speaker, "text": self.text}
        if self.act is not None:
            data["act"] = self.act
        if self.subtask is not None:
            data["subtask"] = self.subtask
        return data


@dataclass
class Session:
    """One person's session under one kind of control, with its questionnaire answers."""

    user: str
    control: str  # flexible | strict
    started: str  # ISO 8601 with a UTC offset, e.g. 2024-05-01T14:03:00+02:00
    answers: dict[str, int] = field(default_factory=dict)  # Q1..Q9 -> 1..5 (missing: not given)
    log: list[Turn] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)  # free JSON: policy, seed, domain ...
    source: str | None = field(default=None, compare=False)  # the file it was loaded from
    questions: tuple[Item, ...] = QUESTIONNAIRE  # the questionnaire asked (the domain's)

    def __post_init__(self) -> None:
        user_key(self.user)
        if self.control not in CONTROLS:
            raise UsageError("unknown control", found=self.control,
                             expected=" or ".join(CONTROLS))
        _parse_time(self.started)

    @classmethod
    def new(cls, user: str, control: str, now: datetime | None = None,
            meta: Mapping[str, Any] | None = None) -> Session:
        now = now or datetime.now(timezone.utc).astimezone()
        if now.tzinfo is None:
            now = now.replace(tzinfo=timezone.utc)
        return cls(user=user, control=control, started=now.isoformat(timespec="seconds"),
                   meta=dict(meta or {}))

    @property
    def started_at(self) -> datetime:
        return _parse_time(self.started)

    @property
    def complete(self) -> bool:
        """Whether every question was answered."""
        return all(q.id in self.answers for q in self.questions)

    @property
    def rated(self) -> bool:
        """Whether any question was answered (a skipped questionnaire is not a rating)."""
        return bool(self.answers)

    @property
    def domain(self) -> str:
        return str(self.meta.get("domain", ""))

    def add_turn(self, speaker: str, text: str, act: str | None = None,
                 subtask: str | None = None) -> Turn:
        if speaker not in SPEAKERS:
            raise UsageError("unknown speaker", found=speaker, expected=" or ".join(SPEAKERS))
        turn = Turn(speaker, text, act, subtask)
        self.log.append(turn)
        return turn

    def set_answer(self, question: str, value: int) -> None:
        ids = [q.id for q in self.questions]
        if question not in ids:
            raise UsageError("unknown question", found=question, expected=", ".join(ids))
        if isinstance(value, bool) or not isinstance(value, int) \
                or not SCALE[0] <= value <= SCALE[1]:
            raise UsageError("a rating must be 1 to 5", found=value, expected="1, 2, 3, 4 or 5")
        self.answers[question] = value

    def file_name(self) -> str:
        stamp = self.started_at.astimezone(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
        return f"{stamp}_{safe_file_name(self.user)}_{self.control}.json"

    def to_json(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": VERSION,
            "user": self.user,
            "control": self.control,
            "started": self.started,
            "answers": {q.id: self.answers[q.id] for q in self.questions
                        if q.id in self.answers},
            "questions": {item.id: item.text for item in self.questions},
            "log": [turn.to_json() for turn in self.log],
            "meta": self.meta,
        }


def _parse_time(text: object) -> datetime:
    if not isinstance(text, str):
        raise UsageError("a start time must be an ISO 8601 string", found=text)
    try:
        when = datetime.fromisoformat(text)
    except ValueError:
        raise UsageError("not an ISO 8601 time", found=text,
                         expected="e.g. 2024-05-01T14:03:00+02:00") from None
    return when if when.tzinfo else when.replace(tzinfo=timezone.utc)


def save_session(session: Session, folder: str | Path | None = None) -> Path:
    """Write ``session`` atomically into ``folder`` (default :func:`sessions_dir`).

    Saving the same session again (a longer log, the answers) replaces its file.
    """
    folder = Path(folder) if folder is not None else sessions_dir()
    path = Path(session.source) if session.source else folder / session.file_name()
    k = 1
    while not session.source and path.exists():  # another session began in the same second
        k += 1  # "_002" sorts after the bare name (and before "_010"): names sort by start
        path = folder / session.file_name().replace(".json", f"_{k:03d}.json")
    write_json_atomic(path, session.to_json())
    session.source = str(path)
    return path


def load_session(path: str | Path) -> Session:
    """Read and validate one session file; problems raise a one-line SpecError naming it."""
    path = Path(path)
    where = str(path)
    if os.path.lexists(path) and not path.is_file():  # a FIFO or a device
        raise SpecError("cannot read session file: not a regular file", where=where)
    return parse_session(read_text(path, what="session file", max_bytes=MAX_SESSION_BYTES),
                         where)


def parse_session(text: str, where: str) -> Session:
    fail = failer(where)
    data = read_record(text, where, kind="session", format=FORMAT, version=VERSION, known=(
        "format", "version", "user", "control", "started", "answers", "questions", "log",
        "meta"), hint="a JSON session written by flexhrl play")
    for key in ("user", "control", "started"):
        if key not in data:
            fail(f"missing key '{key}'", key)
    user = data["user"]
    if not isinstance(user, str) or not user.strip():
        fail("the session has no user name", "user", found=user, expected="a non-empty string")
    if data["control"] not in CONTROLS:
        fail("unknown control", "control", found=data["control"],
             expected=" or ".join(CONTROLS))
    try:
        _parse_time(data["started"])
    except UsageError as exc:
        fail(exc.message, "started", found=data["started"], expected=exc.expected)

    questions = _questions(data.get("questions"), fail)
    ids = [q.id for q in questions]
    answers = data.get("answers", {})
    if not isinstance(answers, dict):
        fail("'answers' must be a mapping", "answers", found=type(answers).__name__,
             expected='{"Q1": 4, ...}')
    for q, value in answers.items():
        if q not in ids:
            fail("unknown question", f"answers.{q}", found=q, expected=", ".join(ids))
        if isinstance(value, bool) or not isinstance(value, int) \
                or not SCALE[0] <= value <= SCALE[1]:
            fail("a rating must be 1 to 5", f"answers.{q}", found=value,
                 expected="an integer from 1 to 5")

    log_data = data.get("log", [])
    if not isinstance(log_data, list):
        fail("'log' must be a list of turns", "log", found=type(log_data).__name__)
    log = []
    for i, turn in enumerate(log_data):
        ok = (isinstance(turn, dict) and turn.get("speaker") in SPEAKERS
              and isinstance(turn.get("text"), str)
              and set(turn) <= {"speaker", "text", "act", "subtask"}
              and all(turn.get(k) is None or isinstance(turn[k], str) for k in ("act", "subtask")))
        if not ok:
            fail("bad turn", f"log[{i}]", found=turn,
                 expected='{"speaker": "robot"|"user", "text": "...", "act": ..., "subtask": ...}')
        log.append(Turn(turn["speaker"], turn["text"], turn.get("act"), turn.get("subtask")))
    meta = data.get("meta", {})
    if not isinstance(meta, dict):
        fail("'meta' must be a mapping", "meta", found=type(meta).__name__)
    return Session(user=user, control=data["control"], started=data["started"],
                   answers={q: answers[q] for q in ids if q in answers}, log=log,
                   meta=meta, source=where, questions=questions)


def _questions(raw: Any, fail: Any) -> tuple[Item, ...]:
    """A session's ``questions`` (id -> text); Table VI's nine when absent."""
    if raw is None:
        return QUESTIONNAIRE
    if not isinstance(raw, dict) or not raw or len(raw) > MAX_QUESTIONS:
        fail("'questions' must map question ids to their text", "questions",
             found=type(raw).__name__, expected=f'1 to {MAX_QUESTIONS} of {{"Q1": "..."}}')
    for k, v in raw.items():
        if not QUESTION_ID.fullmatch(k) or not isinstance(v, str) or not v.strip():
            fail("bad question", f"questions.{k}", found=v, expected="Q1 .. Q20: a text")
    return tuple(Item(k, v) for k, v in raw.items())


def load_sessions(folder: str | Path) -> tuple[Session, ...]:
    """Every ``*.json`` session in ``folder`` (hidden and temporary files skipped), by name."""
    folder = Path(folder)
    if not folder.exists():
        raise UsageError("sessions folder not found", where=str(folder),
                         expected="a folder of session files written by flexhrl play")
    if not folder.is_dir():
        raise UsageError("not a folder", where=str(folder),
                         expected="a folder of session files written by flexhrl play")
    files = sorted(p for p in folder.iterdir()
                   if p.suffix == ".json" and not p.name.startswith(".") and p.is_file())
    return tuple(load_session(p) for p in files)




def questionnaire_of(domain: Any) -> tuple[Item, ...]:
    """The domain's questionnaire (its `play: questionnaire`), else Table VI's nine."""
    play = getattr(domain, "play", None)
    items = getattr(play, "questionnaire", ()) if play is not None else ()
    return tuple(Item(k, v) for k, v in items) or QUESTIONNAIRE

