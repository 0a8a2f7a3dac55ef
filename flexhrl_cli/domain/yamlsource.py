"""Read a YAML file safely and remember where each key came from.

The reading itself is the bounded one of :mod:`flexhrl_cli.readers` (no alias bombs or
self-references, bounded nesting, finite numbers); this module keeps the names the spec code
has always used.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..readers import KeyPath, SourceMap, SpecLoader, format_path, read_yaml

__all__ = ["KeyPath", "SourceMap", "SpecLoader", "format_path", "load_yaml"]


def load_yaml(path: Path, *, what: str = "domain file",
              loader: type = SpecLoader) -> tuple[Any, SourceMap]:
    """Parse ``path`` with a safe loader; errors name the file, line and column.

    ``loader`` is :class:`SpecLoader` (YAML 1.2 booleans) or ``yaml.SafeLoader``.
    """
    return read_yaml(path, what=what, loader=loader)
