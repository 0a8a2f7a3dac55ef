"""What every command shares: option types and turning library errors into one line + exit 2."""

from __future__ import annotations

import functools
from enum import Enum
from typing import Annotated, Callable, Optional, TypeVar

import typer

F = TypeVar("F", bound=Callable)


SetOption = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a value of the domain YAML before loading, e.g. --set "
         "events.0.probability=0 (repeatable; part of the domain's hash).")]


WorldSetOption = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a value of the domain YAML, e.g. --set events.0.probability=0.08 "
         "(repeatable). Repeat the policy's own --set; event and G-rule probabilities and "
         "recognition rates may differ from them (a changed world, named in the output).")]


class World(str, Enum):
    learnt = "learnt"
    declared = "declared"


WorldOption = Annotated[Optional[World], typer.Option(
    help="learnt: the user, T and G fitted to the domain's corpus (fitted first when missing, "
         "or when the corpus or the domain changed); declared: the YAML's own effects, events "
         "and G rules \\[default: learnt when the domain has a 'models:' section].")]


PolicyWorldOption = Annotated[Optional[World], typer.Option(
    help="learnt: the user, T and G fitted to the domain's corpus (fitted first when missing "
         "or stale); declared: the YAML's own effects, events and G rules \\[default: the "
         "policy's own world; without a policy, the domain's].")]


class Layout(str, Enum):
    state = "state"
    conversation = "conversation"


class Control(str, Enum):
    flexible = "flexible"
    strict = "strict"
    flat = "flat"


def guarded(command: F) -> F:
    """Run ``command``; a FlexHRLError becomes one line on stderr and exit status 2."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        from ..errors import FlexHRLError
        from rich.markup import escape

        from ..render.console import err, error_line

        try:
            return command(*args, **kwargs)
        except FlexHRLError as exc:
            error_line(exc.line())
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            from ..writers.files import WRITTEN

            done = ", ".join(dict.fromkeys(WRITTEN))  # what this command put in place
            err.print(f"[yellow]interrupted[/]: already written before that: {escape(done)}"
                      if done else "[yellow]interrupted[/]: nothing was written")
            raise typer.Exit(130) from None

    return wrapper  # type: ignore[return-value]
