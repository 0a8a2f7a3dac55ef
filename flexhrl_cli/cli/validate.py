"""flexhrl validate DOMAIN"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import SetOption, guarded


@guarded
def validate(
    domain: Annotated[Path, typer.Argument(help="Domain YAML file, e.g. domains/taxi.yaml.")],
    grammar_limit: Annotated[int, typer.Option(help="Largest initial state space to expand.")
                             ] = 1_000_000,
    set_: SetOption = None,
) -> None:
    """Check a domain spec and its grammar; print a short summary."""
    from ..render.info import print_validation
    from ..domain import load_domain

    print_validation(load_domain(domain, grammar_limit=grammar_limit, overrides=set_ or ()))
