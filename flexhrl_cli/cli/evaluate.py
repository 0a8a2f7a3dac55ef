"""flexhrl evaluate DOMAIN --policy P [--world ...] [--dialogues N] [--seed S] [--json]
[--min-success X] [--against Q] [--bootstrap B [--bootstrap-dialogues N] [--jobs J]]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..readers import values
from .common import (POLICY_HELP, DomainArgument, PolicyWorldOption, WorldSetOption,
                     dialogues_option, guarded, real, seed_option, whole)

DialoguesOption = dialogues_option("Greedy dialogues to run.")
SeedOption = seed_option("Seed of the simulated users.")


@guarded
def evaluate(
    domain: DomainArgument,
    policy: Annotated[Path, typer.Option(metavar="POLICY", help=POLICY_HELP)],
    dialogues: DialoguesOption = 200,
    seed: SeedOption = 0,
    json_: Annotated[bool, typer.Option("--json", help="Print the results as JSON.")] = False,
    min_success: Annotated[Optional[float], typer.Option(
        "--min-success", metavar="RATE", parser=real("--min-success", values.PROBABILITY),
        help="Exit with status 1 when the success rate is below this (0 to 1), e.g. in CI.")
    ] = None,
    world: PolicyWorldOption = None,
    set_: WorldSetOption = None,
    bootstrap: Annotated[int, typer.Option(
        "--bootstrap", metavar="B", parser=whole("--bootstrap", values.REFITS),
        help="Learnt world: also refit the models to B resamplings of the corpus (its "
             "dialogues drawn with replacement) and run the policy in each; prints the "
             "reward's corpus interval, what the corpus's chance alone moves it by "
             "(docs/evaluation-format.md). 0: none; B ≥ 2 (20 is a sound choice).")] = 0,
    bootstrap_dialogues: Annotated[int, typer.Option(
        "--bootstrap-dialogues", metavar="N",
        parser=whole("--bootstrap-dialogues", values.DIALOGUES),
        help="Greedy dialogues in each refitted world.")] = 500,
    against: Annotated[Optional[Path], typer.Option(
        "--against", metavar="POLICY",
        help="Another policy.npz of the domain (e.g. the strict one), run as many dialogues "
             "in the same world: prints POLICY's lead over it with its interval and which is "
             "ahead; with --bootstrap both also run in the same refitted worlds, and the "
             "verdict holds the corpus's chance as well as the dialogues'.")] = None,
    jobs: Annotated[Optional[int], typer.Option(
        "--jobs", "-j", metavar="N", parser=whole("--jobs", values.JOBS),
        help="Worker processes for --bootstrap's refitted worlds; the figures do not depend on "
             "it \\[default: all cores].")] = None,
) -> None:
    """Judge a saved policy: success, reward, length and flexible transitions with 95 %
    intervals; exit 1 below --min-success. With --against, which of two policies is ahead."""
    import json
    import os

    from ..experiment.evaluate import evaluate_policy
    from ..render.dialogue import changed_world_line
    from ..render.console import err, escape, out
    from ..render.evaluation import evaluation_table
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    result = evaluate_policy(spec, policy, dialogues=dialogues, seed=seed,
                             world=world.value if world else None, min_success=min_success,
                             progress=lambda text: err.print(f"[cyan]{escape(text)}[/]"),
                             overrides=set_ or (), bootstrap=bootstrap,
                             bootstrap_dialogues=bootstrap_dialogues, against=against,
                             jobs=jobs or os.cpu_count() or 1)
    data = result.as_dict()
    if json_:
        typer.echo(json.dumps(data, indent=2))
    else:
        out.print(evaluation_table(data))
        if result.changes:
            out.print(escape(changed_world_line(result.changes, result.trained_with)))
    if result.passed is False:
        raise typer.Exit(1)
