"""Initial state spaces written in the context-free notation of Appendix A of the paper.

``load_grammar`` / ``parse_grammar`` read and check a grammar; ``expand_symbol`` turns one
subtask's symbol into its list of partial states. See ``docs/grammar.md`` for the notation.
"""

from flexhrl_cli.grammar.expand import count_symbol, expand_symbol, resolve_symbol
from flexhrl_cli.grammar.parser import (
    ASSIGNMENT, VALUE, Conjunction, Disjunction, Expression, Grammar, Literal, Position, Reference,
    Rule, Term, load_grammar, parse_grammar,
)

__all__ = [
    "ASSIGNMENT", "VALUE", "Conjunction", "Disjunction", "Expression", "Grammar", "Literal",
    "Position", "Reference", "Rule", "Term", "count_symbol", "expand_symbol", "load_grammar",
    "parse_grammar", "resolve_symbol",
]
