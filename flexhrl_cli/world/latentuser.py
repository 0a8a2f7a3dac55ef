"""The user model with a latent kind of person per dialogue (``models.user: latent``).

:class:`LatentUser` is a mixture of ``K`` per-turn user models of one base kind (the state
user model of ``stateuser.py``, or the context model of ``usersim.py``), one per kind of
person, with mixture weights π.  A dialogue's person is one kind throughout: the fitted world
draws the kind once, when a dialogue starts (:meth:`start`, one draw from π), and every user
act of that dialogue comes from that kind's model.  The kinds' counts are the
responsibility-weighted counts of EM (``models/latent.py``), real numbers; their smoothing
and backoff are the base model's (Witten-Bell, to the kind's own bigram).

The support (docs/corpus-format.md, "The support") is the corpus's, not a kind's: the
evidence of a context is the pooled base model's count (every dialogue's turns, whatever its
kind), so the same steps are on the support for every K and for the base model.
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Any, Mapping, Sequence

from .draw import Uniform, _cumulative
from .stateuser import StateUser, load_user_model
from .usersim import ContextUser, check_header

__all__ = ["LatentUser", "load_any"]

_BASES = {"state": StateUser, "context": ContextUser}


class LatentUser:
    """A mixture over kinds of person, the kind kept for a whole dialogue."""

    FORMAT = "flexhrl-latent-user"
    VERSION = 1

    def __init__(self, kinds: Sequence[Any], weights: Sequence[float], pooled: Any,
                 em: Mapping[str, Any] | None = None) -> None:
        kinds, weights = list(kinds), [float(w) for w in weights]
        if not kinds or len(kinds) != len(weights):
            raise ValueError("a latent user model needs one weight per kind, and a kind")
        if any(not w >= 0 for w in weights) or abs(sum(weights) - 1.0) > 1e-6:
            raise ValueError(f"the kinds' weights must be >= 0 and sum to 1: {weights}")
        base = type(pooled)
        if base not in _BASES.values() or any(type(k) is not base for k in kinds):
            raise ValueError("the kinds and the pooled model must be of one base kind")
        self.kinds, self.weights, self.pooled = kinds, tuple(weights), pooled
        self.base = "state" if base is StateUser else "context"
        self.em = dict(em or {})
        self.bigram = pooled.bigram
        self.events = pooled.events
        self.repeats = pooled.repeats
        self._cumulative = _cumulative(self.weights)
        self.kind = 0  # this dialogue's kind (start)

    # -- a dialogue ---------------------------------------------------------------------------

    def start(self, u: Uniform) -> int:
        """A new dialogue: its kind, drawn from the weights with one ``u()`` (none when there is
        one kind, so that K = 1 draws exactly what the base model draws)."""
        if len(self.kinds) == 1:
            self.kind = 0
        else:
            k = bisect_right(self._cumulative, u())
            self.kind = min(k, len(self.kinds) - 1)
        return self.kind

    def draw(self, a: int, m: int, u: Uniform, kb: Sequence[int] = ()) -> int:
        """One user act index after system act ``a`` with memory ``m`` (in state ``kb``, for
        the state base), from this dialogue's kind, one draw of ``u``."""
        model = self.kinds[self.kind]
        return model.draw(a, m, u, kb) if self.base == "state" else model.draw(a, m, u)

    def evidence(self, a: int, m: int, kb: Sequence[int] = ()) -> int:
        """The corpus turns of the context (the pooled base model's count, every kind's)."""
        return self.pooled.evidence(a, m, kb)

    def probabilities(self, a: int, m: int, state: Mapping[str, str] | None = None,
                      kind: int | None = None) -> tuple[float, ...]:
        """P(· | a, m, the state) of kind ``kind`` (this dialogue's when None)."""
        model = self.kinds[self.kind if kind is None else kind]
        return model.probabilities(a, m, state) if self.base == "state" else \
            model.probabilities(a, m)

    def bind(self, index: Mapping[str, int], values: Sequence[Sequence[str]]) -> None:
        """As :meth:`StateUser.bind`, for every kind and the pooled model (state base)."""
        if self.base == "state":
            for model in [*self.kinds, self.pooled]:
                model.bind(index, values)

    # -- saving -------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """Layout (``version`` 1)::

            {"format": "flexhrl-latent-user", "version": 1, "base": "state" | "context",
             "weights": [π_1, ...],                 # the kinds' mixture weights, sum 1
             "kinds": [base model, ...],            # per kind, its base model's document with
                                                    # responsibility-weighted (real) counts
             "pooled": base model,                  # the base model of the whole corpus: the
                                                    # support's evidence
             "em": {...}}                           # how EM ran (seed, iterations, ...)
        """
        return {"format": self.FORMAT, "version": self.VERSION, "base": self.base,
                "weights": list(self.weights), "kinds": [k.to_dict() for k in self.kinds],
                "pooled": self.pooled.to_dict(), "em": dict(self.em)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "LatentUser":
        check_header(data, cls.FORMAT, cls.VERSION)
        base = _BASES.get(data.get("base"))  # type: ignore[arg-type]
        if base is None:
            raise ValueError(f"base: state or context expected, found {data.get('base')!r}")
        kinds, weights = data.get("kinds"), data.get("weights")
        if not isinstance(kinds, list) or not isinstance(weights, list):
            raise ValueError("kinds and weights: lists expected")
        if any(isinstance(w, bool) or not isinstance(w, (int, float)) for w in weights):
            raise ValueError(f"weights: numbers expected, found {weights!r}")
        em = data.get("em", {})
        if not isinstance(em, dict):
            raise ValueError(f"em: a mapping expected, found {em!r}")
        return cls([base.from_dict(k, weighted=True) for k in kinds], weights,
                   base.from_dict(data["pooled"]), em)

    def __repr__(self) -> str:
        return f"LatentUser({len(self.kinds)} kinds of {self.base}, weights {self.weights})"


def load_any(data: Mapping[str, Any]) -> Any:
    """The user model saved in ``data`` (``user.json``), whichever of the four kinds it is."""
    if data.get("format") == LatentUser.FORMAT:
        return LatentUser.from_dict(data)
    return load_user_model(data)
