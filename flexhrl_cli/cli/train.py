"""flexhrl train DOMAIN [--control flexible|strict] [--episodes N] [--seed S] [--out DIR]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import Control, SetOption, WorldOption, guarded

LOW_SUCCESS = 0.5  # below this greedy success rate, train says so


@guarded
def train(
    domain: Annotated[Path, typer.Argument(help="Domain YAML file, e.g. domains/taxi.yaml.")],
    control: Annotated[Control, typer.Option(
        help="Non-strict (FlexHSMQ), strict (HSMQ) or a flat learner over all variables (the "
             "baseline).")] = Control.flexible,
    episodes: Annotated[Optional[int], typer.Option(min=1, help="Training dialogues "
                                                    "\\[default: the domain's learning.episodes].")
                        ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the run's random generator.")] = 0,
    out: Annotated[Optional[Path], typer.Option(help="Folder for policy.npz, curve.csv and "
                                                "summary.json \\[default: runs/NAME-CONTROL].")
                   ] = None,
    alpha: Annotated[Optional[float], typer.Option(min=0.0, max=1.0, help="Step size α "
                                                   "\\[default: the domain's].")] = None,
    evaluate: Annotated[int, typer.Option(min=0, help="Greedy dialogues to evaluate the "
                                          "learnt policy on.")] = 200,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    init: Annotated[Optional[Path], typer.Option(
        "--init", metavar="POLICY", help="Continue from this saved policy.npz (policy reuse): "
        "same domain, control and --set overrides; only learning.* may differ (ε schedule, α, "
        "dialogues), e.g. --set learning.epsilon.start=0.2. The rest is refused in one line.")
        ] = None,
    world: WorldOption = None,
    set_: SetOption = None,
) -> None:
    """Learn a policy with (Flex)HSMQ-Learning; write the policy and the learning curve."""
    from ..errors import UsageError
    from ..experiment.runs import train_and_save
    from ..render.console import err
    from ..render.console import out as console
    from ..render.progress import TrainProgress
    from ..render.training import training_summary
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    folder = out if out is not None else Path("runs") / f"{spec.name}-{control.value}"
    if folder.exists() and not folder.is_dir():
        raise UsageError("--out is a file", where=str(folder), expected="a folder")
    progress = None if quiet else TrainProgress(f"{spec.name} {control.value}")
    report = train_and_save(spec, control.value, folder, episodes=episodes, seed=seed,
                            alpha=alpha, evaluate=evaluate, callback=progress,
                            world=world.value if world else None,
                            progress=lambda text: err.print(f"[cyan]{text}[/]"), init=init,
                            overrides=set_ or ())
    console.print(training_summary(report))
    ev = report.evaluation
    if ev is not None and ev.dialogues and ev.success_rate < LOW_SUCCESS:
        err.print(f"[yellow]warning: the greedy policy reaches the goal in only "
                  f"{ev.success_rate:.0%} of {ev.dialogues} dialogues; more --episodes, "
                  f"another --seed or `flexhrl simulate` on the policy may tell why[/]")
