"""BIF files of fitted networks: the writer (verified round trip, atomic) and the reader.

:func:`save_network` writes a :class:`~.network.FittedNetwork` as BIF with its class labels marked
(``flexhrl_role``, ``flexhrl_order``); :func:`load_network` reads one back, bounded, every failure
one ``SpecError`` line.  ``_bif_text`` and ``_bif_reader`` are fast equivalents of pgmpy's
``BIFWriter`` and ``BIFReader``.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import OutputError, SpecError
from ..readers import read_text
from ..readers.limits import MAX_BIF_BYTES
from .network import (ORDER_PROPERTY, ROLE_PROPERTY, ROLE_TARGET, FittedNetwork, compile_network,
                      mark_targets)

# What pgmpy's BIF reader parses back unchanged: it splits states on commas, strips blanks,
# turns quotes into blanks and cuts comments at "//" and "/*"; names must also survive its
# header regexes.  Anything outside these sets is refused by save_network.
_BIF_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*\Z")

_BIF_STATE = re.compile(r"[A-Za-z0-9_.+\-]+\Z")


def save_network(network: FittedNetwork, path: str | Path, *, verify: bool = True) -> None:
    """Write ``network`` as a BIF file, atomically (a temporary file next to it, then a rename).

    The targets are marked with the node property ``flexhrl_role = target`` so that
    ``load_network`` finds them again.  Probabilities are written as ``str(numpy.float64)``,
    i.e. Python's shortest repr that round-trips, so a file read back gives bit-identical
    tables; with ``verify`` (the default) the text is parsed back and compared before anything
    is written.  Raises ``OutputError`` for a variable or state name that pgmpy's BIF reader
    would not read back (commas, blanks, quotes, parentheses, ...), a failed verification or an
    OS error.
    """
    from ..writers.files import write_text_atomic

    path = Path(path)
    model = network.model
    for name, values in network.states.items():
        if not _BIF_NAME.match(name):
            raise OutputError("variable name cannot be written to BIF", where=str(path),
                              found=name, expected="letters, digits, '_', '.', '-'")
        for value in values:
            if not _BIF_STATE.match(value):
                raise OutputError(f"state of {name} cannot be written to BIF", where=str(path),
                                  found=value, expected="letters, digits, '_', '.', '+', '-'")
    mark_targets(model, network.targets)
    text = _bif_text(model)
    if verify:
        try:
            back = _bif_reader(text).get_model()
            again = compile_network(back, network.targets)
        except Exception as exc:  # noqa: BLE001 - pgmpy/pyparsing raise many kinds
            raise OutputError(f"BIF text does not read back: {_one_line(exc)}",
                              where=str(path)) from None
        for t, c in network.conditionals.items():
            d = again[t]
            if (d.parents != c.parents or d.states != c.states
                    or d.table.shape != c.table.shape or np.abs(d.table - c.table).max() > 1e-12):
                raise OutputError(f"BIF round trip changed the table of {t}", where=str(path))
    write_text_atomic(path, text)


def _bif_text(model) -> str:
    """The text pgmpy's ``BIFWriter(model)`` writes, built with joins rather than one string
    concatenation and one template per table row (~20 s for the quiz's T network); the tests
    compare the two byte for byte."""
    out = [f"network {model.name or 'unknown'} {{\n}}\n"]
    cpds = {str(cpd.variable): cpd for cpd in model.get_cpds()}
    nodes = sorted(model.nodes())
    for var in nodes:
        states = [str(x) for x in cpds[var].state_names[var]]
        props = "".join(f"    property {k} = {v} ;\n" for k, v in sorted(model.nodes[var].items()))
        out.append(f"variable {var} {{\n    type discrete [ {len(states)} ] "
                   f"{{ {', '.join(states)} }};\n{props}}}\n")
    for var in nodes:
        cpd = cpds[var]
        parents = [str(p) for p in cpd.variables[1:]]
        if not parents:
            values = ", ".join(map(repr, np.asarray(cpd.values, dtype=float).ravel().tolist()))
            out.append(f"probability ( {var} ) {{\n    table {values} ;\n}}\n")
            continue
        rows = np.asarray(cpd.get_values(), dtype=float).T.tolist()
        configs = itertools.product(*[[str(x) for x in cpd.state_names[p]] for p in parents])
        body = "".join(f"    ( {', '.join(c)} ) {', '.join(map(repr, row))};\n"
                       for c, row in zip(configs, rows))
        out.append(f"probability ( {var} | {', '.join(parents)} ) {{\n{body}\n}}\n")
    return "".join(out)


def load_network(path: str | Path, targets: Sequence[str] | None = None) -> FittedNetwork:
    """Read a BIF file written by ``save_network`` and compile it.

    ``targets`` defaults to the variables marked ``flexhrl_role = target`` in the file, in the
    order given by their ``flexhrl_order`` property (else the file's, i.e. sorted by name).
    Any
    failure — unreadable file, BIF that does not parse,
    inconsistent tables, a target that is not a leaf — raises a one-line ``SpecError`` whose
    ``where`` is the path.
    """
    path = Path(path)
    where = str(path)
    text = read_text(path, what="Bayesian network file",
                     max_bytes=MAX_BIF_BYTES)  # bounded: docs/input-limits.md
    if "variable" not in text or "probability" not in text:
        raise SpecError("not a BIF file (no variable or probability blocks)", where=where,
                        expected="a Bayesian network written by flexhrl")
    try:
        reader = _bif_reader(text)
        model = reader.get_model()
        model.check_model()
    except Exception as exc:  # noqa: BLE001 - pgmpy/pyparsing raise many kinds
        raise SpecError(f"corrupt BIF file: {_one_line(exc)}", where=where,
                        expected="a Bayesian network written by flexhrl") from None
    if targets is None:
        marked = [str(n) for n in reader.variable_names
                  if model.nodes[n].get(ROLE_PROPERTY) == ROLE_TARGET]

        def rank(name: str) -> tuple[int, int]:  # the drawing order, where the file has one
            value = str(model.nodes[name].get(ORDER_PROPERTY, "")).strip()
            return (int(value), 0) if value.isdigit() else (len(marked), marked.index(name))

        targets = sorted(marked, key=rank)
        if not targets:
            raise SpecError(f"no variable is marked '{ROLE_PROPERTY} = {ROLE_TARGET}'",
                            where=where, expected="a Bayesian network written by flexhrl")
    targets = list(targets)
    try:
        conditionals = compile_network(model, targets)
    except ValueError as exc:
        raise SpecError(f"unusable Bayesian network: {_one_line(exc)}", where=where) from None
    states = {}
    for cpd in model.get_cpds():
        states[str(cpd.variable)] = tuple(str(s) for s in cpd.state_names[cpd.variable])
    return FittedNetwork(model=model, targets=tuple(targets), conditionals=conditionals,
                         states=states)

_BIF_READER_CLASS: Any = None


def _bif_reader(text: str) -> Any:
    """pgmpy's ``BIFReader`` on ``text`` (with node properties), minus a 1-second overhead.

    pgmpy 1.1.2 builds its pyparsing grammars afresh for every reader, with
    ``pyparsing.unicode.alphanums`` in two ``Word``s; pyparsing spends ~0.9 s collapsing that
    character set into ranges, whatever the file's size.  Those two ``Word``s belong to
    expressions the reader builds but never uses (``__init__`` parses names, states and headers
    with regular expressions and uses only ``name_expr``, ``property_expr`` and ``cpd_expr``),
    so this subclass builds the same grammars with ASCII ``alphanums`` there, once per process.
    """
    global _BIF_READER_CLASS
    if _BIF_READER_CLASS is None:
        import pyparsing as pp
        from pgmpy.readwrite import BIFReader

        grammars: dict[str, tuple] = {}

        class FastBIFReader(BIFReader):
            def get_variable_grammar(self):
                if "variable" not in grammars:
                    name_expr = (pp.Suppress("variable") + pp.Regex(r"[^{]+").set_parse_action(
                        lambda t: t[0].strip()) + pp.Suppress("{"))
                    state_value = pp.Regex(r"[^,};]+").set_parse_action(lambda t: t[0].strip())
                    state_expr = (pp.Suppress("type") + pp.Suppress(pp.Word(pp.alphanums + "_-."))
                                  + pp.Suppress("[") + pp.Suppress(pp.Word(pp.nums))
                                  + pp.Suppress("]") + pp.Suppress("{")
                                  + pp.Group(state_value + pp.ZeroOrMore(pp.Suppress(",")
                                                                         + state_value))
                                  + pp.Suppress("}") + pp.Suppress(";"))
                    property_expr = (pp.Suppress("property") + pp.CharsNotIn(";")
                                     + pp.Suppress(";"))
                    grammars["variable"] = (name_expr, state_expr, property_expr)
                return grammars["variable"]

            def get_probability_grammar(self):
                if "probability" not in grammars:
                    word_expr = (pp.Word(pp.alphanums + "-_.") + pp.Suppress(pp.Optional("|"))
                                 + pp.Suppress(pp.Optional(",")))
                    num_expr = pp.Word(pp.nums + "-+eE.") + pp.Suppress(pp.Optional(","))
                    probability_expr = (pp.Suppress("probability") + pp.Suppress("(")
                                        + pp.OneOrMore(word_expr) + pp.Suppress(")"))
                    state_value = pp.Regex(r"[^,)]+").set_parse_action(lambda t: t[0].strip())
                    optional_expr = (pp.Suppress("(") + state_value
                                     + pp.ZeroOrMore(pp.Suppress(",") + state_value)
                                     + pp.Suppress(")"))
                    attributes = optional_expr | pp.Suppress("table") | pp.Suppress("default")
                    cpd_expr = attributes + pp.OneOrMore(num_expr)
                    grammars["probability"] = (probability_expr, cpd_expr)
                return grammars["probability"]

        _BIF_READER_CLASS = FastBIFReader
    return _BIF_READER_CLASS(string=text, include_properties=True)


def _one_line(exc: BaseException, limit: int = 200) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    if len(text) > limit:
        text = text[:limit - 3] + "..."
    return f"{type(exc).__name__}: {text}"
