"""flexhrl validate DOMAIN"""

from __future__ import annotations


from .common import DomainArgument, GrammarLimitOption, SetOption, guarded


@guarded
def validate(
    domain: DomainArgument,
    grammar_limit: GrammarLimitOption = 1_000_000,
    set_: SetOption = None,
) -> None:
    """Check a domain spec and its grammar; print a short summary."""
    from ..render.info import print_validation
    from ..domain import load_domain

    print_validation(load_domain(domain, grammar_limit=grammar_limit, overrides=set_ or ()))
