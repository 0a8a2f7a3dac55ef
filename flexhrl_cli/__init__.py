"""flexhrl: non-strict hierarchical reinforcement learning for interactive systems and robots."""

__version__ = "0.1.0"
