"""The loader's grammar part: a subtask's initial state space from the domain's grammar file.

:class:`InitialStatesPart` loads the ``grammar:`` file (the notation is
:mod:`flexhrl_cli.grammar`'s),
expands each subtask's ``initial_states`` symbol, filters it by ``select`` and completes every
partial assignment over the subtask's variables, bounded by the grammar limit.
"""

from __future__ import annotations

import itertools
from pathlib import Path

from .load_values import ValuesPart
from .model import Subtask
from .reader import suggest
from .yamlsource import KeyPath



class InitialStatesPart(ValuesPart):
    path: Path
    top: dict
    grammar_limit: int
    def _initial_states(self, subtasks):
        if "grammar" not in self.top:
            return None, ()
        from ..grammar import expand_symbol, load_grammar  # the grammar room owns the notation

        rel = self.r.name(self.top["grammar"], ("grammar",), what="a path to a grammar file")
        gpath = (self.path.parent / rel).resolve()
        if not gpath.is_file():
            raise self.r.fail(("grammar",), "grammar file not found", found=str(gpath),
                              expected="a path relative to the domain file")
        grammar = load_grammar(gpath)
        values = {k: v.values for k, v in self.variables.items()}
        out = []
        for sub in subtasks:
            if sub.initial_symbol is None:
                continue
            path = ("subtasks", sub.family or sub.name, "initial_states")
            symbol = sub.initial_symbol.lstrip("$")
            if symbol not in grammar.symbols:
                raise self.r.fail(path, f"symbol not defined in {gpath.name}",
                                  found=sub.initial_symbol,
                                  expected=suggest(symbol, list(grammar.symbols)))
            partial = expand_symbol(grammar, symbol, variables=values, limit=self.grammar_limit)
            partial = [a for a in partial
                       if all(a.get(var) == value for var, value in sub.initial_select)]
            out.append((sub.name, self._complete(sub, partial, path)))
        return gpath, tuple(out)

    def _complete(self, sub: Subtask, partial: list[dict[str, str]], path: KeyPath):
        """Full states over the subtask's variables.

        A variable a rule does not mention takes its declared ``default``, or every value.
        """
        sizes = {v: 1 if self.variables[v].default is not None else
                 len(self.variables[v].values) for v in sub.variables}
        count = 0
        for assignment in partial:
            n = 1
            for v in sub.variables:
                if v not in assignment:
                    n *= sizes[v]
            count += n
        if count > self.grammar_limit:
            raise self.r.fail(path, "initial state space too large", found=f"{count:,} states",
                              expected=f"at most {self.grammar_limit:,} (raise --grammar-limit)")
        states: dict[tuple[str, ...], None] = {}
        for assignment in partial:
            choices = [(assignment[v],) if v in assignment else
                       (self.variables[v].default,) if self.variables[v].default is not None
                       else self.variables[v].values for v in sub.variables]
            for combo in itertools.product(*choices):
                states[combo] = None
        return tuple(states)
