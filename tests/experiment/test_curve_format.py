"""docs/curve-format.md, checked: a short run's curve.csv read back with the csv module."""

from __future__ import annotations

import csv
import re
from pathlib import Path

from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment.runs import train_and_save
from flexhrl_cli.experiment.train import CURVE_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "curve-format.md"


def documented_columns() -> list[str]:
    """The first cell of every row of the page's table, in order."""
    return re.findall(r"^\| `(\w+)` \|", PAGE.read_text(encoding="utf-8"), flags=re.M)


def test_every_column_is_documented_in_order() -> None:
    assert documented_columns() == list(CURVE_COLUMNS)


def test_a_curve_reads_back_as_the_page_says(tmp_path) -> None:
    domain = load_domain(ROOT / "domains" / "booking.yaml")
    report = train_and_save(domain, "flexible", tmp_path, episodes=40, seed=2, evaluate=0,
                            world="declared")
    text = (tmp_path / "curve.csv").read_text(encoding="utf-8")
    assert "\r" not in text and '"' not in text
    rows = list(csv.DictReader(text.splitlines()))
    assert list(rows[0]) == documented_columns()
    assert [int(r["episode"]) for r in rows] == list(range(1, 41))  # one row per dialogue
    curve = report.result.curve
    spaces, unseen = [], []
    for row, kept in zip(rows, curve):
        for name in ("steps", "success", "state_actions", "unseen_states", "case1", "case2"):
            assert re.fullmatch(r"\d+", row[name]), (name, row[name])
        assert row["success"] in ("0", "1")
        assert 0.0 <= float(row["epsilon"]) <= 1.0
        for name in ("reward", "epsilon", "discounted_return"):
            assert float(row[name]) == round(float(row[name]), 6)
            assert float(row[name]) == getattr(kept, name)
        spaces.append(int(row["state_actions"]))
        unseen.append(int(row["unseen_states"]))
    assert unseen == sorted(unseen)  # "so far": never shrinks
    assert spaces == sorted(spaces)  # a flexible learner's spaces only grow
    eps = [float(r["epsilon"]) for r in rows]
    assert eps[0] > eps[-1]  # the ε schedule
