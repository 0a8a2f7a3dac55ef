"""flexhrl fidelity DOMAIN --policy P [--policy Q ...] [--wizard] [--dialogues N] [--seed S]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import Control, WorldSetOption, guarded


@guarded
def fidelity(
    domain: Annotated[Path, typer.Argument(help="Domain YAML file with a 'models:' section, "
                                                "e.g. domains/quiz.yaml.")],
    policy: Annotated[Optional[list[Path]], typer.Option(
        help="A policy.npz written by 'flexhrl train' (repeatable).")] = None,
    wizard: Annotated[Optional[float], typer.Option(
        help="Also run the corpus's scripted wizard, with this randomness (e.g. 0.3).")] = None,
    dialogues: Annotated[int, typer.Option(min=1, help="Greedy dialogues per world.")] = 300,
    seed: Annotated[int, typer.Option(help="Seed of the simulated users.")] = 1,
    control: Annotated[Optional[Control], typer.Option(help="Control to run under "
                                                       "\\[default: the policy's].")] = None,
    population: Annotated[Optional[Path], typer.Option(
        metavar="FILE", help="Also run each policy in the declared world made the way the corpus "
        "was (its people and wizard: a flexhrl-population file, e.g. "
        "domains/quiz/population.yaml): the world the fitted one models.")] = None,
    json_: Annotated[Optional[Path], typer.Option("--json", help="Also write the figures to "
                                                  "this JSON file.")] = None,
    set_: WorldSetOption = None,
) -> None:
    """Run the same policies in the fitted (learnt) and the declared world, side by side."""
    from ..errors import UsageError
    from ..experiment.fidelity import fidelity as run
    from ..writers.files import write_json_atomic
    from ..experiment.policy import read_policy_info
    from ..experiment.population import read_population
    from ..experiment.runs import ensure_models
    from rich.markup import escape

    from ..render.console import err, out
    from ..render.models import fidelity_table, not_in_corpus_lines
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    if not policy and wizard is None:
        raise UsageError("nothing to run", where="--policy",
                         expected="one or more --policy FILE, or --wizard RANDOMNESS")
    if spec.models is None:
        raise UsageError("the domain has no learnt world", where=str(domain),
                         expected="a domain with a 'models:' section")
    for path in policy or []:
        read_policy_info(path)  # a missing or damaged file: one line, before any fitting
    people = read_population(population) if population is not None else None
    ensure_models(spec, progress=lambda text: err.print(f"[cyan]{text}[/]"))
    rows = run(spec, list(policy or []), count=dialogues, seed=seed, wizard_randomness=wizard,
               control=control.value if control else None, population=people,
               overrides=set_ or ())
    out.print(fidelity_table(rows, f"{spec.name}: learnt vs declared world, {dialogues} greedy "
                                   f"dialogues each, seed {seed}"))
    if set_:
        out.print(escape(f"every world here with --set {', '.join(set_)}"))
    for line in not_in_corpus_lines(rows):
        err.print(f"[yellow]note:[/] {escape(line)}")
    if json_ is not None:
        write_json_atomic(json_, {"domain": spec.name, "dialogues": dialogues, "seed": seed,
                                  "set": list(set_ or []), "rows": [r.as_dict() for r in rows]})
