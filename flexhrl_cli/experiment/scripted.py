"""The corpus's scripted wizard, a policy without learning (``fidelity``, ``ladder``,
``domains/quiz/make_corpus.py``; ``experiment.fidelity.wizard`` re-exports it)."""

from __future__ import annotations

__all__ = ["wizard"]


def wizard(randomness: float):
    """The corpus's scripted wizard: the first available action, now and then any of them."""
    def choose(m, available, kb, u):
        if u() < randomness:
            return available[int(u() * len(available))]
        return available[0]
    return choose
