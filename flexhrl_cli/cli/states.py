"""flexhrl states DOMAIN [--subtask NAME]"""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from ..readers import values
from .common import (DomainArgument, GrammarLimitOption, SetOption, dialogues_option,
                     guarded)

LimitOption = dialogues_option("How many states to list with --subtask.", values.LISTED,
                               "--limit")


@guarded
def states(
    domain: DomainArgument,
    subtask: Annotated[Optional[str], typer.Option(
        metavar="SUBTASK", help="Only this subtask; lists its states.")] = None,
    limit: LimitOption = 50,
    grammar_limit: GrammarLimitOption = 1_000_000,
    set_: SetOption = None,
) -> None:
    """The initial states the grammar expands to, and their count per subtask."""
    from ..errors import UsageError
    from ..render.console import out
    from ..render.info import state_listing, states_table
    from ..domain import load_domain

    spec = load_domain(domain, grammar_limit=grammar_limit, overrides=set_ or ())
    if subtask is not None and not spec.is_subtask(subtask):
        raise UsageError("unknown subtask", where="--subtask", found=subtask,
                         expected=", ".join(s.name for s in spec.subtasks))
    out.print(states_table(spec, subtask, limit))
    if subtask is not None:
        out.print(state_listing(spec, subtask, limit))
