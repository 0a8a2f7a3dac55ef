"""Parts of a built world kept between the training runs of one process, keyed by content.

A comparison trains 30 runs (hundreds in a grid) of one domain over the same fitted models;
building the learnt world from those models and packing it for the compiled loop cost more
than a compiled run's training.  Inside :func:`keeping` (``experiment.compare.run_one``: every
run of a comparison, in a pool worker, on Ray or in the driver itself) the parts that are a
function of the content alone are kept here and reused:

* ``world.learnt.LearntWorld``'s fitted part (user model, recognition, T, G, their evidence,
  the person's map), keyed by a digest of the fitted models' contents and of the domain as
  loaded (never by a path: a refitted model or another ``--set`` is another key);
* ``engine.compiled_learnt``'s packed tables of that part (read-only arrays).

What a run changes (the support tallies, the user's memory, the step's flags, every learner's
θ and state spaces) is never kept: each run starts it fresh, exactly as a world built whole.
Outside :func:`keeping` nothing is looked up or kept, so a lone run, a test that replaces a
function and every other caller build everything themselves, as before.
"""

from __future__ import annotations

from collections import OrderedDict
from contextlib import contextmanager
from typing import Hashable, Iterator

LIMIT = 4  # entries per kind: a comparison uses two (hierarchical and flat control)
_depth = 0
_kept: dict[str, OrderedDict] = {}


@contextmanager
def keeping() -> Iterator[None]:
    """Parts are looked up and kept while inside (nested scopes are one)."""
    global _depth
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1


def active() -> bool:
    return _depth > 0


def get(kind: str, key: Hashable | None):
    """The part of ``kind`` kept under ``key``; None when not kept or outside :func:`keeping`."""
    if not _depth or key is None:
        return None
    store = _kept.get(kind)
    if store is None or key not in store:
        return None
    store.move_to_end(key)
    return store[key]


def put(kind: str, key: Hashable | None, part) -> None:
    """Keep ``part`` under ``key`` (inside :func:`keeping` only); the oldest beyond LIMIT go."""
    if not _depth or key is None:
        return
    store = _kept.setdefault(kind, OrderedDict())
    store[key] = part
    store.move_to_end(key)
    while len(store) > LIMIT:
        store.popitem(last=False)


def clear() -> None:
    """Forget every kept part (tests)."""
    _kept.clear()


__all__ = ["LIMIT", "active", "clear", "get", "keeping", "put"]
