"""Generate the synthetic example dialogues of the interactive taxi (domains/taxi/corpus.jsonl).

The paper trained the taxi in its declared world only; there are no taxi dialogues to fit a
world to.  This script makes a small corpus in the format of docs/corpus-format.md, so that the
taxi, like the quiz, has a learnt world (``flexhrl fit domains/taxi.yaml``, ``--world learnt``).
It is SYNTHETIC: made by flexhrl itself on the declared taxi world (domains/taxi.yaml), with

* a scripted driver (the wizard): at the root it greets first, then takes the first available
  subtask in the order get, where, put, pay, bye; it drives to the passenger and then to the
  destination it acknowledged, by a move that brings the taxi closer (a random one of two
  when both axes are off), and picks up or puts down on arrival; in the spoken sub-dialogues
  (where, pay) it takes the first available action in the subtask's declared order (ask,
  confirm, reject, acknowledge). With probability --wizard-randomness it takes any available
  action instead, in every subtask (a wrong turn, an unconfirmed destination, ...);
* simulated passengers, taking turns dialogue by dialogue: "steady" (never changes their mind),
  "average" (the domain's 0.08 per step while driven) and "fickle" (0.2 per step);
* the domain's own recognition, as declared: the destination is heard right at 80 %, the fare
  understood at 80 %, with the declared confidence levels (confScore).  The recognised act is
  therefore the act (``models.recognition.error_rate: 0``): what went wrong is in the state;
* an annotated log: the hidden state (``models.logged``: where the passenger really wants to
  go, what the recogniser heard, whether the fare was understood, whether they changed their
  mind) is logged with the observed state, as an annotator of a recorded ride would have it.

Every dialogue is run under flexible control: the taxi's one G rule (a change of destination
while driving goes to ``where``) is followed, as a driver would.

Usage (from the repository root):

    python domains/taxi/make_corpus.py                  # writes domains/taxi/corpus.jsonl
    python domains/taxi/make_corpus.py --dialogues 12 --seed 7 --out /tmp/corpus.jsonl

docs/corpus-format.md ("The bundled taxi corpus") describes the design.

The same arguments give the same file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from flexhrl_cli.domain import load_domain
from flexhrl_cli.models.recording import (Recognition, record_dialogue, user_acts,
                                          write_generated)
from flexhrl_cli.experiment.train import make_learner
from flexhrl_cli.models.corpus import corpus_variables

HERE = Path(__file__).resolve().parent
DOMAIN = HERE.parent / "taxi.yaml"

# --set overrides per kind of passenger (events.0 is the change of destination)
PERSONAS = {
    "steady": ["events.0.probability=0.0"],
    "average": [],
    "fickle": ["events.0.probability=0.2"],
}
ROOT_ORDER = ("hello", "get", "where", "put", "pay", "bye")


def driver(domain, learner, randomness: float):
    """The scripted driver: a policy ``(task, available, kb, u) -> action index``."""
    names = [v.name for v in domain.variables]
    values = {v.name: v.values for v in domain.variables}
    taxi, passenger, dest = (names.index(n) for n in ("taxiLoc", "passengerLoc", "passengerDest"))
    landmark = dict(dict(domain.maps)["landmark"])
    tasks = [(t.name, list(t.actions)) for t in learner.tasks]

    def at(kb, place: str) -> bool:
        return values["taxiLoc"][kb[taxi]] == landmark[place]

    def choose(m, available, kb, u):
        if u() < randomness:
            return available[int(u() * len(available))]
        name, actions = tasks[m]
        named = {actions[a]: a for a in available}
        if name == "root":
            return next(named[a] for a in ROOT_ORDER + tuple(named) if a in named)
        if name in ("get", "put"):
            place = values["passengerLoc" if name == "get" else "passengerDest"][
                kb[passenger if name == "get" else dest]]
            final = "pickup" if name == "get" else "putdown"
            if final in named and at(kb, place):
                return named[final]
            return named.get(f"nav({place})", available[0])
        if name.startswith("nav("):
            x, y = (int(c) for c in values["taxiLoc"][kb[taxi]].split(","))
            tx, ty = (int(c) for c in landmark[name[4:-1]].split(","))
            moves = [m for m, need in (("east", tx > x), ("west", tx < x), ("north", ty > y),
                                       ("south", ty < y)) if need and m in named]
            if moves:
                return named[moves[int(u() * len(moves))]]
        return available[0]  # where, pay: the declared order (ask, confirm, reject, acknowledge)
    return choose


def generate(dialogues: int, seed: int, randomness: float) -> tuple[dict, list]:
    rng = np.random.default_rng(seed)
    personas = list(PERSONAS)
    worlds = {}
    turns: list[dict] = []
    base = load_domain(DOMAIN)
    for n in range(dialogues):
        persona = personas[n % len(personas)]
        if persona not in worlds:
            domain = load_domain(DOMAIN, overrides=PERSONAS[persona])
            learner, _ = make_learner(domain, "flexible", rng, world="declared")
            learner.policy = driver(domain, learner, randomness)
            assert domain.models is not None
            recognition = Recognition(user_acts(domain), ("1.0",), domain.models.families)
            worlds[persona] = (domain, learner, recognition)
        domain, learner, recognition = worlds[persona]
        learner.reseed(rng)  # one generator for the whole corpus
        turns.extend(record_dialogue(learner, domain, f"d{n + 1:03d}-{persona}", recognition))
    header = {"format": "flexhrl-corpus", "version": 1, "domain": base.name, "synthetic": True,
              "description": "Synthetic taxi rides: a scripted driver and simulated passengers "
                             "who may change their destination, on the declared taxi world, "
                             "with an annotated log of the hidden state (see "
                             "domains/taxi/make_corpus.py).",
              "generator": f"domains/taxi/make_corpus.py --dialogues {dialogues} --seed {seed} "
                           f"--wizard-randomness {randomness}",
              "seed": seed, "variables": list(corpus_variables(base))}
    return header, turns


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dialogues", type=int, default=10, help="dialogues to generate")
    parser.add_argument("--seed", type=int, default=2014, help="seed of the one generator")
    parser.add_argument("--wizard-randomness", type=float, default=0.05,
                        help="how often the driver takes any available action")
    parser.add_argument("--out", type=Path, default=HERE / "corpus.jsonl", help="output file")
    args = parser.parse_args(argv)
    return write_generated(args.out, lambda: generate(args.dialogues, args.seed,
                                                      args.wizard_randomness), load_domain(DOMAIN))


if __name__ == "__main__":
    sys.exit(main())
