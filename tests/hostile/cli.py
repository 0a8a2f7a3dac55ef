"""The command line as the hostile tests drive it: one invocation, one refused line."""

from __future__ import annotations

from typer.testing import CliRunner

from flexhrl_cli.cli.main import app

runner = CliRunner()


def invoke(*args: object):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


def one_line(result, *words: str) -> str:
    """The refusal: exit status 2, one line, no traceback, each of ``words`` in it."""
    assert result.exit_code == 2, result.output
    text = result.output.strip()
    assert len(text.splitlines()) == 1 and "Traceback" not in text, text
    for word in words:
        assert word in text, (word, text)
    return text
