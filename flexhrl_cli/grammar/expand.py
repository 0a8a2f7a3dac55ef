"""Expand a grammar symbol into the partial states it denotes, after proving the result is small.

The paper's initial state space of a subtask is "the full expansion of its non-terminal symbols"
(Appendix A). Expansion is a cross product, so a careless rule can denote 10^12 states; the size
is therefore bounded by *counting* first (sums for alternatives, products for conjunctions) and
only a symbol whose bound is within the limit is materialised. Because every sub-expression's
bound is at most the whole bound, the intermediate lists are bounded by the limit too.
"""

from __future__ import annotations

import difflib
import itertools
from collections.abc import Iterable, Mapping, Sequence

from flexhrl_cli.errors import GrammarError
from flexhrl_cli.grammar.parser import (
    VALUE, Conjunction, Disjunction, Expression, Grammar, Literal, Position, Reference, Rule, Term,
)

Assignment = tuple[tuple[str, str], ...]
# A value with the reference it came through (for messages), e.g. ("0.1", "$score").
SourcedValue = tuple[str, "str | None"]

_SHOWN_VALUES = 12


def expand_symbol(grammar: Grammar, symbol: str,
                  variables: Mapping[str, Sequence[str]] | None = None,
                  limit: int = 100_000) -> list[dict[str, str]]:
    """The distinct partial states ``symbol`` expands to, in the order written.

    ``variables`` maps each known state variable to its values; every assignment is checked
    against it (pass ``None`` to skip the check). Raises GrammarError if the symbol is unknown,
    defines values rather than states, may expand to more than ``limit`` states, or meets an
    unknown variable or value or a contradictory conjunction.
    """
    name = resolve_symbol(grammar, symbol)
    first = grammar.rules_for(name)[0]
    if grammar.kind_of(name) == VALUE:
        raise GrammarError(f"{grammar.display(name)} defines values, not states",
                           where=grammar.where(first.position),
                           expected="a symbol whose rules assign state variables, e.g. Var(value)")
    bound = count_symbol(grammar, name)
    if bound > limit:
        raise GrammarError(
            f"{grammar.display(name)} expands to up to {bound:,} states, more than the limit "
            f"of {limit:,}", where=grammar.where(first.position), found=bound,
            expected=f"at most {limit:,} states (split the rule or raise the limit)")
    try:
        states = _Expander(grammar, variables).symbol(name)
    except RecursionError:
        raise _too_deep(grammar, first) from None
    return [dict(assignment) for assignment in states]


def resolve_symbol(grammar: Grammar, symbol: str) -> str:
    """Accept ``root``, ``$root`` or ``<$root>`` and return the defined name ``root``."""
    name = symbol.strip()
    if name[:1] in "<⟨" and name[-1:] in ">⟩" and len(name) >= 2:
        name = name[1:-1].strip()
    name = name.removeprefix("$")
    if name not in grammar.symbols:
        close = difflib.get_close_matches(name, grammar.symbols, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise GrammarError(f"unknown symbol '{symbol}'{hint}", where=f"{grammar.source}:1",
                           found=symbol, expected=f"one of {_abbreviate(grammar.symbols)}")
    return name


def count_symbol(grammar: Grammar, symbol: str) -> int:
    """An upper bound on the number of states (or values) of ``symbol``, computed without expanding.

    It is exact unless alternatives overlap (duplicates are removed by expansion).
    """
    name = resolve_symbol(grammar, symbol)
    try:
        return _Counter(grammar).symbol(name)
    except RecursionError:
        raise _too_deep(grammar, grammar.rules_for(name)[0]) from None


def _too_deep(grammar: Grammar, rule: Rule) -> GrammarError:
    """Chains of thousands of non-terminals exceed Python's stack; say so instead of crashing."""
    return GrammarError(f"{grammar.display(rule.head)} nests non-terminals too deeply to expand",
                        where=grammar.where(rule.position), expected="fewer nested non-terminals")


class _Counter:
    """Memoised size bound: alternatives add, conjuncts and term arguments multiply."""

    def __init__(self, grammar: Grammar) -> None:
        self._grammar = grammar
        self._memo: dict[str, int] = {}

    def symbol(self, name: str) -> int:
        if name not in self._memo:
            self._memo[name] = sum(self.expression(rule.body)
                                   for rule in self._grammar.rules_for(name))
        return self._memo[name]

    def expression(self, expression: Expression) -> int:
        if isinstance(expression, Literal):
            return 1
        if isinstance(expression, Reference):
            return self.symbol(expression.name)
        if isinstance(expression, Term):
            return _product(self.expression(part)
                            for part in (*expression.values, *expression.nested))
        if isinstance(expression, Conjunction):
            return _product(self.expression(conjunct) for conjunct in expression.conjuncts)
        return sum(self.expression(alternative) for alternative in expression.alternatives)


def _product(numbers: Iterable[int]) -> int:
    result = 1
    for number in numbers:
        result *= number
    return result


class _Expander:
    """Materialise expansions, memoised per symbol, checking variables and contradictions."""

    def __init__(self, grammar: Grammar, variables: Mapping[str, Sequence[str]] | None) -> None:
        self._grammar = grammar
        self._domains = None if variables is None else {
            str(variable): tuple(str(value) for value in values)
            for variable, values in variables.items()}
        self._allowed = None if self._domains is None else {
            variable: frozenset(values) for variable, values in self._domains.items()}
        self._states: dict[str, tuple[Assignment, ...]] = {}
        self._values: dict[str, tuple[SourcedValue, ...]] = {}

    def symbol(self, name: str) -> tuple[Assignment, ...]:
        if name not in self._states:
            self._states[name] = _distinct(
                assignment for rule in self._grammar.rules_for(name)
                for assignment in self.assignments(rule.body, rule))
        return self._states[name]

    def assignments(self, expression: Expression, rule: Rule) -> tuple[Assignment, ...]:
        if isinstance(expression, Reference):
            return self.symbol(expression.name)
        if isinstance(expression, Term):
            return self.term(expression, rule)
        if isinstance(expression, Conjunction):
            result: tuple[Assignment, ...] = ((),)
            for conjunct in expression.conjuncts:
                result = self._cross(result, self.assignments(conjunct, rule), conjunct, rule)
            return result
        if isinstance(expression, Disjunction):
            return _distinct(assignment for alternative in expression.alternatives
                             for assignment in self.assignments(alternative, rule))
        raise AssertionError(f"value {expression} in assignment position passed the kind check")

    def term(self, term: Term, rule: Rule) -> tuple[Assignment, ...]:
        result = tuple(((term.variable, value),) for value in self.term_values(term))
        for nested in term.nested:
            result = self._cross(result, self.term(nested, rule), nested, rule)
        return result

    def term_values(self, term: Term) -> tuple[str, ...]:
        """The term's values: each combination of its value atoms joined with ','."""
        parts = [self.values(atom) for atom in term.values]
        values = []
        for combination in itertools.product(*parts):
            text = ",".join(value for value, _via in combination)
            via = next((via for _value, via in combination if via), None)
            self._check_value(term, text, via)
            values.append(text)
        return tuple(dict.fromkeys(values))

    def values(self, atom: Expression) -> tuple[SourcedValue, ...]:
        if isinstance(atom, Literal):
            return ((atom.text, None),)
        if not isinstance(atom, Reference):
            raise AssertionError(f"assignment {atom} in value position passed the kind check")
        if atom.name not in self._values:
            found = (value for rule in self._grammar.rules_for(atom.name)
                     for value in self._alternative_values(rule.body))
            self._values[atom.name] = tuple(
                (value, atom.spelling) for value in dict.fromkeys(found))
        return self._values[atom.name]

    def _alternative_values(self, expression: Expression) -> Iterable[str]:
        if isinstance(expression, Disjunction):
            for alternative in expression.alternatives:
                yield from self._alternative_values(alternative)
        else:
            yield from (value for value, _via in self.values(expression))

    def _check_value(self, term: Term, value: str, via: str | None) -> None:
        if self._domains is None or self._allowed is None:
            return
        if term.variable not in self._domains:
            close = difflib.get_close_matches(term.variable, self._domains, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise GrammarError(f"unknown state variable '{term.variable}'{hint}",
                               where=self._grammar.where(term.position), found=term.variable,
                               expected=f"one of {_abbreviate(tuple(self._domains))}")
        if value not in self._allowed[term.variable]:
            origin = f" (a value of {via})" if via else ""
            raise GrammarError(
                f"'{value}'{origin} is not a value of {term.variable}",
                where=self._grammar.where(term.values[0].position), found=value,
                expected=f"one of {_abbreviate(self._domains[term.variable])}")

    def _cross(self, lefts: tuple[Assignment, ...], rights: tuple[Assignment, ...],
               conjunct: Expression, rule: Rule) -> tuple[Assignment, ...]:
        return _distinct(self._merge(left, right, conjunct.position, rule)
                         for left in lefts for right in rights)

    def _merge(self, left: Assignment, right: Assignment, position: Position,
               rule: Rule) -> Assignment:
        merged = dict(left)
        for variable, value in right:
            earlier = merged.setdefault(variable, value)
            if earlier != value:
                raise GrammarError(
                    f"contradictory conjunction in the rule for {self._grammar.display(rule.head)}"
                    f" (line {rule.position.line}): {variable} would be both '{earlier}' and "
                    f"'{value}'", where=self._grammar.where(position), found=f"{variable}({value})",
                    expected=f"{variable}({earlier}) or another variable")
        return tuple(merged.items())


def _distinct(assignments: Iterable[Assignment]) -> tuple[Assignment, ...]:
    """Remove duplicates, keeping the first; assignments are equal regardless of variable order."""
    seen: dict[frozenset[tuple[str, str]], Assignment] = {}
    for assignment in assignments:
        seen.setdefault(frozenset(assignment), assignment)
    return tuple(seen.values())


def _abbreviate(items: Sequence[str]) -> str:
    """A readable list: the first dozen items and how many more there are."""
    shown = ", ".join(items[:_SHOWN_VALUES])
    more = len(items) - _SHOWN_VALUES
    return f"{shown}, ... ({more} more)" if more > 0 else shown
