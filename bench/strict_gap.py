"""Why the fitted world mis-pays a strict robot (issue 19): the reward gap, broken down.

Trains the ladder's full-budget strict and flexible policies in the fitted world (as
``flexhrl fidelity --ladder`` does: ``experiment.ladder``), then runs each for ``--dialogues``
greedy dialogues in the fitted world and in the source world (the population's people, taken in
turn; a strict robot never meets a request, a flexible one as the schedule's wizard), on the
reference engine with every step recorded.  Prints, per world, policy and person (source) or
latent kind drawn at reset (fitted):

* per dialogue: reward, length, same-state steps, events fired (read off the user acts said:
  an act no effect of the system act can say is the event's that says it), turns with a
  pending request (the hidden variable ``--pending``, not at ``--none``), the share of steps
  off the support, and how each pending request ended (met, given up, replaced, dialogue
  over); means and the 10/50/90 % quantiles;
* step by step, over the steps that start with the declared person's insisting rule
  (``unresponsive``) holding, i.e. a request the robot has not followed: who answered (the
  fitted model on the support, the declared person off it) and what (insist, give up, the
  request again, an act as if heard), and whether the fitted user's memory still holds the
  request;
* the pending spells per cause (fitted request, kept act, declared event, resume, silent) and
  per request, the kept acts, the fitted world's steps by who answered them and why,
  each task's own reward, penalty and bonuses apart, and the robot's acts that differ most
  (``bench/strict_gap_spells.py``).

Run: python bench/strict_gap.py [DOMAIN] [--population FILE] [--dialogues N] [--budget N]
[--set KEY=VALUE ...]; the models are the domain's (``flexhrl fit`` first; ``--set
models.output=DIR`` to use others).  Figures only: nothing is written.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.ladder import _copier  # noqa: E402
from flexhrl_cli.experiment.population import read_population  # noqa: E402
from flexhrl_cli.experiment.train import TrainConfig, make_learner, train  # noqa: E402
from flexhrl_cli.models.fitted import read_fitted  # noqa: E402

from strict_gap_spells import (actions_table, kept_table, reward_table, spell_table,  # noqa: E402
                               why_table)

EVENTS = ("request", "insist", "give up", "request met", "resume")
ENDS = ("met", "given up", "replaced", "dialogue over")


class Recorder:
    """Wraps a learner's world (and its tasks' rewards) to record every primitive step."""

    def __init__(self, learner, domain, pending: str, none: str) -> None:
        self.env = env = learner.env
        self.fitted = hasattr(env, "support_tally")
        self.var = env.index[pending]
        self.none = env.names[self.var].index(none)
        self.names = env.names[self.var]
        self.dialogues: list[dict] = []
        self.group = ""
        # per system act, the user acts its declared effects can say (an answer, not an event)
        self.answers = [{e.act for e in a.effects if e.act} for a in domain.actions]
        self.event_of: dict[str, str] = {}
        for event in domain.events:
            for e in event.effects:
                if e.act:
                    self.event_of.setdefault(e.act, event.name)
        self.insist = domain.unresponsive_act
        self.tasks = [t.name for t in learner.tasks]
        self.requests = {n for n in self.event_of.values() if _label(n) == "request"}
        self._step: dict | None = None
        self._wrap(learner)

    # ------------------------------------------------------------------ the wrappers
    def _wrap(self, learner) -> None:
        env = self.env
        reset, execute, react, focus = env.reset, env.execute, env.react, env.focus

        def on_reset(kb, u):
            reset(kb, u)
            kind = getattr(env, "_kind", 0) if self.fitted else 0
            self.dialogues.append({"group": self.group if not self.fitted else f"kind {kind}",
                                   "steps": []})

        def on_execute(action, kb, u, said):
            own = [] if said is None else said
            start = len(own)
            step = {"action": env.action_names[action], "wants": kb[self.var],
                    "insisting": bool(env._unresponsive and env._unresponsive(kb)),
                    "off": False, "declared": False, "same": None, "acts": [],
                    "event_acts": [], "memory": None, "evidence": None}
            if self.fitted and env.user is not None:
                step["memory"] = env.acts[env._memory] if env._memory else ""
                sees = env._sees_state
                step["evidence"] = (env.user.evidence(action, env._memory, kb) if sees else
                                    env.user.evidence(action, env._memory))
                off0 = env._off
            self._step = step
            execute(action, kb, u, own)
            if self.fitted:
                step["off"] = env._off > off0 if env.user is not None else False
                step["declared"] = bool(env._declared_step)
                step["kept"] = env._kept  # the act keep_act keeps (react clears it)
            step["acts"] = [e[2] for e in own[start:] if e[0] == "user" and e[2]]
            step["answers"] = self.answers[action]
            self.dialogues[-1]["steps"].append(step)
            self._step = step

        def on_react(task, kb, u, said):
            own = [] if said is None else said
            start = len(own)
            step = self._step
            if step is not None:  # the requests' opportunities: their `when` after the act
                step["task"] = self.tasks[task]
                step["chances"] = [e.name for e in env._events[task] if e.name in self.requests
                                   and (e.when is None or e.when(kb))]
            react(task, kb, u, own)
            if step is not None:
                step["event_acts"] = [e[2] for e in own[start:] if e[0] == "user" and e[2]]
                step["after"] = kb[self.var]

        def on_focus(task, kb, u):
            off0 = env._off if self.fitted else 0
            pending = kb[self.var] != self.none
            g_off = self.fitted and (env._declared_step or (  # who answers G: the declared rules
                env._fresh and env.g is not None and env._g_evidence is not None
                and env._g_evidence.least(kb, kb, *env._last, task) < env.min_support))
            out = focus(task, kb, u)
            if self.fitted and env._off > off0 and self._step is not None:
                self._step["off"] = True
            if pending and self._step is not None and "g" not in self._step:
                self._step["g"] = ("declared" if g_off or not self.fitted else "fitted",
                                   out != task)
            return out

        env.reset, env.execute, env.react, env.focus = on_reset, on_execute, on_react, on_focus
        if self.fitted and env.user is not None:  # what the fitted user drew, kept or not
            draw = env.user.draw

            def on_draw(*args, **kwargs):
                act = draw(*args, **kwargs)
                if self._step is not None:
                    self._step["drawn"] = env.acts[act] if act else "-"
                return act
            env.user.draw = on_draw
        for task in learner.tasks:
            task.reward = self._rewarded(task.reward, task.name)

    def _rewarded(self, reward, name: str):
        def wrapped(a, same, outcome, kb):
            step = self._step
            if step is not None and step["same"] is None:
                step["same"] = bool(same)
            r = reward(a, same, outcome, kb)
            if r and self.dialogues:  # each task's own reward: penalty, ending, rule bonus
                key = (name, "penalty" if r < 0 else "end" if outcome else "rule")
                parts = self.dialogues[-1].setdefault("rewards", Counter())
                parts[key] += r
            return r
        return wrapped

    def end(self, episode) -> None:
        """The dialogue just run ended: its figures."""
        d = self.dialogues[-1]
        d["reward"], d["length"] = float(episode.reward), int(episode.steps)
        self._step = None

    # ------------------------------------------------------------------ per dialogue
    def summary(self, d: dict) -> dict:
        events: Counter = Counter()
        ends: Counter = Counter()
        spans: list[int] = []
        pending_turns = same = off = 0
        open_at = None
        for t, s in enumerate(d["steps"]):
            same += bool(s["same"])
            off += s["off"]
            pending_turns += s["wants"] != self.none
            if s["wants"] != self.none and open_at is None:
                open_at = t
            said = s["acts"] + s["event_acts"]
            asked = False
            for i, act in enumerate(said):
                if act == self.insist:
                    events["insist"] += 1
                elif i < len(s["acts"]) and act in s["answers"]:
                    continue  # the act's own answer
                elif act in self.event_of:
                    events[_label(self.event_of[act])] += 1
                    if self.event_of[act] in self.requests:
                        asked = True
                        by = "fitted" if i < len(s["acts"]) and not s["declared"] else "declared"
                        events[f"request by {by}"] += 1
            chance = bool(s.get("chances")) or asked
            events["chances"] += chance
            who = "declared" if s["declared"] or not self.fitted else "fitted"
            events[f"chances {who}"] += chance
            events[f"asked {who}"] += chance and asked
            events[f"in {s.get('task', '?')}"] += 1
            after = s.get("after", s["wants"])
            if s["wants"] != self.none and after == self.none:
                how = "given up" if any(self.event_of.get(a) == "give up" for a in said) \
                    else "met"
                ends[how] += 1
                events["request met"] += how == "met"
                spans.append(t + 1 - open_at)
                open_at = None
            elif s["wants"] != self.none and after != s["wants"]:
                ends["replaced"] += 1
                spans.append(t + 1 - open_at)
                open_at = t + 1
        if open_at is not None or (d["steps"] and d["steps"][-1].get("after", self.none)
                                   != self.none):
            ends["dialogue over"] += 1
            spans.append(len(d["steps"]) - (open_at or 0))
        n = max(1, len(d["steps"]))
        return {"reward": d["reward"], "length": d["length"], "same": same,
                "pending": pending_turns, "off": off / n, "events": events, "ends": ends,
                "spans": spans}


def _label(name: str) -> str:
    """An event's name as a column: the requests together, the others as named."""
    return name if name in EVENTS else "request" if name not in ("stop",) else "stop"


def _q(values) -> str:
    if not len(values):
        return "-"
    v = np.asarray(values, dtype=float)
    q10, q50, q90 = np.quantile(v, [0.1, 0.5, 0.9])
    return f"{v.mean():7.1f} [{q10:6.0f} {q50:5.0f} {q90:5.0f}]"


def dialogue_table(title: str, recorder: Recorder) -> None:
    rows = defaultdict(list)
    for d in recorder.dialogues:
        s = recorder.summary(d)
        rows[d["group"]].append(s)
        rows["all"].append(s)
    print(f"\n{title}: per dialogue, mean [10 % 50 % 90 %]")
    print(f"{'group':>10} {'n':>4} {'reward':>28} {'length':>28} {'same-state':>28} "
          f"{'pending turns':>28} {'off':>6}")
    for group in sorted(rows, key=lambda g: (g == "all", g)):
        r = rows[group]
        print(f"{group:>10} {len(r):>4} {_q([x['reward'] for x in r]):>28} "
              f"{_q([x['length'] for x in r]):>28} {_q([x['same'] for x in r]):>28} "
              f"{_q([x['pending'] for x in r]):>28} "
              f"{100 * np.mean([x['off'] for x in r]):5.1f}%")
    cols = ("request", "stop", "resume", "insist", "give up", "request met")
    print(f"{'group':>10} " + " ".join(f"{c:>12}" for c in cols) + "   ends per dialogue: "
          + ", ".join(ENDS) + "   pending spell length mean [10 50 90]")
    for group in sorted(rows, key=lambda g: (g == "all", g)):
        r = rows[group]
        ev = " ".join(f"{np.mean([x['events'][c] for x in r]):12.2f}" for c in cols)
        ends = ", ".join(f"{np.mean([x['ends'][e] for x in r]):.2f}" for e in ENDS)
        spans = [s for x in r for s in x["spans"]]
        print(f"{group:>10} {ev}   {ends}   {_q(spans)}")
    tasks = sorted({k for r in rows.values() for x in r for k in x["events"]
                    if k.startswith("in ")})
    print("  a request's chances: steps after which a request event's `when` holds (or that "
          "said one); per chance, its rate, on the fitted and on the declared steps")
    print(f"{'group':>10} {'chances':>9} {'requests':>9} {'per chance':>10} "
          f"{'fitted: n':>10} {'rate':>6} {'declared: n':>12} {'rate':>6} "
          + " ".join(f"{t:>12}" for t in tasks))

    def rate(a, b):
        return f"{a / b:6.3f}" if b else "     -"
    for group in sorted(rows, key=lambda g: (g == "all", g)):
        r = rows[group]
        m = {k: np.mean([x["events"][k] for x in r]) for k in
             ("chances", "request", "chances fitted", "asked fitted", "chances declared",
              "asked declared", *tasks)}
        print(f"{group:>10} {m['chances']:9.2f} {m['request']:9.2f} "
              f"{rate(m['request'], m['chances']):>10} {m['chances fitted']:10.2f} "
              f"{rate(m['asked fitted'], m['chances fitted'])} {m['chances declared']:12.2f} "
              f"{rate(m['asked declared'], m['chances declared'])} "
              + " ".join(f"{m[t]:12.1f}" for t in tasks))


def insisting_table(title: str, recorder: Recorder) -> None:
    """The steps that start with the insisting rule holding: who answered, and what."""
    request_acts = {a for a, n in recorder.event_of.items() if n not in ("give up", "resume")}
    rows: dict[str, Counter] = defaultdict(Counter)
    memory_holds: dict[str, Counter] = defaultdict(Counter)
    for d in recorder.dialogues:
        for s in d["steps"]:
            if not s["insisting"]:
                continue
            who = "declared" if s["declared"] or not recorder.fitted else "fitted"
            acts = s["acts"]
            what = ("insist" if recorder.insist in acts else
                    "request again" if any(a in request_acts for a in acts) else
                    "give up" if any(recorder.event_of.get(a) == "give up" for a in acts) else
                    "silent" if not acts else "as if heard")
            gave_up = any(recorder.event_of.get(a) == "give up" for a in s["event_acts"])
            for key in (d["group"], "all"):
                rows[key][who, what] += 1
                rows[key][who, "then gives up"] += gave_up
                rows[key]["steps"] += 1
                if recorder.fitted:
                    holds = s["memory"] in request_acts
                    memory_holds[key][who, holds] += 1
    print(f"\n{title}: steps that start with a request not followed (insisting rule holds)")
    whats = ("insist", "request again", "give up", "as if heard", "silent", "then gives up")
    print(f"{'group':>10} {'steps':>6} {'who':>9} " + " ".join(f"{w:>13}" for w in whats)
          + ("   memory holds the request" if recorder.fitted else ""))
    for group in sorted(rows, key=lambda g: (g == "all", g)):
        c = rows[group]
        for who in ("fitted", "declared"):
            n = sum(v for (w, what), v in ((k, v) for k, v in c.items() if k != "steps")
                    if w == who and what != "then gives up")
            if not n:
                continue
            cells = " ".join(f"{c[who, w]:>6} {100 * c[who, w] / n:5.1f}%" for w in whats)
            mem = ""
            if recorder.fitted:
                h = memory_holds[group]
                mem = f"   {h[who, True]} of {h[who, True] + h[who, False]}"
            print(f"{group:>10} {c['steps']:>6} {who:>9} {cells}{mem}")


def fitted_acts_table(title: str, recorder: Recorder, top: int = 8) -> None:
    """On the support, while a request is not followed: the fitted acts, per system act, and
    the corpus turns of the context (the evidence)."""
    seen: Counter = Counter()
    evidence: dict = defaultdict(list)
    for d in recorder.dialogues:
        for s in d["steps"]:
            if s["insisting"] and not s["declared"]:
                act = s["acts"][0] if s["acts"] else "-"
                key = (s["action"], s["memory"] or "-", act)
                seen[key] += 1
                evidence[key].append(s["evidence"])
    print(f"\n{title}: fitted answers while a request is not followed (most common)")
    for (action, memory, act), n in seen.most_common(top):
        print(f"  {n:>5}  a_sys {action:<44} memory {memory:<26} -> {act:<26} "
              f"evidence {int(np.median(evidence[action, memory, act]))}")


def chances_table(title: str, recorder: Recorder, top: int = 10) -> None:
    """A request's chances on the fitted steps, per system act: how many, and the share that
    said a request (the fitted user model's rate there)."""
    n: Counter = Counter()
    asked: Counter = Counter()
    for d in recorder.dialogues:
        for s in d["steps"]:
            if s["declared"]:
                continue
            said = [a for a in s["acts"] + s["event_acts"]
                    if recorder.event_of.get(a) in recorder.requests]
            if s.get("chances") or said:
                key = (s["action"], s.get("task", "?"))
                n[key] += 1
                asked[key] += bool(said)
    print(f"\n{title}: a request's chances on the {'fitted' if recorder.fitted else 'source'}"
          " world's steps (the declared steps left out), per system act")
    for (action, task), c in n.most_common(top):
        print(f"  {c:>6} {action:<62} in {task:<10} requests {asked[action, task]:>4} "
              f"({asked[action, task] / c:.3f})")


def undone_table(title: str, recorder: Recorder, top: int = 14) -> None:
    """Per act the fitted user drew on the support: how often T's evidence then lacked and the
    step was undone (the declared step instead, whose person says what it says)."""
    drawn: Counter = Counter()
    undone: Counter = Counter()
    for d in recorder.dialogues:
        for s in d["steps"]:
            if "drawn" in s:
                drawn[s["drawn"]] += 1
                undone[s["drawn"]] += s["declared"]
    total = sum(drawn.values())
    print(f"\n{title}: acts the fitted user drew on the support ({total}), and the share of "
          f"them undone because T's evidence lacked (all: {sum(undone.values()) / total:.2f})")
    for act, n in drawn.most_common(top):
        print(f"  {act:<34} drawn {n:6d}  undone {undone[act]:6d} ({undone[act] / n:.2f})")


def focus_table(title: str, recorder: Recorder) -> None:
    """Flexible control: G's answers while a request is pending, by who gave them (the fitted
    G, or the declared rules: off the support, or in the source world the wizard's)."""
    c: Counter = Counter()
    for d in recorder.dialogues:
        for s in d["steps"]:
            if "g" in s:
                c[s["g"]] += 1
    if not c:
        return
    print(f"\n{title}: G while a request is pending (moved = the focus changed)")
    for who in ("fitted", "declared"):
        n = c[who, True] + c[who, False]
        if n:
            print(f"  {who:>9}: {n:6d} steps, moved {c[who, True]:6d} ({c[who, True] / n:.2f})")


def run(recorder: Recorder, learner, dialogues: int, group=None) -> None:
    for n in range(dialogues):
        if group is not None:
            recorder.group = group(n)
        ep = learner.run_episode(0.0, learn=False)
        recorder.end(ep)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("domain", nargs="?", default=str(ROOT / "domains/quiz.yaml"))
    ap.add_argument("--population", default=str(ROOT / "domains/quiz/population.yaml"))
    ap.add_argument("--dialogues", type=int, default=300)
    ap.add_argument("--budget", type=int, default=None)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--train-seed", type=int, default=1)
    ap.add_argument("--pending", default="wants", help="the person's hidden request variable")
    ap.add_argument("--none", default="none", help="... its value when nothing is pending")
    ap.add_argument("--controls", default="strict,flexible")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    args = ap.parse_args(argv)
    domain = load_domain(args.domain, overrides=args.overrides)
    population = read_population(args.population)
    fitted = read_fitted(domain)
    budget = args.budget if args.budget is not None else domain.learning.episodes
    print(f"{domain.name}: models {domain.models.output} (user {domain.models.user}, "
          f"fallback {domain.models.fallback}); budget {budget}, {args.dialogues} dialogues "
          f"per world, seed {args.seed}, training seed {args.train_seed}")
    for control in args.controls.split(","):
        t0 = time.time()
        result = train(domain, TrainConfig(control=control, world="learnt", episodes=budget,
                                           seed=args.train_seed), fitted=fitted,
                       record_every=max(1, budget))
        setup = _copier(result.learner)
        # the fitted world
        learner, _ = make_learner(domain, control, np.random.default_rng(args.seed),
                                  world="learnt", fitted=fitted, reference=True)
        setup(learner)
        fit_rec = Recorder(learner, domain, args.pending, args.none)
        run(fit_rec, learner, args.dialogues)
        # the source world: one learner per (person, control), as experiment.ladder does
        rng = np.random.default_rng(args.seed)
        learners: dict = {}
        src_dialogues: list[dict] = []
        src_rec = None
        for n in range(args.dialogues):
            person, scheduled = population.schedule(n)
            control_n = scheduled if control == "flexible" else control
            key = (person, control_n)
            if key not in learners:
                world = population.world(person, domain, args.overrides)
                lrn, _ = make_learner(world, control_n, rng, world="declared", reference=True)
                setup(lrn)
                learners[key] = (lrn, Recorder(lrn, world, args.pending, args.none))
            lrn, rec = learners[key]
            rec.group = person
            lrn.reseed(rng)
            rec.end(lrn.run_episode(0.0, learn=False))
            src_dialogues.append(rec.dialogues[-1])
            src_rec = rec
        merged = src_rec
        merged.dialogues = src_dialogues
        name = f"{control}-full"
        print(f"\n=== {name} ({time.time() - t0:.0f} s) ===")
        dialogue_table(f"{name}, source world", merged)
        dialogue_table(f"{name}, fitted world", fit_rec)
        insisting_table(f"{name}, source world", merged)
        insisting_table(f"{name}, fitted world", fit_rec)
        fitted_acts_table(f"{name}, fitted world", fit_rec)
        chances_table(f"{name}, source world", merged)
        chances_table(f"{name}, fitted world", fit_rec)
        undone_table(f"{name}, fitted world", fit_rec)
        focus_table(f"{name}, source world", merged)
        focus_table(f"{name}, fitted world", fit_rec)
        for by in ("cause", "wants"):
            spell_table(f"{name}, source world", merged, by)
            spell_table(f"{name}, fitted world", fit_rec, by)
        kept_table(f"{name}, fitted world", fit_rec)
        why_table(f"{name}, fitted world", fit_rec)
        reward_table(f"{name}, source world", merged)
        reward_table(f"{name}, fitted world", fit_rec)
        actions_table(name, merged, fit_rec)
    return 0


if __name__ == "__main__":
    sys.exit(main())
