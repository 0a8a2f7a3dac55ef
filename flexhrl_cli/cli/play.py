"""flexhrl play DOMAIN [--policy FILE] [--control flexible|strict] [--user NAME] [--seed S]"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import (POLICY_HELP, Control, SetOption, choice, choices_metavar, guarded,
                     seed_option)


DomainArgument = Annotated[Path, typer.Argument(
    metavar="DOMAIN", help="Domain YAML file with a 'play:' section, e.g. domains/quiz.yaml.")]
PolicyOption = Annotated[Optional[Path], typer.Option(
    metavar="POLICY", help=POLICY_HELP + " \\[default: train one now].")]
ControlOption = Annotated[Control, typer.Option(
    "--control", metavar=choices_metavar(Control), parser=choice("--control", Control),
    help="Follow the person's requests (flexible) or keep the dialogue's structure (strict).")]
UserOption = Annotated[Optional[str], typer.Option(
    metavar="NAME", help="Your name: your profile is kept and you are re-greeted next time.")]
SeedOption = seed_option("Seed of the robot's choices of words and questions.")
DataDirOption = Annotated[Optional[Path], typer.Option(
    metavar="DIR", help="Where profiles and sessions are kept \\[default: $FLEXHRL_DATA_DIR, else "
         "~/.local/share/flexhrl].")]
ReportOption = Annotated[bool, typer.Option(
    "--recogniser-report", help="Print the dialogue-act recogniser's accuracy and per-act "
    "confusion table on a held-out fifth of the domain's utterances (split by --seed), "
    "then exit.")]
ProbeOption = Annotated[Optional[Path], typer.Option(
    metavar="FILE", help="With --recogniser-report: also score the recogniser (trained on all "
    "the domain's utterances) on a file of everyday replies, e.g. domains/taxi/everyday.yaml: "
    "right / None / WRONG counts per half and reply point (docs/domain-spec.md).")]


@guarded
def play(domain: DomainArgument, policy: PolicyOption = None,
         control: ControlOption = Control.flexible, user: UserOption = None,
         seed: SeedOption = 0, data_dir: DataDirOption = None,
         recogniser_report: ReportOption = False, probe: ProbeOption = None,
         set_: SetOption = None) -> None:
    """Talk with the robot in the terminal or through a pipe (no learning while playing).

    Type 'bye' (or goodbye, quit, exit, stop) to end: a closing line, then a short
    questionnaire you may 'skip'. Your session is filed under the name you give.
    """
    from ..dialogue.play import check_playable, check_writable
    from ..dialogue.play import play as run
    from ..render.console import err, escape, out
    from ..readers import shown
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    check_playable(spec)
    if recogniser_report:
        from ..dialogue.play import recogniser_report as held_out
        from ..render.report import recogniser_table

        probed = None
        if probe is not None:  # a bad probe file is refused before any work is shown
            from ..dialogue.everyday import check_probes, load_probes, report_lines, score
            from ..dialogue.play import recogniser_for, slot_words

            recogniser, probes = recogniser_for(spec), load_probes(probe)
            check_probes(probes, recogniser, probe)
            probed = score(recogniser, probes, slot_words(spec), spec.play.role("anywhere"))
        out.print(recogniser_table(held_out(spec, seed)))
        if probed is not None:
            for line in report_lines(probed, probe):
                out.print(escape(line), highlight=False)
        return
    if probe is not None:
        from ..errors import UsageError

        raise UsageError("--probe needs --recogniser-report", where="--probe")
    check_writable(data_dir)  # before anything is said
    if policy is not None:
        from ..experiment.policy import read_policy_info

        read_policy_info(policy)  # a missing or damaged policy: one line, before the banner
    read, write = _terminal(escape(shown(spec.play.speaker if spec.play else "robot")))
    if policy is None:
        err.print(f"[yellow]no --policy given:[/] training a {control.value} policy first "
                  f"({spec.learning.episodes} episodes, declared world)")
    err.print("[dim]Speak freely, and change your mind at any time; 'bye', Ctrl-C or Ctrl-D "
              "ends and saves. Where the robot goes on by itself, press Enter to let it, or "
              "speak.[/]")
    result = run(spec, policy=policy, control=control.value, user=user, seed=seed,
                 data_dir=data_dir, read=read, write=write)
    why = {"asked": "you said goodbye", "goodbye": "the robot said goodbye"}.get(
        result.ended, result.ended)
    user, where = escape(shown(result.session.user)), escape(shown(result.session_file))
    if result.profile_file is None:
        err.print(f"[yellow]your profile was left as it was:[/] {escape(shown(result.problem))}")
        err.print(f"[dim]session ended ({why}); filed under {user}: saved {where}[/]")
        return
    err.print(f"[dim]session ended ({why}); filed under {user}: saved {where} and "
              f"{escape(shown(result.profile_file))}[/]")


def _terminal(robot: str):
    """The person's side on this terminal or pipe: ``read()`` a line (None at the end) and
    ``write(speaker, text, act)`` the robot's line; piped input is echoed."""
    from ..readers import shown
    from ..render.console import escape, out

    stdin = sys.stdin
    piped = stdin is None or not stdin.isatty()
    try:  # a line that is not UTF-8 is a line not understood, not the end of the conversation
        stdin.reconfigure(errors="replace")  # type: ignore[union-attr]
    except (AttributeError, ValueError, OSError):
        pass

    def read() -> str | None:
        if stdin is None or stdin.closed:  # started with standard input closed (<&-)
            return None
        try:
            line = stdin.readline() if piped else input("you> ")
        except KeyboardInterrupt:  # Ctrl-C at the prompt: the robot's next line on its own line
            if not piped:
                out.print()
            raise
        except (EOFError, OSError, ValueError):
            if not piped:  # Ctrl-D at the prompt: likewise
                out.print()
            return None
        if piped:
            if line == "":
                return None
            out.print(f"[yellow]you>[/] {escape(shown(line.rstrip()))}")
        return line

    def write(speaker: str, text: str, act: str = "") -> None:
        out.print(f"[bold cyan]{robot}:[/] {escape(shown(text))}")

    return read, write
