"""The one bounded reader every file the tool reads goes through (docs/input-limits.md).

* :func:`read_yaml` / :func:`parse_yaml`: safe YAML, no alias bombs or self-references, bounded
  nesting, finite numbers, a line for every key path;
* :func:`read_json` / :func:`parse_json`: JSON, bounded nesting, finite and sane numbers;
* :func:`read_npz`: ``.npz`` arrays, every header checked before any array is allocated;
* :func:`read_text` / :func:`read_bytes` / :func:`read_lines`: only a regular file (no FIFO or
  device), refused before reading when too large;
* :func:`not_an_input`: an output never replaces a file this process read;
* :func:`safe_name`: a name that becomes part of a path cannot leave its folder;
* :func:`shown`: text from outside made safe to print (control characters escaped, one line).

Each name is imported from its module when it is first asked for (PEP 562), so importing this
package loads neither numpy nor yaml: ``flexhrl --help`` uses only :func:`shown` and ``values``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .display import shown
    from .json import parse_json, read_json
    from .names import safe_name
    from .npz import read_npz
    from .source import KeyPath, SourceMap, format_path
    from .text import not_an_input, open_regular, read_bytes, read_lines, read_text, was_read
    from .yaml import SafeLoader, SpecLoader, parse_yaml, read_yaml

_WHERE = {"parse_json": "json", "read_json": "json", "shown": "display", "safe_name": "names",
          "read_npz": "npz", "KeyPath": "source", "SourceMap": "source", "format_path": "source",
          "not_an_input": "text", "open_regular": "text", "read_bytes": "text",
          "read_lines": "text", "read_text": "text", "was_read": "text", "SafeLoader": "yaml",
          "SpecLoader": "yaml", "parse_yaml": "yaml", "read_yaml": "yaml"}

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
