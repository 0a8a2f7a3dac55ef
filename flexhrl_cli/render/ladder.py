"""The ladder's figure (``flexhrl fidelity --ladder --plot FILE``): each policy's reward in the
source world against the fitted world, with their 95 % intervals, the diagonal where the two
agree and the band within which issue 19 asks them to (``experiment.ladder.GAP_LIMIT``).

A policy above the diagonal is overpaid by the fitted world, below it underpaid; the ranking
the two worlds agree on reads off as the order along the diagonal.
"""

from __future__ import annotations

from pathlib import Path

from .figures import OKABE_ITO, _pyplot, _save


def ladder_figure(ladder: dict, path: Path, title: str, gap_limit: float) -> Path:
    """Draw ``ladder`` (``experiment.ladder.run_ladder``'s result) to ``path`` (png, svg or
    pdf, by its suffix); the file is written whole or not at all."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 5.6), layout="constrained")
    rows = ladder["policies"]
    points = [(row["worlds"]["source"]["reward"], row["worlds"]["fitted"]["reward"])
              for row in rows]
    ends = [v for s, f in points for v in (s["low"], s["high"], f["low"], f["high"])]
    low, high = min(ends), max(ends)
    pad = max(1.0, (high - low) * 0.08)
    low, high = low - pad - gap_limit * 0.2, high + pad + gap_limit * 0.2
    ax.fill_between([low, high], [low - gap_limit, high - gap_limit],
                    [low + gap_limit, high + gap_limit], color="0.92", zorder=0,
                    label=f"within {gap_limit:g} of the source world")
    ax.plot([low, high], [low, high], color="0.55", lw=0.8, ls=":", label="fitted = source")
    for i, (row, (s, f)) in enumerate(zip(rows, points)):
        colour = OKABE_ITO[i % len(OKABE_ITO)]
        ax.errorbar(s["mean"], f["mean"], xerr=[[s["mean"] - s["low"]], [s["high"] - s["mean"]]],
                    yerr=[[f["mean"] - f["low"]], [f["high"] - f["mean"]]], fmt="o",
                    color=colour, ms=6, elinewidth=0.9, capsize=2, label=row["policy"])
    ax.set_xlim(low, high)
    ax.set_ylim(low, high)
    ax.set_aspect("equal")
    ax.set_xlabel("source world: dialogue reward (95 % interval)")
    ax.set_ylabel("fitted world: dialogue reward (95 % interval)")
    rho = ladder["spearman"]
    verdict = ladder["verdict"]
    said = [f"Spearman ρ {'undefined' if rho is None else f'{rho:.3f}'}",
            f"best: {ladder['best']['fitted']} (fitted), {ladder['best']['source']} (source)"]
    if "fitted" in verdict:
        said.append("flexible − strict: {:+.1f} fitted, {:+.1f} source".format(
            verdict["fitted"]["flexible_minus_strict"],
            verdict["source"]["flexible_minus_strict"]))
    ax.set_title(title + "\n" + "; ".join(said), fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=7, frameon=False)
    _save(fig, path)
    plt.close(fig)
    return path
