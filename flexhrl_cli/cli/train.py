"""flexhrl train DOMAIN [--control flexible|strict] [--episodes N] [--seed S] [--out DIR]"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..readers import values
from .common import (Control, DomainArgument, EpisodesOption, SetOption, WorldOption, choice,
                     choices_metavar, dialogues_option, guarded, real, seed_option)

LOW_SUCCESS = 0.5  # below this greedy success rate, train says so

SeedOption = seed_option("Seed of the run's random generator.")
EvaluateOption = dialogues_option("Greedy dialogues to evaluate the learnt policy on (0: none).",
                                  values.EVALUATE, "--evaluate")


@guarded
def train(
    domain: DomainArgument,
    control: Annotated[Control, typer.Option(
        "--control", metavar=choices_metavar(Control), parser=choice("--control", Control),
        help="Non-strict (FlexHSMQ), strict (HSMQ) or a flat learner over all variables (the "
             "baseline).")] = Control.flexible,
    episodes: EpisodesOption = None,
    seed: SeedOption = 0,
    out: Annotated[Optional[Path], typer.Option(
        metavar="DIR", help="Folder for policy.npz, curve.csv and summary.json \\[default: "
                            "runs/NAME-CONTROL].")] = None,
    alpha: Annotated[Optional[float], typer.Option(
        "--alpha", metavar="ALPHA", parser=real("--alpha", values.PROBABILITY),
        help="Step size α, from 0 to 1 \\[default: the domain's].")] = None,
    evaluate: EvaluateOption = 200,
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
    import os

    from ..errors import UsageError
    from ..readers import not_an_input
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
    for name in ("policy.npz", "curve.csv", "summary.json"):  # outputs never replace inputs
        not_an_input(folder / name, "--out")
    if init is not None and (folder / "policy.npz").exists() and init.exists() \
            and os.path.samefile(init, folder / "policy.npz"):
        raise UsageError("would write over the --init policy it continues from", where="--out",
                         found=str(folder), expected="another --out folder")
    progress = None if quiet else TrainProgress(f"{spec.name} {control.value}")
    report = train_and_save(spec, control.value, folder, episodes=episodes, seed=seed,
                            alpha=alpha, evaluate=evaluate, callback=progress,
                            world=world.value if world else None,
                            progress=lambda text: err.print(f"[cyan]{text}[/]"), init=init,
                            overrides=set_ or ())
    console.print(training_summary(report))
    if hasattr(report.result.world, "support_tally"):  # the learnt world: off its support
        from ..experiment.evaluate import support_dict
        from ..render.evaluation import support_line

        tally = support_dict(*report.result.world.support_tally())
        err.print(f"training and its greedy dialogues: {support_line(tally)}")
    ev = report.evaluation
    if ev is not None and ev.dialogues and ev.success_rate < LOW_SUCCESS:
        err.print(f"[yellow]warning: the greedy policy reaches the goal in only "
                  f"{ev.success_rate:.0%} of {ev.dialogues} dialogues; more --episodes, "
                  f"another --seed or `flexhrl simulate` on the policy may tell why[/]")
