"""flexhrl report DIR [--domain NAME] [--json]"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import guarded


@guarded
def report(
    folder: Annotated[Path, typer.Argument(
        metavar="DIR", help="Folder of saved play sessions (JSON), e.g. "
                            "~/.local/share/flexhrl/sessions.")],
    domain: Annotated[Optional[str], typer.Option(
        help="Only this domain's sessions (its 'name:', e.g. quiz) \\[default: one table "
             "per domain].")] = None,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print the tables as JSON (one object per domain) instead.")] = False,
) -> None:
    """Print Table VI (questionnaire means ± std, flexible vs strict, Wilcoxon) for sessions.

    Each user's latest rated session per control and domain is used (a session whose
    questionnaire was skipped loses no earlier rating); the sessions used are listed.
    """
    from ..dialogue.questionnaire import load_sessions
    from ..dialogue.table import report as make_report
    from ..dialogue.table import reports_by_domain
    from ..render.console import out
    from ..render.report import report_table, used_sessions

    tables = reports_by_domain(load_sessions(folder), domain=domain)
    if as_json:
        typer.echo(json.dumps({name or "(no domain)": t.to_json() for name, t in tables.items()},
                              indent=2, ensure_ascii=True))
        return
    for table in tables.values() or [make_report([])]:
        out.print(report_table(table, str(folder)))
        out.print(used_sessions(table))
