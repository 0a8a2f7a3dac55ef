"""One-draw sampling tables: a distribution as cumulative bounds, sampled with ``bisect``.

Every sampler of the simulated user (:mod:`.usersim`, :mod:`.recognition`) precompiles its
rows with :func:`_cumulative` and spends one uniform draw ``u()`` per sample.
"""

from __future__ import annotations

from typing import Callable, Sequence

Uniform = Callable[[], float]


def _cumulative(probabilities: Sequence[float]) -> tuple[float, ...]:
    """Running sums of ``probabilities`` with the last bound forced to exactly 1.0.

    Forcing the last bound guards against rounding: ``bisect_right(cum, r)`` for any
    ``r`` in [0, 1) then always lands on a valid index.
    """
    total = 0.0
    out = []
    for p in probabilities:
        total += p
        out.append(total)
    if out:
        out[-1] = 1.0
    return tuple(out)
