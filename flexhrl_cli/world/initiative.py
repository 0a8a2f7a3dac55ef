"""The person's initiative from the declared events on every step (``models.initiative:
events``; docs/corpus-format.md, "The person's initiative from the events").

A fitted user model's context (the system act, the user's memory, a state variable) does not see
when the person *can* take the initiative, so its probability of a request is an average over
the corpus turns where a request was possible and where it was not.  The declared events say
where it is possible (their ``when``), and the fallback person's rates are per opportunity.
With this option the learnt world splits the person in two:

* the **pure initiative acts** (:func:`pure_acts`): the user acts some declared event says and
  no system act's effect says (in the quiz the requests, stop, and the ``Accept`` of giving up);
* the fitted user draws from its rows with those acts' probability removed and the rest
  renormalised (:func:`quiet_user`; its evidence, and so the support, are unchanged);
* after every step on the support the declared events that say such acts run with the
  bookkeeping events, in declared order (:func:`fitted_step_events`), at the world's event
  rates (the kind's, for a latent user).
"""

from __future__ import annotations

import copy
from typing import Any, Collection, Sequence

from ..domain.model import Domain
from .declaredperson import is_bookkeeping, own_variables

__all__ = ["pure_acts", "fitted_step_events", "quiet_row", "quiet_user"]


def pure_acts(domain: Domain, act_index: dict[str, int]) -> frozenset[int]:
    """The user acts (indices of ``act_index``) a declared event says and no system act's
    effect says."""
    answers = {e.act for a in domain.actions for e in a.effects if e.act}
    said = {e.act for ev in domain.events for e in ev.effects if e.act}
    return frozenset(act_index[a] for a in said - answers if a in act_index)


def fitted_step_events(domain: Domain, task_index: dict[str, int], flat: bool,
                       pure: Collection[str]) -> list[tuple[bool, ...]]:
    """Per task, aligned with ``declared.events_with``'s list: whether the event runs after a
    step on the support: a bookkeeping event (``declaredperson.is_bookkeeping``), or one that
    says acts, each of them in ``pure`` (act names)."""
    own = own_variables(domain)
    out: list[list[bool]] = [[] for _ in task_index]
    for event in domain.events:
        says = [e.act for e in event.effects if e.act]
        runs = is_bookkeeping(event, own) or (bool(says) and all(a in pure for a in says))
        for name, m in task_index.items():
            if flat or event.subtasks is None or name in event.subtasks:
                out[m].append(runs)
    return [tuple(flags) for flags in out]


def quiet_row(probabilities: Sequence[float], pure: Collection[int]) -> tuple[float, ...]:
    """The cumulative row of ``probabilities`` without the acts ``pure``, renormalised (all of
    its mass on them: the null act, index 0), exactly 1.0 from its last act of non-zero
    probability on (a draw never lands on an act of probability 0)."""
    p = [0.0 if j in pure else float(x) for j, x in enumerate(probabilities)]
    total = sum(p)
    p = [x / total for x in p] if total > 0 else [1.0] + [0.0] * (len(p) - 1)
    out, acc = [], 0.0
    for x in p:
        acc += x
        out.append(acc)
    last = max(j for j, x in enumerate(p) if x > 0)
    return tuple(out[:last] + [1.0] * (len(out) - last))


def _quiet_bigram(bigram: Any, pure: Collection[int]) -> Any:
    out = copy.copy(bigram)
    out.cumulative = tuple(quiet_row(row, pure) for row in bigram._table)
    return out


def _quiet_context(user: Any, pure: Collection[int]) -> Any:
    out = copy.copy(user)
    out.bigram = _quiet_bigram(user.bigram, pure)
    out._rows = {key: quiet_row(user._probabilities[key], pure) for key in user._rows}
    return out


def _quiet_state(user: Any, pure: Collection[int], values: Sequence[Sequence[str]]) -> Any:
    out = copy.copy(user)
    out.context = _quiet_context(user.context, pure)
    out.bigram = out.context.bigram
    rows = [dict(r) for r in user._rows]
    for a, v in user.variables.items():
        i = user._where[a]
        rows[a] = {k: quiet_row(user._probabilities.get((a, x), user.bigram._table[a]), pure)
                   for k, x in enumerate(values[i])}
    out._rows = rows
    return out


def quiet_user(user: Any, pure: Collection[int], values: Sequence[Sequence[str]]) -> Any:
    """A copy of the fitted ``user`` (bigram, context, state or latent; a state model bound to
    the world, ``values`` its variables' value names) that draws as it does with the acts
    ``pure`` removed from every row.  Its evidence is the original's (a latent user's pooled
    model is shared, not copied)."""
    from .latentuser import LatentUser
    from .stateuser import StateUser
    from .usersim import ContextUser, WittenBellBigram

    if isinstance(user, LatentUser):
        out = copy.copy(user)
        out.kinds = [quiet_user(k, pure, values) for k in user.kinds]
        return out
    if isinstance(user, StateUser):
        return _quiet_state(user, pure, values)
    if isinstance(user, ContextUser):
        return _quiet_context(user, pure)
    if isinstance(user, WittenBellBigram):
        return _quiet_bigram(user, pure)
    raise TypeError(f"models.initiative: events: a user model of another kind ({user!r})")
