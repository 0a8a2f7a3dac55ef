"""Parse the Appendix A notation into an immutable tree, and check it before anything expands it.

The paper (Cuayáhuitl et al. 2014, Appendix A) defines each subtask's initial state space with a
context-free grammar whose terminals are ``StateVariable(value)`` terms. Parsing is done by lark
(LALR, ``appendix.lark``); everything that can be checked without the domain's variables is checked
here -- undefined non-terminals, recursion, and values used where assignments belong -- so that a
``Grammar`` that exists is one that expansion cannot loop on.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache, cached_property
from importlib import resources
from os import PathLike
from pathlib import Path
from typing import NoReturn, Union

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from flexhrl_cli.errors import GrammarError
from flexhrl_cli.readers.limits import MAX_GRAMMAR_CHARS, MAX_GRAMMAR_RULES

VALUE = "value"
ASSIGNMENT = "assignment"


@dataclass(frozen=True)
class Position:
    """A 1-based line and column in the grammar text, kept so every later error can point back."""

    line: int
    column: int


@dataclass(frozen=True)
class Literal:
    """A value as written: an identifier, a number (its text: ``0.1`` stays ``0.1``) or a string."""

    text: str
    position: Position


@dataclass(frozen=True)
class Reference:
    """A use of a non-terminal; ``name`` has no ``$``, ``spelling`` is how the author wrote it."""

    name: str
    spelling: str
    position: Position


ValueAtom = Union[Literal, Reference]


@dataclass(frozen=True)
class Term:
    """``variable(v1, v2, Nested(...))``: the value atoms joined by ``,`` form one value."""

    variable: str
    values: tuple[ValueAtom, ...]
    nested: tuple[Term, ...]
    position: Position


@dataclass(frozen=True)
class Conjunction:
    """Two or more conjuncts (``∧``): their expansions are crossed and merged."""

    conjuncts: tuple[Expression, ...]
    position: Position


@dataclass(frozen=True)
class Disjunction:
    """Two or more alternatives (``|``/``∨``): their expansions are united."""

    alternatives: tuple[Expression, ...]
    position: Position


Expression = Union[Literal, Reference, Term, Conjunction, Disjunction]


@dataclass(frozen=True)
class Rule:
    """``<head> ::= body``; ``dollar`` records whether the head was written ``<$head>``."""

    head: str
    body: Expression
    position: Position
    dollar: bool


@dataclass(frozen=True)
class Grammar:
    """A parsed and checked grammar; build it with ``parse_grammar`` or ``load_grammar``."""

    rules: tuple[Rule, ...]
    source: str
    kinds: tuple[tuple[str, str], ...]

    @cached_property
    def symbols(self) -> tuple[str, ...]:
        """Defined non-terminals without ``$``, in order of first definition."""
        return tuple(dict.fromkeys(rule.head for rule in self.rules))

    def rules_for(self, symbol: str) -> tuple[Rule, ...]:
        """All rules of ``symbol``: several rules with one head are alternatives."""
        return self._by_head.get(symbol, ())

    @cached_property
    def _by_head(self) -> dict[str, tuple[Rule, ...]]:
        grouped: dict[str, list[Rule]] = {}
        for rule in self.rules:
            grouped.setdefault(rule.head, []).append(rule)
        return {head: tuple(rules) for head, rules in grouped.items()}

    def kind_of(self, symbol: str) -> str:
        """``VALUE`` if the symbol expands to bare values, else ``ASSIGNMENT``."""
        return self._kind_map[symbol]

    @cached_property
    def _kind_map(self) -> dict[str, str]:
        return dict(self.kinds)

    def display(self, symbol: str) -> str:
        """The symbol as an author would write it in a use: ``$root``, or ``L`` for ``<L>``."""
        dollar = any(rule.dollar for rule in self.rules_for(symbol))
        return f"${symbol}" if dollar else symbol

    def where(self, position: Position) -> str:
        """``source:line:col`` for error messages."""
        return where(self.source, position)


def where(source: str, position: Position) -> str:
    """Format a location the way every flexhrl error does."""
    return f"{source}:{position.line}:{position.column}"


# --------------------------------------------------------------------------------------- parsing

@cache
def _lark() -> Lark:
    """Build the LALR parser once; LALR gives exact expected-token sets for error messages."""
    text = resources.files(__package__).joinpath("appendix.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", propagate_positions=True, maybe_placeholders=False)


def load_grammar(path: str | PathLike[str]) -> Grammar:
    """Read a UTF-8 grammar file and parse it; unreadable files are GrammarErrors too."""
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise GrammarError(f"cannot read grammar file: {error.strerror or error}",
                           where=f"{source}:1") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[:error.start].count(b"\n") + 1
        raise GrammarError("grammar file is not valid UTF-8", where=f"{source}:{line}",
                           found=f"byte 0x{data[error.start]:02x}", expected="UTF-8 text") from None
    return parse_grammar(text, source=source)


def parse_grammar(text: str, source: str = "<string>") -> Grammar:
    """Parse grammar text and check it; ``source`` names the text in error locations."""
    _check_size(text, source)
    try:
        tree = _lark().parse(text)
    except UnexpectedInput as error:
        raise _syntax_error(error, text, source) from None
    bare_heads = frozenset(str(head.children[1]) for head in tree.find_data("head_name"))
    try:
        rules = _TreeBuilder(bare_heads).transform(tree)
        if not rules:
            raise GrammarError("grammar defines no rules", where=f"{source}:1",
                               expected="at least one rule such as <$root> ::= <Var(value)>")
        return Grammar(rules, source, _check(rules, source))
    except (RecursionError, VisitError) as error:
        # Thousands of nested brackets or chained symbols exceed Python's stack; lark wraps
        # what happens inside a Transformer callback in a VisitError.
        if isinstance(error, VisitError) and not isinstance(error.orig_exc, RecursionError):
            raise
        raise GrammarError("grammar is nested too deeply", where=f"{source}:1",
                           expected="fewer nested brackets or chained non-terminals") from None


def _check_size(text: str, source: str) -> None:
    """Refuse a grammar above the documented bounds before lark spends time on it.

    Checking is linear in the number of rules, but lark's LALR parse with positions costs about a
    millisecond a rule, so a grammar is bounded (docs/input-limits.md).
    """
    if len(text) > MAX_GRAMMAR_CHARS:
        raise GrammarError("grammar file is too large", where=f"{source}:1",
                           found=f"{len(text)} characters",
                           expected=f"at most {MAX_GRAMMAR_CHARS} (docs/input-limits.md)")
    rules = text.count("::=")
    if rules > MAX_GRAMMAR_RULES:
        line = text[:_nth(text, "::=", MAX_GRAMMAR_RULES + 1)].count("\n") + 1
        raise GrammarError("grammar has too many rules", where=f"{source}:{line}",
                           found=f"{rules} rules",
                           expected=f"at most {MAX_GRAMMAR_RULES} (docs/input-limits.md)")


def _nth(text: str, needle: str, n: int) -> int:
    at = -1
    for _ in range(n):
        at = text.find(needle, at + 1)
    return max(at, 0)


def _position(token: Token) -> Position:
    return Position(token.line, token.column)


def _unquote(token: Token) -> str:
    return re.sub(r"\\(.)", r"\1", str(token)[1:-1])


class _TreeBuilder(Transformer):
    """Turn lark's parse tree into the frozen dataclasses; one method per named alternative."""

    def __init__(self, bare_heads: frozenset[str]) -> None:
        super().__init__()
        # A bare identifier in `< >` is a reference only if some head is written `<Name>`, so that
        # a value such as `root` stays a value even though `$root` is defined.
        self._bare_heads = bare_heads

    def start(self, rules: list[Rule]) -> tuple[Rule, ...]:
        return tuple(rules)

    def rule(self, children: list) -> Rule:
        (name, dollar, position), _define, body = children
        return Rule(name, body, position, dollar)

    def head_nonterminal(self, children: list[Token]) -> tuple[str, bool, Position]:
        return str(children[1])[1:], True, _position(children[0])

    def head_name(self, children: list[Token]) -> tuple[str, bool, Position]:
        return str(children[1]), False, _position(children[0])

    def disjunction(self, children: list) -> Expression:
        items = tuple(child for child in children if not isinstance(child, Token))
        return items[0] if len(items) == 1 else Disjunction(items, items[0].position)

    def conjunction(self, children: list) -> Expression:
        items = tuple(child for child in children if not isinstance(child, Token))
        return items[0] if len(items) == 1 else Conjunction(items, items[0].position)

    def angle_group(self, children: list) -> Expression:
        return children[1]

    def paren_group(self, children: list) -> Expression:
        return children[1]

    def reference(self, children: list[Token]) -> Reference:
        token = children[0]
        return Reference(str(token)[1:], str(token), _position(token))

    def bare_name(self, children: list[Token]) -> Expression:
        token = children[0]
        if str(token) in self._bare_heads:
            return Reference(str(token), str(token), _position(token))
        return Literal(str(token), _position(token))

    def bare_number(self, children: list[Token]) -> Literal:
        return Literal(str(children[0]), _position(children[0]))

    def bare_string(self, children: list[Token]) -> Literal:
        return Literal(_unquote(children[0]), _position(children[0]))

    def value(self, children: list[Token]) -> ValueAtom:
        token = children[0]
        if token.type == "NONTERM":
            return self.reference(children)
        text = _unquote(token) if token.type == "STRING" else str(token)
        return Literal(text, _position(token))

    def term(self, children: list) -> Term:
        name = children[0]
        arguments = [child for child in children[1:] if not isinstance(child, Token)]
        values = tuple(arg for arg in arguments if not isinstance(arg, Term))
        nested = tuple(arg for arg in arguments if isinstance(arg, Term))
        return Term(str(name), values, nested, _position(name))


# --------------------------------------------------------------------------------- syntax errors

_TERMINALS = {
    "DEFINE": "'::='", "LANGLE": "'<'", "RANGLE": "'>'", "LPAR": "'('", "RPAR": "')'",
    "COMMA": "','", "AND": "'∧'", "KW_AND": "'∧'", "OR": "'|'", "KW_OR": "'|'",
    "NONTERM": "a non-terminal ($name)", "NAME": "an identifier", "NUMBER": "a number",
    "STRING": "a quoted string", "$END": "end of file",
}


def _describe_expected(names: set[str]) -> str:
    """Human names of the terminals lark would have accepted, in a stable order."""
    described = dict.fromkeys(_TERMINALS.get(name, name) for name in sorted(names))
    return " or ".join(described) if described else "nothing more"


def _syntax_error(error: UnexpectedInput, text: str, source: str) -> GrammarError:
    """Convert lark's exception into a GrammarError with line:col, found, expected and a caret."""
    expected = set(getattr(error, "expected", None) or getattr(error, "allowed", None) or ())
    at_end = isinstance(error, UnexpectedEOF) or (
        isinstance(error, UnexpectedToken) and error.token.type == "$END")
    if at_end:
        lines = text.split("\n")
        line, column, found = len(lines), len(lines[-1]) + 1, "end of file"
    else:
        line, column = error.line, error.column
        found = str(error.token) if isinstance(error, UnexpectedToken) else error.char
        found = found if found.isprintable() else f"U+{ord(found[0]):04X}"
    message = "syntax error"
    if not at_end and expected in ({"RANGLE"}, {"DEFINE"}):
        # Only a rule head accepts nothing but '>' or '::=': the author probably forgot an operator.
        message += (": a '<' after a complete conjunct opens a new rule '<head> ::= ...'"
                    " -- is an operator ('∧' or '|') missing before it?")
    result = GrammarError(message, where=f"{source}:{line}:{column}", found=found,
                          expected=_describe_expected(expected))
    result.context = _caret(text, line, column)
    return result


def _caret(text: str, line: int, column: int) -> str:
    """The offending source line and a caret under the column, for the CLI to print."""
    lines = text.split("\n")
    shown = lines[line - 1].rstrip("\r") if 0 < line <= len(lines) else ""
    padding = "".join("\t" if char == "\t" else " " for char in shown[:column - 1])
    return f"{shown}\n{padding.ljust(column - 1)}^"


# ------------------------------------------------------------------------------ semantic checks

def _check(rules: tuple[Rule, ...], source: str) -> tuple[tuple[str, str], ...]:
    """Check references, recursion and kinds; return each symbol's kind."""
    heads = tuple(dict.fromkeys(rule.head for rule in rules))
    _check_references(rules, heads, source)
    _check_recursion(rules, heads, source)
    return _KindChecker(rules, source).kinds(heads)


def _references(expression: Expression) -> Iterator[Reference]:
    """Every reference inside an expression, in textual order (values of terms included)."""
    if isinstance(expression, Reference):
        yield expression
    elif isinstance(expression, Term):
        yield from (value for value in expression.values if isinstance(value, Reference))
        for nested in expression.nested:
            yield from _references(nested)
    elif isinstance(expression, Conjunction):
        for conjunct in expression.conjuncts:
            yield from _references(conjunct)
    elif isinstance(expression, Disjunction):
        for alternative in expression.alternatives:
            yield from _references(alternative)


def _suggest(name: str, candidates: tuple[str, ...]) -> str:
    close = difflib.get_close_matches(name, candidates, n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _check_references(rules: tuple[Rule, ...], heads: tuple[str, ...], source: str) -> None:
    """An undefined non-terminal is reported at its use site."""
    defined = set(heads)  # a set: a tuple scan per reference would be quadratic
    for rule in rules:
        for reference in _references(rule.body):
            if reference.name not in defined:
                raise GrammarError(
                    f"undefined non-terminal {reference.spelling}{_suggest(reference.name, heads)}",
                    where=where(source, reference.position), found=reference.spelling,
                    expected="a symbol defined by a rule '<$name> ::= ...'")


def _check_recursion(rules: tuple[Rule, ...], heads: tuple[str, ...], source: str) -> None:
    """Reject direct and indirect recursion: the paper's state spaces are finite expansions."""
    uses: dict[str, list[Reference]] = {head: [] for head in heads}
    for rule in rules:
        uses[rule.head].extend(_references(rule.body))
    dollar = {rule.head for rule in rules if rule.dollar}
    done: set[str] = set()
    for head in heads:
        _visit(head, {}, uses, done, dollar, source)


def _visit(symbol: str, path: dict[str, None], uses: dict[str, list[Reference]], done: set[str],
           dollar: set[str], source: str) -> None:
    """Depth-first search; ``path`` is the chain of symbols being expanded (a dict: O(1) tests)."""
    if symbol in done:
        return
    path[symbol] = None
    for reference in uses[symbol]:
        if reference.name in path:
            chain = list(path)
            cycle = chain[chain.index(reference.name):] + [reference.name]
            shown = " -> ".join(f"${name}" if name in dollar else name for name in cycle)
            raise GrammarError(f"recursive non-terminal: {shown}",
                               where=where(source, reference.position), found=reference.spelling,
                               expected="a non-recursive grammar (state spaces are finite)")
        _visit(reference.name, path, uses, done, dollar, source)
    path.popitem()
    done.add(symbol)


class _KindChecker:
    """Infer whether each symbol yields values or assignments; reject mixtures at the use site."""

    def __init__(self, rules: tuple[Rule, ...], source: str) -> None:
        self._by_head: dict[str, list[Rule]] = {}
        for rule in rules:  # grouped once: a scan of every rule per head is quadratic
            self._by_head.setdefault(rule.head, []).append(rule)
        self._source = source
        self._kinds: dict[str, str] = {}

    def kinds(self, heads: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
        return tuple((head, self.symbol(head)) for head in heads)

    def symbol(self, name: str) -> str:
        if name not in self._kinds:
            rules = self._by_head.get(name, [])
            kinds = [self.expression(rule.body) for rule in rules]
            for rule, kind in zip(rules, kinds):
                if kind != kinds[0]:
                    self._fail(rule.position, f"the rules for '{rule.head}' mix values and "
                               "assignments", expected=f"only {kinds[0]}s, like its first rule")
            self._kinds[name] = kinds[0]
        return self._kinds[name]

    def expression(self, expression: Expression) -> str:
        if isinstance(expression, Literal):
            return VALUE
        if isinstance(expression, Reference):
            return self.symbol(expression.name)
        if isinstance(expression, Term):
            return self.term(expression)
        if isinstance(expression, Conjunction):
            for conjunct in expression.conjuncts:
                self.conjunct(conjunct)
            return ASSIGNMENT
        kinds = [self.expression(alternative) for alternative in expression.alternatives]
        for alternative, kind in zip(expression.alternatives, kinds):
            if kind != kinds[0]:
                self._fail(alternative.position, "alternatives mix values and assignments",
                           expected=f"only {kinds[0]}s, like the first alternative")
        return kinds[0]

    def conjunct(self, expression: Expression) -> None:
        if self.expression(expression) == ASSIGNMENT:
            return
        if isinstance(expression, Reference):
            self._fail(expression.position,
                       f"{expression.spelling} expands to values, which cannot be a conjunct",
                       expected=f"a term such as Var({expression.spelling})")
        text = expression.text if isinstance(expression, Literal) else "..."
        self._fail(expression.position, f"value '{text}' cannot be a conjunct",
                   expected=f"a term such as Var({text})")

    def term(self, term: Term) -> str:
        if not term.values:
            self._fail(term.position, f"term {term.variable}(...) has no value of its own",
                       expected=f"{term.variable}(value, ...)")
        for value in term.values:
            if isinstance(value, Reference) and self.symbol(value.name) != VALUE:
                self._fail(value.position, f"{value.spelling} expands to assignments, so it cannot "
                           f"be a value of {term.variable}",
                           expected="a non-terminal of values, like <$yesno> ::= <yes> | <no>")
        for nested in term.nested:
            self.term(nested)
        return ASSIGNMENT

    def _fail(self, position: Position, message: str, expected: str) -> NoReturn:
        raise GrammarError(message, where=where(self._source, position), expected=expected)
