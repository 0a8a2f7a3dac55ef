"""The user-study questionnaire of the paper's Table VI, session records and the report's data.

At the end of a session the person rates nine statements on a 1–5 scale (5 is best), exactly the
questions of Table VI.  A :class:`Session` (user, control, start time, answers, the log of turns)
is saved as one JSON file in a sessions folder (by default ``<data dir>/sessions``, the data
directory of :mod:`flexhrl_cli.dialogue.profile`).

:func:`report` computes Table VI's numbers as plain data (rendering belongs to
``flexhrl_cli/render``): per question, mean ± sample standard deviation under flexible and strict
control, and a two-sided Wilcoxon signed-rank test over *paired* sessions.

Pairing and which sessions count
--------------------------------
Sessions are grouped by user (names compared as profiles do: case and spacing ignored).  Per
user and control the *latest* session (by its start time) is used, so every person counts once
per control.  A pair is one user's flexible and strict session.  Means and standard deviations
use every user's latest session under that control (also users who played only one control);
the tests use pairs only.  Per question, a pair counts when both sessions answered it.

Overall ("All" row): with ``overall="answers"`` (the default) all answers are pooled, and each
(user, question) answered in both sessions of a pair is one paired observation; with
``overall="users"`` each pair contributes one observation, the mean of its answers.

The test is ``scipy.stats.wilcoxon(flexible, strict, zero_method="wilcox",
alternative="two-sided")`` with scipy's default ``method`` ("auto"); ``zero_method="wilcox"``
drops pairs whose difference is zero.  With fewer than two pairs, or when every difference is
zero, no test is run: ``p`` is None and ``reason`` says why.
"""

from __future__ import annotations

import functools
import math
import re
import statistics
import warnings
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from ..errors import SpecError, UsageError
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

TEST_NAME = "two-sided Wilcoxon signed-rank test (scipy.stats.wilcoxon)"
ZERO_METHOD = "wilcox"
METHOD = "auto"  # scipy's default: exact, permutation or normal approximation by sample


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
        """Whether all nine questions were answered."""
        return all(q in self.answers for q in QUESTION_IDS)

    def add_turn(self, speaker: str, text: str, act: str | None = None,
                 subtask: str | None = None) -> Turn:
        if speaker not in SPEAKERS:
            raise UsageError("unknown speaker", found=speaker, expected=" or ".join(SPEAKERS))
        turn = Turn(speaker, text, act, subtask)
        self.log.append(turn)
        return turn

    def set_answer(self, question: str, value: int) -> None:
        if question not in QUESTION_IDS:
            raise UsageError("unknown question", found=question, expected="Q1 to Q9")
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
            "answers": {q: self.answers[q] for q in QUESTION_IDS if q in self.answers},
            "questions": {item.id: item.text for item in QUESTIONNAIRE},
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
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError("session file not found", where=where) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read session file: {getattr(exc, 'strerror', None) or exc}",
                        where=where) from None
    return parse_session(text, where)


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

    answers = data.get("answers", {})
    if not isinstance(answers, dict):
        fail("'answers' must be a mapping", "answers", found=type(answers).__name__,
             expected='{"Q1": 4, ...}')
    for q, value in answers.items():
        if q not in QUESTION_IDS:
            fail("unknown question", f"answers.{q}", found=q, expected="Q1 to Q9")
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
                   answers={q: answers[q] for q in QUESTION_IDS if q in answers}, log=log,
                   meta=meta, source=where)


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


# ------------------------------------------------------------------------------- report

@dataclass(frozen=True)
class Summary:
    """Mean and sample standard deviation (ddof=1) of ``n`` ratings (None when undefined)."""

    mean: float | None
    std: float | None
    n: int


@dataclass(frozen=True)
class WilcoxonResult:
    """A paired test of flexible against strict; ``p`` is None (with ``reason``) if not run."""

    statistic: float | None
    p: float | None
    n_pairs: int
    n_nonzero: int  # pairs with a non-zero difference (the ones zero_method="wilcox" keeps)
    mean_difference: float | None  # flexible - strict, over the pairs
    reason: str | None = None
    note: str | None = None  # warnings scipy gave, if any
    zero_method: str = ZERO_METHOD
    method: str = METHOD
    alternative: str = "two-sided"


@dataclass(frozen=True)
class ReportRow:
    id: str  # Q1..Q9, or "All"
    text: str
    flexible: Summary
    strict: Summary
    test: WilcoxonResult


@dataclass(frozen=True)
class ReportTable:
    """Table VI as data: one row per question and the overall row."""

    rows: tuple[ReportRow, ...]
    overall: ReportRow
    sessions: int  # sessions given
    used: int  # sessions used (the latest per user and control)
    users: int
    pairs: tuple[str, ...]  # the users with both a flexible and a strict session
    unpaired: tuple[str, ...]  # users with only one of them
    overall_unit: str  # "answers" or "users"
    test: str = TEST_NAME
    zero_method: str = ZERO_METHOD
    method: str = METHOD
    std_ddof: int = 1

    def to_json(self) -> dict[str, Any]:
        def row(r: ReportRow) -> dict[str, Any]:
            return {"id": r.id, "text": r.text, "flexible": vars(r.flexible),
                    "strict": vars(r.strict), "test": vars(r.test)}
        return {"test": self.test, "zero_method": self.zero_method, "method": self.method,
                "std_ddof": self.std_ddof, "overall_unit": self.overall_unit,
                "sessions": self.sessions, "used": self.used, "users": self.users,
                "pairs": list(self.pairs), "unpaired": list(self.unpaired),
                "rows": [row(r) for r in self.rows], "overall": row(self.overall)}


def summarize(values: Sequence[float]) -> Summary:
    n = len(values)
    if n == 0:
        return Summary(None, None, 0)
    mean = statistics.fmean(values)
    std = statistics.stdev(values) if n >= 2 else None
    return Summary(mean, std, n)


def wilcoxon_test(flexible: Sequence[float], strict: Sequence[float]) -> WilcoxonResult:
    """The two-sided signed-rank test of paired ratings, or the reason it cannot be run."""
    if len(flexible) != len(strict):
        raise ValueError("paired samples must have the same length")
    n = len(flexible)
    diffs = [f - s for f, s in zip(flexible, strict)]
    nonzero = sum(1 for d in diffs if d != 0)
    mean_diff = statistics.fmean(diffs) if diffs else None
    if n < 2:
        return WilcoxonResult(None, None, n, nonzero, mean_diff,
                              reason=f"fewer than 2 pairs ({n})")
    if nonzero == 0:
        return WilcoxonResult(None, None, n, 0, mean_diff,
                              reason="all differences are zero")
    statistic, p, note = _scipy_wilcoxon(tuple(map(float, flexible)), tuple(map(float, strict)))
    if math.isnan(p):
        return WilcoxonResult(None, None, n, nonzero, mean_diff,
                              reason="scipy returned no p-value", note=note)
    return WilcoxonResult(statistic, p, n, nonzero, mean_diff, note=note)


@functools.lru_cache(maxsize=1024)
def _scipy_wilcoxon(flexible: tuple[float, ...],
                    strict: tuple[float, ...]) -> tuple[float, float, str | None]:
    """``(statistic, p, warnings)``; cached, since scipy's default method is deterministic but
    slow for small samples with ties (an exhaustive permutation test)."""
    from scipy.stats import wilcoxon  # lazily: scipy is slow to import

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = wilcoxon(flexible, strict, zero_method=ZERO_METHOD, alternative="two-sided")
    note = "; ".join(sorted({str(w.message) for w in caught})) or None
    return float(result.statistic), float(result.pvalue), note


def latest_sessions(sessions: Iterable[Session]) -> dict[str, dict[str, Session]]:
    """user key -> control -> the latest session (ties: the later one given wins)."""
    chosen: dict[str, dict[str, Session]] = {}
    for session in sessions:
        per_user = chosen.setdefault(user_key(session.user), {})
        old = per_user.get(session.control)
        if old is None or session.started_at >= old.started_at:
            per_user[session.control] = session
    return chosen


def report(sessions: Iterable[Session], overall: str = "answers") -> ReportTable:
    """Table VI's numbers for ``sessions`` (see the module's notes on pairing)."""
    if overall not in ("answers", "users"):
        raise UsageError("unknown unit for the overall row", found=overall,
                         expected="'answers' or 'users'")
    sessions = list(sessions)
    chosen = latest_sessions(sessions)
    keys = sorted(chosen)
    paired = [k for k in keys if len(chosen[k]) == 2]
    unpaired = [k for k in keys if len(chosen[k]) == 1]

    def name(key: str) -> str:
        per_user = chosen[key]
        return max(per_user.values(), key=lambda s: s.started_at).user

    rows = []
    for item in QUESTIONNAIRE:
        flex, strict = _paired_ratings(chosen, paired, (item.id,))
        rows.append(ReportRow(item.id, item.text,
                              summarize(_ratings(chosen, keys, "flexible", item.id)),
                              summarize(_ratings(chosen, keys, "strict", item.id)),
                              wilcoxon_test(flex, strict)))
    overall_row = (_pooled_answers(chosen, keys, paired) if overall == "answers"
                   else _user_means(chosen, keys, paired))
    return ReportTable(rows=tuple(rows), overall=overall_row, sessions=len(sessions),
                       used=sum(len(v) for v in chosen.values()), users=len(keys),
                       pairs=tuple(name(k) for k in paired),
                       unpaired=tuple(name(k) for k in unpaired), overall_unit=overall)


_Chosen = dict[str, dict[str, Session]]


def _ratings(chosen: _Chosen, keys: list[str], control: str, question: str) -> list[float]:
    """Every chosen session's rating of ``question`` under ``control``, paired or not."""
    return [float(chosen[k][control].answers[question]) for k in keys
            if control in chosen[k] and question in chosen[k][control].answers]


def _paired_ratings(chosen: _Chosen, paired: list[str],
                    questions: Iterable[str]) -> tuple[list[float], list[float]]:
    """(flexible, strict) ratings, pair by pair, question by question, where both answered."""
    flex, strict = [], []
    for k in paired:
        f, s = chosen[k]["flexible"].answers, chosen[k]["strict"].answers
        for q in questions:
            if q in f and q in s:
                flex.append(float(f[q]))
                strict.append(float(s[q]))
    return flex, strict


def _pooled_answers(chosen: _Chosen, keys: list[str], paired: list[str]) -> ReportRow:
    """The overall row over all answers pooled (``overall="answers"``)."""
    all_flex = [v for q in QUESTION_IDS for v in _ratings(chosen, keys, "flexible", q)]
    all_strict = [v for q in QUESTION_IDS for v in _ratings(chosen, keys, "strict", q)]
    test = wilcoxon_test(*_paired_ratings(chosen, paired, QUESTION_IDS))
    if len(paired) < 2 and test.p is not None:  # one person's answers are no comparison
        test = WilcoxonResult(None, None, test.n_pairs, test.n_nonzero, test.mean_difference,
                              reason=f"fewer than 2 paired users ({len(paired)})")
    return ReportRow("All", "All answers pooled", summarize(all_flex), summarize(all_strict),
                     test)


def _user_mean(session: Session, only: Iterable[str] | None = None) -> float | None:
    values = [session.answers[q] for q in (only or QUESTION_IDS) if q in session.answers]
    return statistics.fmean(values) if values else None


def _user_means(chosen: _Chosen, keys: list[str], paired: list[str]) -> ReportRow:
    """The overall row over each user's mean answer (``overall="users"``)."""
    means = {c: [m for k in keys if c in chosen[k]
                 for m in [_user_mean(chosen[k][c])] if m is not None] for c in CONTROLS}
    mean_flex: list[float] = []
    mean_strict: list[float] = []
    for k in paired:
        f, s = chosen[k]["flexible"], chosen[k]["strict"]
        both = [q for q in QUESTION_IDS if q in f.answers and q in s.answers]
        if both:
            mean_flex.append(_user_mean(f, both))  # type: ignore[arg-type]
            mean_strict.append(_user_mean(s, both))  # type: ignore[arg-type]
    return ReportRow("All", "Mean answer per user", summarize(means["flexible"]),
                     summarize(means["strict"]), wilcoxon_test(mean_flex, mean_strict))
