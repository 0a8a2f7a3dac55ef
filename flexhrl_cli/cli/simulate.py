"""flexhrl simulate DOMAIN [--policy FILE] [--control ...] [--dialogues N] [--seed S]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import Control, Layout, PolicyWorldOption, WorldSetOption, guarded


@guarded
def simulate(
    domain: Annotated[Path, typer.Argument(help="Domain YAML file, e.g. domains/taxi.yaml.")],
    policy: Annotated[Optional[Path], typer.Option(help="A policy.npz written by 'flexhrl "
                                                   "train' \\[default: train one now].")] = None,
    control: Annotated[Optional[Control], typer.Option(help="Control to run under "
                                                       "\\[default: the policy's].")] = None,
    dialogues: Annotated[int, typer.Option(min=1, help="Dialogues to simulate.")] = 100,
    show: Annotated[int, typer.Option(min=0, help="How many dialogues to print in full.")] = 1,
    only_flexible: Annotated[bool, typer.Option("--only-flexible", help="Print only dialogues "
                                                "with a flexible transition.")] = False,
    summary_only: Annotated[bool, typer.Option("--summary-only", help="Print the summary "
                                               "alone.")] = False,
    seed: Annotated[int, typer.Option(help="Seed of the simulated users.")] = 0,
    world: PolicyWorldOption = None,
    layout: Annotated[Optional[Layout], typer.Option(help="state: Table III (subtask, state, "
                                                     "action); conversation: Table V (agent, "
                                                     "dialogue act, utterance) \\[default: the "
                                                     "domain's].")] = None,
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
