"""Fig. 5 in PNG: average reward and |S×A| against training dialogues, one line per control.

matplotlib (Agg, no display) is imported inside the functions: the CLI's start-up stays light.
Each figure is written atomically (rendered to memory, then a temporary file and a rename).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..experiment.compare import CompareResult
from ..experiment.comparison import FIGURE_FILES
from ..experiment.summary import Curves, moving_average, smoothing_window
from ..writers.files import write_atomic

# Okabe & Ito's colour-blind-safe palette, and a line style and marker per control, so that a
# line lying on another one is still seen (and the figure survives grey-scale printing).
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
             "#000000")
STYLES = {"flexible": ("#0072B2", "-", "o"), "strict": ("#D55E00", "--", "s"),
          "flat": ("#009E73", "-.", "^")}
OTHER_STYLES = (":", (0, (5, 1, 1, 1)), (0, (1, 1)))
OTHER_MARKERS = ("D", "v", "P", "X")
LABELS = {"flexible": "flexible (FlexHSMQ)", "strict": "strict (HSMQ)", "flat": "flat (Q-learning)"}
MARKERS_PER_LINE = 8


def style(control: str, i: int) -> dict:
    """Colour, line style and marker of a control (the i-th one drawn)."""
    if control in STYLES:
        colour, line, marker = STYLES[control]
    else:
        colour = OKABE_ITO[(3 + i) % len(OKABE_ITO)]
        line, marker = OTHER_STYLES[i % len(OTHER_STYLES)], OTHER_MARKERS[i % len(OTHER_MARKERS)]
    return {"color": colour, "linestyle": line, "marker": marker}


def _line(ax, x, y, control: str, i: int, **extra):
    """One control's line, markers spread along it (offset per control so none hide)."""
    n = len(x)
    step = max(1, n // MARKERS_PER_LINE)
    marks = list(range(min(n - 1, (i * step) // 3), n, step)) if n else []
    return ax.plot(x, y, lw=1.6, markevery=marks, markersize=5,
                   label=LABELS.get(control, control), **style(control, i), **extra)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    import io

    buffer = io.BytesIO()
    kind = Path(path).suffix.lower().lstrip(".") or "png"  # png, svg or pdf
    fig.savefig(buffer, format=kind, dpi=120, bbox_inches="tight")
    write_atomic(Path(path), lambda handle: handle.write(buffer.getvalue()))


def _style(ax, ylabel: str, title: str, runs: int) -> None:
    from matplotlib.ticker import FuncFormatter

    ax.set_xlabel("Training dialogues")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:,.0f}"))
    ax.legend(loc="best", title=f"mean of {runs} runs", frameon=False)


def fitted_limits(lows: list[np.ndarray], highs: list[np.ndarray], skip: int,
                  margin: float = 0.05) -> tuple[float, float] | None:
    """y limits that hold every band after the first ``skip`` points (the first smoothing
    window, where a moving average over a few dialogues swings widely), with a margin."""
    lo = [float(np.min(v[skip:])) for v in lows if len(v) > skip]
    hi = [float(np.max(v[skip:])) for v in highs if len(v) > skip]
    if not lo or not hi:
        return None
    low, high = min(lo), max(hi)
    pad = (high - low) * margin or max(1.0, abs(high)) * margin
    return low - pad, high + pad


def first_fitted(episodes: int, window: int) -> int:
    """The first point of a moving average whose window holds none of the first ``window``
    dialogues (or, for short curves, the first full window)."""
    return 2 * window - 1 if episodes > 2 * window else window - 1


def reward_figure(curves: Curves, path: Path, title: str = "") -> Path:
    """Average dialogue reward (moving average over ~1 % of the episodes), ±1 std over runs.

    The y-axis is fitted to the curves once the first smoothing window of dialogues is out of
    the moving average: the first dialogues' wide swings do not squeeze the rest."""
    plt = _pyplot()
    window = smoothing_window(len(curves.episodes))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    runs = 0
    lows, highs = [], []
    for i, (control, reward) in enumerate(curves.reward.items()):
        smooth = moving_average(reward, window)
        mean = smooth.mean(axis=0)
        std = smooth.std(axis=0, ddof=1) if len(smooth) > 1 else np.zeros_like(mean)
        _line(ax, curves.episodes, mean, control, i)
        ax.fill_between(curves.episodes, mean - std, mean + std, color=style(control, i)["color"],
                        alpha=0.15, lw=0)
        lows.append(mean - std)
        highs.append(mean + std)
        runs = max(runs, len(reward))
    limits = fitted_limits(lows, highs, first_fitted(len(curves.episodes), window))
    if limits is not None:
        ax.set_ylim(*limits)
    _style(ax, f"Average dialogue reward (moving average of {window})",
           f"{title}: dialogue reward (±1 std over runs)" if title else "Dialogue reward", runs)
    _save(fig, path)
    plt.close(fig)
    return Path(path)


def _space(curves: Curves, control: str) -> np.ndarray:
    """What the growth figure draws per run: |S_0×A| + the switch state-actions (what flexible
    transitions added); the dynamic |S×A| only for curves that do not have them."""
    if control in curves.switch and control in curves.initial:
        return curves.switch_space(control)
    return curves.state_actions[control]


def _space_panel(ax, curves: Curves, controls: list[str]) -> None:
    from matplotlib.ticker import FuncFormatter

    order = list(curves.state_actions)
    means = []
    for control in controls:
        mean = _space(curves, control).mean(axis=0)
        _line(ax, curves.episodes, mean, control, order.index(control))
        means.append(mean)
    low = min((float(m.min()) for m in means if len(m)), default=0.0)
    high = max((float(m.max()) for m in means if len(m)), default=0.0)
    switched = all(c in curves.switch and c in curves.initial for c in controls)
    label = "|S₀×A| + state–actions added by switching" if switched else \
        "State–action space size |S×A|"
    if low > 0 and high / low > 100:
        ax.set_yscale("log")
        ax.set_ylabel(f"{label} (log scale)")
    elif high >= 1e7:  # flat's 6·10⁶ or 3·10¹³: a power of ten, not a row of zeros
        power = int(np.floor(np.log10(high)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y / 10 ** power:.2f}"))
        ax.set_ylabel(f"{label} (×10$^{{{power}}}$)")
    else:
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:,.0f}"))
        ax.set_ylabel(label)


def state_actions_figure(curves: Curves, path: Path, title: str = "") -> Path:
    """Fig. 5 (right): |S_0×A| plus the state-actions that switching added (``Curves.switch``,
    summary.SWITCH_DEFINITION), mean over runs, against training dialogues.  Flat under strict
    control, and under flexible control when nobody switches.

    The flat learner's |S×A| (millions, or 10^13 for the quiz) gets its own panel, so that it
    does not squeeze the hierarchies' curves into a line at the bottom."""
    plt = _pyplot()
    controls = list(curves.state_actions)
    runs = max((len(v) for v in curves.state_actions.values()), default=0)
    split = "flat" in controls and len(controls) > 1
    groups = [[c for c in controls if c != "flat"], ["flat"]] if split else [controls]
    fig, axes = plt.subplots(1, len(groups), figsize=(6.4 * (1.55 if split else 1), 4.4),
                             squeeze=False, layout="constrained",
                             gridspec_kw={"width_ratios": [2, 1]} if split else None)
    switched = all(c in curves.switch and c in curves.initial for c in controls)
    what = "growth by switching" if switched else "state–action space growth"
    name = f"{title}: {what}" if title else what[0].upper() + what[1:]
    for k, (ax, group) in enumerate(zip(axes[0], groups)):
        _space_panel(ax, curves, group)
        _style(ax, ax.get_ylabel(), name if k == 0 else "flat learner (own scale)", runs)
    _save(fig, path)
    plt.close(fig)
    return Path(path)


def comparison_figures(result: CompareResult) -> list[Path]:
    """Both Fig. 5 figures of a finished comparison, in its folder (``FIGURE_FILES``)."""
    assert result.curves is not None
    title = f"{result.domain_name} ({result.config.world} world)"
    reward_png, space_png = (result.folder / name for name in FIGURE_FILES)
    return [reward_figure(result.curves, reward_png, title=title),
            state_actions_figure(result.curves, space_png, title=title)]


def runs_figure(runs: list[tuple[str, dict[str, np.ndarray]]], path: Path, window: int,
                title: str = "") -> Path:
    """Single training runs side by side: one column per run, the dialogue reward (each
    dialogue, and a trailing moving average of ``window``) above its |S×A|; shared axes."""
    from matplotlib.ticker import FuncFormatter

    plt = _pyplot()
    n = len(runs)
    fig, axes = plt.subplots(2, n, figsize=(max(4.8, 4.2 * n), 6.4), squeeze=False,
                             sharex="col", sharey="row", layout="constrained")
    for k, (label, columns) in enumerate(runs):
        top, bottom = axes[0][k], axes[1][k]
        x, reward = columns["episode"], columns["reward"]
        colour = OKABE_ITO[k % len(OKABE_ITO)]
        top.plot(x, reward, color=colour, lw=0.6, alpha=0.3, label="each dialogue")
        top.plot(x, moving_average(reward, window), color=colour, lw=1.8,
                 label=f"moving average of {window}")
        top.set_title(label, fontsize=10)
        top.grid(True, alpha=0.3)
        bottom.plot(x, columns["state_actions"], color=colour, lw=1.6)
        bottom.grid(True, alpha=0.3)
        bottom.set_xlabel("Training dialogues")
        bottom.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}"))
        bottom.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}"))
        if k == 0:
            top.set_ylabel("Dialogue reward")
            bottom.set_ylabel("State–action space size |S×A|")
            top.legend(loc="best", frameon=False, fontsize=8)
    if title:
        fig.suptitle(title)
    _save(fig, path)
    plt.close(fig)
    return Path(path)
