"""Runs: seeds, training with callbacks, learning curves, policy files, simulated dialogues,
and multi-run comparisons (``comparison``, ``compare``, ``summary``). Nothing here draws."""
