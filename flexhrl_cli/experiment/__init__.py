"""Runs: seeds, training with callbacks, learning curves, policy files, simulated dialogues."""
