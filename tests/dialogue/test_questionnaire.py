"""Table VI: the questionnaire, session files, and the report's numbers checked against
``statistics`` and ``scipy.stats.wilcoxon`` computed here from fixture sessions."""

from __future__ import annotations

import functools
import json
import statistics
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
from scipy.stats import wilcoxon

from flexhrl_cli.dialogue.questionnaire import (
    QUESTION_IDS, QUESTIONNAIRE, Session, load_session, load_sessions, parse_rating,
    save_session, sessions_dir)
from flexhrl_cli.dialogue.table import report
from flexhrl_cli.errors import SpecError, UsageError
from flexhrl_cli.writers.files import write_text_atomic

T0 = datetime(2024, 5, 1, 10, 0, tzinfo=timezone.utc)

# Eight people, each with a flexible and a strict session: answers Q1..Q9.  Q7 is the same under
# both controls for everyone (all differences zero); the others differ, with zeros and ties.
USERS = ["Harry", "Maria", "Ali", "Chen", "Sofia", "Tom", "Ana", "Lee"]
FLEX = [
    [4, 3, 4, 3, 4, 4, 3, 4, 3],
    [3, 3, 5, 4, 3, 3, 4, 4, 4],
    [5, 4, 3, 3, 4, 4, 3, 5, 2],
    [4, 2, 4, 3, 3, 3, 4, 3, 3],
    [3, 3, 2, 4, 4, 4, 3, 4, 5],
    [4, 4, 4, 2, 3, 3, 4, 3, 3],
    [3, 3, 3, 3, 4, 4, 2, 4, 4],
    [4, 2, 3, 4, 2, 3, 5, 3, 2],
]
STRICT = [
    [3, 3, 4, 3, 3, 4, 3, 3, 3],
    [3, 2, 4, 4, 3, 3, 4, 3, 4],
    [4, 4, 3, 2, 3, 4, 3, 4, 3],
    [3, 2, 4, 3, 3, 2, 4, 2, 3],
    [3, 3, 3, 4, 3, 4, 3, 3, 4],
    [3, 3, 4, 3, 3, 2, 4, 3, 3],
    [2, 3, 3, 3, 3, 4, 2, 3, 4],
    [4, 2, 2, 4, 3, 3, 5, 2, 2],
]


def session(user: str, control: str, answers: list[int] | dict[str, int], minutes: int = 0,
            turns: int = 2) -> Session:
    s = Session.new(user, control, now=T0 + timedelta(minutes=minutes))
    items = answers.items() if isinstance(answers, dict) else zip(QUESTION_IDS, answers)
    for q, value in items:
        s.set_answer(q, value)
    for i in range(turns):
        s.add_turn("robot" if i % 2 == 0 else "user", f"turn {i}", act="Salutation(Greet)",
                   subtask="root")
    return s


@pytest.fixture
def study() -> list[Session]:
    """Half start with strict control, half with flexible (as in the paper)."""
    out = []
    for i, user in enumerate(USERS):
        first, second = ("strict", "flexible") if i % 2 == 0 else ("flexible", "strict")
        answers = {"flexible": FLEX[i], "strict": STRICT[i]}
        out.append(session(user, first, answers[first], minutes=60 * i))
        out.append(session(user, second, answers[second], minutes=60 * i + 20))
    return out


@functools.cache
def _scipy(flex: tuple[float, ...], strict: tuple[float, ...]) -> tuple[float, float]:
    result = wilcoxon(flex, strict, zero_method="wilcox")  # computed here, independently
    return float(result.statistic), float(result.pvalue)


def expected_p(flex: list[float], strict: list[float]) -> float:
    return _scipy(tuple(flex), tuple(strict))[1]


def column(table: list[list[int]], j: int) -> list[float]:
    return [float(row[j]) for row in table]


# ------------------------------------------------------------------------- the questionnaire

def test_the_nine_questions_of_table_vi() -> None:
    assert QUESTION_IDS == tuple(f"Q{i}" for i in range(1, 10))
    assert QUESTIONNAIRE[0].text == "Was the robot easy to understand?"
    assert QUESTIONNAIRE[4].text == "Was the pace of the interaction with the robot appropriate?"
    assert QUESTIONNAIRE[8].text == "Do you think you would use the robot in the future?"
    assert len({item.text for item in QUESTIONNAIRE}) == 9


@pytest.mark.parametrize("text, value", [
    ("4", 4), (" 5 ", 5), ("three", 3), ("Four.", 4), ("2/5", 2), ("1", 1),
    ("0", None), ("6", None), ("", None), ("good", None), ("3 4", None),
])
def test_parse_rating(text: str, value: int | None) -> None:
    assert parse_rating(text) == value


# ---------------------------------------------------------------------------------- report

def test_means_and_stds_per_question(study: list[Session]) -> None:
    table = report(study)
    assert [row.id for row in table.rows] == list(QUESTION_IDS)
    for j, row in enumerate(table.rows):
        assert row.text == QUESTIONNAIRE[j].text
        for summary, answers in ((row.flexible, FLEX), (row.strict, STRICT)):
            assert summary.n == 8
            assert summary.mean == pytest.approx(statistics.mean(column(answers, j)))
            assert summary.std == pytest.approx(statistics.stdev(column(answers, j)))


def test_p_values_per_question_match_scipy(study: list[Session]) -> None:
    table = report(study)
    for j, row in enumerate(table.rows):
        flex, strict = column(FLEX, j), column(STRICT, j)
        assert row.test.n_pairs == 8
        assert row.test.zero_method == "wilcox" and row.test.alternative == "two-sided"
        if flex == strict:
            assert row.id == "Q7"
            assert row.test.p is None and row.test.reason == "all differences are zero"
            continue
        statistic, p = _scipy(tuple(flex), tuple(strict))
        assert row.test.p == pytest.approx(p), row.id
        assert row.test.statistic == pytest.approx(statistic)
        assert row.test.n_nonzero == sum(f != s for f, s in zip(flex, strict))
        assert row.test.mean_difference == pytest.approx(statistics.mean(flex) -
                                                         statistics.mean(strict))


def test_overall_pools_all_answers_pair_by_pair(study: list[Session]) -> None:
    table = report(study)
    flex = [float(v) for row in FLEX for v in row]
    strict = [float(v) for row in STRICT for v in row]
    overall = table.overall
    assert overall.id == "All" and table.overall_unit == "answers"
    assert overall.flexible.n == 72
    assert overall.flexible.mean == pytest.approx(statistics.mean(flex))
    assert overall.strict.std == pytest.approx(statistics.stdev(strict))
    assert overall.test.n_pairs == 72
    assert overall.test.p == pytest.approx(expected_p(flex, strict))
    assert overall.test.p < 0.05  # flexible is rated higher in these fixtures


def test_overall_per_user(study: list[Session]) -> None:
    table = report(study, overall="users")
    flex = [statistics.mean(row) for row in FLEX]
    strict = [statistics.mean(row) for row in STRICT]
    assert table.overall_unit == "users"
    assert table.overall.flexible.mean == pytest.approx(statistics.mean(flex))
    assert table.overall.strict.std == pytest.approx(statistics.stdev(strict))
    assert table.overall.test.n_pairs == 8
    assert table.overall.test.p == pytest.approx(expected_p(flex, strict))
    with pytest.raises(UsageError):
        report(study, overall="sessions")


def test_the_table_states_its_test(study: list[Session]) -> None:
    table = report(study)
    assert "Wilcoxon signed-rank" in table.test and "two-sided" in table.test
    assert table.zero_method == "wilcox" and table.method == "auto" and table.std_ddof == 1
    data = json.loads(json.dumps(table.to_json()))  # plain data, ready for JSON output
    assert data["rows"][0]["test"]["zero_method"] == "wilcox"
    assert data["overall"]["flexible"]["n"] == 72


# ---------------------------------------------------------------------------------- pairing

def test_pairs_by_user_with_the_latest_session_of_each_control(study: list[Session]) -> None:
    base = report(study)
    extra = [
        # older sessions of Harry and Maria with other answers: replaced by the later ones
        session("harry", "strict", [1] * 9, minutes=-600),
        session("MARIA ", "flexible", [5] * 9, minutes=-300),
        # someone who played only one control: counts in the means, not in the tests
        session("Solo", "flexible", [5] * 9, minutes=30),
    ]
    table = report(extra + study)
    assert table.sessions == 19 and table.used == 17 and table.users == 9
    assert sorted(table.pairs) == sorted(USERS)
    assert table.unpaired == ("Solo",)
    for row, old in zip(table.rows, base.rows):
        assert row.test == old.test
        assert row.strict == old.strict
        assert row.flexible.n == 9
    j = 0
    assert table.rows[j].flexible.mean == pytest.approx(statistics.mean(column(FLEX, j) + [5.0]))


def test_a_later_session_replaces_an_earlier_one(study: list[Session]) -> None:
    later = session("Harry", "flexible", [1] * 9, minutes=10_000)
    table = report(study + [later])
    flex = [[1] * 9] + FLEX[1:]
    assert table.rows[0].flexible.mean == pytest.approx(statistics.mean(column(flex, 0)))
    assert table.rows[0].test.p == pytest.approx(expected_p(column(flex, 0), column(STRICT, 0)))


def test_unanswered_questions_leave_the_pair_out_of_that_question(study: list[Session]) -> None:
    partial = session("Zed", "flexible", {"Q1": 5, "Q2": 5})
    partial_strict = session("Zed", "strict", {"Q1": 1, "Q3": 1})
    table = report(study + [partial, partial_strict])
    assert table.rows[0].test.n_pairs == 9  # Q1: both answered
    assert table.rows[1].test.n_pairs == 8  # Q2: only the flexible one
    assert table.rows[1].flexible.n == 9 and table.rows[1].strict.n == 8
    assert table.overall.test.n_pairs == 73


def test_no_test_with_fewer_than_two_pairs() -> None:
    one = [session("Harry", "flexible", FLEX[0]), session("Harry", "strict", STRICT[0], 5),
           session("Maria", "strict", STRICT[1], 9)]
    table = report(one)
    for row in table.rows + (table.overall,):
        assert row.test.p is None and row.test.statistic is None
        assert row.test.reason and "fewer than 2" in row.test.reason
    assert table.overall.test.reason == "fewer than 2 paired users (1)"
    assert table.rows[0].strict.n == 2 and table.rows[0].flexible.std is None


def test_empty_report() -> None:
    table = report([])
    assert table.users == 0 and table.pairs == ()
    assert table.rows[0].flexible.mean is None and table.rows[0].flexible.n == 0
    assert table.overall.test.reason == "fewer than 2 pairs (0)"


def test_all_differences_zero() -> None:
    same = [session(u, c, [3] * 9, minutes=i) for i, u in enumerate(USERS[:4])
            for c in ("flexible", "strict")]
    table = report(same)
    assert all(row.test.reason == "all differences are zero" for row in table.rows)
    assert table.overall.test.p is None


# ------------------------------------------------------------------------------ session files

def test_round_trip(tmp_path: Path, study: list[Session]) -> None:
    for s in study:
        save_session(s, tmp_path)
    loaded = load_sessions(tmp_path)
    assert len(loaded) == 16
    assert sorted(loaded, key=lambda s: (s.user, s.control)) == \
        sorted(study, key=lambda s: (s.user, s.control))
    assert report(loaded) == report(study)
    first = json.loads(sorted(tmp_path.iterdir())[0].read_text(encoding="utf-8"))
    assert first["format"] == "flexhrl-session" and first["version"] == 1
    assert first["questions"]["Q1"] == "Was the robot easy to understand?"
    assert first["log"][0] == {"speaker": "robot", "text": "turn 0", "act": "Salutation(Greet)",
                               "subtask": "root"}


def test_saving_again_replaces_the_file_and_leaves_no_temporaries(tmp_path: Path) -> None:
    s = session("Ana María/../x", "strict", {}, turns=1)
    path = save_session(s, tmp_path)
    assert path.parent == tmp_path and path.name.endswith("_strict.json")
    assert path.name == "20240501T100000Z_ana_maría%2F%2E%2E%2Fx_strict.json"
    s.add_turn("user", "bye")
    s.set_answer("Q3", 4)
    assert save_session(s, tmp_path) == path
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
    back = load_session(path)
    assert back.answers == {"Q3": 4} and len(back.log) == 2 and not back.complete
    assert back.source == str(path)


def test_sessions_begun_in_the_same_second_sort_in_the_order_they_began(tmp_path: Path) -> None:
    """A second (and an eleventh) session of one person in one second gets its own file, and
    the folder's names, sorted, list the sessions in the order they began."""
    paths = [save_session(session("Harry", "flexible", {}, turns=k + 1), tmp_path)
             for k in range(11)]
    assert len(set(paths)) == 11
    assert sorted(paths) == paths
    assert [len(load_session(p).log) for p in sorted(tmp_path.iterdir())] == list(range(1, 12))


def test_default_sessions_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FLEXHRL_DATA_DIR", str(tmp_path))
    assert sessions_dir() == tmp_path / "sessions"
    path = save_session(session("Lee", "flexible", FLEX[7]))
    assert path.parent == tmp_path / "sessions"


def test_hidden_and_other_files_are_skipped(tmp_path: Path) -> None:
    save_session(session("Lee", "flexible", FLEX[7]), tmp_path)
    write_text_atomic(tmp_path / ".x.json.123.tmp", "{half")
    write_text_atomic(tmp_path / ".hidden.json", "{half")
    write_text_atomic(tmp_path / "notes.txt", "not a session")
    assert len(load_sessions(tmp_path)) == 1


def good(**changes: object) -> str:
    data = session("Harry", "strict", STRICT[0]).to_json()
    data.update(changes)
    return json.dumps(data)


@pytest.mark.parametrize("text, message", [
    ("{", "corrupt session file"),
    ("null", "not a JSON object"),
    (good(format="flexhrl-profile"), "not a flexhrl session file"),
    (good(version=2), "unsupported session version"),
    (good(control="relaxed"), "unknown control"),
    (good(user=""), "no user name"),
    (good(started="yesterday"), "not an ISO 8601 time"),
    (good(answers={"Q1": 6}), "a rating must be 1 to 5"),
    (good(answers={"Q1": True}), "a rating must be 1 to 5"),
    (good(answers={"Q10": 3}), "unknown question"),
    (good(answers=[3, 4]), "'answers' must be a mapping"),
    (good(log=[{"speaker": "nao", "text": "hi"}]), "bad turn"),
    (good(log="hi"), "'log' must be a list"),
    (good(extra=1), "unknown key in session"),
])
def test_bad_files_are_one_line_errors_naming_the_file(tmp_path: Path, text: str,
                                                       message: str) -> None:
    save_session(session("Lee", "flexible", FLEX[7]), tmp_path)
    bad = tmp_path / "zz-bad.json"
    write_text_atomic(bad, text)
    with pytest.raises(SpecError, match=message) as info:
        load_sessions(tmp_path)
    assert str(info.value).startswith(str(bad))
    assert "\n" not in str(info.value)


def test_missing_folder_and_not_a_folder(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="sessions folder not found"):
        load_sessions(tmp_path / "nope")
    write_text_atomic(tmp_path / "file.json", "{}")
    with pytest.raises(UsageError, match="not a folder"):
        load_sessions(tmp_path / "file.json")


def test_sessions_refuse_bad_values() -> None:
    with pytest.raises(UsageError, match="unknown control"):
        Session.new("Harry", "loose")
    s = Session.new("Harry", "flexible")
    assert s.started_at.tzinfo is not None
    with pytest.raises(UsageError, match="1 to 5"):
        s.set_answer("Q1", 0)
    with pytest.raises(UsageError, match="unknown question"):
        s.set_answer("Q0", 3)
    with pytest.raises(UsageError, match="unknown speaker"):
        s.add_turn("nao", "hi")
