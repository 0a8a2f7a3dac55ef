"""Parse and check the condition language (see ``condition.lark`` and docs/domain-spec.md).

A condition is parsed once, at load time, into a small immutable tree whose names are already
resolved: a name that is a declared variable is a :class:`VarRef`, any other name is a
:class:`Literal` value, checked against the variable it is compared with.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Callable, Mapping, Sequence, Union

from lark import Lark, Token, Transformer, UnexpectedInput

from ..errors import SpecError


@dataclass(frozen=True)
class VarRef:
    name: str


@dataclass(frozen=True)
class Literal:
    value: str


@dataclass(frozen=True)
class Lookup:
    """``map_name[key]``: the value a declared map gives to ``key``."""

    map_name: str
    key: "Operand"


Operand = Union[VarRef, Literal, Lookup]


@dataclass(frozen=True)
class Const:
    value: bool


@dataclass(frozen=True)
class Not:
    item: "Expr"


@dataclass(frozen=True)
class And:
    items: tuple["Expr", ...]


@dataclass(frozen=True)
class Or:
    items: tuple["Expr", ...]


@dataclass(frozen=True)
class Compare:
    equal: bool
    left: Operand
    right: Operand


@dataclass(frozen=True)
class Member:
    negated: bool
    operand: Operand
    options: tuple[Operand, ...]


Expr = Union[Const, Not, And, Or, Compare, Member]


@dataclass(frozen=True)
class Condition:
    """A parsed condition with its source text (for messages and rendering)."""

    text: str
    expr: Expr

    def variables(self) -> frozenset[str]:
        """Every variable the condition reads."""
        return frozenset(_variables(self.expr))


TRUE = Condition("true", Const(True))


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = resources.files(__package__).joinpath("condition.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr")


class _ToTree(Transformer):
    def __init__(self, variables: Mapping[str, Sequence[str]]) -> None:
        super().__init__()
        self._variables = variables

    def start(self, items):  # noqa: D401 - transformer callbacks
        return items[0]

    def or_(self, items):
        return Or(tuple(items))

    def and_(self, items):
        return And(tuple(items))

    def negation(self, items):
        return Not(items[0])

    def true(self, _):
        return Const(True)

    def false(self, _):
        return Const(False)

    def comparison(self, items):
        left, op, right = items
        return Compare(str(op) == "==", left, right)

    def member(self, items):
        return Member(False, items[0], tuple(items[1]))

    def nonmember(self, items):
        return Member(True, items[0], tuple(items[1]))

    def options(self, items):
        return list(items)

    def name(self, items):
        text = str(items[0])
        return VarRef(text) if text in self._variables else Literal(text)

    def lookup(self, items):
        return Lookup(str(items[0]), items[1])

    def string(self, items):
        return Literal(str(items[0])[1:-1])

    def number(self, items):
        return Literal(str(items[0]))


def parse_condition(text: object, *, where: str, variables: Mapping[str, Sequence[str]],
                    maps: Mapping[str, Mapping[str, str]],
                    warn: Callable[[str], None] | None = None) -> Condition:
    """Parse ``text`` and check every name and value against ``variables`` and ``maps``.

    ``warn`` receives a one-line message (``where`` first) for each bare word that is read as a
    variable although it is also a value of what it is compared with (``topic == hotel`` with a
    variable ``hotel`` compares two variables; ``topic == "hotel"`` means the value).
    """
    if isinstance(text, bool):
        return Condition(str(text).lower(), Const(text))
    if not isinstance(text, str) or not text.strip():
        raise SpecError("condition must be a non-empty string", where=where, found=text,
                        expected="an expression such as \"passengerLoc == Taxi\"")
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        column = getattr(exc, "column", "?")
        token = getattr(exc, "token", None)
        found = str(token) if isinstance(token, Token) and str(token) else "end of text"
        raise SpecError(f"condition \"{text}\" does not parse at column {column}", where=where,
                        found=found, expected="a comparison such as 'var == value', "
                        "'var in [a, b]', joined by and/or/not") from None
    expr = _ToTree(variables).transform(tree)
    _check(expr, text, where, variables, maps)
    if warn is not None:
        for word, other in _ambiguous(expr, variables, maps):
            warn(f"{where}: in \"{text}\" the bare word '{word}' is read as the variable "
                 f"{word}, not as the value '{word}' of {other}; quote it (\'{word}\') to mean "
                 "the value")
    return Condition(text, expr)


def _ambiguous(expr: Expr, variables, maps):
    """(word, what it is compared with) for each variable operand that is also a value there."""
    if isinstance(expr, Not):
        yield from _ambiguous(expr.item, variables, maps)
    elif isinstance(expr, (And, Or)):
        for item in expr.items:
            yield from _ambiguous(item, variables, maps)
    elif isinstance(expr, (Compare, Member)):
        operands = (expr.left, expr.right) if isinstance(expr, Compare) else (
            expr.operand, *expr.options)
        for i, operand in enumerate(operands):
            if not isinstance(operand, VarRef):
                continue
            # a member test compares its operand with each option, each option with the operand
            others = operands[1:] if isinstance(expr, Member) and i == 0 else (
                (operands[0],) if isinstance(expr, Member) else operands[1 - i:2 - i])
            for other in others:
                values = operand_values(other, variables, maps)
                if values is not None and operand.name in values:
                    yield operand.name, ", ".join(sorted(_names((other,))))


def operand_values(operand: Operand, variables: Mapping[str, Sequence[str]],
                   maps: Mapping[str, Mapping[str, str]]) -> tuple[str, ...] | None:
    """The values an operand can take, or ``None`` for a literal."""
    if isinstance(operand, VarRef):
        return tuple(variables[operand.name])
    if isinstance(operand, Lookup):
        return tuple(dict.fromkeys(maps[operand.map_name].values()))
    return None


def _check(expr: Expr, text: str, where: str, variables, maps) -> None:
    if isinstance(expr, (Not,)):
        _check(expr.item, text, where, variables, maps)
    elif isinstance(expr, (And, Or)):
        for item in expr.items:
            _check(item, text, where, variables, maps)
    elif isinstance(expr, Compare):
        _check_operands((expr.left, expr.right), text, where, variables, maps)
    elif isinstance(expr, Member):
        _check_operands((expr.operand, *expr.options), text, where, variables, maps)


def _check_operands(operands: Sequence[Operand], text, where, variables, maps) -> None:
    for operand in operands:
        _check_lookup(operand, text, where, variables, maps)
    domains = [operand_values(o, variables, maps) for o in operands]
    typed = [d for d in domains if d is not None]
    if not typed:
        raise SpecError(f"condition \"{text}\" compares two values but no variable", where=where,
                        found=" vs ".join(o.value for o in operands if isinstance(o, Literal)),
                        expected="a declared variable on one side")
    allowed = set().union(*typed)
    for operand in operands:
        if isinstance(operand, Literal) and operand.value not in allowed:
            names = ", ".join(sorted(_names(operands)))
            raise SpecError(f"condition \"{text}\": unknown variable or value '{operand.value}'",
                            where=where, found=operand.value,
                            expected=f"a declared variable or a value of {names}: "
                            + _abbreviate(sorted(allowed)))


def _check_lookup(operand: Operand, text, where, variables, maps) -> None:
    if not isinstance(operand, Lookup):
        return
    if operand.map_name not in maps:
        raise SpecError(f"condition \"{text}\": unknown map '{operand.map_name}'", where=where,
                        found=operand.map_name, expected="one of the maps declared under "
                        "'maps': " + _abbreviate(sorted(maps)))
    keys = maps[operand.map_name]
    key = operand.key
    if isinstance(key, Literal) and key.value not in keys:
        raise SpecError(f"condition \"{text}\": map '{operand.map_name}' has no key "
                        f"'{key.value}'", where=where, found=key.value,
                        expected=_abbreviate(sorted(keys)))
    if isinstance(key, Lookup):
        _check_lookup(key, text, where, variables, maps)


def _names(operands: Sequence[Operand]) -> set[str]:
    names = set()
    for operand in operands:
        if isinstance(operand, VarRef):
            names.add(operand.name)
        elif isinstance(operand, Lookup):
            names.add(f"{operand.map_name}[...]")
    return names


def _abbreviate(items: Sequence[str], limit: int = 12) -> str:
    shown = ", ".join(items[:limit])
    if not items:
        return "none"
    return shown + (f", ... ({len(items)} in all)" if len(items) > limit else "")


def _variables(expr: Expr):
    if isinstance(expr, Not):
        yield from _variables(expr.item)
    elif isinstance(expr, (And, Or)):
        for item in expr.items:
            yield from _variables(item)
    elif isinstance(expr, Compare):
        yield from _operand_variables(expr.left)
        yield from _operand_variables(expr.right)
    elif isinstance(expr, Member):
        yield from _operand_variables(expr.operand)
        for option in expr.options:
            yield from _operand_variables(option)


def _operand_variables(operand: Operand):
    if isinstance(operand, VarRef):
        yield operand.name
    elif isinstance(operand, Lookup):
        yield from _operand_variables(operand.key)
