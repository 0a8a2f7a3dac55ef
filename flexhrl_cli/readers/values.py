"""Values from outside checked against their ranges, declared once (docs/input-limits.md).

The command line's options (``cli/common.py``) and the files that record them (a comparison's
``compare.json``) check a seed, a number of runs or of dialogues with the same :class:`Whole`,
so a value refused on the command line is refused in a file too, in the same words.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Sequence

from ..errors import FlexHRLError, UsageError
from .display import shown

_DIGITS = re.compile(r"^[+]?[0-9]{1,19}$")


@dataclass(frozen=True)
class Whole:
    """A whole number from ``low`` to ``high``."""

    low: int
    high: int

    def expected(self) -> str:
        return f"a whole number from {self.low:,} to {self.high:,}"

    def check(self, value: object, where: str, *,
              error: type[FlexHRLError] = UsageError) -> int:
        """``value`` (an int, or text of digits) as an int; anything else is one ``error``."""
        if isinstance(value, bool) or not isinstance(value, (int, str)):
            raise error("not a whole number", where=where, found=_found(value),
                        expected=self.expected())
        if isinstance(value, str):
            text = value.strip()
            if not _DIGITS.match(text):
                kind = "out of range" if re.match(r"^-[0-9]+$", text) else "not a whole number"
                raise error(kind, where=where, found=_found(value), expected=self.expected())
            value = int(text)
        if not self.low <= value <= self.high:
            raise error("out of range", where=where, found=_found(value),
                        expected=self.expected())
        return value


@dataclass(frozen=True)
class Real:
    """A finite number from ``low`` to ``high``."""

    low: float
    high: float

    def expected(self) -> str:
        return f"a number from {self.low:g} to {self.high:g}"

    def check(self, value: object, where: str, *,
              error: type[FlexHRLError] = UsageError) -> float:
        number: float | None = None
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            number = float(value)
        elif isinstance(value, str) and len(value) <= 40:
            try:
                number = float(value)
            except ValueError:
                number = None
        if number is None or not math.isfinite(number):
            raise error("not a finite number", where=where, found=_found(value),
                        expected=self.expected())
        if not self.low <= number <= self.high:
            raise error("out of range", where=where, found=_found(value),
                        expected=self.expected())
        return number


def one_of(value: object, names: Sequence[str], where: str, *,
           error: type[FlexHRLError] = UsageError) -> str:
    """``value`` when it is exactly one of ``names``."""
    if not isinstance(value, str) or value not in names:
        raise error("unknown value", where=where, found=_found(value),
                    expected="one of " + ", ".join(names))
    return value


def names_list(value: object, names: Sequence[str], where: str, *,
               error: type[FlexHRLError] = UsageError) -> tuple[str, ...]:
    """A comma-separated text (or a list) of distinct ``names``, at least one."""
    items = value.split(",") if isinstance(value, str) else value
    if not isinstance(items, (list, tuple)) or not items:
        raise error("not a list of names", where=where, found=_found(value),
                    expected="comma-separated names among " + ", ".join(names))
    out: list[str] = []
    for item in items:
        name = item.strip() if isinstance(item, str) else item
        if name in out:
            raise error("named twice", where=where, found=_found(name),
                        expected="each of " + ", ".join(names) + " at most once")
        out.append(one_of(name, names, where, error=error))
    return tuple(out)


def _found(value: object) -> str:
    return shown(value if isinstance(value, str) else repr(value), 60)


SEED = Whole(0, 2**32 - 1)          # numpy's classic seed range; SeedSequence takes it all
RUNS = Whole(1, 1_000)              # runs per control in one comparison
EPISODES = Whole(1, 1_000_000)      # training dialogues of one run (a curve of about 60 MB)
DIALOGUES = Whole(1, 1_000_000)     # dialogues to evaluate or simulate
EVALUATE = Whole(0, 1_000_000)      # greedy dialogues after training (0: none)
REFITS = Whole(0, 1_000)            # worlds refitted to resampled corpora (0: none; each a fit)
WINDOW = Whole(1, 1_000_000)        # moving average of a curve
JOBS = Whole(1, 256)                # worker processes
SHOW = Whole(0, 10_000)             # dialogues printed in full
LISTED = Whole(0, 1_000_000)        # states listed
DPI = Whole(50, 1_200)              # figure resolution
GRAMMAR_LIMIT = Whole(1, 1_000_000_000)  # initial states a grammar may expand to
PROBABILITY = Real(0.0, 1.0)        # a rate, a step size, a randomness
