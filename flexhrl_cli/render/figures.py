"""Fig. 5: average reward and |S×A| against training dialogues, one line per control.

PNG, SVG or PDF (the file name's suffix), at ``dpi`` for the raster parts. Fit for a paper: a
PDF embeds its fonts as TrueType (Type 42; matplotlib's default, Type 3, is refused by ACM's
and IEEE's checkers), the reward axis holds every point drawn, the ±1 std bands stay within the
range the dialogue rewards were seen in, and a constant |S×A| is drawn flat from zero.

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
FORMATS = ("png", "svg", "pdf")
DPI = 120
# TrueType in PDF and PostScript; SVG text as paths (matplotlib's default): no font needed
PAPER_RC = {"pdf.fonttype": 42, "ps.fonttype": 42, "svg.fonttype": "path"}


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


def warm_up() -> None:
    """Import what drawing a figure needs (matplotlib with Agg, its PNG writer): the compare
    command has this done in a thread while its runs train (``experiment.compare``)."""
    _pyplot()
    import matplotlib.backends.backend_agg  # noqa: F401  (savefig's, loaded on first use)
    import matplotlib.ticker  # noqa: F401


def _save(fig, path: Path, dpi: int | None = None) -> None:
    import io

    import matplotlib

    buffer = io.BytesIO()
    kind = Path(path).suffix.lower().lstrip(".") or "png"  # png, svg or pdf
    with matplotlib.rc_context(PAPER_RC):
        fig.savefig(buffer, format=kind, dpi=dpi or DPI, bbox_inches="tight",
                    metadata={"CreationDate": None} if kind == "pdf" else None)
    write_atomic(Path(path), lambda handle: handle.write(buffer.getvalue()))


def _style(ax, ylabel: str, title: str, runs: int) -> None:
    from matplotlib.ticker import FuncFormatter

    ax.set_xlabel("Training dialogues")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:,.0f}"))
    ax.legend(loc="best", title=f"mean of {runs} runs", frameon=False)


def fitted_limits(lows: list[np.ndarray], highs: list[np.ndarray],
                  margin: float = 0.05) -> tuple[float, float] | None:
    """y limits that hold every point of every band (the lines lie inside them), with a
    margin: nothing drawn is ever off the axis."""
    lo = [float(np.min(v)) for v in lows if len(v)]
    hi = [float(np.max(v)) for v in highs if len(v)]
    if not lo or not hi:
        return None
    low, high = min(lo), max(hi)
    pad = (high - low) * margin or max(1.0, abs(high)) * margin
    return low - pad, high + pad


def reward_range(rewards) -> tuple[float, float]:
    """The range the dialogue rewards were seen in, every run and control: a moving average
    of them, and its ±1 std band, cannot honestly leave it."""
    values = [np.asarray(r, dtype=float) for r in rewards]
    values = [v[np.isfinite(v)] for v in values if v.size]
    values = [v for v in values if v.size]
    if not values:
        return -np.inf, np.inf
    return min(float(v.min()) for v in values), max(float(v.max()) for v in values)


def reward_figure(curves: Curves, path: Path, title: str = "", dpi: int | None = None) -> Path:
    """Average dialogue reward (moving average over ~1 % of the episodes), ±1 std over runs.

    The y-axis holds every point drawn, the first dialogues' included; the bands are cut to
    the range the dialogue rewards were seen in (``reward_range``)."""
    plt = _pyplot()
    window = smoothing_window(len(curves.episodes))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    runs = 0
    lows, highs = [], []
    floor, ceiling = reward_range(curves.reward.values())
    for i, (control, reward) in enumerate(curves.reward.items()):
        smooth = moving_average(reward, window)
        mean = smooth.mean(axis=0)
        std = smooth.std(axis=0, ddof=1) if len(smooth) > 1 else np.zeros_like(mean)
        low, high = np.maximum(mean - std, floor), np.minimum(mean + std, ceiling)
        _line(ax, curves.episodes, mean, control, i)
        ax.fill_between(curves.episodes, low, high, color=style(control, i)["color"],
                        alpha=0.15, lw=0)
        lows.append(np.minimum(low, mean))
        highs.append(np.maximum(high, mean))
        runs = max(runs, len(reward))
    limits = fitted_limits(lows, highs)
    if limits is not None:
        ax.set_ylim(*limits)
    _style(ax, f"Average dialogue reward (moving average of {window})",
           f"{title}: dialogue reward (±1 std over runs)" if title else "Dialogue reward", runs)
    _save(fig, path, dpi)
    plt.close(fig)
    return Path(path)


def _constant(ax, low: float, high: float) -> bool:
    """A constant |S×A| (the flat learner's static space) is drawn as one level line from
    zero, on plain ticks, not zoomed into rounding noise (2.90 to 3.15 × 10¹³)."""
    from matplotlib.ticker import FuncFormatter

    if not (high > 0 and high - low <= 1e-9 * high):
        return False
    ax.set_ylim(0.0, high * 1.15)
    power = int(np.floor(np.log10(high)))
    if power >= 7:
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y / 10 ** power:.2g}"))
        ax.set_ylabel(f"State–action space size |S×A| (×10$^{{{power}}}$)")
    else:
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:,.0f}"))
        ax.set_ylabel("State–action space size |S×A|")
    return True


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
    if _constant(ax, low, high):
        return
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


def state_actions_figure(curves: Curves, path: Path, title: str = "",
                         dpi: int | None = None) -> Path:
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
    _save(fig, path, dpi)
    plt.close(fig)
    return Path(path)


def comparison_figures(result: CompareResult, fmt: str = "png",
                       dpi: int | None = None) -> list[Path]:
    """Both Fig. 5 figures of a finished comparison, in its folder (``FIGURE_FILES``, with the
    suffix of ``fmt``)."""
    assert result.curves is not None
    title = f"{result.domain_name} ({result.config.world} world)"
    reward, space = (result.folder / Path(name).with_suffix(f".{fmt}") for name in FIGURE_FILES)
    return [reward_figure(result.curves, reward, title=title, dpi=dpi),
            state_actions_figure(result.curves, space, title=title, dpi=dpi)]


def runs_figure(runs: list[tuple[str, dict[str, np.ndarray]]], path: Path, window: int,
                title: str = "", dpi: int | None = None) -> Path:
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
    sizes = [np.asarray(c["state_actions"], dtype=float) for _, c in runs]
    sizes = [v for v in sizes if v.size]
    if sizes:
        _constant(axes[1][0], min(float(v.min()) for v in sizes),
                  max(float(v.max()) for v in sizes))
    if title:
        fig.suptitle(title)
    _save(fig, path, dpi)
    plt.close(fig)
    return Path(path)
