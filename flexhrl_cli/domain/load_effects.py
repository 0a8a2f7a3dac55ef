"""The loader's part for effects: ``set``, ``copy``, ``choose``, ``uniform``, ``move`` and ``beta``.

:class:`EffectsPart` turns one effect mapping of an action, an event or ``start:`` into its typed
:mod:`.model` effect, checking each kind's body (docs/domain-spec.md, "Effects").
"""

from __future__ import annotations

import re
from typing import Any

from .conditions import TRUE, Lookup, VarRef
from .load_values import ValuesPart
from .model import (BetaEffect, ChooseEffect, CopyEffect, Effect, MoveEffect, SetEffect,
                    UniformEffect, Variable)
from .reader import suggest
from .yamlsource import KeyPath


EFFECT_KINDS = ("set", "copy", "choose", "uniform", "move", "beta")

DIRECTIONS = ("north", "south", "east", "west")

def _has_confidence_bins(var: Variable) -> bool:
    """Whether a Beta score has bins in ``var``: edges increasing in (0, 1], the last 1.0."""
    edges = [x for _, x in var.confidence_bins()]
    return (bool(edges) and edges[0] > 0.0 and edges[-1] == 1.0
            and all(b > a for a, b in zip(edges, edges[1:])))


class EffectsPart(ValuesPart):
    def _effects(self, raw: Any, path: KeyPath) -> tuple[Effect, ...]:
        items = self.r.sequence(raw, path, what="a list of effects")
        return tuple(self._effect(item, path + (i,)) for i, item in enumerate(items))

    def _effect(self, raw: Any, path: KeyPath) -> Effect:
        r = self.r
        spec = r.mapping(raw, path, allowed=EFFECT_KINDS + ("when", "user", "act", "p", "otherwise",
                                                             "among"), what="an effect mapping")
        kinds = [k for k in EFFECT_KINDS if k in spec]
        if len(kinds) != 1:
            raise r.fail(path, "an effect needs exactly one kind", found=", ".join(kinds) or None,
                         expected="one of " + ", ".join(EFFECT_KINDS))
        kind = kinds[0]
        common = {"when": self._condition(spec["when"], path + ("when",)) if "when" in spec
                  else TRUE, "user": r.text(spec.get("user"), path + ("user",)),
                  "act": r.text(spec.get("act"), path + ("act",))}
        body = r.mapping(spec[kind], path + (kind,), what=f"a mapping under '{kind}'")
        if not body:
            raise r.fail(path + (kind,), f"'{kind}' needs at least one variable")
        kpath = path + (kind,)
        if kind in ("copy", "choose", "move", "beta") and len(body) != 1:
            raise r.fail(kpath, f"'{kind}' takes exactly one variable", found=len(body))
        for key, kinds in (("p", ("copy", "move")), ("otherwise", ("copy", "move")),
                           ("among", ("copy",))):
            if key in spec and kind not in kinds:
                raise r.fail(path + (key,), f"'{key}' only applies to {' and '.join(kinds)} "
                             "effects")
        if kind == "set":
            pairs = tuple((self._var(k, kpath + (k,)).name,
                           self._val(self.variables[k], v, kpath + (k,))) for k, v in body.items())
            return SetEffect(pairs, **common)
        if kind == "uniform":
            return UniformEffect(tuple(self._uniform(k, v, kpath + (k,))
                                       for k, v in body.items()), **common)
        target, value = next(iter(body.items()))
        var = self._var(target, kpath + (target,))
        if kind == "choose":
            return ChooseEffect(var.name, self._distribution(var, value, kpath + (target,)),
                                **common)
        if kind == "beta":
            return self._beta(var, value, kpath + (target,), common)
        return self._copy_or_move(kind, spec, var, value, path, common)

    def _copy_or_move(self, kind: str, spec: dict, var: Variable, value: Any, path: KeyPath,
                      common: dict) -> Effect:
        """``copy`` (from a variable or ``map[variable]``) or ``move`` (on a grid), each with p."""
        r, kpath, target = self.r, path + (kind,), var.name
        p = r.number(spec.get("p", 1.0), path + ("p",), low=0.0, high=1.0)
        otherwise = spec.get("otherwise", "other" if kind == "copy" else "neighbour")
        wanted = "other" if kind == "copy" else "neighbour"
        if otherwise != wanted:
            raise r.fail(path + ("otherwise",), f"unknown 'otherwise' for {kind}",
                         found=otherwise, expected=f"'{wanted}'")
        if kind == "move":
            if var.grid is None:
                raise r.fail(kpath + (target,), "'move' needs a grid variable", found=var.name,
                             expected="a variable declared with grid: {width, height}")
            if value not in DIRECTIONS:
                raise r.fail(kpath + (target,), "unknown direction", found=value,
                             expected=suggest(str(value), list(DIRECTIONS)))
            return MoveEffect(var.name, value, p, **common)
        source = self._source(value, kpath + (target,))
        among = None
        if "among" in spec:
            among = tuple(self._val(var, v, path + ("among", i))
                          for i, v in enumerate(r.sequence(spec["among"], path + ("among",))))
        return CopyEffect(var.name, source, p, among, **common)

    def _beta(self, var: Variable, raw: Any, path: KeyPath, common: dict) -> BetaEffect:
        params = self.r.sequence(raw, path, what="[alpha, beta]")
        if len(params) != 2 or not all(isinstance(p, int) and not isinstance(p, bool) and p >= 1
                                       for p in params):
            raise self.r.fail(path, "beta takes two whole numbers", found=raw,
                              expected="[alpha, beta] such as [6, 2]")
        if not _has_confidence_bins(var):
            raise self.r.fail(path, "beta needs confidence bins", found=var.name, expected=(
                "numeric values increasing in (0, 1] up to 1.0 (0.1, ..., 1.0), or an ordered "
                "variable with bins: {low: 0.4, medium: 0.7, high: 1.0}"))
        return BetaEffect(var.name, params[0], params[1], **common)

    def _source(self, raw: Any, path: KeyPath) -> VarRef | Lookup:
        text = self.r.name(raw, path, what="a variable or map[variable] to copy from")
        match = re.fullmatch(r"\s*([A-Za-z_][\w\-]*)\s*\[\s*([A-Za-z_][\w\-]*)\s*\]\s*", text)
        if match:
            mname, key = match.groups()
            if mname not in self.maps:
                raise self.r.fail(path, "unknown map", found=mname,
                                  expected=suggest(mname, list(self.maps)))
            if key not in self.variables:
                raise self.r.fail(path, "a copy from a map needs a variable as its key",
                                  found=key, expected=suggest(key, list(self.variables)))
            return Lookup(mname, VarRef(key))
        return VarRef(self._var(text.strip(), path).name)

    def _uniform(self, name: str, raw: Any, path: KeyPath) -> tuple[str, tuple[str, ...]]:
        var = self._var(name, path)
        if raw == "all":
            return var.name, var.values
        items = self.r.sequence(raw, path, what="'all' or a list of values")
        if not items:
            raise self.r.fail(path, "uniform needs at least one value",
                              expected="'all' or a non-empty list")
        return var.name, tuple(self._val(var, v, path + (i,)) for i, v in enumerate(items))

    def _distribution(self, var: Variable, raw: Any, path: KeyPath):
        table = self.r.mapping(raw, path, what="a mapping value: probability")
        pairs = tuple((self._val(var, k, path + (k,)),
                       self.r.number(p, path + (k,), low=0.0, high=1.0)) for k, p in table.items())
        total = sum(p for _, p in pairs)
        if abs(total - 1.0) > 1e-6:
            raise self.r.fail(path, "probabilities must sum to 1", found=round(total, 6),
                              expected="a total of 1.0")
        return pairs
