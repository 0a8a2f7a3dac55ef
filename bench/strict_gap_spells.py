"""bench/strict_gap.py's pending spells: where each request the robot leaves pending comes from.

A spell is a run of steps with the person's hidden request variable (``--pending``) not at
``--none``: it opens at the step after which a value is set (or replaced by another) and ends at
the step after which it is back at ``--none``.  Per group (person or kind) and per the spell's
cause (what said the request at the step that opened it):

* ``fitted``: the fitted user model said a request act on the support (T took it);
* ``kept``: the fitted user drew a request act, T lacked the evidence, and the declared event
  that says it fired for certain (``models.support.keep_act``);
* ``declared``: a declared step (off the support) whose fallback person's event fired at its
  (fitted) rate;
* ``resume``, and ``silent`` (the value changed and no request act was said: an act whose
  declared effects set the variable, e.g. a role switch heard as the person's own);

the spells per dialogue, their mean length, the share of their steps that were declared and
that were same-state steps, and how they ended (given up, met, dialogue over, or at once: a
request said and given up within the step that said it, no step pending).  Then, per
request value, the same, to tell stop from a role switch.  Figures only.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

CAUSES = ("fitted", "kept", "declared", "resume", "silent")


def spells(recorder, d: dict) -> list[dict]:
    """The pending spells of one recorded dialogue."""
    out: list[dict] = []
    none, names = recorder.none, recorder.names
    spell = None
    for s in d["steps"]:
        after = s.get("after", s["wants"])
        said = s["acts"] + s["event_acts"]
        if spell is not None:
            spell["length"] += 1
            spell["same"] += bool(s["same"])
            spell["declared"] += bool(s["declared"])
            if after == none or after != spell["value"]:
                gave = any(recorder.event_of.get(a) == "give up" for a in said)
                spell["end"] = "given up" if gave else "met" if after == none else "replaced"
                out.append(spell)
                spell = None
        if after != none and spell is None:
            spell = {"value": after, "wants": names[after], "cause": _cause(recorder, s),
                     "length": 0, "same": 0, "declared": 0, "end": "dialogue over"}
        elif s["wants"] == none and after == none and _asked(recorder, s) is not None:
            out.append({"value": None, "wants": _asked(recorder, s), "length": 0, "same": 0,
                        "cause": _cause(recorder, s), "declared": 0, "end": "at once"})
    if spell is not None:
        out.append(spell)
    return out


def _asked(recorder, s: dict) -> str | None:
    """A request (or stop) said and given up within one step: which (None: not so)."""
    said = s["acts"] + s["event_acts"] + ([s["kept"]] if s.get("kept") else [])
    if not any(recorder.event_of.get(a) == "give up" for a in said):
        return None
    for a in said:
        name = recorder.event_of.get(a)
        if name in recorder.requests or name == "stop":
            return f"({name})"  # the event's name: the value it sets is not recorded
    return None


def _cause(recorder, s: dict) -> str:
    requests = {a for a, n in recorder.event_of.items() if n in recorder.requests
                or n == "stop"}
    if s.get("kept") in requests:
        return "kept"
    if any(recorder.event_of.get(a) == "resume" for a in s["acts"] + s["event_acts"]):
        return "resume"
    if s["declared"] and any(a in requests for a in s["event_acts"] + s["acts"]):
        return "declared"
    if not s["declared"] and any(a in requests for a in s["acts"]):
        return "fitted"
    if not recorder.fitted and any(a in requests for a in s["event_acts"]):
        return "declared"  # the source world: every step is its declared person's
    return "silent"


def spell_table(title: str, recorder, by: str = "cause") -> None:
    """Per group and per ``by`` (``cause`` or ``wants``): spells per dialogue, length, shares."""
    rows: dict = defaultdict(list)
    dialogues: dict = defaultdict(int)
    for d in recorder.dialogues:
        for group in (d["group"], "all"):
            dialogues[group] += 1
            for sp in spells(recorder, d):
                rows[group, sp[by]].append(sp)
    keys = sorted({k for _, k in rows})
    print(f"\n{title}: pending spells by {by} (per dialogue; length mean; shares of the "
          "spell's steps; ends)")
    print(f"{'group':>10} {by:>10} {'spells':>7} {'length':>7} {'steps':>6} {'declared':>9} "
          f"{'same':>6}   given up / met / replaced / dialogue over / at once")
    for group in sorted(dialogues, key=lambda g: (g == "all", g)):
        for key in keys:
            r = rows.get((group, key), [])
            if not r:
                continue
            n = dialogues[group]
            steps = sum(x["length"] for x in r)
            ends = " / ".join(f"{sum(x['end'] == e for x in r) / n:.2f}" for e in
                              ("given up", "met", "replaced", "dialogue over", "at once"))
            print(f"{group:>10} {key:>10} {len(r) / n:7.2f} "
                  f"{np.mean([x['length'] for x in r]):7.2f} {steps / n:6.2f} "
                  f"{sum(x['declared'] for x in r) / max(1, steps):9.2f} "
                  f"{sum(x['same'] for x in r) / max(1, steps):6.2f}   {ends}")


def kept_table(title: str, recorder, top: int = 8) -> None:
    """The kept acts (models.support.keep_act): per act, how often, the system act and the
    subtask it came after, and whether the declared event set the request."""
    if not recorder.fitted:
        return
    n: dict = defaultdict(int)
    opened: dict = defaultdict(int)
    for d in recorder.dialogues:
        for s in d["steps"]:
            if s.get("kept"):
                key = (s["kept"], s["action"], s.get("task", "?"))
                n[key] += 1
                opened[key] += s["wants"] == recorder.none and s.get("after") != recorder.none
    total = sum(n.values())
    print(f"\n{title}: kept acts ({total}, {total / max(1, len(recorder.dialogues)):.2f} per "
          "dialogue), most common, and how many opened a pending request")
    for key, c in sorted(n.items(), key=lambda kv: -kv[1])[:top]:
        print(f"  {c:>5} {key[0]:<26} after {key[1]:<50} in {key[2]:<10} opened {opened[key]}")


def reward_table(title: str, recorder) -> None:
    """Per group, each task's own reward per dialogue (R^m of every step, composite ones
    included): its penalties (same-state), its bonus on ending (goal, terminal) and its rule
    bonuses (while it continues) apart."""
    rows: dict = defaultdict(list)
    for d in recorder.dialogues:
        for group in (d["group"], "all"):
            rows[group].append(d.get("rewards", {}))
    keys = sorted({k for r in rows.values() for x in r for k in x})
    print(f"\n{title}: each task's own reward per dialogue: penalty, ending, rule bonus")
    print(f"{'group':>10} " + " ".join(f"{t[:9] + ' ' + p[:3]:>13}" for t, p in keys))
    for group in sorted(rows, key=lambda g: (g == "all", g)):
        r = rows[group]
        print(f"{group:>10} " + " ".join(f"{np.mean([x.get(k, 0.0) for x in r]):13.1f}"
                                         for k in keys))


def why_table(title: str, recorder) -> None:
    """The fitted world's steps by who answered and why: on the support (the fitted user and
    T), off the user model's support (no draw), or undone because T lacked evidence, with the
    drawn act kept (an initiative act) or not (the declared person's events run at their
    rates); per kind, the steps per dialogue, a request's (or stop's) chances, and the share
    of those that said one."""
    if not recorder.fitted:
        return
    requests = {a for a, n in recorder.event_of.items() if n in recorder.requests
                or n == "stop"}
    rows: dict = defaultdict(lambda: defaultdict(float))
    dialogues: dict = defaultdict(int)
    for d in recorder.dialogues:
        for group in (d["group"], "all"):
            dialogues[group] += 1
        for s in d["steps"]:
            why = ("fitted" if not s["declared"] else "user off" if "drawn" not in s else
                   "undone, kept" if s.get("kept") else "undone, other")
            said = any(a in requests for a in s["acts"] + s["event_acts"]) or \
                s.get("kept") in requests
            chance = bool(s.get("chances")) or said
            for group in (d["group"], "all"):
                r = rows[group, why]
                r["steps"] += 1
                r["chances"] += chance
                r["said"] += chance and said
    whys = ("fitted", "user off", "undone, kept", "undone, other")
    print(f"\n{title}: steps by who answered (per dialogue: steps, a request's or stop's "
          "chances, requests said per chance)")
    print(f"{'group':>10} " + " ".join(f"{w:>26}" for w in whys))
    for group in sorted(dialogues, key=lambda g: (g == "all", g)):
        n = dialogues[group]
        cells = []
        for w in whys:
            r = rows[group, w]
            rate = r["said"] / r["chances"] if r["chances"] else float("nan")
            cells.append(f"{r['steps'] / n:8.1f} {r['chances'] / n:8.1f} {rate:8.3f}")
        print(f"{group:>10} " + " ".join(f"{c:>26}" for c in cells))


def actions_table(title: str, source, fitted, top: int = 12) -> None:
    """The robot's primitive acts per dialogue in each world, per subtask: the ``top`` whose
    counts differ the most (what the policy does more or less of in the fitted world)."""
    def counts(recorder) -> dict:
        c: dict = defaultdict(float)
        for d in recorder.dialogues:
            for s in d["steps"]:
                c[s.get("task", "?"), s["action"]] += 1
        n = max(1, len(recorder.dialogues))
        return {k: v / n for k, v in c.items()}
    a, b = counts(source), counts(fitted)
    keys = sorted(set(a) | set(b), key=lambda k: -abs(b.get(k, 0) - a.get(k, 0)))[:top]
    print(f"\n{title}: the robot's acts per dialogue, source against fitted (largest differences)")
    for task, action in keys:
        print(f"  {task:<10} {action:<62} {a.get((task, action), 0):7.2f} "
              f"{b.get((task, action), 0):7.2f}")
