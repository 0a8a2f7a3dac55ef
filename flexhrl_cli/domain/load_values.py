"""The loader's part for variables, maps, names and conditions.

:class:`ValuesPart` reads ``variables:`` (values, grids, defaults, confidence bins) and ``maps:``,
checks names, and turns a variable reference, a value or a condition text into typed objects
(the condition language itself is :mod:`.conditions`).  It is mixed into the loader's builder
and uses its ``r`` (the :class:`~.reader.Reader`), ``variables``, ``maps`` and ``warnings``.
"""

from __future__ import annotations

import re
from typing import Any

from .conditions import Condition, parse_condition
from .model import Variable
from .reader import Reader, suggest
from .yamlsource import KeyPath


_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")

# actions and subtasks may be named as speech acts with parameters: Feedback(IncorrectAnswer)
_ACT_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-+=(),.]*$")


class ValuesPart:
    r: Reader
    variables: dict[str, Variable]
    maps: dict[str, dict[str, str]]
    warnings: dict[str, None]
    def _variables(self, raw: Any) -> dict[str, Variable]:
        r = self.r
        table = r.mapping(raw, ("variables",), what="a mapping of variable names")
        if not table:
            raise r.fail(("variables",), "a domain needs at least one variable",
                         expected="variables: {name: [value, ...]}")
        out: dict[str, Variable] = {}
        for name, spec in table.items():
            path = ("variables", name)
            self._check_name(name, path)
            out[name] = self._variable(name, spec, path)
        return out

    def _variable(self, name: str, spec: Any, path: KeyPath) -> Variable:
        r = self.r
        if isinstance(spec, list):
            spec = {"values": spec}
        spec = r.mapping(spec, path, allowed=("values", "grid", "hidden", "default", "bins"),
                         what="a list of values or a mapping with 'values' or 'grid'")
        hidden = spec.get("hidden", False)
        if not isinstance(hidden, bool):
            raise r.fail(path + ("hidden",), "expected true or false", found=hidden)
        if ("grid" in spec) == ("values" in spec):
            raise r.fail(path, "a variable needs exactly one of 'values' or 'grid'",
                         expected="values: [a, b] or grid: {width: W, height: H}")
        if "grid" in spec:
            grid = r.mapping(spec["grid"], path + ("grid",), allowed=("width", "height"),
                             required=("width", "height"))
            width = r.integer(grid["width"], path + ("grid", "width"), low=1)
            height = r.integer(grid["height"], path + ("grid", "height"), low=1)
            width, height = r.grid(width, height, path + ("grid",))
            values = tuple(f"{x},{y}" for x in range(width) for y in range(height))
            if "bins" in spec:
                raise r.fail(path + ("bins",), "a grid variable cannot hold confidence bins",
                             expected="bins on a variable with 'values'")
            return Variable(name, values, hidden, (width, height),
                            self._default(spec, values, path))
        items = r.sequence(spec["values"], path + ("values",))
        values = tuple(r.value(v, path + ("values", i)) for i, v in enumerate(items))
        if not values:
            raise r.fail(path + ("values",), "a variable needs at least one value",
                         expected="a non-empty list")
        if len(set(values)) != len(values):
            dup = next(v for v in values if values.count(v) > 1)
            raise r.fail(path + ("values",), "duplicate value", found=dup,
                         expected="each value once")
        return Variable(name, values, hidden, None, self._default(spec, values, path),
                        self._bins(spec.get("bins"), values, path + ("bins",)))

    def _bins(self, raw: Any, values: tuple[str, ...], path: KeyPath):
        """``bins: {low: 0.4, medium: 0.7, high: 1.0}``: confidence bins of an ordered variable."""
        if raw is None:
            return None
        r = self.r
        table = r.mapping(raw, path, what="a mapping value: upper edge")
        if not table:
            raise r.fail(path, "bins must not be empty", expected="value: upper edge, ...")
        out, last, order = [], 0.0, -1
        for key, edge in table.items():
            value = r.value(key, path + (key,))
            if value not in values:
                raise r.fail(path + (key,), "a bin must be one of the variable's values",
                             found=value, expected=suggest(value, list(values)))
            if values.index(value) < order:
                raise r.fail(path + (key,), "bins must follow the order of the values",
                             found=value, expected="the values in their declared order")
            order = values.index(value)
            x = r.number(edge, path + (key,), low=0.0, high=1.0)
            if x <= last:
                raise r.fail(path + (key,), "bin edges must increase and be above 0",
                             found=edge, expected=f"an upper edge above {last:g}")
            out.append((value, x))
            last = x
        if last != 1.0:
            raise r.fail(path, "the last bin must end at 1.0", found=last,
                         expected="an upper edge of 1.0 for the highest value")
        return tuple(out)

    def _default(self, spec: dict, values: tuple[str, ...], path: KeyPath) -> str | None:
        if "default" not in spec:
            return None
        value = self.r.value(spec["default"], path + ("default",))
        if value not in values:
            raise self.r.fail(path + ("default",), "default is not one of the values",
                              found=value, expected=suggest(value, list(values)))
        return value

    def _maps(self, raw: Any) -> dict[str, dict[str, str]]:
        r = self.r
        out = {}
        for name, table in r.mapping(raw, ("maps",)).items():
            self._check_name(name, ("maps", name))
            if name in self.variables:
                raise r.fail(("maps", name), "a map may not share a variable's name", found=name)
            table = r.mapping(table, ("maps", name), what="a mapping of key: value")
            out[name] = {r.value(k, ("maps", name)): r.value(v, ("maps", name, k))
                         for k, v in table.items()}
        return out

    def _condition(self, raw: Any, path: KeyPath) -> Condition:
        return parse_condition(raw, where=self.r.source.where(path),
                               variables={k: v.values for k, v in self.variables.items()},
                               maps=self.maps, warn=lambda text: self.warnings.setdefault(text))

    def _optional_condition(self, raw: Any, path: KeyPath) -> Condition | None:
        return None if raw is None else self._condition(raw, path)

    def _var(self, name: Any, path: KeyPath) -> Variable:
        if not isinstance(name, str) or name not in self.variables:
            raise self.r.fail(path, "unknown variable", found=name,
                              expected=suggest(str(name), list(self.variables)))
        return self.variables[name]

    def _val(self, var: Variable, raw: Any, path: KeyPath) -> str:
        value = self.r.value(raw, path)
        if value not in var.values:
            raise self.r.fail(path, f"unknown value for variable '{var.name}'", found=value,
                              expected=suggest(value, list(var.values)))
        return value

    def _check_name(self, name: Any, path: KeyPath, *, act: bool = False) -> None:
        pattern = _ACT_NAME if act else _NAME
        if not isinstance(name, str) or not pattern.match(name) or name.endswith("(*)"):
            raise self.r.fail(path, "invalid name", found=name, expected=(
                "letters, digits and _ - + = ( ) , . starting with a letter" if act else
                "letters, digits, '_' or '-', starting with a letter"))
