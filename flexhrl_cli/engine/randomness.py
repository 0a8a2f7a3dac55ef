"""One seeded random stream per run, read in blocks for speed.

Every draw of a run (ε-greedy, effects, the simulated user) comes from one
``numpy.random.Generator``; reading it a block at a time keeps the cost of a draw near that of
``next()`` while the sequence stays a pure function of the seed.
"""

from __future__ import annotations

import numpy as np


class RandomStream:
    """Uniform floats in [0, 1) from ``rng``, drawn ``block`` at a time."""

    def __init__(self, rng: np.random.Generator, block: int = 8192) -> None:
        self.rng = rng
        self.block = block
        self._it = iter(())

    def __call__(self) -> float:
        try:
            return next(self._it)
        except StopIteration:
            self._it = iter(self.rng.random(self.block).tolist())
            return next(self._it)

    def below(self, n: int) -> int:
        """A uniform integer in [0, n)."""
        return int(self() * n)
