"""Does the fallback person's fit recover the rates that made its corpus? (issue 19)

Makes a corpus in the declared world with **one kind of person, the domain's own** (its events at
their declared probabilities, nothing overridden) and a scripted wizard (``--follow``,
``--strict-every``, as ``flexhrl grid`` makes a cell's corpus), then fits the fallback person's
event rates to it exactly as ``flexhrl fit`` does (``models/fallback.py``: the replay, EM, the
Beta prior), pooled, without a latent user model. Every fitted event's true rate is then its
declared probability, so the fit should land within sampling error of it: the script prints per
event the declared and fitted rates, the firings and opportunities the replay counted, and
z = (fitted − declared) / √(p(1 − p)/opportunities), with the user acts the corpus shows.
|z| well above 2 on a large corpus is a bias of the replay, not chance.

Run: python bench/fallback_consistency.py [DOMAIN] [--dialogues N] [--seed S] [--follow F]
[--strict-every K] [--error-rate E] [--set KEY=VALUE ...]. Figures only: nothing is written.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.experiment.grid_corpus import make_corpus  # noqa: E402
from flexhrl_cli.experiment.population import Population  # noqa: E402
from flexhrl_cli.models.corpus_format import Turn  # noqa: E402
from flexhrl_cli.models.fallback import PRIOR_STRENGTH, Replay, fit_rates  # noqa: E402
from flexhrl_cli.world.declared import DeclaredWorld, run_effects  # noqa: E402

TRUTH: dict = {}  # (event name, n-th of that name) -> [opportunities, firings], as made


def counting_react(self, task, kb, u, said):
    """DeclaredWorld.react, the same draws in the same order, counting what truly happened."""
    seen: dict = {}
    for event in self._events[task]:
        nth = seen[event.name] = seen.get(event.name, -1) + 1  # two events may share a name
        if event.when is None or event.when(kb):
            tally = TRUTH.setdefault((event.name, nth), [0, 0])
            tally[0] += 1
            if u() < event.probability:
                tally[1] += 1
                run_effects(event.effects, kb, u, said, self.names, self.index)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("domain", nargs="?", default=str(ROOT / "domains" / "quiz.yaml"))
    ap.add_argument("--dialogues", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--follow", type=float, default=0.5)
    ap.add_argument("--strict-every", type=int, default=3)
    ap.add_argument("--error-rate", type=float, default=0.2)
    ap.add_argument("--randomness", type=float, default=0.3)
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    args = ap.parse_args()
    cache: dict = {}

    def load(extra):
        key = tuple(args.overrides) + tuple(extra)
        if key not in cache:
            cache[key] = load_domain(args.domain, overrides=list(key))
        return cache[key]

    people = Population("(bench: the domain's own person)", (("declared", ()),), args.follow,
                        args.strict_every)
    started = time.perf_counter()
    original, DeclaredWorld.react = DeclaredWorld.react, counting_react
    _, turns = make_corpus(load, people, dialogues=args.dialogues, seed=args.seed,
                                error_rate=args.error_rate, randomness=args.randomness,
                                follow=args.follow, description="bench", generator="bench")
    made = time.perf_counter() - started
    DeclaredWorld.react = original
    domain = load((f"models.recognition.error_rate={args.error_rate}",))
    replay = Replay(domain)
    corpus = [Turn(**{k: t[k] for k in Turn.__dataclass_fields__}) for t in turns]
    started = time.perf_counter()
    fit = fit_rates(replay, corpus)
    acts = Counter(t.user_act for t in corpus)
    print(f"{args.dialogues} dialogues ({len(corpus)} turns; made in {made:.1f} s), follow "
          f"{args.follow:g}, never-following every {args.strict_every}, error rate "
          f"{args.error_rate:g}; fitted in {time.perf_counter() - started:.1f} s, "
          f"{fit['rounds']} EM rounds, {fit['unexplained']} turns unexplained; prior "
          f"{PRIOR_STRENGTH:g} opportunities at the declared rate")
    print(f"{'event':<16} {'declared':>8} {'fitted':>8} {'firings':>9} {'chances':>9} "
          f"{'z':>6} {'true firings':>12} {'true chances':>12}  acts it says (in the corpus)")
    for i in replay.fitted:
        e = replay.events[i]
        p, n = e.declared, fit["opportunities"][i]
        z = (fit["rates"][i] - p) / math.sqrt(p * (1 - p) / n) if n and 0 < p < 1 else math.nan
        said = ", ".join(f"{a} {acts[a]}" for a in sorted(e.acts))
        nth = [x.name for x in replay.events[:i]].count(e.name)
        truth = TRUTH.get((e.name, nth), [0, 0])
        print(f"{e.name:<16} {p:>8.3f} {fit['rates'][i]:>8.4f} {fit['fires'][i]:>9.1f} "
              f"{n:>9.1f} {z:>+6.1f} {truth[1]:>12} {truth[0]:>12}  {said}")


if __name__ == "__main__":
    main()
