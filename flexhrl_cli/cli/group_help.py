"""``flexhrl --help`` drawn with rich's core alone, the same text as typer's, sooner.

typer draws help with ``typer.rich_utils``, whose imports (``rich.markdown``, ``rich.traceback``,
``rich.syntax``, pygments, markdown-it, attrs) cost more than the rest of the startup together.
The application's own help (usage, its text, an Options panel of plain options, a Commands panel)
needs none of them: :func:`print_help` draws it with ``rich.console``, ``rich.table`` and
``rich.panel``, line for line as ``typer.rich_utils.rich_format_help`` does (same tables, styles
and highlighters; ``tests/cli/test_group_help.py`` compares the two, colours included). Anything
this drawing does not cover (arguments, help panels, an environment variable, an epilog, a
deprecated command) is :func:`drawable`'s no: typer's own drawing is used then.
"""

from __future__ import annotations

import inspect
import os
from typing import Any

from rich.align import Align
from rich.columns import Columns
from rich.console import Console, Group
from rich.highlighter import RegexHighlighter
from rich.padding import Padding
from rich.panel import Panel
from rich.table import Table
from rich.text import Text
from rich.theme import Theme
import typer.core
from typer.core import TyperArgument, TyperOption


class _Options(RegexHighlighter):
    highlights = [r"(^|\W)(?P<switch>\-\w+)(?![a-zA-Z0-9])",
                  r"(^|\W)(?P<option>\-\-[\w\-]+)(?![a-zA-Z0-9])",
                  r"(?P<types>\<[^\>]+\>)", r"(?P<usage>Usage: )"]


class _Negative(RegexHighlighter):
    highlights = [r"(^|\W)(?P<negative_switch>\-\w+)(?![a-zA-Z0-9])",
                  r"(^|\W)(?P<negative_option>\-\-[\w\-]+)(?![a-zA-Z0-9])"]


class _Types(RegexHighlighter):
    highlights = [r"^(?P<types_sep>(\[|<))", r"(?P<types_sep>\|)",
                  r"(?P<types_sep>(\]|>))(\.\.\.)?$"]


_OPTIONS, _NEGATIVE, _TYPES = _Options(), _Negative(), _Types()
_THEME = {"option": "bold cyan", "switch": "bold green", "negative_option": "bold magenta",
          "negative_switch": "bold red", "types": "bold yellow", "types_sep": "dim",
          "usage": "yellow"}


def drawable(group: Any, ctx: Any) -> bool:
    """Whether :func:`print_help` draws ``group``'s help exactly as typer would."""
    if not typer.core.HAS_RICH or getattr(group, "rich_markup_mode", None) != "rich":
        return False  # typer draws with click then (TYPER_USE_RICH=0, no markup mode)
    if group.epilog or group.deprecated:
        return False
    if getattr(ctx, "auto_envvar_prefix", None) is not None:
        return False
    for param in group.get_params(ctx):
        if getattr(param, "hidden", False):
            continue
        if (not isinstance(param, TyperOption) or isinstance(param, TyperArgument)
                or getattr(param, "rich_help_panel", None) or param.envvar is not None):
            return False
    for name in group.list_commands(ctx):
        command = group.get_command(ctx, name)
        if command is not None and not command.hidden and (
                command.deprecated or getattr(command, "rich_help_panel", None)):
            return False
    return True


def print_help(group: Any, ctx: Any) -> None:
    """Draw ``group``'s help to standard output (``typer.rich_utils.rich_format_help``'s)."""
    console = _console()
    console.print(Padding(_OPTIONS(group.get_usage(ctx)), 1), style="bold")
    if group.help:
        console.print(Padding(Align(_help_text(group.help), pad=False), (0, 1, 1, 1)))
    options = [p for p in group.get_params(ctx) if not getattr(p, "hidden", False)]
    if options:
        console.print(Panel(_options_table(options, ctx), border_style="dim", title="Options",
                            title_align="left"))
    commands = [group.get_command(ctx, name) for name in group.list_commands(ctx)]
    commands = [c for c in commands if c is not None and not c.hidden]
    if commands:
        console.print(Panel(_commands_table(commands), border_style="dim", title="Commands",
                            title_align="left"))


def _console() -> Console:
    width = os.getenv("TERMINAL_WIDTH")
    force = True if (os.getenv("GITHUB_ACTIONS") or os.getenv("FORCE_COLOR")
                     or os.getenv("PY_COLORS")) else None
    if os.getenv("_TYPER_FORCE_DISABLE_TERMINAL"):
        force = False
    return Console(theme=Theme(_THEME), highlighter=_OPTIONS, color_system="auto",
                   force_terminal=force, width=int(width) if width else None)


def _rich_text(text: str, style: str = "") -> Text:
    text = inspect.cleandoc(text)
    if "\033[" in text:
        return _OPTIONS(Text.from_ansi(text, style=style))
    return _OPTIONS(Text.from_markup(text, style=style))


def _help_text(help_text: str) -> Group:
    first, *rest = inspect.cleandoc(help_text).partition("\f")[0].split("\n\n")
    if not first.startswith("\b"):
        first = first.replace("\n", " ")
    parts = [_rich_text(first.strip())]
    if rest:
        parts += [Text(""), _rich_text("\n\n".join(rest), style="dim")]
    return Group(*parts)


def _options_table(options: list[Any], ctx: Any) -> Table:
    rows, required = [], []
    for param in options:
        long = [o for o in param.opts if "--" in o]
        short = [o for o in param.opts if "--" not in o]
        long2 = [o for o in param.secondary_opts if "--" in o]
        short2 = [o for o in param.secondary_opts if "--" not in o]
        types = Text(style="bold yellow", overflow="fold")
        shown_type = param.display_type_rich(ctx=ctx)
        if shown_type is not None:
            types.append(shown_type)
        span = param._get_number_range_help_str()
        if span:
            types.append(f" [{span}]")
        required.append(Text("*", style="red") if param.required else "")
        rows.append([_OPTIONS(",".join(long)), _OPTIONS(",".join(short)),
                     _NEGATIVE(",".join(long2)), _NEGATIVE(",".join(short2)), _TYPES(types),
                     _option_help(param, ctx)])
    table = Table(highlight=True, show_header=False, expand=True, box=None, show_lines=False,
                  leading=0, border_style=None, row_styles=None, pad_edge=False,
                  padding=(0, 1))
    for mark, row in zip(required, rows):
        table.add_row(*([mark, *row] if any(required) else row))
    return table


def _option_help(param: Any, ctx: Any) -> Columns:
    items: list[Text] = []
    if param.help:
        paragraphs = [p.replace("\n", " ").strip() if not p.startswith("\b")
                      else "{}\n".format(p.strip("\b\n")) for p in param.help.split("\n\n")]
        items.append(_rich_text("\n".join(paragraphs).strip()))
    default = param._extract_default_help_str(ctx=ctx)
    as_text = isinstance(param.show_default, str)
    if as_text or (default is not None and (param.show_default or ctx.show_default)):
        text = param._get_default_string(ctx=ctx, show_default_is_str=as_text,
                                         default_value=default)
        if text:
            items.append(Text(f"[default: {text}]", style="dim"))
    if param.required:
        items.append(Text("[required]", style="dim red"))
    return Columns(items)


def _commands_table(commands: list[Any]) -> Table:
    table = Table(highlight=False, show_header=False, expand=True, box=None, show_lines=False,
                  leading=0, border_style=None, row_styles=None, pad_edge=False,
                  padding=(0, 1))
    table.add_column(style="bold cyan", no_wrap=True,
                     width=max(len(c.name or "") for c in commands))
    table.add_column("Description", justify="left", no_wrap=False, ratio=10)
    for command in commands:
        first = inspect.cleandoc(command.short_help or command.help or "").split("\n\n")[0]
        if first.startswith("\b"):
            first = first.replace("\b\n", "")
        table.add_row(Text(command.name or ""), _rich_text(first.strip()))
    return table
