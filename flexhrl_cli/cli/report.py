"""flexhrl report DIR"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import guarded


@guarded
def report(
    folder: Annotated[Path, typer.Argument(
        metavar="DIR", help="Folder of saved play sessions (JSON), e.g. "
                            "~/.local/share/flexhrl/sessions.")],
) -> None:
    """Print Table VI (questionnaire means ± std, flexible vs strict, Wilcoxon) for sessions."""
    from ..dialogue.questionnaire import load_sessions
    from ..dialogue.questionnaire import report as make_report
    from ..render.console import out
    from ..render.report import report_table

    sessions = load_sessions(folder)
    out.print(report_table(make_report(sessions), str(folder)))
