"""The corpus's evidence behind a learnt world's networks (world/learnt.py): a fitted network's
compiled tables read for ancestral sampling, and the corpus rows per parent configuration that
the support (docs/corpus-format.md, "The support") is judged by."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..engine.hierarchy import KB
from ..errors import SpecError
from .change import NetworkSampler

SYSTEM, USER, SUBTASK = "a_sys", "a_usr", "m"
_KIND = {SYSTEM: 1, USER: 2, SUBTASK: 3}

__all__ = ["Evidence", "network"]

def network(data, manifest: dict, name: str, index: dict[str, int], out: Path
            ) -> tuple[NetworkSampler, "Evidence"] | None:
    """The compiled tables of network ``name``, in its targets' order, for ancestral sampling,
    and the corpus's evidence per parent configuration (``support/name/target``)."""
    part = manifest["parts"].get(name)
    if part is None:
        return None
    states = manifest["states"]
    order = {t: j for j, t in enumerate(part["targets"])}
    tables, writes, evidence = [], [], []
    for target in part["targets"]:
        parents = sorted(part["parents"][target])
        table = np.asarray(data[f"{name}/{target}"], dtype=np.float64)
        _check_table(table, parents, states, target, out)
        counts = np.asarray(data[f"support/{name}/{target}"])
        if counts.shape != (table.shape[0],) or (counts.size and counts.min() < 0):
            raise ValueError(f"support/{name}/{target}: one count per row of its table expected")
        strides, acc = [], 1
        for p in reversed(parents):
            strides.append(acc)
            acc *= len(states[p])
        if table.shape[0] != acc:
            raise ValueError(f"{name}/{target} has {table.shape[0]} rows, expected {acc}")
        sources, seen = [], []
        for p, stride in zip(parents, reversed(strides)):
            if p in _KIND:
                sources.append((_KIND[p], 0, stride))
                seen.append((_KIND[p], 0, stride))
            elif p in order:
                if order[p] >= order[target]:
                    raise ValueError(f"{name}/{target}: parent {p} is not an earlier target")
                sources.append((4, order[p], stride))
                seen.append((4, writes[order[p]], stride))  # its value after the step
            else:
                sources.append((0, index[p], stride))
                seen.append((0, index[p], stride))
        cumulative = np.cumsum(table, axis=1)
        # from the last state of non-zero probability on, exactly 1.0: a draw can
        # neither land past the end nor on a state of probability 0 (as in bayesnet)
        last = table.shape[1] - 1 - np.argmax(table[:, ::-1] > 0, axis=1)
        cumulative[np.arange(table.shape[1])[None, :] >= last[:, None]] = 1.0  # [r, last[r]:]
        tables.append((sources, cumulative.tolist()))
        evidence.append((tuple(seen), counts.astype(np.int64).tolist()))
        var = target[len("next_"):]
        writes.append(index.get(var, -1))
    return NetworkSampler(writes, tables), Evidence(evidence)


class Evidence:
    """The corpus's evidence for a network's parent configurations at one step.

    Per target: its parents as ``(kind, index, stride)`` (kind 0 the KB before the step, 1 the
    system act, 2 the recognised user act, 3 the subtask, 4 the KB after the step: an earlier
    target's new value) and the corpus rows per configuration (``models/fit.support_counts``).
    """

    __slots__ = ("tables",)

    def __init__(self, tables: list[tuple[tuple[tuple[int, int, int], ...], list[int]]]) -> None:
        self.tables = tables

    def least(self, before: KB, after: KB, a: int, h: int, m: int) -> int:
        """The fewest corpus rows behind any target's parent configuration at this step."""
        least = None
        for sources, counts in self.tables:
            r = 0
            for kind, i, stride in sources:
                r += (before[i] if kind == 0 else a if kind == 1 else h if kind == 2 else
                      m if kind == 3 else after[i]) * stride
            if least is None or counts[r] < least:
                least = counts[r]
        return (1 << 62) if least is None else least  # no targets: nothing to lack


def _check_table(table: np.ndarray, parents: list[str], states: dict, target: str,
                 out: Path) -> None:
    """A compiled table has one row per parent configuration and sums to 1 in each row."""
    rows = int(np.prod([len(states[p]) for p in parents], dtype=np.int64))
    shape = (rows, len(states[target]))
    if table.shape != shape or (table.size and not np.allclose(table.sum(axis=1), 1.0)):
        raise SpecError(f"fitted table of '{target}' is malformed", where=str(out / "compiled.npz"),
                        found=f"shape {list(table.shape)}",
                        expected=f"shape {list(shape)} with rows summing to 1; run: flexhrl fit")
