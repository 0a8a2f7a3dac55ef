"""What every command shares: its options, each declared once with the range its value is
checked against at the edge (``readers/values.py``), and turning library errors into one line
+ exit 2.

An option's value is checked by its ``parser`` while the command line is read, before the
command prints anything; a refused value is one line naming the option (``cli/usage.py``).
"""

from __future__ import annotations

import functools
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Callable, Optional, TypeVar

import typer

from ..readers import values

F = TypeVar("F", bound=Callable)


def whole(name: str, bound: values.Whole) -> Callable[[Any], int]:
    """The parser of option ``name``: a whole number within ``bound``."""
    return lambda value: bound.check(value, name)


def real(name: str, bound: values.Real) -> Callable[[Any], float]:
    """The parser of option ``name``: a finite number within ``bound``."""
    return lambda value: bound.check(value, name)


def choice(name: str, kind: type[Enum]) -> Callable[[Any], Any]:
    """The parser of option ``name``: one of the values of the enumeration ``kind``."""
    names = [member.value for member in kind]

    def parse(value: Any) -> Any:
        if isinstance(value, kind):
            return value
        return kind(values.one_of(value, names, name))

    return parse


def choices_metavar(kind: type[Enum]) -> str:
    return "|".join(member.value for member in kind)


WorldSetOption = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a value of the domain YAML, e.g. --set events.0.probability=0.08 "
         "(repeatable). Repeat the policy's own --set; event and G-rule probabilities and "
         "recognition rates may differ from them (a changed world, named in the output).")]


class World(str, Enum):
    learnt = "learnt"
    declared = "declared"


class Layout(str, Enum):
    state = "state"
    conversation = "conversation"


class Control(str, Enum):
    flexible = "flexible"
    strict = "strict"
    flat = "flat"


DOMAIN_HELP = "Domain YAML file, e.g. domains/taxi.yaml."
MODELS_DOMAIN_HELP = "Domain YAML file with a 'models:' section, e.g. domains/quiz.yaml."
POLICY_HELP = "A policy.npz written by 'flexhrl train'."

DomainArgument = Annotated[Path, typer.Argument(metavar="DOMAIN", help=DOMAIN_HELP)]
ModelsDomainArgument = Annotated[Path, typer.Argument(metavar="DOMAIN", help=MODELS_DOMAIN_HELP)]

SetOption = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a value of the domain YAML before loading, e.g. --set "
         "events.0.probability=0 (repeatable; part of the domain's hash).")]

WorldOption = Annotated[Optional[World], typer.Option(
    "--world", metavar=choices_metavar(World), parser=choice("--world", World),
    help="learnt: the user, T and G fitted to the domain's corpus (fitted first when missing, "
         "or when the corpus or the domain changed); declared: the YAML's own effects, events "
         "and G rules \\[default: learnt when the domain has a 'models:' section].")]

PolicyWorldOption = Annotated[Optional[World], typer.Option(
    "--world", metavar=choices_metavar(World), parser=choice("--world", World),
    help="learnt: the user, T and G fitted to the domain's corpus; declared: the YAML's own "
         "effects, events and G rules \\[default: the world the policy was trained in; "
         "without a policy, learnt when the domain has a 'models:' section].")]

ControlOptional = Annotated[Optional[Control], typer.Option(
    "--control", metavar=choices_metavar(Control), parser=choice("--control", Control),
    help="Control to run under \\[default: the policy's].")]

LayoutOption = Annotated[Optional[Layout], typer.Option(
    "--layout", metavar=choices_metavar(Layout), parser=choice("--layout", Layout),
    help="state: Table III (subtask, state, action); conversation: Table V (agent, dialogue "
         "act, utterance) \\[default: the domain's].")]


def seed_option(help: str) -> Any:
    """``--seed SEED``: a whole number from 0 to 2**32 - 1."""
    return Annotated[int, typer.Option("--seed", metavar="SEED", help=help,
                                       parser=whole("--seed", values.SEED))]


def optional_seed_option(help: str) -> Any:
    return Annotated[Optional[int], typer.Option("--seed", metavar="SEED", help=help,
                                                 parser=whole("--seed", values.SEED))]


def dialogues_option(help: str, bound: values.Whole = values.DIALOGUES,
                     name: str = "--dialogues") -> Any:
    """``--dialogues N`` (or another count ``name``) within ``bound``."""
    return Annotated[int, typer.Option(name, metavar="N", help=help, parser=whole(name, bound))]


EpisodesOption = Annotated[Optional[int], typer.Option(
    "--episodes", metavar="N", parser=whole("--episodes", values.EPISODES),
    help="Training dialogues \\[default: the domain's learning.episodes].")]

GrammarLimitOption = Annotated[int, typer.Option(
    "--grammar-limit", metavar="N", parser=whole("--grammar-limit", values.GRAMMAR_LIMIT),
    help="Largest initial state space to expand.")]


def guarded(command: F) -> F:
    """Run ``command``; a FlexHRLError becomes one line on stderr and exit status 2."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        from ..errors import FlexHRLError
        from ..readers import shown

        from ..render.console import err, error_line, escape

        try:
            return command(*args, **kwargs)
        except FlexHRLError as exc:
            error_line(shown(exc.line()))  # a newline in a value cannot split the line
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            from ..writers.files import WRITTEN

            done = ", ".join(dict.fromkeys(WRITTEN))  # what this command put in place
            err.print(f"[yellow]interrupted[/]: already written before that: "
                      f"{escape(shown(done))}" if done
                      else "[yellow]interrupted[/]: nothing was written")
            raise typer.Exit(130) from None

    return wrapper  # type: ignore[return-value]
