"""The learnt world (world/learnt.py) as tables for the compiled loop's step in C.

``declared_tables(env)`` gives the world's declared part in the form of
``DeclaredWorld.loop_tables`` (the support's declared steps run it) and ``pack(env, world)``
the fitted part: the user model (``compiled_user.py``: the support's evidence, per kind of
person its cumulative rows, a latent user's kinds' weights and per-kind event rates), the
recognition's families and rates, the person map, T's changes,
T's and G's networks (cumulative rows) and evidence, the bookkeeping events, and each declared
effect's user act (what ``LearntWorld._remember`` keeps), and for models.support.keep_act the
initiative acts and the acts each event says (``LearntWorld._react_kept``).  T's mixture per
context stays Python's: the C loop asks ``JointSampler.lookup`` once per (a, h, inputs) and
keeps the answer.  ``_cloop_learnt.h`` runs the step and must read these sections in this order.

Nothing here knows a domain.  Where a world has a part these tables cannot say,
``declared_tables`` returns why (``attach`` None), and the compiled loop calls the world's
methods in Python instead.
"""

from __future__ import annotations

import numpy as np

from . import kept
from .compiled_user import pack_kind_events, pack_user, unknown

SCALARS = ("n_sys", "n_acts", "min_support", "has_g", "unresp_id", "n_in", "n_changes",
           "tnet_n", "gnet_n", "tev_n", "gev_n", "has_tev", "has_gev", "has_tnet", "n_vars",
           "n_tasks", "n_levels", "n_kinds", "n_kev", "n_events", "keep_act", "keep_choice",
           "insist_declared", "init_events")
SECTIONS = ("donly", "keep", "where", "cev", "soff", "sev", "kwhere", "kcrow", "ksoff", "ksrow",
            "urow", "rec",
            "recoth", "person", "pairs", "input", "instride", "chg", "chgdata", "tnet", "gnet",
            "src", "tev", "gev", "counts", "bkix", "bk", "aeff", "eeff", "effact", "rel",
            "reldata", "mixlev", "mixkey", "mixk", "init", "esay", "says", "loud", "fev",
            "pure")
FLOAT_SECTIONS = ("rate", "rows", "mixlam", "mixp", "kcum", "kev")
KEY_LIMIT = 1 << 62  # (inputs' code, h, a) packed into one key of T's table of entries


def declared_tables(env) -> dict | str:
    """The declared part of learnt world ``env`` as ``loop_tables`` gives it (with
    ``"learnt": True``), or why its step cannot run in C.  Cheap: it builds no table."""
    if not type(env).__dict__.get("loop_step", False):  # not LearntWorld itself (a world
        return f"{type(env).__name__}: its methods are called"  # of another kind, a subclass)
    if getattr(env, "user", None) is None or getattr(env, "t", None) is None:
        return "a learnt world without a fitted user or T"
    if unknown(env.user):
        return "a user model of another kind"
    for evidence in (getattr(env, "_t_evidence", None), getattr(env, "_g_evidence", None)):
        if evidence is not None and not hasattr(evidence, "tables"):
            return "evidence already replaced"

    def effects(items):
        return [(e.when, getattr(e.apply, "table", None)) for e in items]
    every = list(env._start) + [e for a in env._actions for e in a]
    every += [e for events in env._events for ev in events for e in ev.effects]
    if any(getattr(e.apply, "table", None) is None for e in every):
        return "an effect the compiled loop does not know"
    return {
        "compiler": env.compiler, "radices": [len(v) for v in env.names],
        "start": effects(env._start), "actions": [effects(a) for a in env._actions],
        "events": [[(e.when, e.probability, effects(e.effects)) for e in events]
                   for events in env._events],
        "rules": [[(r.when, r.target, r.probability) for r in rules] for rules in env._rules],
        "focus_slots": list(env._focus_slots), "success": env._success,
        "unresponsive": env._unresponsive, "learnt": True}


class _Pack:
    def __init__(self) -> None:
        self.ints: dict[str, list[int]] = {k: [] for k in SECTIONS}
        self.floats: dict[str, list[float]] = {k: [] for k in FLOAT_SECTIONS}
        self.rows: list[np.ndarray] = []  # the "rows" section, in chunks
        self.n_rows = 0

    def add_rows(self, rows) -> int:
        """Append cumulative rows (a list of equal-length lists) to "rows"; their offset."""
        chunk = np.asarray(rows, dtype=np.float64)
        if chunk.ndim not in (1, 2):
            raise ValueError("rows of another shape")
        self.rows.append(chunk.reshape(-1))
        self.n_rows += chunk.size
        return self.n_rows - chunk.size

    def network(self, key: str, sampler, radices) -> int:
        """Per table: n_sources, first source, n_states, first row (in rows), n_rows, write."""
        if sampler is None:
            return 0
        for (sources, rows), write in zip(sampler.tables, sampler.targets):
            n_states = len(rows[0]) if rows else 0
            chunk = np.asarray(rows, dtype=np.float64) if rows else None
            if chunk is None or chunk.ndim != 2 or n_states < 1:
                raise ValueError("a network table of another shape")
            if key == "tnet":  # its draws are written (-1: the last value, as in Python)
                if not -len(radices) <= write < len(radices) or n_states > radices[write]:
                    raise ValueError("a network target with more states than its variable")
                write %= len(radices)
            self.ints[key] += [len(sources), len(self.ints["src"]) // 3, n_states,
                               self.add_rows(chunk), len(rows), write]
            for kind, i, stride in sources:
                earlier = len(self.ints[key]) // 6 - 1  # the tables before this one
                if kind == 0 and not 0 <= i < len(radices) or kind == 4 and not 0 <= i < earlier:
                    raise ValueError("a network parent the tables lack")
                self.ints["src"] += [int(kind), int(i), int(stride)]
        return len(sampler.tables)

    def evidence(self, key: str, evidence, n_vars: int) -> int:
        """Per table: n_sources, first source, n_counts, first count."""
        if evidence is None:
            return 0
        for sources, counts in evidence.tables:
            self.ints[key] += [len(sources), len(self.ints["src"]) // 3, len(counts),
                               len(self.ints["counts"])]
            for kind, i, stride in sources:  # a KB index -1 reads the last value, as in Python
                if kind in (0, 4) and not -n_vars <= i < n_vars:
                    raise ValueError("evidence of a variable the KB lacks")
                self.ints["src"] += [int(kind), int(i) % n_vars if kind in (0, 4) else int(i),
                                     int(stride)]
            self.ints["counts"] += [int(c) for c in counts]
        return len(evidence.tables)


def pack(env, world: dict, event_first: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """(LI, LD) of learnt world ``env``; ``event_first[m]``: the first of task m's events in
    the packed event table (``_cloop_core.h``'s event_ix).  ValueError: not packable."""
    p = _Pack()
    ints = p.ints
    radices = world["radices"]
    n_vars, n_sys, n_acts = len(radices), len(env.action_names), len(env.acts)
    ints["donly"] = [int(a in env.declared_only) for a in range(n_sys)]
    ints["keep"] = [int(j != 0 and j not in env._repeats) for j in range(n_acts)]
    users = pack_user(p, env, radices, n_sys, n_acts)
    rec = env.recognition
    for j in range(n_acts):
        others, rate = rec.rows[j]
        if any(not 0 <= o < n_acts for o in others):
            raise ValueError("a recognition family outside the acts")
        ints["rec"] += [len(ints["recoth"]), len(others)]
        ints["recoth"] += list(others)
        p.floats["rate"].append(float(rate))
    for j in range(n_acts):
        pairs = env._person.get(j, ())
        ints["person"] += [len(ints["pairs"]) // 2, len(pairs)]
        for i, v in pairs:
            ints["pairs"] += [i, v]
    t = env.t
    ints["input"] = list(t.input_kb)
    stride, strides = 1, []
    for i in reversed(t.input_kb):
        strides.append(stride)
        stride *= radices[i]
    ints["instride"] = strides[::-1]
    if stride * (n_acts + 1) * n_sys >= KEY_LIMIT:
        raise ValueError("too many joint inputs for T's keys")
    for sets, steps in t._sets:
        ints["chg"].append(len(ints["chgdata"]))
        ints["chgdata"].append(len(sets))
        for i, v in sets:
            if not 0 <= v < radices[i]:
                raise ValueError("a change to a value the variable lacks")
            ints["chgdata"] += [i, v]
        ints["chgdata"].append(len(steps))
        for i, d, top in steps:
            if not 0 <= top < radices[i]:
                raise ValueError("a step beyond the variable's values")
            ints["chgdata"] += [i, d, top]
    n_levels = _mixture(p, t, radices, n_sys, n_acts)
    counts = {"n_levels": n_levels, "tnet_n": p.network("tnet", t.network, radices),
              "gnet_n": p.network("gnet", env.g, radices),
              "tev_n": p.evidence("tev", env._t_evidence, n_vars),
              "gev_n": p.evidence("gev", env._g_evidence, n_vars)}
    _bookkeeping(env, ints, event_first)
    users.update(pack_kind_events(p, env, event_first))
    ints["aeff"], ints["eeff"] = [], []
    act_of = env._act_index

    pure = getattr(env, "_pure", frozenset())  # models.initiative: events

    def said(items) -> None:
        for effect in items:
            j = act_of.get(effect.act) if effect.act else None
            ints["effact"].append(j if j and j not in env._repeats else 0)
            ints["pure"].append(j if j and j in pure else 0)  # the act G is then asked with
    for items in env._actions:
        ints["aeff"].append(len(ints["effact"]))
        said(items)
    for events in env._events:
        for event in events:
            ints["eeff"].append(len(ints["effact"]))
            said(event.effects)
    _initiative(env, ints, n_acts)
    flags = getattr(env, "_fitted_events", None)  # models.initiative: events, per packed event
    if flags is not None and [len(f) for f in flags] != [len(e) for e in env._events]:
        raise ValueError("the initiative's events are not the declared ones")
    ints["fev"] = [int(x) for f in flags for x in f] if flags is not None else []
    unresp = 0
    if env._unresponsive_act and (env._unresponsive_user or env._unresponsive_act):
        j = act_of.get(env._unresponsive_act)
        unresp = j if j and j not in env._repeats else 0
    scalars = {"n_sys": n_sys, "n_acts": n_acts, "min_support": int(env.min_support),
               "has_g": int(env.g is not None), "unresp_id": unresp, "n_in": len(t.input_kb),
               "n_changes": len(t._sets), "has_tev": int(env._t_evidence is not None),
               "has_gev": int(env._g_evidence is not None),
               "has_tnet": int(t.network is not None), "n_vars": n_vars,
               "n_tasks": len(env._events), "keep_act": int(env._initiative is not None),
               "keep_choice": int(bool(getattr(env, "_quiet", False))),
               "insist_declared": int(getattr(env, "_insisting", None) is not None),
               "init_events": int(flags is not None),
               **counts, **users}
    head = [scalars[k] for k in SCALARS] + [0] * len(SECTIONS) + [0] * len(FLOAT_SECTIONS)
    out = list(head)
    for k, name in enumerate(SECTIONS):
        out[len(SCALARS) + k] = len(out)
        out += ints[name]
    chunks, n = [], 0
    for k, name in enumerate(FLOAT_SECTIONS):
        out[len(SCALARS) + len(SECTIONS) + k] = n
        part = p.rows if name == "rows" else [np.asarray(p.floats[name], dtype=np.float64)]
        chunks += part
        n += sum(c.size for c in part)
    floats = np.concatenate(chunks + [np.zeros(1)])
    return np.asarray(out, dtype=np.int64), floats


def _initiative(env, ints: dict, n_acts: int) -> None:
    """models.support.keep_act (``LearntWorld._react_kept``): per user act, whether a declared
    step keeps it (``_initiative``); per packed event, the user acts its effects say (-1: an act
    the fitted user lacks), whatever their ``when``."""
    initiative = env._initiative or frozenset()
    ints["init"] = [int(j in initiative) for j in range(n_acts)]
    loud = getattr(env, "_loud", frozenset())  # models.support.repeat_declared: never quiet
    ints["loud"] = [int(j in loud) for j in range(n_acts)]
    for events in env._events:
        for event in events:
            ints["esay"].append(len(ints["says"]))
            ints["says"] += [env._act_index.get(e.act, -1) for e in event.effects if e.act]
    ints["esay"].append(len(ints["says"]))


def _mixture(p: _Pack, t, radices, n_sys: int, n_acts: int) -> int:
    """T's model (``ChangeModel._rows``: per level and context, λ and the changes' shares) for
    ``ChangeModel._mixture`` in C; each context as one key, (code · (n_acts + 1) + h + 1) ·
    n_sys + a, its code the mixed-radix value of the level's inputs.  0 levels: the C loop
    asks ``JointSampler.lookup`` instead."""
    model, ints = t.model, p.ints
    levels = getattr(model, "LEVELS", None)  # world/change.py's, with the model
    if levels is None or len(model.relevant) < n_sys or len(model._rows) != len(levels):
        return 0
    strides = []  # per act: (KB index, stride) of its relevant inputs
    for a in range(n_sys):
        pairs, stride = [], 1
        for pos in reversed(model.relevant[a]):
            pairs.append((t.input_kb[pos], stride))
            stride *= radices[t.input_kb[pos]]
        ints["rel"] += [len(ints["reldata"]) // 2, len(pairs)]
        ints["reldata"] += [x for pair in reversed(pairs) for x in pair]
        strides.append([s for _, s in reversed(pairs)])
    full = ints["instride"]
    n_changes = len(t._sets)
    for rows, (_, keep, which) in zip(model._rows, levels):
        ints["mixlev"] += [int(keep), ("all", "relevant", "none").index(which),
                           len(ints["mixkey"]) // 3, 0]
        entries = [(key, found) for key, found in rows.items()
                   if 0 <= key[0] < n_sys and -1 <= key[1] < n_acts and
                   (key[1] >= 0) == bool(keep)]
        codes = [0] * len(entries)
        groups: dict[int, list[int]] = {}  # per act (or all: -1), its entries
        for j, ((a, _, _), _) in enumerate(entries):
            groups.setdefault(a if which == "relevant" else -1, []).append(j)
        for a, members in groups.items():
            positions = (range(len(t.input_kb)) if which == "all" else
                         model.relevant[a] if which == "relevant" else ())
            limits = [radices[t.input_kb[q]] for q in positions]
            mult = full if which == "all" else strides[a] if which == "relevant" else []
            found = _codes([entries[j][0][2] for j in members], limits, mult)
            for j, code in zip(members, found):
                codes[j] = code
        for ((a, h, _), (lam, row)), code in zip(entries, codes):
            if code < 0:
                continue  # a context no knowledge base can be in
            ints["mixkey"] += [(int(code) * (n_acts + 1) + h + 1) * n_sys + a,
                               len(ints["mixk"]), len(row)]
            p.floats["mixlam"].append(float(lam))
            ks = [k for k, _ in row]
            if any(not 0 <= k < n_changes for k in ks):
                raise ValueError("a share of a change the model lacks")
            ints["mixk"] += ks
            p.floats["mixp"] += [float(share) for _, share in row]
        ints["mixlev"][-1] = len(ints["mixkey"]) // 3 - ints["mixlev"][-2]
    return len(levels)


def _codes(values: list, limits: list[int], mult: list[int]) -> list[int]:
    """The mixed-radix code of each tuple of ``values`` (digits below ``limits``, weights
    ``mult``), -1 for one no knowledge base can hold."""
    def one(v) -> int:
        if len(v) != len(limits) or any(not 0 <= x < r for x, r in zip(v, limits)):
            return -1
        return sum(x * m for x, m in zip(v, mult))
    if not limits or len(values) < 8:
        return [one(v) for v in values]
    try:
        table = np.array(values, dtype=np.int64)
    except (ValueError, OverflowError, TypeError):
        return [one(v) for v in values]
    if table.ndim != 2 or table.shape[1] != len(limits):
        return [one(v) for v in values]
    ok = ((table >= 0) & (table < np.asarray(limits, dtype=np.int64))).all(axis=1)
    codes = table @ np.asarray(mult, dtype=np.int64)
    return np.where(ok, codes, -1).tolist()


def _bookkeeping(env, ints: dict, event_first: list[int]) -> None:
    """Per task, the packed events that are its bookkeeping (``LearntWorld._bookkeeping[m]``,
    a subsequence of its declared events ``_events[m]``, matched in order)."""
    for m, books in enumerate(env._bookkeeping):
        ints["bkix"].append(len(ints["bk"]))
        events, j = env._events[m], 0
        for book in books:
            while j < len(events) and not _same_event(events[j], book):
                j += 1
            if j == len(events):
                raise ValueError("a bookkeeping event not among the declared ones")
            ints["bk"].append(event_first[m] + j)
            j += 1
    ints["bkix"].append(len(ints["bk"]))


def _same_event(a, b) -> bool:
    return (a.name == b.name and a.probability == b.probability
            and getattr(a.when, "source", None) == getattr(b.when, "source", None)
            and [getattr(e.apply, "table", None) for e in a.effects]
            == [getattr(e.apply, "table", None) for e in b.effects]
            and [getattr(e.when, "source", None) for e in a.effects]
            == [getattr(e.when, "source", None) for e in b.effects])


KEEP = None  # outcomes kept over T's entries (None: _cloop_learnt.h's ENTRY_CAP; for tests)


def attach(loop, env, ints: np.ndarray, n_tasks: int):
    """A ``_cloop.Learnt`` for learnt world ``env``, given to ``loop`` (a ``_cloop.Loop`` over
    its declared tables ``ints``); None where the tables cannot say it (the loop then calls
    the world's methods)."""
    from . import _cloop
    from .compiled_tables import HEADER, SECTIONS as LOOP_SECTIONS

    if not hasattr(_cloop, "Learnt"):  # an extension built before the step was in C
        return None
    if len(SCALARS) + len(SECTIONS) + len(FLOAT_SECTIONS) != _cloop.LEARNT_HEADER:
        raise RuntimeError("compiled_learnt.py and _cloop_learnt.h disagree on the layout")
    at = int(ints[len(HEADER) + LOOP_SECTIONS.index("event_ix")])
    world = declared_tables(env)
    if isinstance(world, str):
        return None
    first = [int(x) for x in ints[at:at + n_tasks]]
    key = getattr(env, "content_key", None)  # the world's content (engine/kept.py), or None
    key = None if key is None else (key, tuple(first))
    packed = kept.get("learnt tables", key)
    if packed is None:
        try:
            packed = pack(env, world, first)
        except (ValueError, KeyError, IndexError, TypeError, AttributeError):
            return None
        for array in packed:  # shared by the runs that keep it: the loop only reads them
            array.flags.writeable = False
        kept.put("learnt tables", key, packed)
    li, ld = packed
    learnt = _cloop.Learnt(li, ld, miss(env.t), *(() if KEEP is None else (KEEP,)))
    loop.set_learnt(learnt)
    return learnt


def miss(t):
    """T's entry for the C loop: ``JointSampler.lookup`` with each outcome as its change's
    number (-1 the network, -2 nothing)."""
    ids = {id(s): k for k, s in enumerate(t._sets)}

    def entry(kb: list, a: int, h: int):
        cumulative, outcomes = t.lookup(kb, a, h)
        out = []
        for o in outcomes:
            if o is None:
                out.append(-1)
            elif id(o) in ids:
                out.append(ids[id(o)])
            elif o == ((), ()):
                out.append(-2)
            else:
                raise ValueError("an outcome of T that is no change of its model")
        return list(cumulative), out
    return entry


STATE = ("_steps", "_off", "_memory", "_declared_step", "_fresh")
QUIET = -2  # the kept act of a quiet declared step (models.support.keep_choice)
WORLD_QUIET = ""  # ... as world/learnt.py says it (QUIET there; the engine imports no world)


def state_in(env) -> tuple:
    """The world's state the C step carries: the support tallies, memory, flags, last, and the
    dialogue's kind of person (a latent user's, else 0) and the act a declared step keeps
    (models.support.keep_act; -1 none)."""
    a, h = env._last
    kind = env.user.kind if getattr(env, "_latent", False) else 0
    kept = -1 if env._kept is None else QUIET if env._kept == WORLD_QUIET else \
        env._act_index[env._kept]
    return tuple(int(getattr(env, k)) for k in STATE) + (int(a), int(h), int(kind), kept)


def state_out(env, state: tuple) -> None:
    steps, off, memory, declared, fresh, a, h, kind, kept = state
    env._steps, env._off, env._memory = steps, off, memory
    env._kept = WORLD_QUIET if kept == QUIET else None if kept < 0 else env.acts[kept]
    env._declared_step, env._fresh, env._last = bool(declared), bool(fresh), (a, h)
    if getattr(env, "_latent", False):  # as LearntWorld.reset leaves them
        env.take_kind(kind)


__all__ = ["declared_tables", "attach", "pack", "miss", "state_in", "state_out"]
