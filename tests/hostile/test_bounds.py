"""Bounded sizes and the linear grammar checker."""

from __future__ import annotations

import pytest

from flexhrl_cli.errors import GrammarError
from flexhrl_cli.grammar import parser
from flexhrl_cli.grammar.parser import Literal, Reference, Rule, parse_grammar
from flexhrl_cli.readers.limits import MAX_GRAMMAR_CHARS, MAX_GRAMMAR_RULES


def test_a_grammar_over_the_rule_bound_is_refused_before_parsing():
    text = "<$root> ::= <A(x)>\n" + "".join(f"<r{i}> ::= <x>\n" for i in range(MAX_GRAMMAR_RULES))
    with pytest.raises(GrammarError, match="too many rules") as info:
        parse_grammar(text, "g.cfg")
    assert info.value.where == f"g.cfg:{MAX_GRAMMAR_RULES + 1}"


def test_a_grammar_over_the_size_bound_is_refused():
    with pytest.raises(GrammarError, match="too large"):
        parse_grammar("<$root> ::= <A(x)>\n" + "#" * MAX_GRAMMAR_CHARS, "g.cfg")


def test_a_grammar_at_the_bound_parses():
    text = "<$root> ::= <A($v)>\n<$v> ::= " + " | ".join(f"<x{i}>" for i in range(10)) + "\n"
    text += "".join(f"<$u{i}> ::= <A(y)>\n" for i in range(MAX_GRAMMAR_RULES - 2))
    assert len(parse_grammar(text, "g.cfg").rules) == MAX_GRAMMAR_RULES


def _chain(count: int) -> tuple[Rule, ...]:
    """``count`` rules, each head with a few alternatives, all values: what the checker walks."""
    position = parser.Position(1, 1)
    rules = []
    for i in range(count):
        body = Reference(f"v{i + 1}", f"v{i + 1}", position) if i + 1 < count and i % 2 == 0 \
            else Literal(f"x{i}", position)
        rules.append(Rule(f"v{i}", body, position, False))
    return tuple(rules)


class _CountingRules(tuple):
    """A tuple of rules that counts how often it is iterated (a scan per head is quadratic)."""

    scans = 0

    def __iter__(self):
        type(self).scans += 1
        return super().__iter__()


def test_the_kind_checker_scans_the_rules_once_for_any_number_of_rules():
    for count in (100, 100_000):
        rules = _CountingRules(_chain(count))
        heads = tuple(dict.fromkeys(rule.head for rule in rules))
        _CountingRules.scans = 0
        kinds = parser._KindChecker(rules, "g.cfg").kinds(heads)
        assert len(kinds) == count and {k for _, k in kinds} == {parser.VALUE}
        assert _CountingRules.scans == 1, count


def test_every_check_of_100_000_rules_ends_within_a_generous_bound():
    """References, recursion and kinds together: linear, about 4 s on a busy 2-core machine;
    a quadratic step (a tuple scanned per reference, say) takes minutes and trips the alarm.
    The alarm is a hang guard, not a timing assertion."""
    import signal

    def stop(*_):
        raise TimeoutError("checking 100,000 rules took over 90 s: a step is not linear")

    rules = _chain(100_000)
    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(90)
    try:
        kinds = parser._check(rules, "g.cfg")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert len(kinds) == 100_000
