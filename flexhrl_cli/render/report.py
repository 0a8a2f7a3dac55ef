"""Table VI (user satisfaction under flexible and strict control), and the recogniser's held-out
confusion table of ``play --recogniser-report``."""

from __future__ import annotations

from rich.table import Table

from ..dialogue.table import ReportRow, ReportTable
from ..readers import shown
from .console import escape


def _cell(summary) -> str:
    if summary.mean is None:
        return "-"
    std = f" ± {summary.std:.2f}" if summary.std is not None else ""
    return f"{summary.mean:.2f}{std}"


#: p-values are printed with this many decimals ("1.000", "0.941"); smaller ones as "< 0.001".
P_DECIMALS = 3


def p_text(p: float) -> str:
    """A p-value as the table prints it: always ``P_DECIMALS`` decimals, never "1" beside
    "0.941"; below the last decimal, "< 0.001" (a p of 0 is never printed)."""
    least = 10.0 ** -P_DECIMALS
    return f"< {least:.{P_DECIMALS}f}" if p < least else f"{p:.{P_DECIMALS}f}"


def _p(row: ReportRow) -> str:
    if row.test.p is None:
        return f"[dim]n/a ({escape(row.test.reason or '')})[/]"
    return p_text(row.test.p)


def report_table(report: ReportTable, source: str) -> Table:
    domain = f" ({escape(shown(report.domain))})" if report.domain else ""
    table = Table(title=f"Table VI{domain}: {report.used} sessions of {report.users} users "
                        f"({len(report.pairs)} paired) from {escape(shown(source))}",
                  title_justify="left",
                  caption=f"{report.test}, zero_method={report.zero_method!r}, over sessions "
                          f"paired by user (each user's latest rated flexible and strict "
                          f"session); "
                          f"± is the sample standard deviation.", caption_justify="left")
    table.add_column("Subjective Metric")
    table.add_column("Flexible", justify="right")
    table.add_column("Non-Flexible", justify="right")
    table.add_column("p-value", justify="right")
    for row in report.rows:
        table.add_row(f"({row.id}) {escape(shown(row.text))}", _cell(row.flexible),
                      _cell(row.strict),
                      _p(row))
    table.add_section()
    overall = report.overall
    table.add_row("[bold]All[/]", f"[bold]{_cell(overall.flexible)}[/]",
                  f"[bold]{_cell(overall.strict)}[/]", _p(overall))
    return table


def used_sessions(report: ReportTable) -> str:
    """The sessions the table used, one a line, and how many were left out unrated."""
    lines = [f"[dim]sessions used ({len(report.files)}):[/]"]
    lines += [f"[dim]  {escape(shown(f))}[/]" for f in report.files]
    if report.unrated:
        lines.append(f"[dim]{report.unrated} session(s) without ratings (questionnaire "
                     f"skipped) left out[/]")
    return "\n".join(lines)


def recogniser_table(report) -> Table:
    """The held-out report as a table: per true act, its count, recall and what it was taken for."""
    table = Table(title=f"dialogue-act recogniser: trained on {report.train} utterances, "
                        f"{report.accuracy:.1%} right on {report.test} held out",
                  title_justify="left")
    table.add_column("act (true)", overflow="fold")
    table.add_column("n", justify="right")
    table.add_column("recall", justify="right")
    table.add_column("recognised as (count)", overflow="fold")
    recall = report.per_act()
    for act in report.acts:
        row = report.confusion[act]
        taken = ", ".join(f"{escape(shown(a))} ({n})" for a, n in
                          sorted(row.items(), key=lambda x: (-x[1], x[0])))
        table.add_row(escape(shown(act)), str(sum(row.values())), f"{recall[act]:.0%}", taken)
    return table
