"""Read a YAML file safely and remember where each key came from.

The data comes from ``yaml.safe_load``; a second, node-level pass (``yaml.compose`` with the safe
loader) records the line of every key path, so validation errors can say ``taxi.yaml:42``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..errors import SpecError


_Safe = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present: ~10x faster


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

KeyPath = tuple[str | int, ...]


def format_path(path: KeyPath) -> str:
    """``('subtasks', 'root', 'actions', 2)`` → ``subtasks.root.actions[2]``."""
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += ("." if text else "") + str(part)
    return text or "<top>"


@dataclass(frozen=True)
class SourceMap:
    """Lines of key paths in one YAML file."""

    file: str
    lines: dict[KeyPath, int] = field(default_factory=dict)

    def where(self, path: KeyPath) -> str:
        """``file:line key.path`` for the deepest known prefix of ``path``."""
        probe = tuple(path)
        while probe and probe not in self.lines:
            probe = probe[:-1]
        line = self.lines.get(probe)
        location = f"{self.file}:{line}" if line else self.file
        return f"{location} {format_path(path)}" if path else location


def _record(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int]) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node.value)
            lines[path + (key,)] = key_node.start_mark.line + 1
            _record(value_node, path + (key,), lines)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            lines[path + (index,)] = item.start_mark.line + 1
            _record(item, path + (index,), lines)


def load_yaml(path: Path, *, what: str = "domain file",
              loader: type = SpecLoader) -> tuple[Any, SourceMap]:
    """Parse ``path`` with a safe loader; errors name the file, line and column.

    ``loader`` is :class:`SpecLoader` (YAML 1.2 booleans) or ``yaml.SafeLoader``.
    """
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError(f"{what} not found", where=name) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read {what}: {exc}", where=name) from None
    try:
        data = yaml.load(text, Loader=loader)  # noqa: S506 - safe loaders only
        root = yaml.compose(text, Loader=loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}:{mark.column + 1}" if mark else name
        problem = exc.problem or exc.context or "invalid YAML"
        raise SpecError(f"YAML does not parse: {problem}", where=where) from None
    except yaml.YAMLError as exc:
        raise SpecError(f"YAML does not parse: {exc}", where=name) from None
    lines: dict[KeyPath, int] = {}
    if root is not None:
        _record(root, (), lines)
    return data, SourceMap(name, lines)
