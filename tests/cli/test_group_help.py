"""``flexhrl --help`` is drawn by cli/group_help.py: the same text and colours as typer's own
drawing (typer.rich_utils), which it saves the startup from importing."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
import typer
from typer.testing import CliRunner

from flexhrl_cli.cli.usage import Command, Group

BOTH = """
import sys
from typer import rich_utils
from typer.main import get_command
from flexhrl_cli.cli.group_help import drawable, print_help
from flexhrl_cli.cli.main import app
group = get_command(app)
ctx = group.make_context("flexhrl", [], resilient_parsing=True)
assert drawable(group, ctx)
print_help(group, ctx)
print("=" * 20)
rich_utils.rich_format_help(obj=group, ctx=ctx, markup_mode="rich")
"""


@pytest.mark.parametrize("width, colour", [("60", False), ("80", True), ("140", True),
                                           ("", False)])
def test_the_application_help_is_typers_own(width: str, colour: bool) -> None:
    env = {k: v for k, v in os.environ.items()
           if k not in ("FORCE_COLOR", "PY_COLORS", "GITHUB_ACTIONS", "TERMINAL_WIDTH",
                        "_TYPER_FORCE_DISABLE_TERMINAL")}
    env.update({"TERMINAL_WIDTH": width} if width else {})
    env.update({"FORCE_COLOR": "1"} if colour else {})
    out = subprocess.run([sys.executable, "-c", BOTH], capture_output=True, text=True,
                         check=True, env=env).stdout
    ours, typers = out.split("=" * 20 + "\n")
    assert ours == typers
    assert ("\033[" in ours) is colour
    text = re.sub("\033\\[[0-9;]*m", "", ours)
    for command in ("validate", "info", "train", "compare", "grid"):
        assert f"│ {command} " in text


def _app(**extra) -> typer.Typer:
    app = typer.Typer(cls=Group, add_completion=False, rich_markup_mode="rich", **extra)

    @app.command("go", cls=Command)
    def go() -> None:
        """Go somewhere."""

    @app.command("stay", cls=Command)
    def stay() -> None:
        """Stay here."""

    return app


def test_what_it_does_not_draw_typer_draws() -> None:
    """An epilog (not drawn by group_help) still shows: typer's drawing is used."""
    result = CliRunner().invoke(_app(epilog="Read the manual."), ["--help"])
    assert result.exit_code == 0 and "Read the manual." in result.output
    assert "go" in result.output and "Go somewhere." in result.output


def test_without_rich_typer_draws_with_click(monkeypatch) -> None:
    monkeypatch.setattr(typer.core, "HAS_RICH", False)
    result = CliRunner().invoke(_app(), ["--help"])
    assert result.exit_code == 0 and "╭" not in result.output and "Go somewhere." in result.output


def test_a_plain_group_is_drawn_here(monkeypatch) -> None:
    from flexhrl_cli.cli import group_help

    drawn = []
    monkeypatch.setattr(group_help, "print_help", lambda group, ctx: drawn.append(group.name))
    CliRunner().invoke(_app(name="plain"), ["--help"])
    assert drawn == ["plain"]
    CliRunner().invoke(_app(name="plain", epilog="More."), ["--help"])
    assert drawn == ["plain"]


def test_options_and_a_long_help_are_drawn_as_typer_draws(capsys) -> None:
    from typer import rich_utils
    from typer.main import get_command

    from flexhrl_cli.cli.group_help import drawable, print_help

    app = _app(help="A first line\nwrapped by hand, [bold]marked[/].\n\nA second\nparagraph.")

    @app.callback()
    def main(level: int = typer.Option(3, "--level", "-l", help="How high.\n\nReally."),
             quiet: bool = typer.Option(False, "--quiet/--loud", help="Say less.")) -> None:
        """Not used: the Typer's help wins."""

    group = get_command(app)
    ctx = group.make_context("demo", [], resilient_parsing=True)
    assert drawable(group, ctx)
    print_help(group, ctx)
    ours = capsys.readouterr().out
    rich_utils.rich_format_help(obj=group, ctx=ctx, markup_mode="rich")
    assert ours == capsys.readouterr().out
    assert "--loud" in ours and "wrapped by hand" in ours
