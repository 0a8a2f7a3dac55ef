"""What `flexhrl fit` prints."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

from ..spec.model import Domain
from .console import escape


def fit_summary(domain: Domain, manifest: dict) -> Table:
    spec = domain.models
    assert spec is not None
    summary = manifest.get("corpus_summary", {})
    table = Table(title=f"{escape(domain.name)}: models fitted to {escape(spec.corpus)}",
                  title_justify="left", show_header=False)
    table.add_column("what", style="bold")
    table.add_column("value")
    table.add_row("corpus", f"{summary.get('dialogues', '?')} dialogues, {summary.get('turns', '?')}"
                  f" turns, {summary.get('user_turns', '?')} user turns")
    parts = manifest["parts"]
    if "user" in parts:
        table.add_row("user", f"Witten-Bell bigrams over {len(manifest['states']['a_usr'])} user "
                      f"acts × {len(manifest['states']['a_sys'])} system acts → {parts['user']}")
    for name, label in (("transitions", "T"), ("subtasks", "G")):
        if name in parts:
            part = parts[name]
            edges = sum(len(p) for p in part["parents"].values())
            seconds = manifest["seconds"].get(name, 0)
            table.add_row(label, f"{len(part['targets'])} targets, {edges} edges (hill climbing, "
                          f"BDeu) in {seconds:.1f} s → {part['bif']}")
    table.add_row("written", escape(str(Path(spec.output))))
    return table
