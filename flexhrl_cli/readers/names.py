"""Names that become part of a file or folder name (a domain's, a user's) stay in their folder."""

from __future__ import annotations

import re

from ..errors import FlexHRLError, SpecError
from .limits import MAX_NAME_CHARS

_SAFE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")


def safe_name(value: str, where: str, *, what: str = "name",
              error: type[FlexHRLError] = SpecError) -> str:
    """``value`` when it is one plain path component: letters, digits, ``_``, ``-`` and ``.``,
    not starting with a dot (so neither ``..`` nor a hidden file), at most MAX_NAME_CHARS."""
    if not isinstance(value, str) or not _SAFE.match(value) or len(value) > MAX_NAME_CHARS:
        raise error(f"{what} cannot be used in a file name", where=where, found=value,
                    expected=f"letters, digits, '_', '-' or '.', not starting with '.', "
                             f"at most {MAX_NAME_CHARS} characters")
    return value
