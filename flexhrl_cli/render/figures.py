"""Fig. 5 in PNG: average reward and |S×A| against training dialogues, one line per control.

matplotlib (Agg, no display) is imported inside the functions: the CLI's start-up stays light.
Each figure is written atomically (rendered to memory, then a temporary file and a rename).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..experiment.compare import Curves, moving_average, smoothing_window
from ..experiment.files import write_atomic

COLOURS = {"flexible": "tab:blue", "strict": "tab:red", "flat": "tab:green"}
LABELS = {"flexible": "flexible (FlexHSMQ)", "strict": "strict (HSMQ)", "flat": "flat (Q-learning)"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight")
    write_atomic(Path(path), lambda handle: handle.write(buffer.getvalue()))


def _style(ax, ylabel: str, title: str, runs: int) -> None:
    from matplotlib.ticker import FuncFormatter

    ax.set_xlabel("Training dialogues")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:,.0f}"))
    ax.legend(loc="best", title=f"mean of {runs} runs", frameon=False)


def reward_figure(curves: Curves, path: Path, title: str = "") -> Path:
    """Average dialogue reward (moving average over ~1 % of the episodes), ±1 std over runs."""
    plt = _pyplot()
    window = smoothing_window(len(curves.episodes))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    runs = 0
    for i, (control, reward) in enumerate(curves.reward.items()):
        smooth = moving_average(reward, window)
        mean = smooth.mean(axis=0)
        std = smooth.std(axis=0, ddof=1) if len(smooth) > 1 else np.zeros_like(mean)
        colour = COLOURS.get(control, f"C{i}")
        ax.plot(curves.episodes, mean, color=colour, lw=1.5, label=LABELS.get(control, control))
        ax.fill_between(curves.episodes, mean - std, mean + std, color=colour, alpha=0.2, lw=0)
        runs = max(runs, len(reward))
    _style(ax, f"Average dialogue reward (moving average of {window})",
           f"{title}: dialogue reward (±1 std over runs)" if title else "Dialogue reward", runs)
    _save(fig, path)
    plt.close(fig)
    return Path(path)


def state_actions_figure(curves: Curves, path: Path, title: str = "") -> Path:
    """State–action space size |S×A| (mean over runs) against training dialogues."""
    from matplotlib.ticker import FuncFormatter

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    runs = 0
    for i, (control, space) in enumerate(curves.state_actions.items()):
        ax.plot(curves.episodes, space.mean(axis=0), color=COLOURS.get(control, f"C{i}"), lw=1.5,
                label=LABELS.get(control, control))
        runs = max(runs, len(space))
    sizes = [s for s in (v.mean(axis=0) for v in curves.state_actions.values()) if len(s)]
    low = min((float(s.min()) for s in sizes), default=0.0)
    high = max((float(s.max()) for s in sizes), default=0.0)
    log = low > 0 and high / low > 100  # e.g. flat's millions next to the hierarchies' thousands
    if log:
        ax.set_yscale("log")
    else:
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:,.0f}"))
    _style(ax, "State–action space size |S×A|" + (" (log scale)" if log else ""),
           f"{title}: state–action space growth" if title else "State–action space growth",
           runs)
    _save(fig, path)
    plt.close(fig)
    return Path(path)
