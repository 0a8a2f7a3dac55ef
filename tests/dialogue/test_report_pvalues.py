"""Issue 21: `flexhrl report` prints every p-value the same way: "1.000" beside "0.941", never
"1" beside "0.941" (three decimals; below 0.001, "< 0.001")."""

from __future__ import annotations

import re

import pytest

from flexhrl_cli.dialogue.questionnaire import save_session
from flexhrl_cli.render.report import p_text

from .scripted import piped
from .test_report_ratings import rated


def _p_column(output: str) -> list[str]:
    """The last cell of every row of Table VI (the p-value column)."""
    return [cells[-1].strip() for line in output.splitlines()
            if (cells := [c for c in re.split(r"[│┃]", line) if c.strip()])
            and re.match(r"\s*(\(Q\d\)|All)", cells[0])]


def test_the_p_value_column_has_one_format(tmp_path):
    folder = tmp_path / "sessions"
    # two pairs: each row's exact p is 1; over all 18 rating pairs it is below 1
    for minutes, (user, control, value) in enumerate([
            ("Ana", "flexible", 5), ("Ana", "strict", 2), ("Ben", "flexible", 1),
            ("Ben", "strict", 4)]):
        session = rated(user, control, value, minutes)
        for i in range(9):
            session.set_answer(f"Q{i + 1}", value if i % 3 else min(5, value + 1))
        save_session(session, folder)
    code, output = piped(["report", str(folder)], [])
    assert code == 0, output
    column = _p_column(output)
    assert len(column) == 10, output
    assert all(re.fullmatch(r"\d\.\d{3}|< 0\.001", p) for p in column), column
    assert "1.000" in column[:9]


@pytest.mark.parametrize("p, text", [(1.0, "1.000"), (0.9412, "0.941"), (0.05, "0.050"),
                                     (0.0004, "< 0.001"), (0.0, "< 0.001")])
def test_a_p_value_is_printed_with_three_decimals(p, text):
    assert p_text(p) == text
