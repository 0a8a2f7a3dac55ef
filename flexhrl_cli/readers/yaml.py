"""Read YAML with the safe loader, bounded: no alias bomb, no self-reference, no deep nesting,
no NaN, infinity or absurdly long number, and a line for every key path.

The document is parsed to a node graph once (``compose``: aliases stay shared nodes, so a
"billion laughs" costs only its text). Before anything is built, one pass over the graph
computes each node's expanded size and depth, memoised per node, which finds cycles and
bombs in time linear in the text. Only then are the values constructed.
"""

from __future__ import annotations

import math
import os
import re
from typing import Any

import yaml as pyyaml

from ..errors import FlexHRLError, SpecError
from .limits import MAX_DEPTH, MAX_NODES, MAX_NUMBER_CHARS, MAX_TEXT_BYTES
from .source import KeyPath, SourceMap, format_path
from .text import decode, read_bytes

_Safe = getattr(pyyaml, "CSafeLoader", pyyaml.SafeLoader)  # libyaml when present: ~10x faster
_MAP, _SEQ = "tag:yaml.org,2002:map", "tag:yaml.org,2002:seq"
_MERGE, _NUMBERS = "tag:yaml.org,2002:merge", ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")


class SpecLoader(_Safe):  # type: ignore[misc, valid-type]
    """``yaml.SafeLoader`` (libyaml's when available) with YAML 1.2 booleans.

    Dialogue domains are full of values named ``yes``, ``no``, ``on`` and ``off``; YAML 1.1 would
    silently turn them into booleans.  Everything else is exactly the safe loader.
    """


SpecLoader.yaml_implicit_resolvers = {
    first: [r for r in resolvers if r[0] != "tag:yaml.org,2002:bool"]
    for first, resolvers in _Safe.yaml_implicit_resolvers.items()
}
SpecLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
SafeLoader = _Safe


def read_yaml(path: str | os.PathLike, *, what: str = "domain file", loader: type = SpecLoader,
              error: type[FlexHRLError] = SpecError,
              max_bytes: int = MAX_TEXT_BYTES) -> tuple[Any, SourceMap]:
    """Read and parse ``path``; every problem is one ``error`` naming file, line and key path."""
    text = decode(read_bytes(path, what=what, error=error, max_bytes=max_bytes), str(path),
                  what=what, error=error)
    return parse_yaml(text, str(path), loader=loader, error=error)


def parse_yaml(text: str, name: str, *, loader: type = SpecLoader,
               error: type[FlexHRLError] = SpecError,
               syntax: str = "YAML does not parse") -> tuple[Any, SourceMap]:
    """Parse YAML ``text`` (``name`` is what errors call it): the data and its source map.

    ``syntax`` begins the message of a syntax error."""
    instance = loader(text)
    try:
        _check_depth(loader, text, name, error)
        root = instance.get_single_node()
        if root is None:
            return None, SourceMap(name, {})
        _Measure(name, error).check(root)
        lines: dict[KeyPath, int] = {}
        data = _Builder(instance, name, error, lines).build(root, ())
    except pyyaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}:{mark.column + 1}" if mark else name
        problem = exc.problem or exc.context or "invalid YAML"
        raise error(f"{syntax}: {problem}", where=where) from None
    except pyyaml.reader.ReaderError as exc:  # a control character: where, in words
        line = text[:max(exc.position, 0)].count("\n") + 1
        raise error(f"{syntax}: a control character is not allowed in YAML",
                    where=f"{name}:{line}", found=f"character 0x{exc.character:02x}"
                    if isinstance(exc.character, int) else None,
                    expected="printable text (write an escape such as \\t inside quotes)"
                    ) from None
    except pyyaml.YAMLError as exc:
        raise error(f"{syntax}: {str(exc).splitlines()[0] if str(exc) else 'invalid YAML'}",
                    where=name) from None
    finally:
        instance.dispose()
    return data, SourceMap(name, lines)


def _check_depth(loader: type, text: str, name: str, error: type[FlexHRLError]) -> None:
    """Walk the event stream (the parser is iterative) so composing cannot overflow the stack."""
    depth = 0
    for event in pyyaml.parse(text, Loader=loader):
        if isinstance(event, pyyaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise error("YAML is nested too deeply",
                            where=f"{name}:{event.start_mark.line + 1}",
                            found=f"more than {MAX_DEPTH} levels",
                            expected=f"at most {MAX_DEPTH} (docs/input-limits.md)")
        elif isinstance(event, pyyaml.CollectionEndEvent):
            depth -= 1


class _Measure:
    """Expanded size and depth of every node, memoised: alias bombs and cycles found early."""

    def __init__(self, name: str, error: type[FlexHRLError]) -> None:
        self.name, self.error = name, error
        self.size: dict[int, int] = {}
        self.depth: dict[int, int] = {}
        self.open: set[int] = set()

    def check(self, root: pyyaml.Node) -> None:
        total = self.visit(root)
        if self.depth[id(root)] > MAX_DEPTH:
            raise self.error("YAML is nested too deeply once aliases expand",
                             where=f"{self.name}:{root.start_mark.line + 1}",
                             found=f"more than {MAX_DEPTH} levels",
                             expected=f"at most {MAX_DEPTH} (docs/input-limits.md)")
        if total > MAX_NODES:
            self.too_many(root, total)

    def visit(self, node: pyyaml.Node) -> int:
        key = id(node)
        if key in self.size:
            return self.size[key]
        if key in self.open:
            raise self.error("YAML alias refers to itself", where=f"{self.name}:"
                             f"{node.start_mark.line + 1}", expected="an alias to a finished value")
        total, depth = 1, 1
        if isinstance(node, (pyyaml.MappingNode, pyyaml.SequenceNode)):
            self.open.add(key)
            children = (item for pair in node.value for item in pair) \
                if isinstance(node, pyyaml.MappingNode) else iter(node.value)
            for child in children:
                total = min(total + self.visit(child), MAX_NODES + 1)  # small numbers in a bomb
                depth = max(depth, self.depth[id(child)] + 1)
                if depth > MAX_DEPTH:  # stop before the recursion itself gets deep
                    break
            self.open.discard(key)
            if total > MAX_NODES:  # post-order: the first node over the bound is the deepest
                self.too_many(node, total)
        self.size[key], self.depth[key] = total, depth
        return total

    def too_many(self, node: pyyaml.Node, total: int) -> None:
        raise self.error("YAML expands to too many values (an alias bomb?)",
                         where=f"{self.name}:{node.start_mark.line + 1}",
                         found=f"more than {MAX_NODES} values after aliases",
                         expected=f"at most {MAX_NODES} (docs/input-limits.md)")


class _Builder:
    """Construct Python values from checked nodes, recording the line of every key path."""

    def __init__(self, loader: Any, name: str, error: type[FlexHRLError],
                 lines: dict[KeyPath, int]) -> None:
        self.loader, self.name, self.error, self.lines = loader, name, error, lines

    def fail(self, node: pyyaml.Node, path: KeyPath, message: str, **details) -> FlexHRLError:
        where = f"{self.name}:{node.start_mark.line + 1}"
        return self.error(message, where=f"{where} {format_path(path)}" if path else where,
                          **details)

    def build(self, node: pyyaml.Node, path: KeyPath) -> Any:
        self.lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, pyyaml.MappingNode):
            return self.mapping(node, path)
        if isinstance(node, pyyaml.SequenceNode):
            if node.tag != _SEQ:
                raise self.fail(node, path, "YAML tag not allowed here", found=node.tag,
                                expected="a plain list")
            return [self.build(item, path + (i,)) for i, item in enumerate(node.value)]
        return self.scalar(node, path)

    def mapping(self, node: pyyaml.MappingNode, path: KeyPath) -> dict:
        if node.tag != _MAP:
            raise self.fail(node, path, "YAML tag not allowed here", found=node.tag,
                            expected="a plain mapping")
        out: dict = {}
        merged: dict = {}
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE:
                sources = value_node.value if isinstance(value_node, pyyaml.SequenceNode) \
                    else [value_node]
                for source in sources:
                    if not isinstance(source, pyyaml.MappingNode):
                        raise self.fail(source, path, "a merge key '<<' needs a mapping",
                                        expected="<<: *anchor_of_a_mapping")
                    for key, value in self.mapping(source, path).items():
                        merged.setdefault(key, value)
                continue
            if not isinstance(key_node, pyyaml.ScalarNode):
                raise self.fail(key_node, path, "a mapping key must be a plain value",
                                found="a list or mapping", expected="a name")
            key = self.scalar(key_node, path)
            child = path + (key,) if isinstance(key, (str, int)) else path + (str(key),)
            self.lines[child] = key_node.start_mark.line + 1
            out[key] = self.build(value_node, child)
        for key, value in merged.items():
            out.setdefault(key, value)
        return out

    def scalar(self, node: pyyaml.ScalarNode, path: KeyPath) -> Any:
        if node.tag in _NUMBERS and len(node.value) > MAX_NUMBER_CHARS:
            raise self.fail(node, path, "number is absurdly long", found=node.value,
                            expected=f"at most {MAX_NUMBER_CHARS} characters")
        value = self.loader.construct_object(node, deep=True)
        if isinstance(value, float) and not math.isfinite(value):
            raise self.fail(node, path, "number is not finite", found=node.value,
                            expected="a finite number (no NaN or infinity)")
        return value
