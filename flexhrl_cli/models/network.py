"""The fitted Bayesian network and its compiled tables (the models room's sampling side).

:class:`CompiledConditional` holds one class label's P(target | parents) as a numpy table that the
training loop samples with one uniform draw and a ``bisect``; :class:`FittedNetwork` keeps the
pgmpy model (for reference queries) with the compiled table of every target;
:func:`compile_network` turns a pgmpy model into those tables; :func:`inference_engine` gives
pgmpy's exact inference on it.  Why the tables are exact, and the layout of their rows:
:mod:`.bayesnet`'s docstring.  pgmpy is imported inside the functions, never at module level.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - typing only
    from pgmpy.models import DiscreteBayesianNetwork


#: Node property (written into the BIF file) that marks a class label.
ROLE_PROPERTY = "flexhrl_role"

ROLE_TARGET = "target"

#: Node property holding a class label's position in the order targets are drawn in.
ORDER_PROPERTY = "flexhrl_order"


@dataclass(eq=False)
class CompiledConditional:
    """P(target | parents) as a numpy table, with a cumulative copy for sampling.

    ``table[index(evidence), k]`` is the probability of the target's ``k``-th state; ``table``
    has shape ``(prod(parent_cards), card(target))`` (one row when there are no parents).
    ``evidence`` maps (at least) every parent to its *value index*; extra keys are ignored, so a
    whole state row can be passed.
    """

    target: str
    parents: tuple[str, ...]
    parent_cards: tuple[int, ...]
    table: np.ndarray
    states: tuple[str, ...] = ()
    parent_states: tuple[tuple[str, ...], ...] = ()
    cumulative: np.ndarray = field(init=False, repr=False)
    _radix: tuple[tuple[str, int], ...] = field(init=False, repr=False)
    _cum_rows: list[list[float]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        table = np.ascontiguousarray(self.table, dtype=float)
        rows = int(np.prod(self.parent_cards, dtype=np.int64)) if self.parent_cards else 1
        if len(self.parents) != len(self.parent_cards):
            raise ValueError(f"{self.target}: {len(self.parents)} parents but "
                             f"{len(self.parent_cards)} cardinalities")
        if table.ndim != 2 or table.shape[0] != rows or table.shape[1] < 1:
            raise ValueError(f"{self.target}: table of shape {table.shape}, expected "
                             f"({rows}, card({self.target}))")
        if not self.states:
            self.states = tuple(str(k) for k in range(table.shape[1]))
        if len(self.states) != table.shape[1]:
            raise ValueError(f"{self.target}: {len(self.states)} states but the table has "
                             f"{table.shape[1]} columns")
        if (table < 0).any() or not np.allclose(table.sum(axis=1), 1.0, rtol=0, atol=1e-6):
            raise ValueError(f"{self.target}: a row of the table is not a distribution")
        self.table = table
        strides = []
        stride = 1
        for card in reversed(self.parent_cards):
            strides.append(stride)
            stride *= card
        self._radix = tuple(zip(self.parents, reversed(strides)))
        cumulative = np.cumsum(table, axis=1)
        # Make the sampler immune to rounding: from the last state with a non-zero probability
        # on, the cumulative value is exactly 1.0, so bisect_right(row, u) with u in [0, 1)
        # never returns a state of probability 0 nor an index past the end.
        last = table.shape[1] - 1 - np.argmax(table[:, ::-1] > 0, axis=1)
        for r, k in enumerate(last):
            cumulative[r, k:] = 1.0
        self.cumulative = cumulative
        self._cum_rows = cumulative.tolist()

    @property
    def card(self) -> int:
        """The number of states of the target."""
        return self.table.shape[1]

    def index(self, evidence: Mapping[str, int]) -> int:
        """The table row of ``evidence`` (parents' value indices, first parent most significant)."""
        i = 0
        for name, stride in self._radix:
            i += evidence[name] * stride
        return i

    def probabilities(self, row: Mapping[str, int]) -> np.ndarray:
        """P(target | parents as in ``row``), one probability per target state (a read-only
        view)."""
        out = self.table[self.index(row)]
        out.flags.writeable = False
        return out

    def sample(self, row: Mapping[str, int], u: Callable[[], float]) -> int:
        """The index of a target state drawn from P(target | row), using one draw ``u()``."""
        return bisect_right(self._cum_rows[self.index(row)], u())

    def sample_state(self, row: Mapping[str, int], u: Callable[[], float]) -> str:
        """Like ``sample``, but the state's name."""
        return self.states[self.sample(row, u)]


@dataclass(eq=False)
class FittedNetwork:
    """A pgmpy ``DiscreteBayesianNetwork`` and the compiled conditional of each target.

    ``states`` gives every variable's states in index order; ``forced_parents`` the targets that
    hill climbing left without a parent and the single parent given to them instead (see
    ``fit_network``); ``structure_seconds`` / ``parameter_seconds`` how long learning took
    (``None`` for a loaded network).
    """

    model: Any  # pgmpy.models.DiscreteBayesianNetwork
    targets: tuple[str, ...]
    conditionals: dict[str, CompiledConditional]
    states: dict[str, tuple[str, ...]]
    forced_parents: dict[str, str] = field(default_factory=dict)
    structure_seconds: float | None = None
    parameter_seconds: float | None = None
    _inference: Any = field(default=None, init=False, repr=False)

    def __getitem__(self, target: str) -> CompiledConditional:
        return self.conditionals[target]

    def parents(self, target: str) -> tuple[str, ...]:
        """The target's parents, sorted by name."""
        return self.conditionals[target].parents

    @property
    def edges(self) -> list[tuple[str, str]]:
        """The network's edges, sorted."""
        return sorted((str(a), str(b)) for a, b in self.model.edges())

    def encode(self, values: Mapping[str, str]) -> dict[str, int]:
        """Value names to value indices (the keys of ``values`` must be variables)."""
        out = {}
        for name, value in values.items():
            try:
                out[name] = self.states[name].index(str(value))
            except KeyError:
                raise ValueError(f"unknown variable {name!r}") from None
            except ValueError:
                raise ValueError(f"{name} = {value!r} is not one of {list(self.states[name])}"
                                 ) from None
        return out

    def sample(self, target: str, row: Mapping[str, int], u: Callable[[], float]) -> int:
        """``self[target].sample(row, u)``."""
        return self.conditionals[target].sample(row, u)

    def sample_joint(self, row: Mapping[str, int], u: Callable[[], float]) -> dict[str, int]:
        """Every target drawn in order, each given the inputs in ``row`` and the earlier draws."""
        evidence = dict(row)
        for target in self.targets:
            evidence[target] = self.conditionals[target].sample(evidence, u)
        return {t: evidence[t] for t in self.targets}

    def joint_probability(self, row: Mapping[str, int], values: Mapping[str, int]) -> float:
        """P(targets = ``values`` | the inputs in ``row``): the product of the compiled CPDs."""
        evidence = {**row, **values}
        p = 1.0
        for target in self.targets:
            p *= float(self.conditionals[target].table[self.conditionals[target].index(evidence),
                                                        values[target]])
        return p

    def query(self, target: str, evidence: Mapping[str, str]) -> dict[str, float]:
        """P(target | evidence) computed by pgmpy's VariableElimination (slow: for checking)."""
        if self._inference is None:
            self._inference = inference_engine(self.model, "ve")
        if target in evidence:
            raise ValueError(f"the evidence names the queried variable {target!r}")
        factor = self._inference.query([target], evidence={k: str(v) for k, v in evidence.items()},
                                       show_progress=False)
        names = factor.state_names[target]
        values = np.asarray(factor.values, dtype=float)
        return {str(s): float(p) for s, p in zip(names, values)}


def mark_targets(model, targets: Sequence[str]) -> None:
    """Mark each class label of a pgmpy model (node properties, written into BIF files)."""
    for i, t in enumerate(targets):
        model.nodes[t][ROLE_PROPERTY] = ROLE_TARGET
        model.nodes[t][ORDER_PROPERTY] = str(i)


def inference_engine(model: DiscreteBayesianNetwork, kind: str = "ve") -> Any:
    """pgmpy's ``VariableElimination`` (``"ve"``) or ``BeliefPropagation`` (``"bp"``) on ``model``.

    Imported here, silencing the FutureWarning that ``pgmpy.inference`` 1.1.2 triggers by
    importing the deprecated ``pgmpy.estimators`` package.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=FutureWarning, message=r".*pgmpy\.estimators")
        from pgmpy.inference import BeliefPropagation, VariableElimination
    if kind == "ve":
        return VariableElimination(model)
    if kind == "bp":
        return BeliefPropagation(model)
    raise ValueError(f"kind must be 've' or 'bp', got {kind!r}")


def compile_network(model: DiscreteBayesianNetwork,
                    targets: Sequence[str]) -> dict[str, CompiledConditional]:
    """The compiled conditional of each target of a fitted pgmpy model.

    Raises ``ValueError`` if a target is not a node, has a child that is not a later target
    (then drawing the targets in order would not draw from P(targets | inputs)) or has no CPD,
    or if the state lists of a parent disagree between CPDs.
    """
    targets = list(targets)
    nodes = set(model.nodes())
    own_states: dict[str, tuple[str, ...]] = {}
    for cpd in model.get_cpds():
        own_states[str(cpd.variable)] = tuple(str(s) for s in cpd.state_names[cpd.variable])
    out: dict[str, CompiledConditional] = {}
    for t in targets:
        if t not in nodes:
            raise ValueError(f"target {t!r} is not a variable of the network")
        later = set(targets[targets.index(t) + 1:])
        children = sorted(str(c) for c in model.successors(t) if str(c) not in later)
        if children:
            raise ValueError(f"target {t!r} has children {children}: a target's children must "
                             f"be later targets")
        cpd = model.get_cpds(t)
        if cpd is None:
            raise ValueError(f"target {t!r} has no conditional probability table")
        evidence = [str(v) for v in cpd.variables[1:]]
        values = np.asarray(cpd.values, dtype=float)  # shape (card, *parent cards)
        order = sorted(range(len(evidence)), key=lambda i: evidence[i])
        values = np.transpose(values, [0] + [1 + i for i in order])
        ps = tuple(evidence[i] for i in order)
        cards = tuple(int(values.shape[1 + i]) for i in range(len(ps)))
        table = values.reshape(values.shape[0], -1).T.copy()
        parent_states = tuple(tuple(str(s) for s in cpd.state_names[p]) for p in ps)
        for p, s in zip(ps, parent_states):
            if p in own_states and own_states[p] != s:
                raise ValueError(f"{t}: the states of parent {p} are {list(s)} here but "
                                 f"{list(own_states[p])} in its own table")
        out[t] = CompiledConditional(target=t, parents=ps, parent_cards=cards, table=table,
                                     states=tuple(str(s) for s in cpd.state_names[t]),
                                     parent_states=parent_states)
    return out
