"""Compile conditions and effects of a :class:`Domain` into small, fast Python callables.

The knowledge base K is a plain ``list[int]`` of value indices, one per variable, in declaration
order.  Conditions become generated functions ``f(kb) -> bool`` (source built only from validated
indices and constants, so ``exec`` sees no user text); effects become closures ``f(kb, u)`` where
``u()`` returns the next uniform draw of the run's one random stream.  Each keeps what it was
made from (a predicate its ``source``, an effect its ``table``) for the compiled loop
(``engine/compiled.py``), which runs the same data in C.
"""

from __future__ import annotations

from typing import Callable, Sequence

from ..domain.conditions import (And, Compare, Condition, Const, Literal, Lookup, Member, Not, Or,
                               VarRef)
from ..domain.model import (BetaEffect, ChooseEffect, CopyEffect, Domain, Effect, MoveEffect,
                            SetEffect, UniformEffect)

KB = list[int]
Predicate = Callable[[KB], bool]
Uniform = Callable[[], float]
_DELTAS = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
# compile()'s code objects by (generated code, label): a pure function of the two strings,
# kept for the process (a comparison's worker compiles one domain's conditions every run);
# each function is still made anew in its own compiler's scope
_CODE: dict[tuple[str, str], object] = {}
CODE_LIMIT = 20_000


class CompiledEffect:
    """One effect: apply it when ``when`` holds; ``user`` is the utterance it may produce."""

    __slots__ = ("when", "apply", "user", "act")

    def __init__(self, when: Predicate | None, apply: Callable[[KB, Uniform], None],
                 user: str | None, act: str | None = None) -> None:
        self.when = when
        self.apply = apply
        self.user = user
        self.act = act


class Compiler:
    """Turns validated spec objects into callables over the knowledge-base list."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.index = {v.name: i for i, v in enumerate(domain.variables)}
        self.values = [v.values for v in domain.variables]
        self._gid: dict[str, int] = {}
        self.var_gid = [tuple(self.gid(x) for x in vals) for vals in self.values]
        self.maps = {name: dict(pairs) for name, pairs in domain.maps}
        self._namespace: dict[str, object] = {}
        self._cache: dict[str, Predicate] = {}

    def gid(self, text: str) -> int:
        """A global id per distinct value text, so values of different variables compare."""
        return self._gid.setdefault(text, len(self._gid))

    def value_index(self, var: str, value: str) -> int:
        return self.values[self.index[var]].index(value)

    # -- conditions ---------------------------------------------------------------------------
    def predicate(self, condition: Condition | None) -> Predicate | None:
        """A function ``kb -> bool`` (``None`` for an absent or always-true condition)."""
        if condition is None or condition.expr == Const(True):
            return None
        source = self.source(condition)
        if source not in self._cache:
            code = f"def _f(kb):\n    return {source}\n"
            self._cache[source] = self.function(code, f"condition {condition.text}")
            self._cache[source].source = source  # what engine/compiled.py tabulates
        return self._cache[source]

    def function(self, code: str, label: str):
        """Compile generated ``code`` defining ``_f`` with this compiler's tables in scope."""
        scope = dict(self._namespace)
        compiled = _CODE.get((code, label))
        if compiled is None:
            if len(_CODE) >= CODE_LIMIT:
                _CODE.clear()
            compiled = _CODE[code, label] = compile(code, f"<{label}>", "exec")
        exec(compiled, scope)  # noqa: S102 - generated, no user text
        return scope["_f"]

    def source(self, condition: Condition) -> str:
        """The Python expression (over ``kb``) that a condition compiles to."""
        return self._expr(condition.expr)

    def _expr(self, expr) -> str:
        if isinstance(expr, Const):
            return "True" if expr.value else "False"
        if isinstance(expr, Not):
            return f"(not {self._expr(expr.item)})"
        if isinstance(expr, And):
            return "(" + " and ".join(self._expr(e) for e in expr.items) + ")"
        if isinstance(expr, Or):
            return "(" + " or ".join(self._expr(e) for e in expr.items) + ")"
        if isinstance(expr, Compare):
            text = self._equal(expr.left, expr.right)
            return text if expr.equal else f"(not {text})"
        if isinstance(expr, Member):
            text = self._member(expr.operand, expr.options)
            return f"(not {text})" if expr.negated else text
        raise TypeError(f"unknown condition node {expr!r}")

    def _equal(self, a, b) -> str:
        if isinstance(b, VarRef) and not isinstance(a, VarRef):
            a, b = b, a
        if isinstance(a, VarRef) and isinstance(b, Literal):
            i = self.index[a.name]
            if b.value in self.values[i]:
                return f"(kb[{i}] == {self.values[i].index(b.value)})"
            return "False"
        if isinstance(a, VarRef) and isinstance(b, VarRef):
            i, j = self.index[a.name], self.index[b.name]
            if self.values[i] == self.values[j]:
                return f"(kb[{i}] == kb[{j}])"
        return f"({self._gid_source(a)} == {self._gid_source(b)})"

    def _member(self, operand, options: Sequence) -> str:
        if isinstance(operand, VarRef) and all(isinstance(o, Literal) for o in options):
            i = self.index[operand.name]
            hits = sorted({self.values[i].index(o.value) for o in options
                           if o.value in self.values[i]})
            if not hits:
                return "False"
            return f"(kb[{i}] in {tuple(hits)!r})"
        return "(" + " or ".join(self._equal(operand, o) for o in options) + ")"

    def _gid_source(self, operand) -> str:
        if isinstance(operand, Literal):
            return str(self.gid(operand.value))
        if isinstance(operand, VarRef):
            i = self.index[operand.name]
            return f"{self._table(f'G{i}', self.var_gid[i])}[kb[{i}]]"
        mapping = self.maps[operand.map_name]
        key = operand.key
        if isinstance(key, Literal):
            return str(self.gid(mapping[key.value])) if key.value in mapping else "-1"
        if isinstance(key, VarRef):
            i = self.index[key.name]
            table = tuple(self.gid(mapping[v]) if v in mapping else -1 for v in self.values[i])
            return f"{self._table(f'M_{operand.map_name}_{i}', table)}[kb[{i}]]"
        by_gid = {self.gid(k): self.gid(v) for k, v in mapping.items()}
        name = self._table(f"MG_{operand.map_name}", by_gid)
        return f"{name}.get({self._gid_source(key)}, -1)"

    def _table(self, name: str, table) -> str:
        name = name.replace("-", "_")
        self._namespace[name] = table
        return name

    # -- effects ------------------------------------------------------------------------------
    def effects(self, effects: Sequence[Effect]) -> tuple[CompiledEffect, ...]:
        return tuple(CompiledEffect(self.predicate(e.when), self._apply(e), e.user, e.act)
                     for e in effects)

    def _apply(self, effect: Effect) -> Callable[[KB, Uniform], None]:
        if isinstance(effect, SetEffect):
            return self._set(effect)
        if isinstance(effect, UniformEffect):
            return self._uniform(effect)
        if isinstance(effect, ChooseEffect):
            return self._choose(effect)
        if isinstance(effect, CopyEffect):
            return self._copy(effect)
        if isinstance(effect, MoveEffect):
            return self._move(effect)
        if isinstance(effect, BetaEffect):
            return self._beta(effect)
        raise TypeError(f"unknown effect {effect!r}")

    def _set(self, effect: SetEffect):
        pairs = tuple((self.index[v], self.value_index(v, x)) for v, x in effect.assignments)
        if len(pairs) == 1:
            (i, j), = pairs

            def apply_one(kb: KB, u: Uniform) -> None:
                kb[i] = j
            apply_one.table = ("set", pairs)  # type: ignore[attr-defined]
            return apply_one

        def apply(kb: KB, u: Uniform) -> None:
            for i, j in pairs:
                kb[i] = j
        apply.table = ("set", pairs)  # type: ignore[attr-defined]
        return apply

    def _uniform(self, effect: UniformEffect):
        draws = tuple((self.index[v], tuple(self.value_index(v, x) for x in xs))
                      for v, xs in effect.assignments)

        def apply(kb: KB, u: Uniform) -> None:
            for i, choices in draws:
                kb[i] = choices[int(u() * len(choices))]
        apply.table = ("uniform", draws)  # type: ignore[attr-defined]
        return apply

    def _choose(self, effect: ChooseEffect):
        i = self.index[effect.target]
        cumulative, total = [], 0.0
        for value, p in effect.distribution:
            total += p
            cumulative.append((total, self.value_index(effect.target, value)))
        cumulative[-1] = (float("inf"), cumulative[-1][1])
        steps = tuple(cumulative)

        def apply(kb: KB, u: Uniform) -> None:
            x = u()
            for bound, j in steps:
                if x < bound:
                    kb[i] = j
                    return
        apply.table = ("choose", i, steps)  # type: ignore[attr-defined]
        return apply

    def _copy(self, effect: CopyEffect):
        t = self.index[effect.target]
        target_values = self.values[t]
        allowed = tuple(target_values.index(v) for v in effect.among) if effect.among \
            else tuple(range(len(target_values)))
        key, correct = self._correct_table(effect, target_values)
        # others[c]: where a wrong copy may land when c is right (-1: c is not representable)
        others = {c: tuple(a for a in allowed if a != c) or allowed for c in set(correct)}
        p = effect.p

        def apply(kb: KB, u: Uniform) -> None:
            c = correct[kb[key]]
            if c >= 0 and (p >= 1.0 or u() < p):
                kb[t] = c
            else:
                choices = others[c]
                kb[t] = choices[int(u() * len(choices))]
        apply.table = ("copy", t, key, correct, others, p)  # type: ignore[attr-defined]
        return apply

    def _correct_table(self, effect: CopyEffect, target_values) -> tuple[int, tuple[int, ...]]:
        """(key variable index, table key value → target value index or -1)."""
        source = effect.source
        if isinstance(source, VarRef):
            k = self.index[source.name]
            texts = list(self.values[k])
        else:
            assert isinstance(source, Lookup) and isinstance(source.key, VarRef)
            k = self.index[source.key.name]
            mapping = self.maps[source.map_name]
            texts = [mapping.get(v) for v in self.values[k]]
        table = tuple(target_values.index(x) if x in target_values else -1 for x in texts)
        return k, table

    def _beta(self, effect: BetaEffect):
        from .usersim import BetaConfidence

        i = self.index[effect.target]
        bins = self.domain.variable(effect.target).confidence_bins()  # numeric or declared
        score = BetaConfidence(effect.alpha, effect.beta, bins=tuple(edge for _, edge in bins))
        value_of_bin = tuple(j for j, _ in bins)

        def apply(kb: KB, u: Uniform) -> None:
            kb[i] = value_of_bin[score.sample(u)]
        # score.sample is bisect_right over its cumulative row, the last bin catching the rest
        apply.table = ("beta", i, score.cumulative, value_of_bin)  # type: ignore[attr-defined]
        return apply

    def _move(self, effect: MoveEffect):
        t = self.index[effect.target]
        var = self.domain.variable(effect.target)
        assert var.grid is not None
        width, height = var.grid
        dx, dy = _DELTAS[effect.direction]

        def cell(x: int, y: int) -> int:
            return x * height + y

        target, others = [], []
        for x in range(width):
            for y in range(height):
                here = cell(x, y)
                nx, ny = x + dx, y + dy
                aim = cell(nx, ny) if 0 <= nx < width and 0 <= ny < height else here
                near = [cell(x + a, y + b) for a, b in _DELTAS.values()
                        if 0 <= x + a < width and 0 <= y + b < height]
                target.append(aim)
                others.append(tuple(n for n in near if n != aim) or (aim,))
        target_t, others_t, p = tuple(target), tuple(others), effect.p

        def apply(kb: KB, u: Uniform) -> None:
            c = kb[t]
            if p >= 1.0 or u() < p:
                kb[t] = target_t[c]
            else:
                choices = others_t[c]
                kb[t] = choices[int(u() * len(choices))]
        apply.table = ("move", t, target_t, others_t, p)  # type: ignore[attr-defined]
        return apply


def run_effects(effects: Sequence[CompiledEffect], kb: KB, u: Uniform,
                said: list[tuple[str, str, str | None]] | None = None,
                names: Sequence[Sequence[str]] | None = None,
                index: dict[str, int] | None = None) -> None:
    """Apply effects in order; with ``said``, collect ``("user", text, act)`` utterances."""
    for effect in effects:
        if effect.when is None or effect.when(kb):
            effect.apply(kb, u)
            if said is not None and (effect.user or effect.act):
                text = fill_template(effect.user, kb, names or (), index or {}) \
                    if effect.user else ""
                said.append(("user", text, effect.act))


def fill_template(template: str, kb: KB, names: Sequence[Sequence[str]],
                  index: dict[str, int]) -> str:
    """Replace ``{var}`` by the variable's current value; unknown names stay as written."""
    out, pos = [], 0
    while True:
        start = template.find("{", pos)
        end = template.find("}", start + 1) if start >= 0 else -1
        if start < 0 or end < 0:
            out.append(template[pos:])
            return "".join(out)
        name = template[start + 1:end]
        out.append(template[pos:start])
        out.append(names[index[name]][kb[index[name]]] if name in index
                   else template[start:end + 1])
        pos = end + 1
