"""The learnt world's user model as tables for the compiled loop (``compiled_learnt.pack``).

Two parts, read by ``_cloop_learnt.h``:

* **the evidence** of the support (``LearntWorld.execute``'s ``user.evidence``): per system act
  the KB index of its state variable (``where``, -1: none), per (a, memory) the count
  (``cev``), and per (a, value) the state's count (``soff``, ``sev``).  For the latent user
  model these are the pooled base model's (world/latentuser.py: support is pooled, whatever
  the kind);
* **the draws**, per kind of person (one kind for the bigram, context and state models; K for
  the latent one, each of its base kind): per (kind, a) the variable (``kwhere``), per
  (kind, a, memory) a row (``kcrow``), per (kind, a) the first of its rows per value
  (``ksoff``, ``ksrow``); a row is a number in ``urow``, the offset of its cumulative row.

With the latent model, ``kcum`` holds the kinds' cumulative weights (``LatentUser.start``:
one ``u()`` at reset, none when K = 1), and with ``models.fallback: fitted`` per kind
(``LearntWorld._kind_events``) ``kev`` holds each kind's probability of every packed event
(the declared events are the same for every kind; only their probabilities differ).
"""

from __future__ import annotations

# a user model's class (world/usersim.py, stateuser.py, latentuser.py) by its own FORMAT: a
# subclass, which may draw otherwise, has none of its own (engine does not import world)
KINDS = {"flexhrl-witten-bell-bigram": "bigram", "flexhrl-witten-bell-context": "context",
         "flexhrl-witten-bell-state": "state", "flexhrl-latent-user": "latent"}


def kind_of(user) -> str | None:
    return KINDS.get(type(user).__dict__.get("FORMAT"))


def unknown(user) -> bool:
    """Is ``user`` a model these tables cannot say (another class, a latent mixture of
    anything but state or context models)?"""
    kind = kind_of(user)
    if kind == "latent":
        models = [getattr(user, "pooled", None), *getattr(user, "kinds", [None])]
        return not getattr(user, "kinds", None) or any(
            kind_of(m) not in ("state", "context") or kind_of(m) != kind_of(models[0])
            or unknown(m) for m in models)
    return kind is None or kind_of(getattr(user, "context", user)) is None


def _rows_of(user, a: int, m: int):
    """The cumulative row a bigram or context model draws from after ``a`` with memory ``m``."""
    if kind_of(user) == "bigram":
        return user.cumulative[a]
    assert kind_of(user) == "context"
    row = user._rows.get(a * user._n + m)
    return row if row is not None else user.bigram.cumulative[a]


def _bigram(user):
    return getattr(user, "bigram", user)  # a WittenBellBigram is its own


def pack_user(p, env, radices, n_sys: int, n_acts: int) -> dict[str, int]:
    """The user's sections into ``p`` (a ``compiled_learnt._Pack``); its scalars."""
    ints, model = p.ints, env.user
    latent = kind_of(model) == "latent"
    pooled = model.pooled if latent else model
    kinds = list(model.kinds) if latent else [model]
    if len(model.events) != n_acts or len(_bigram(pooled).contexts) < n_sys:
        raise ValueError("a user model over other acts")
    rows: dict[int, int] = {}  # id of a cumulative row -> its number
    keep: list = []  # the rows, alive while their ids are used; then packed at once
    base = p.n_rows

    def row_id(row) -> int:
        if id(row) not in rows:
            if len(row) != n_acts:
                raise ValueError("a user row of another length")
            rows[id(row)] = len(ints["urow"])
            ints["urow"].append(base + n_acts * len(keep))
            keep.append(row)
        return rows[id(row)]
    # the evidence: the pooled model's
    state = kind_of(pooled) == "state"
    context = pooled.context if state else pooled
    for a in range(n_sys):
        where = pooled._where[a] if state else -1
        ints["where"].append(where)
        ints["cev"] += [int(context.evidence(a, m)) for m in range(n_acts)]
        ints["soff"].append(len(ints["sev"]) if where >= 0 else -1)
        if where >= 0:
            ints["sev"] += [int(pooled._evidence[a][x]) for x in range(radices[where])]
    # the draws: each kind's
    for user in kinds:
        if len(user.events) != n_acts or len(_bigram(user).contexts) < n_sys:
            raise ValueError("a kind of person over other acts")
        state = kind_of(user) == "state"
        context = user.context if state else user
        for a in range(n_sys):
            where = user._where[a] if state else -1
            ints["kwhere"].append(where)
            ints["kcrow"] += [row_id(_rows_of(context, a, m)) for m in range(n_acts)]
            ints["ksoff"].append(len(ints["ksrow"]) if where >= 0 else -1)
            if where >= 0:
                ints["ksrow"] += [row_id(user._rows[a][x]) for x in range(radices[where])]
    if keep and p.add_rows(keep) != base:
        raise ValueError("the user's rows out of place")
    if latent:
        cumulative = [float(c) for c in model._cumulative]
        if len(cumulative) != len(kinds) or cumulative[-1] != 1.0:
            raise ValueError("the kinds' weights of another shape")
        p.floats["kcum"] += cumulative
    return {"n_kinds": len(kinds)}


def pack_kind_events(p, env, event_first: list[int]) -> dict[str, int]:
    """Per kind of a latent user, its probability of every packed event (event j of task m at
    ``event_first[m] + j``), when the fallback person's rates are fitted per kind."""
    events = env._events
    n_events = sum(len(e) for e in events)
    per_kind = getattr(env, "_kind_events", None) or []
    if per_kind and not getattr(env, "_latent", False):
        raise ValueError("per-kind events without a latent user")
    if per_kind and len(per_kind) != len(env.user.kinds):
        raise ValueError("per-kind events of another number of kinds")
    books = env._bookkeeping
    for kind in per_kind:
        if len(kind) != len(events):
            raise ValueError("a kind's events of other tasks")
        for m, (mine, theirs) in enumerate(zip(kind, events)):
            if len(mine) != len(theirs) or event_first[m] != sum(map(len, events[:m])) or any(
                    x.name != y.name for x, y in zip(mine, theirs)):
                raise ValueError("a kind's events are not the declared ones")
            # the bookkeeping runs at its declared rate (LearntWorld.react): the C step reads
            # it from the packed events, so a kind must not change it
            rates = {x.name: x.probability for x in mine}
            if any(rates.get(b.name, b.probability) != b.probability for b in books[m]):
                raise ValueError("a kind's rate of a bookkeeping event")
            p.floats["kev"] += [float(x.probability) for x in mine]
    return {"n_kev": len(per_kind), "n_events": n_events}


__all__ = ["KINDS", "kind_of", "unknown", "pack_user", "pack_kind_events"]
