"""flexhrl fidelity DOMAIN --policy P [--policy Q ...] [--wizard] [--dialogues N] [--seed S]
flexhrl fidelity DOMAIN --ladder --population FILE [--budget N] [--dialogues N] [--seed S]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import (POLICY_HELP, ControlOptional, ModelsDomainArgument, WorldSetOption,
                     guarded, real, seed_option, whole)
from ..readers import values

# the ladder ranks policies, so the source world must tell them apart: at 300 dialogues it
# could not (docs/user-model-selection.md, "the ladder on fresh seeds")
DIALOGUES, LADDER_DIALOGUES = 300, 3000
DialoguesOption = Annotated[Optional[int], typer.Option(
    "--dialogues", metavar="N", parser=whole("--dialogues", values.DIALOGUES),
    help=f"Greedy dialogues per world \\[default: {DIALOGUES}; {LADDER_DIALOGUES:,} with "
         "--ladder].")]
SeedOption = seed_option("Seed of the simulated users.")


@guarded
def fidelity(
    domain: ModelsDomainArgument,
    policy: Annotated[Optional[list[Path]], typer.Option(
        metavar="POLICY", help=POLICY_HELP + " Repeatable.")] = None,
    wizard: Annotated[Optional[float], typer.Option(
        "--wizard", metavar="RANDOMNESS", parser=real("--wizard", values.PROBABILITY),
        help="Also run the corpus's scripted wizard, with this randomness from 0 to 1 "
             "(e.g. 0.3).")] = None,
    dialogues: DialoguesOption = None,
    seed: SeedOption = 1,
    control: ControlOptional = None,
    population: Annotated[Optional[Path], typer.Option(
        metavar="FILE", help="Also run each policy in the declared world made the way the corpus "
        "was (its people and wizard: a flexhrl-population file, e.g. "
        "domains/quiz/population.yaml): the world the fitted one models.")] = None,
    ladder: Annotated[bool, typer.Option(
        "--ladder", help="Run the fixed ladder instead (random, the corpus's wizard, strict and "
        "flexible trained in the fitted world for 5 dialogues and the full budget), in the "
        "fitted and the source world (--population): rank correlation, best policy, verdict.")
    ] = False,
    budget: Annotated[Optional[int], typer.Option(
        min=1, help="--ladder: training dialogues of the full-budget policies "
                    "\\[default: the domain's learning.episodes].")] = None,
    json_: Annotated[Optional[Path], typer.Option(
        "--json", metavar="FILE", help="Also write the figures to this JSON file.")] = None,
    plot: Annotated[Optional[Path], typer.Option(
        "--plot", metavar="FILE", help="--ladder: also draw each policy's source-world against "
        "fitted-world reward, with intervals, to this .png, .svg or .pdf.")] = None,
    set_: WorldSetOption = None,
) -> None:
    """Run the same policies in the fitted (learnt) and the declared world, side by side."""
    from ..errors import UsageError
    from ..readers import not_an_input
    from ..experiment.fidelity import fidelity as run
    from ..writers.files import write_json_atomic
    from ..experiment.policy import read_policy_info
    from ..experiment.population import read_population
    from ..experiment.runs import ensure_models

    from ..render.console import err, escape, out
    from ..render.models import fidelity_table, not_in_corpus_lines
    from ..domain import load_domain

    if plot is not None:
        _check_plot(plot, ladder)
    spec = load_domain(domain, overrides=set_ or ())
    if ladder:
        _ladder(spec, domain, population, dialogues or LADDER_DIALOGUES, seed, budget, json_,
                set_ or (), plot)
        return
    dialogues = dialogues or DIALOGUES
    if not policy and wizard is None:
        raise UsageError("nothing to run", where="--policy",
                         expected="one or more --policy FILE, or --wizard RANDOMNESS")
    if spec.models is None:
        raise UsageError("the domain has no learnt world", where=str(domain),
                         expected="a domain with a 'models:' section")
    for path in policy or []:
        read_policy_info(path)  # a missing or damaged file: one line, before any fitting
    people = read_population(population) if population is not None else None
    if json_ is not None:
        not_an_input(json_, "--json")  # the figures never replace an input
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
    for row in rows:
        if row.support and row.support[0]:
            err.print(f"[yellow]note:[/] {escape(row.label)}: {row.support[1] / row.support[0]:.1%}"
                      f" of its {row.support[0]:,} learnt-world steps were off the corpus's "
                      f"support (the declared world's step ran)")
    if json_ is not None:
        write_json_atomic(json_, {"domain": spec.name, "dialogues": dialogues, "seed": seed,
                                  "set": list(set_ or []), "rows": [r.as_dict() for r in rows]})


def _check_plot(plot: Path, ladder: bool) -> None:
    """--plot: only with --ladder, and a figure's suffix."""
    from ..errors import UsageError
    from ..render.figures import FORMATS

    if not ladder:
        raise UsageError("--plot draws the ladder", where="--plot", expected="--ladder with it")
    if plot.suffix.lower().lstrip(".") not in FORMATS:
        raise UsageError("unknown figure format", where="--plot", found=plot.name,
                         expected="a file name ending in .png, .svg or .pdf")


def _ladder(spec, domain: Path, population: Optional[Path], dialogues: int, seed: int,
            budget: Optional[int], json_: Optional[Path], overrides,
            plot: Optional[Path] = None) -> None:
    """``fidelity --ladder``: experiment.ladder.run_ladder, as a table and its figures."""
    from ..errors import UsageError
    from ..experiment.ladder import GAP_LIMIT, RHO_TARGET, run_ladder
    from ..experiment.population import read_population
    from ..experiment.runs import ensure_models
    from ..readers import not_an_input
    from ..render.console import err, out
    from ..render.models import ladder_lines, ladder_table
    from ..writers.files import write_json_atomic

    if spec.models is None:
        raise UsageError("the domain has no learnt world", where=str(domain),
                         expected="a domain with a 'models:' section")
    if population is None:
        raise UsageError("the ladder needs the source world", where="--population",
                         expected="--population FILE, the world the corpus was made in")
    people = read_population(population)
    for path, option in ((json_, "--json"), (plot, "--plot")):
        if path is not None:
            not_an_input(path, option)  # the figures never replace an input
    ensure_models(spec, progress=lambda text: err.print(f"[cyan]{text}[/]"))
    result = run_ladder(spec, people, dialogues=dialogues, seed=seed, budget=budget,
                        overrides=overrides,
                        progress=lambda text: err.print(f"[cyan]{text}[/]"))
    out.print(ladder_table(result, f"{spec.name}: the ladder, {dialogues} greedy dialogues per "
                                   f"policy and world, seed {seed}, full budget "
                                   f"{result['settings']['budget']}, support min_count "
                                   f"{spec.models.min_support}"))
    for line in ladder_lines(result, GAP_LIMIT, RHO_TARGET):
        out.print(line, markup=False, highlight=False)
    if json_ is not None:
        write_json_atomic(json_, {"domain": spec.name, "ladder": result})
    if plot is not None:
        from ..render.ladder import ladder_figure

        ladder_figure(result, plot, f"{spec.name}: the ladder, {dialogues:,} dialogues per "
                                    f"policy and world, seed {seed}", GAP_LIMIT)
        err.print(f"figure: {plot}")
