"""flexhrl study DOMAIN --policy A --policy B --participant ID"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, List

import typer

from .common import SetOption, guarded
from .play import DataDirOption, DomainArgument, SeedOption, _terminal


@guarded
def study(domain: DomainArgument,
          policy: Annotated[List[Path], typer.Option(
              metavar="POLICY",
              help="The two robots: a flexible and a strict policy.npz of the domain "
                   "(given twice: condition A, then B).")],
          participant: Annotated[str, typer.Option(
              help="The participant's name or code: both sessions are filed under it.")],
          seed: SeedOption = 0, data_dir: DataDirOption = None,
          set_: SetOption = None) -> None:
    """Run one participant of a user study: both robots in a counterbalanced order (AB, BA,
    AB ... by arrival), each rated; then 'flexhrl report' gives Table VI over participants."""
    from ..dialogue.play import check_playable, check_writable
    from ..dialogue.study import conditions, run_study
    from ..domain import load_domain
    from ..readers import shown
    from ..render.console import err, escape

    spec = load_domain(domain, overrides=set_ or ())
    check_playable(spec)
    conditions(spec, list(policy))  # checked before anything is said
    check_writable(data_dir)
    read, write = _terminal(escape(shown(spec.play.speaker if spec.play else "robot")))
    results = run_study(spec, list(policy), participant, seed=seed, data_dir=data_dir,
                        read=read, write=write,
                        announce=lambda text: err.print(f"[bold]{escape(text)}[/]"))
    for r in results:
        study = r.session.meta["study"]
        err.print(f"[dim]robot {study['condition']} ({escape(r.session.control)}, part "
                  f"{study['position']} of order {study['order']}): saved "
                  f"{escape(shown(r.session_file))}[/]")
    if len(results) < 2:
        err.print("[yellow]the study stopped before the second robot[/]")


