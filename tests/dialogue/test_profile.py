"""User profiles: where they live, round trips, safe file names, atomic writes, bad files."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from flexhrl_cli.dialogue import profile as profile_module
from flexhrl_cli.dialogue.profile import (
    ENV_VAR, Profile, Score, load_profile, profile_path, profiles_dir, resolve_data_dir,
    safe_file_name, save_profile, user_key)
from flexhrl_cli.dialogue.questions import Question
from flexhrl_cli.errors import OutputError, SpecError, UsageError
from flexhrl_cli.writers.files import write_text_atomic


@pytest.fixture(autouse=True)
def clean_env(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """No test may touch the real home: HOME points into tmp_path, the overrides are unset."""
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.delenv("XDG_DATA_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))


def sample(name: str = "Harry") -> Profile:
    p = Profile(name=name)
    p.start_session()
    p.record_asked("sci-001")
    p.record_answer("sci-001", True)
    p.record_answer("art-004", False)
    p.record_role_switch()
    p.record_score(2, 3)
    return p


# ---------------------------------------------------------------------------------- where

def test_default_is_xdg_data_home_or_local_share(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    assert profiles_dir() == tmp_path / "home" / ".local" / "share" / "flexhrl" / "profiles"
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    assert profiles_dir() == tmp_path / "xdg" / "flexhrl" / "profiles"
    monkeypatch.setenv("XDG_DATA_HOME", "relative/ignored")  # the XDG spec says: ignore it
    assert resolve_data_dir() == tmp_path / "home" / ".local" / "share" / "flexhrl"


def test_environment_variable_and_explicit_path_override(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "env"))
    assert profiles_dir() == tmp_path / "env" / "profiles"
    assert profiles_dir(tmp_path / "opt") == tmp_path / "opt" / "profiles"

    path = save_profile(sample())
    assert path == tmp_path / "env" / "profiles" / "harry.json"
    assert load_profile("Harry").sessions == 1
    assert load_profile("Harry", tmp_path / "opt").sessions == 0  # the explicit folder wins


# -------------------------------------------------------------------------- round trips

def test_round_trip(tmp_path: Path) -> None:
    original = sample()
    path = save_profile(original, tmp_path)
    assert path == tmp_path / "profiles" / "harry.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["format"] == "flexhrl-profile" and data["version"] == 1
    loaded = load_profile("Harry", tmp_path)
    assert loaded == original
    assert loaded.questions_asked == ["sci-001", "art-004"]
    assert loaded.questions_answered == {"sci-001": True, "art-004": False}
    assert loaded.scores == [Score(2, 3)]
    assert loaded.role_switches == 1 and loaded.returning


def test_a_missing_file_is_a_fresh_profile(tmp_path: Path) -> None:
    fresh = load_profile("  Maria   José ", tmp_path)
    assert fresh == Profile(name="Maria José")
    assert not fresh.returning
    assert not (tmp_path / "profiles").exists()  # loading writes nothing


def test_names_match_regardless_of_case_and_spacing(tmp_path: Path) -> None:
    save_profile(sample("Harry Potter"), tmp_path)
    again = load_profile("  harry   POTTER", tmp_path)
    assert again.name == "Harry Potter" and again.sessions == 1
    # NFC and NFD spellings of the same name are one person
    assert user_key("Jos\u00e9") == user_key("Jose\u0301")


def test_a_second_save_replaces_the_file(tmp_path: Path) -> None:
    p = sample()
    save_profile(p, tmp_path)
    p.start_session()
    p.record_score(3, 3)
    save_profile(p, tmp_path)
    assert load_profile("harry", tmp_path).sessions == 2
    assert [f.name for f in (tmp_path / "profiles").iterdir()] == ["harry.json"]


def test_unseen_questions(tmp_path: Path) -> None:
    bank = [Question(f"sci-00{i}", "science", f"Question {i}?", ("a", "b", "c"), 0)
            for i in range(1, 6)]
    p = Profile(name="Ali")
    assert p.unseen(bank) == bank
    p.record_asked(bank[1])
    p.record_answer(bank[3], correct=False)
    save_profile(p, tmp_path)
    back = load_profile("Ali", tmp_path)
    assert [q.id for q in back.unseen(bank)] == ["sci-001", "sci-003", "sci-005"]
    assert back.unseen(["sci-002", "sci-009"]) == ["sci-009"]  # ids work too
    p.record_asked("sci-002")  # asking again does not duplicate
    assert p.questions_asked == ["sci-002", "sci-004"]


# ------------------------------------------------------------------------------ file names

@pytest.mark.parametrize("name", [
    "../../etc/passwd", "a/b", "a\\b", "..", ".", ".hidden", "C:\\Users\\x", "nul\x00byte",
    "tab\tname", "100%", "a_b", "Ünïcödé Ñame", "李小龙", "Zoë O'Brien-Smith",
    "emoji 🙂",
    "x" * 500, "ü" * 300,
])
def test_safe_file_names(tmp_path: Path, name: str) -> None:
    safe = safe_file_name(name)
    assert "/" not in safe and "\\" not in safe and "\x00" not in safe
    assert not safe.startswith(".")
    assert len(safe.encode("utf-8")) <= 120
    assert safe.isprintable()
    path = save_profile(Profile(name=name), tmp_path)  # the file system takes it
    assert path.parent == tmp_path / "profiles"
    assert load_profile(name, tmp_path).name == name


def test_file_names_keep_letters_and_never_collide() -> None:
    assert safe_file_name("Ünïcödé Ñame") == "ünïcödé_ñame"
    assert safe_file_name("李小龙") == "李小龙"
    assert safe_file_name("Harry") == safe_file_name(" HARRY ")
    names = ["a/b", "a_b", "a b", "a%2Fb", "a.b", "ab", "a" * 200, "a" * 201, "a" * 200 + "b"]
    assert len({safe_file_name(n) for n in names}) == len(names)


def test_an_empty_name_is_refused() -> None:
    with pytest.raises(UsageError, match="must not be empty"):
        safe_file_name("   ")


# ---------------------------------------------------------------------------- atomic writes

def test_writes_leave_no_temporary_files(tmp_path: Path) -> None:
    for name in ("Harry", "Maria", "Harry"):
        save_profile(sample(name), tmp_path)
    assert sorted(f.name for f in (tmp_path / "profiles").iterdir()) == \
        ["harry.json", "maria.json"]


def test_a_failed_write_keeps_the_old_file_and_no_temporary(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    p = sample()
    path = save_profile(p, tmp_path)
    before = path.read_text(encoding="utf-8")

    def broken(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken)
    p.start_session()
    with pytest.raises(OutputError, match="No space left"):
        save_profile(p, tmp_path)
    monkeypatch.undo()
    assert path.read_text(encoding="utf-8") == before
    assert [f.name for f in path.parent.iterdir()] == ["harry.json"]


# ------------------------------------------------------------------------------- bad files

def put(tmp_path: Path, name: str, text: str) -> Path:
    path = profile_path(name, tmp_path)
    write_text_atomic(path, text)
    return path


def good_json(**changes: object) -> str:
    data = sample().to_json()
    data.update(changes)
    return json.dumps(data)


@pytest.mark.parametrize("text, message", [
    ("{not json", "corrupt profile file"),
    ("", "corrupt profile file"),
    ("[1, 2]", "not a JSON object"),
    (good_json(version=2), "unsupported profile version"),
    (good_json(version=True), "unsupported profile version"),
    (good_json(format="something-else"), "not a flexhrl profile file"),
    (good_json(sessions=-1), "'sessions' must be a count"),
    (good_json(role_switches="many"), "'role_switches' must be a count"),
    (good_json(questions_asked="sci-001"), "'questions_asked' must be a list"),
    (good_json(questions_answered={"sci-001": "yes"}), "'questions_answered' must map"),
    (good_json(scores=[{"right": 1}]), "a score must be"),
    (good_json(name="Maria"), "belongs to another user"),
    (good_json(extra=1), "unknown key in profile"),
])
def test_bad_files_are_one_line_spec_errors_naming_the_file(tmp_path: Path, text: str,
                                                            message: str) -> None:
    path = put(tmp_path, "Harry", text)
    with pytest.raises(SpecError, match=message) as info:
        load_profile("Harry", tmp_path)
    assert str(info.value).startswith(str(path))
    assert "\n" not in str(info.value)


def test_corrupt_json_error_gives_line_and_column(tmp_path: Path) -> None:
    path = put(tmp_path, "Harry", '{\n  "format": "flexhrl-profile",\n  "version": 1,,\n}')
    with pytest.raises(SpecError) as info:
        load_profile("Harry", tmp_path)
    assert info.value.where == f"{path}:3:16"  # the second comma


def test_module_documents_the_data_directory() -> None:
    doc = profile_module.__doc__ or ""
    assert "FLEXHRL_DATA_DIR" in doc and "XDG_DATA_HOME" in doc and ".local/share" in doc
