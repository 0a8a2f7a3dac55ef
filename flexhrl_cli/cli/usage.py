"""One voice for every error and help a person reads: the command classes of the application.

* :class:`Group` runs the application. Every usage error from typer or click (a bad value, an
  unknown option, a missing argument, an unknown command) and every :class:`FlexHRLError` an
  option's parser raises becomes one line in the project's format (``error: WHERE: what
  (found ..., expected ...)``) with exit status 2, never a box, a usage block or a traceback.
* :class:`Command` shows each argument by its metavar (DOMAIN, POLICY, RUN...) and each option
  by its metavar (N, SEED, FILE...), flags by nothing: no Python type names, no ``{domain}``.
"""

from __future__ import annotations

import re
import sys
from typing import Any, Sequence

import typer
from typer.core import TyperArgument, TyperCommand, TyperGroup, TyperOption

from ..errors import FlexHRLError, UsageError
from ..readers import shown


class _Argument(TyperArgument):
    """An argument shown by its metavar alone."""

    def display_type_rich(self, ctx: Any) -> str | None:
        return None

    def _get_number_range_help_str(self) -> str | None:
        return None

    def _usage_display_name(self) -> str:
        name = self.metavar or (self.name or "").upper()
        name = name if self.required else f"[{name}]"
        return name + ("..." if self.nargs != 1 else "")


class _Option(TyperOption):
    """An option shown by its metavar; a flag by nothing."""

    def display_type_rich(self, ctx: Any) -> str | None:
        if self.is_flag:
            return ""
        return self.metavar or "VALUE"

    def _get_number_range_help_str(self) -> str | None:
        return None


def _readable(params: Sequence[Any]) -> None:
    for param in params:
        if type(param) is TyperArgument:
            param.__class__ = _Argument
        elif type(param) is TyperOption:
            param.__class__ = _Option


class _Readable:
    """Help that names values as a person would (see the module's docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        _readable(self.params)

    def get_help_option(self, ctx: Any) -> Any:
        option = super().get_help_option(ctx)
        _readable([option] if option is not None else [])
        return option


class Command(_Readable, TyperCommand):
    """A command whose help names values as a person would."""


class Group(_Readable, TyperGroup):
    """The application: help as :class:`Command`'s, and one line for every usage error.

    Its own help is drawn by ``cli/group_help.py`` (typer's drawing, without the imports of
    ``typer.rich_utils``) whenever that drawing covers it."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        from .group_help import drawable, print_help

        if drawable(self, ctx):
            print_help(self, ctx)
        else:
            super().format_help(ctx, formatter)

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             **extra: Any) -> Any:
        if not standalone_mode:
            return super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                                standalone_mode=False, **extra)
        from typer._click.exceptions import ClickException, NoArgsIsHelpError
        from typer.exceptions import Abort

        from ..render.console import error_line

        try:
            code = super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                                standalone_mode=False, **extra)
        except NoArgsIsHelpError as asked:  # ``flexhrl`` or a command alone: its help
            if asked.ctx is not None:
                typer.echo(asked.ctx.get_help())
            sys.exit(0)
        except ClickException as exc:
            error_line(shown(usage_error(exc).line()))
            sys.exit(2)
        except FlexHRLError as exc:  # an option's parser (cli/common.py) refused a value
            error_line(shown(exc.line()))
            sys.exit(2)
        except Abort:
            error_line("aborted")
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)


def usage_error(exc: Any) -> FlexHRLError:
    """A click usage error as the project's one line: where, what, found and expected."""
    from typer._click.exceptions import BadOptionUsage, BadParameter, MissingParameter, \
        NoSuchOption

    ctx = getattr(exc, "ctx", None)
    command = ctx.command_path if ctx is not None else "flexhrl"
    see = f"what '{command} --help' lists"
    if isinstance(exc, NoSuchOption):
        maybe = sorted(exc.possibilities or ())
        return UsageError("unknown option", where=command, found=exc.option_name,
                          expected=("did you mean " + " or ".join(maybe) + "?") if maybe else see)
    if isinstance(exc, MissingParameter):
        param = exc.param
        if isinstance(param, TyperArgument):
            name = param.metavar or (param.name or "").upper()
            what = f"missing argument {name}"
        else:
            name = param.opts[0] if param is not None and param.opts else "an option"
            what = f"missing option {name}"
        return UsageError(what, where=command, expected=_first_sentence(param) or see)
    if isinstance(exc, BadParameter):
        param = exc.param
        where = (param.opts[0] if isinstance(param, TyperOption) and param.opts
                 else (param.metavar or (param.name or "").upper()) if param is not None
                 else command)
        text = exc.message.removeprefix("Value error, ").rstrip(".")
        return UsageError(f"unusable value: {_lower(text)}", where=where,
                          expected=_first_sentence(param) or see)
    if isinstance(exc, BadOptionUsage):
        if "requires an argument" in exc.message:
            return UsageError("needs a value", where=exc.option_name,
                              expected=f"{exc.option_name} VALUE")
        return UsageError(_lower(exc.message.rstrip(".")), where=exc.option_name)
    return UsageError(_lower(exc.format_message().rstrip(".")), where=command,
                      expected=_commands(ctx) or see)


def _first_sentence(param: Any) -> str:
    text = (getattr(param, "help", None) or "").replace("\\[", "[")
    first = re.split(r"\.\s+(?=[A-Z])", text.split(" [default")[0])[0].strip().rstrip(".")
    return _lower(first)


def _lower(text: str) -> str:
    return text[:1].lower() + text[1:] if text[1:2].islower() or len(text) < 2 else text


def _commands(ctx: Any) -> str:
    """The commands to choose from, when the error is in the application itself."""
    command = getattr(ctx, "command", None)
    names = getattr(command, "commands", None)
    return "one of " + ", ".join(names) if names else ""
