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
"""

from .json import parse_json, read_json
from .display import shown
from .names import safe_name
from .npz import read_npz
from .source import KeyPath, SourceMap, format_path
from .text import not_an_input, open_regular, read_bytes, read_lines, read_text, was_read
from .yaml import SafeLoader, SpecLoader, parse_yaml, read_yaml

__all__ = ["KeyPath", "SafeLoader", "SourceMap", "SpecLoader", "format_path", "not_an_input",
           "open_regular", "parse_json", "parse_yaml", "read_bytes", "read_json", "read_lines",
           "read_npz", "read_text", "read_yaml", "safe_name", "shown", "was_read"]
