"""flexhrl play DOMAIN [--policy FILE] [--control flexible|strict] [--user NAME] [--seed S]"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import Control, SetOption, guarded


@guarded
def play(
    domain: Annotated[Path, typer.Argument(help="Domain YAML file with a 'play:' section, e.g. "
                                                "domains/quiz.yaml.")],
    policy: Annotated[Optional[Path], typer.Option(help="A policy.npz written by 'flexhrl "
                                                   "train' \\[default: train one now].")] = None,
    control: Annotated[Control, typer.Option(help="Follow the person's requests (flexible) or "
                                             "keep the dialogue's structure (strict).")
                       ] = Control.flexible,
    user: Annotated[Optional[str], typer.Option(help="Your name: your profile is kept and you "
                                                "are re-greeted next time.")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the robot's choices of words and "
                                      "questions.")] = 0,
    data_dir: Annotated[Optional[Path], typer.Option(help="Where profiles and sessions are "
                                                     "kept \\[default: $FLEXHRL_DATA_DIR, else "
                                                     "~/.local/share/flexhrl].")] = None,
    set_: SetOption = None,
) -> None:
    """Talk with the robot in the terminal (no learning while playing); type 'bye' to stop."""
    from ..dialogue.play import check_playable
    from ..errors import UsageError
    from ..dialogue.play import play as run
    from ..render.console import err, escape, out
    from ..spec import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    check_playable(spec)
    if sys.stdin is None or sys.stdin.closed:
        raise UsageError("standard input is closed: nobody can answer", where="stdin",
                         expected="a terminal, or a pipe of replies")
    piped = not sys.stdin.isatty()

    def read() -> str | None:
        try:
            line = sys.stdin.readline() if piped else input("you> ")
        except EOFError:
            return None
        if piped:
            if line == "":
                return None
            out.print(f"[yellow]you>[/] {escape(line.rstrip())}")
        return line

    def write(speaker: str, text: str, act: str = "") -> None:
        out.print(f"[bold cyan]NAO:[/] {escape(text)}")

    if policy is None:
        err.print(f"[yellow]no --policy given:[/] training a {control.value} policy first "
                  f"({spec.learning.episodes} episodes, declared world)")
    err.print("[dim]Speak freely; you may switch roles, stop or change your mind at any time. "
              "Ctrl-C or Ctrl-D saves and ends.[/]")
    result = run(spec, policy=policy, control=control.value, user=user, seed=seed,
                 data_dir=data_dir, read=read, write=write)
    err.print(f"[dim]session {result.ended}; saved {escape(str(result.session_file))} and "
              f"{escape(str(result.profile_file))}[/]")
