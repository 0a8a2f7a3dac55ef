"""Persistent user profiles: what the robot remembers about each person between sessions.

As in the paper's robot (section 6.1, capability 8), a profile keeps the questions asked and
answered, the scores and the role switches, so that a returning person is re-greeted by name
and not asked the same questions again.

Where profiles live
-------------------
One JSON file per person in the *profiles folder* of the flexhrl data directory::

    <data dir>/profiles/<safe name>.json

The data directory is, in order of precedence:

1. the ``data_dir`` argument (e.g. from a command-line option),
2. the environment variable ``FLEXHRL_DATA_DIR``,
3. ``$XDG_DATA_HOME/flexhrl`` (when ``XDG_DATA_HOME`` is set to an absolute path),
4. ``~/.local/share/flexhrl``.

So by default profiles are in ``~/.local/share/flexhrl/profiles``.  Names are matched without
regard to case, accents' composition or repeated spaces ("Harry", " harry " are one person);
the file name is made safe from any name (unicode letters are kept, spaces become ``_``, path
separators and other characters are %-encoded, very long names are shortened with a hash).

The file format (``"format": "flexhrl-profile"``, ``"version": 1``)::

    {"format": "flexhrl-profile", "version": 1, "name": "Harry", "sessions": 2,
     "questions_asked": ["sci-001", "art-004"], "questions_answered": {"sci-001": true},
     "scores": [{"right": 2, "asked": 3}], "role_switches": 1}

Files are written atomically (a temporary file, then a rename).  A missing file is a new person;
a corrupt file or one of another version is a :class:`~flexhrl_cli.errors.SpecError` naming it.
"""

from __future__ import annotations

import hashlib
import os
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, TypeVar

from ..errors import SpecError, UsageError
from ..readers import read_text
from ..writers.files import write_json_atomic
from .records import failer, read_record

FORMAT = "flexhrl-profile"
VERSION = 1
ENV_VAR = "FLEXHRL_DATA_DIR"
PROFILES = "profiles"
_MAX_FILE_BYTES = 120  # of the safe name; well below the usual 255-byte limit
MAX_PROFILE_BYTES = 8 * 2**20  # one profile file (100,000 questions asked take about 2 MB)

T = TypeVar("T")


# ------------------------------------------------------------------------------ where

def resolve_data_dir(explicit: str | Path | None = None) -> Path:
    """The flexhrl data directory: ``explicit``, ``$FLEXHRL_DATA_DIR``, XDG, or the default."""
    if explicit is not None and str(explicit) != "":
        return Path(explicit).expanduser()
    env = os.environ.get(ENV_VAR, "")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_DATA_HOME", "")
    if xdg and os.path.isabs(xdg):  # the XDG spec: a relative value is to be ignored
        return Path(xdg) / "flexhrl"
    return Path.home() / ".local" / "share" / "flexhrl"


def profiles_dir(explicit: str | Path | None = None) -> Path:
    """The folder of profile files: ``<data dir>/profiles``."""
    return resolve_data_dir(explicit) / PROFILES


def user_key(name: str) -> str:
    """The form two names must share to be the same person (NFC, spaces collapsed, casefolded)."""
    if not isinstance(name, str):
        raise UsageError("a user name must be text", found=name)
    text = " ".join(unicodedata.normalize("NFC", name).split())
    if not text:
        raise UsageError("a user name must not be empty", found=name,
                         expected="a name with at least one visible character")
    return text.casefold()


def safe_file_name(name: str) -> str:
    """A file name (without ``.json``) that is safe on any file system and unique per user key.

    Letters and digits of any script and ``-`` are kept, a space becomes ``_``; every other
    character (``/``, ``\\``, ``.``, ``_``, ``%``, control characters ...) is %-encoded as its
    UTF-8 bytes, so different names never share a file.  Names longer than about 120 bytes are
    cut and end in ``~`` and a hash of the whole name.
    """
    key = user_key(name)
    parts = []
    for ch in key:
        if ch == " ":
            parts.append("_")
        elif ch == "-" or (ch.isalnum() and unicodedata.category(ch)[0] in "LN"):
            parts.append(ch)
        else:
            parts.append("".join(f"%{b:02X}" for b in ch.encode("utf-8")))
    safe = "".join(parts)
    if len(safe.encode("utf-8")) > _MAX_FILE_BYTES:
        digest = hashlib.sha256(key.encode("utf-8")).hexdigest()[:16]
        cut = safe.encode("utf-8")[:_MAX_FILE_BYTES - 17].decode("utf-8", errors="ignore")
        if "%" in cut[-2:]:  # do not leave half an escape behind
            cut = cut[:cut.rindex("%")]
        safe = f"{cut}~{digest}"
    return safe


def profile_path(name: str, data_dir: str | Path | None = None) -> Path:
    """The file of ``name``'s profile."""
    return profiles_dir(data_dir) / f"{safe_file_name(name)}.json"


# ----------------------------------------------------------------------------- the record

@dataclass(frozen=True)
class Score:
    """One session's result for the person: questions answered right out of those asked."""

    right: int
    asked: int


@dataclass
class Profile:
    """What is known about one person.  ``sessions`` counts the sessions played so far."""

    name: str
    sessions: int = 0
    questions_asked: list[str] = field(default_factory=list)      # ids, in the order asked
    questions_answered: dict[str, bool] = field(default_factory=dict)  # id -> answered right
    scores: list[Score] = field(default_factory=list)              # one per finished session
    role_switches: int = 0

    @property
    def returning(self) -> bool:
        """Whether the person has played before (then the robot re-greets them by name)."""
        return self.sessions > 0

    @property
    def key(self) -> str:
        return user_key(self.name)

    def unseen(self, questions: Iterable[T]) -> list[T]:
        """The questions (objects with an ``id``, or ids) not asked to this person before."""
        asked = set(self.questions_asked)
        return [q for q in questions if _qid(q) not in asked]

    def record_asked(self, question: object) -> None:
        qid = _qid(question)
        if qid not in self.questions_asked:
            self.questions_asked.append(qid)

    def record_answer(self, question: object, correct: bool) -> None:
        """The person answered ``question`` (also counts it as asked)."""
        self.record_asked(question)
        self.questions_answered[_qid(question)] = bool(correct)

    def record_role_switch(self) -> None:
        self.role_switches += 1

    def start_session(self) -> None:
        self.sessions += 1

    def record_score(self, right: int, asked: int) -> None:
        self.scores.append(Score(int(right), int(asked)))

    def to_json(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": VERSION,
            "name": self.name,
            "sessions": self.sessions,
            "questions_asked": list(self.questions_asked),
            "questions_answered": dict(self.questions_answered),
            "scores": [{"right": s.right, "asked": s.asked} for s in self.scores],
            "role_switches": self.role_switches,
        }


def _qid(question: object) -> str:
    qid = getattr(question, "id", question)
    if not isinstance(qid, str):
        raise UsageError("a question id must be text", found=qid)
    return qid


# ------------------------------------------------------------------------ reading, writing

def load_profile(name: str, data_dir: str | Path | None = None) -> Profile:
    """``name``'s profile, or a fresh one when there is no file yet."""
    path = profile_path(name, data_dir)
    if not os.path.lexists(path):
        return Profile(name=" ".join(unicodedata.normalize("NFC", name).split()))
    if not path.is_file():  # a FIFO or a device would hang or never end
        raise SpecError("cannot read profile file: not a regular file", where=str(path),
                        expected="a JSON profile written by flexhrl")
    text = read_text(path, what="profile file", max_bytes=MAX_PROFILE_BYTES)
    return parse_profile(text, str(path), expected_name=name)


def parse_profile(text: str, where: str, expected_name: str | None = None) -> Profile:
    """Validate a profile file's text; ``where`` names the file in errors."""
    fail = failer(where)
    data = read_record(text, where, kind="profile", format=FORMAT, version=VERSION, known=(
        "format", "version", "name", "sessions", "questions_asked", "questions_answered",
        "scores", "role_switches"),
        hint="a JSON profile written by flexhrl (move it away to start over)")

    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        fail("the profile has no name", "name", found=name, expected="a non-empty string")
    if expected_name is not None and user_key(name) != user_key(expected_name):
        fail("the profile belongs to another user", "name", found=name,
             expected=f"'{expected_name}'")

    def count(key: str) -> int:
        value = data.get(key, 0)
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            fail(f"'{key}' must be a count", key, found=value, expected="an integer >= 0")
        return value

    asked = data.get("questions_asked", [])
    if not isinstance(asked, list) or not all(isinstance(q, str) for q in asked):
        fail("'questions_asked' must be a list of question ids", "questions_asked",
             found=asked, expected="a list of strings")
    answered = data.get("questions_answered", {})
    if not isinstance(answered, dict) or not all(isinstance(v, bool) for v in answered.values()):
        fail("'questions_answered' must map question ids to true or false",
             "questions_answered", found=answered, expected='{"sci-001": true, ...}')
    scores_data = data.get("scores", [])
    if not isinstance(scores_data, list):
        fail("'scores' must be a list", "scores", found=scores_data,
             expected='[{"right": 2, "asked": 3}, ...]')
    scores = []
    for i, item in enumerate(scores_data):
        ok = (isinstance(item, dict) and set(item) == {"right", "asked"}
              and all(isinstance(item[k], int) and not isinstance(item[k], bool)
                      and item[k] >= 0 for k in ("right", "asked")))
        if not ok:
            fail("a score must be {\"right\": n, \"asked\": m}", f"scores[{i}]", found=item,
                 expected="two integers >= 0")
        scores.append(Score(item["right"], item["asked"]))
    return Profile(name=name, sessions=count("sessions"),
                   questions_asked=list(dict.fromkeys(asked)),
                   questions_answered=dict(answered), scores=scores,
                   role_switches=count("role_switches"))


def save_profile(profile: Profile, data_dir: str | Path | None = None) -> Path:
    """Write ``profile`` atomically into the profiles folder; returns the file's path."""
    path = profile_path(profile.name, data_dir)
    write_json_atomic(path, profile.to_json())
    return path


def merge_profile(before: Profile, after: Profile, name: str,
                  data_dir: str | Path | None = None) -> Path:
    """Add what one session changed (``after`` less ``before``) to ``name``'s saved profile.

    The file is read, updated and written (atomically) under an exclusive ``flock`` on
    ``<profile>.lock``, so two sessions of one person at once both count.
    """
    import fcntl

    path = profile_path(name, data_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(path.name + ".lock"), "a+") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            saved = load_profile(name, data_dir)
            saved.name = name
            saved.sessions += max(0, after.sessions - before.sessions)
            known = set(saved.questions_asked)  # a set: 60,000 questions asked stay quick
            saved.questions_asked.extend(q for q in dict.fromkeys(after.questions_asked)
                                         if q not in known)
            for qid, right in after.questions_answered.items():
                if before.questions_answered.get(qid) != right or qid not in \
                        before.questions_answered:
                    saved.questions_answered[qid] = right
            saved.scores.extend(after.scores[len(before.scores):])
            saved.role_switches += max(0, after.role_switches - before.role_switches)
            write_json_atomic(path, saved.to_json())
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return path
