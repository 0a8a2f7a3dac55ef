"""flexhrl simulate DOMAIN [--policy FILE] [--control ...] [--dialogues N] [--seed S]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..readers import values
from .common import (POLICY_HELP, ControlOptional, DomainArgument, LayoutOption,
                     PolicyWorldOption, WorldSetOption, dialogues_option, guarded, seed_option)

DialoguesOption = dialogues_option("Dialogues to simulate.")
ShowOption = dialogues_option("How many dialogues to print in full.", values.SHOW, "--show")
SeedOption = seed_option("Seed of the simulated users.")


@guarded
def simulate(
    domain: DomainArgument,
    policy: Annotated[Optional[Path], typer.Option(
        metavar="POLICY", help=POLICY_HELP + " \\[default: train one now].")] = None,
    control: ControlOptional = None,
    dialogues: DialoguesOption = 100,
    show: ShowOption = 1,
    only_flexible: Annotated[bool, typer.Option("--only-flexible", help="Print only dialogues "
                                                "with a flexible transition.")] = False,
    summary_only: Annotated[bool, typer.Option("--summary-only", help="Print the summary "
                                               "alone.")] = False,
    seed: SeedOption = 0,
    world: PolicyWorldOption = None,
    layout: LayoutOption = None,
    set_: WorldSetOption = None,
) -> None:
    """Print simulated interactions like the paper's Table III, then a summary."""
    from ..experiment.runs import (check_models_folder, check_world, default_world,
                                   simulate_policy)
    from ..render.console import err, escape, out
    from ..render.dialogue import (changed_world_line, conversation_table, dialogue_table,
                                   summary_table)
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    check_world(spec, world.value if world else None)
    if policy is None:
        if (world.value if world else default_world(spec)) == "learnt":
            check_models_folder(spec)  # its one line before the note below
        chosen_control = control.value if control else "flexible"
        err.print(f"[yellow]no --policy given:[/] training a {escape(chosen_control)} "
                  f"policy first ({spec.learning.episodes} episodes, seed {seed}); pass "
                  "--policy runs/.../policy.npz to use a saved one")
    result = simulate_policy(spec, policy, control.value if control else None, dialogues,
                             seed, record=0 if summary_only else show,
                             only_flexible=only_flexible, world=world.value if world else None,
                             progress=lambda text: err.print(f"[cyan]{text}[/]"),
                             overrides=set_ or ())
    chosen = layout.value if layout is not None else spec.layout
    draw = conversation_table if chosen == "conversation" else dialogue_table
    for i, dialogue in enumerate(result.dialogues, 1):
        out.print(draw(dialogue, i))
    if only_flexible and not result.dialogues and not summary_only:
        out.print("[yellow]no dialogue made a flexible transition[/]")
    out.print(summary_table(result.summary, f"{spec.name}, {result.control} control, "
                                            f"{result.world} world, policy: "
                                            f"{result.policy_label}"))
    if result.changes:
        out.print(escape(changed_world_line(result.changes, result.trained_with)))
