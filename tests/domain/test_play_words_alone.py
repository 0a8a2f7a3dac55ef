"""`play: words_alone` (issue 21): a declared confidence in [0.5, 1]; anything else is one line
naming the file, line and key path, exit status 2."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain

DOMAINS = Path(__file__).resolve().parents[2] / "domains"


def _taxi(tmp_path: Path, value: str) -> Path:
    shutil.copytree(DOMAINS / "taxi", tmp_path / "domains" / "taxi")
    shutil.copytree(DOMAINS.parent / "grammars", tmp_path / "grammars")
    text = (DOMAINS / "taxi.yaml").read_text(encoding="utf-8")
    assert "  words_alone: 0.9\n" in text
    path = tmp_path / "domains" / "taxi.yaml"
    path.write_text(text.replace("  words_alone: 0.9\n", f"  words_alone: {value}\n"),
                    encoding="utf-8")
    return path


def test_the_taxi_declares_its_words_alone_confidence():
    assert load_domain(DOMAINS / "taxi.yaml").play.words_alone == 0.9
    assert load_domain(DOMAINS / "quiz.yaml").play.words_alone is None  # the quiz: none


@pytest.mark.parametrize("value, fragment", [("0.3", "number out of range"),
                                             ("1.5", "number out of range"),
                                             ("high", "expected a number")])
def test_a_bad_words_alone_is_one_line_exit_2(tmp_path, value, fragment):
    path = _taxi(tmp_path, value)
    result = CliRunner().invoke(app, ["validate", str(path)])
    out = result.output.strip()
    assert result.exit_code == 2, out
    assert len(out.splitlines()) == 1 and "Traceback" not in out
    assert "play.words_alone" in out and fragment in out and "taxi.yaml" in out, out
