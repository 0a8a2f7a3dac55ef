"""Generate the synthetic example dialogues of the quiz robot (domains/quiz/corpus.jsonl).

The paper fitted its user simulation and its transition functions T and G to 21 Wizard-of-Oz
dialogues (about 900 user turns) that are not public.  This script makes a corpus in their role,
in the format of docs/corpus-format.md, so that the fitting code has data to work on, and anyone
can regenerate it or replace it with real dialogues.  It is SYNTHETIC: made by flexhrl itself on
the declared quiz world (domains/quiz.yaml), with

* a scripted wizard: in each subtask it takes the first available action in the subtask's
  declared order, and with probability --wizard-randomness any available action.  At each turn
  it follows a pending request of the person (a role switch, a stop) with probability --follow
  (the declared G rules under flexible control); one dialogue in three comes from a wizard who
  never follows one (strict control), so that the corpus shows what people do when ignored;
* simulated people of varied initiative, taking turns dialogue by dialogue: "follower" (almost
  never takes the initiative), "average" (the domain's probabilities), "switcher" (switches roles
  often, at any point) and "quitter" (stops often, and often resumes);
* simulated speech recognition of the person's dialogue acts, as the domain declares it
  (``models.recognition``): the value of a response is distorted at its family's error rate
  (a wrong yes/no, role or choice), confidence from Beta(6,2) when right and Beta(2,6) when
  wrong;
* the system's own counters (``models.logged``: questions asked and answered right this round,
  rounds played) logged with the observed state, as a robot's log would have them.

Usage (from the repository root):

    python domains/quiz/make_corpus.py                  # writes domains/quiz/corpus.jsonl
    python domains/quiz/make_corpus.py --dialogues 30 --seed 7 --out /tmp/corpus.jsonl

docs/corpus-format.md ("The bundled corpus") describes the design.

The same arguments give the same file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from flexhrl_cli.experiment.grid_corpus import make_corpus
from flexhrl_cli.experiment.population import read_population
from flexhrl_cli.models.recording import write_generated
from flexhrl_cli.domain import load_domain

HERE = Path(__file__).resolve().parent
DOMAIN = HERE.parent / "quiz.yaml"

# the people and the wizard: population.yaml (flexhrl fidelity --population reads it too)
POPULATION = read_population(HERE / "population.yaml")


def generate(dialogues: int, seed: int, error_rate: float, randomness: float,
             follow: float = POPULATION.follow) -> tuple[dict, list]:
    return make_corpus(
        lambda overrides: load_domain(DOMAIN, overrides=list(overrides)), POPULATION,
        dialogues=dialogues, seed=seed, error_rate=error_rate, randomness=randomness,
        follow=follow,
        description="Synthetic Wizard-of-Oz-style quiz dialogues: a scripted wizard and "
                    "simulated people of varied initiative on the declared quiz world (see "
                    "domains/quiz/make_corpus.py).",
        generator=f"domains/quiz/make_corpus.py --dialogues {dialogues} --seed {seed} "
                  f"--error-rate {error_rate} --wizard-randomness {randomness} "
                  f"--follow {follow}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dialogues", type=int, default=60, help="dialogues to generate")
    parser.add_argument("--seed", type=int, default=2014, help="seed of the one generator")
    parser.add_argument("--error-rate", type=float, default=0.2,
                        help="speech recognition errors in the values of user responses")
    parser.add_argument("--wizard-randomness", type=float, default=0.3,
                        help="how often the wizard picks any available action")
    parser.add_argument("--follow", type=float, default=POPULATION.follow,
                        help="per turn, how likely a following wizard meets a pending request")
    parser.add_argument("--out", type=Path, default=HERE / "corpus.jsonl", help="output file")
    args = parser.parse_args(argv)
    return write_generated(args.out, lambda: generate(args.dialogues, args.seed, args.error_rate,
                                                      args.wizard_randomness, args.follow),
                           load_domain(DOMAIN))


if __name__ == "__main__":
    sys.exit(main())
