"""The summary of a comparison: final rewards, |S×A| growth, paired tests, time to 95 %.

Growth is reported three ways (docs/architecture.md, "Growth: what Fig. 5's right panel
measures here"): ``switch_state_actions``, what flexible transitions added (the Fig. 5 figure
and the printed ratio); ``outside_state_actions``, every state acted in outside S_0, counted
alike under both controls; and the old ``state_actions`` of the dynamic space with its
``all_states_growth_ratio``, which counts the states the grammar leaves out, not switching.

Pure arithmetic on the runs' curves (:class:`Curves`, read back by :func:`load_curves`); the
figures drawn from the same curves are in ``render/figures.py``. scipy is imported inside the
functions that need it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import combinations
from pathlib import Path
from typing import Mapping

import numpy as np

from .. import __version__
from ..engine.learner import REWARD_DEFINITION
from ..errors import UsageError
from .comparison import CompareConfig, RunSpec, curve_path, read_curve, run_specs
from .train import CURVE_COLUMNS

FINAL_FRACTION = 0.10  # the final average reward is the mean over the last 10 % of episodes
SMOOTHING_FRACTION = 0.01  # figures and time-to-95 %: moving average over 1 % of the episodes
REACH_FRACTION = 0.95


@dataclass
class Curves:
    """Every run's curve, per control: arrays of shape (runs, episodes).

    ``switch``: the switch state-actions (``CurveRow.switch_state_actions``); ``initial``:
    |S_0×A| per control.  The figure draws ``initial + switch`` when both are there."""

    episodes: np.ndarray
    reward: dict[str, np.ndarray]
    state_actions: dict[str, np.ndarray]
    steps: dict[str, np.ndarray]
    outside: dict[str, np.ndarray] = field(default_factory=dict)
    switch: dict[str, np.ndarray] = field(default_factory=dict)
    initial: dict[str, int] = field(default_factory=dict)

    def switch_space(self, control: str) -> np.ndarray:
        """|S_0×A| + the switch state-actions: the space grown by switching alone."""
        return self.initial[control] + self.switch[control]


def load_curves(config: CompareConfig, folder: Path,
                known: Mapping[RunSpec, dict[str, np.ndarray]] | None = None) -> Curves:
    """Every run's curve: from ``known`` (the columns of the runs just written,
    ``comparison.curve_columns``) where it has them, else read back from ``folder``."""
    reward: dict[str, list] = {c: [] for c in config.controls}
    space: dict[str, list] = {c: [] for c in config.controls}
    steps: dict[str, list] = {c: [] for c in config.controls}
    outside: dict[str, list] = {c: [] for c in config.controls}
    switch: dict[str, list] = {c: [] for c in config.controls}
    for spec in sorted(run_specs(config), key=lambda s: (s.control, s.index)):
        path = curve_path(folder, spec)
        columns = known.get(spec) if known else None
        if columns is None:
            columns = read_curve(path, config.episodes)
        if columns is None:
            raise UsageError("a run's curve is missing or incomplete", where=str(path),
                             expected=f"{config.episodes} rows with the columns "
                                      f"{','.join(CURVE_COLUMNS)}")
        reward[spec.control].append(columns["reward"])
        space[spec.control].append(columns["state_actions"])
        steps[spec.control].append(columns["steps"])
        outside[spec.control].append(columns["outside_state_actions"])
        switch[spec.control].append(columns["switch_state_actions"])
    stack = lambda d: {c: np.vstack(v) for c, v in d.items()}  # noqa: E731
    return Curves(np.arange(1, config.episodes + 1), stack(reward), stack(space), stack(steps),
                  stack(outside), stack(switch))


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis; the first points average what there is."""
    values = np.asarray(values, dtype=float)
    window = max(1, int(window))
    cumsum = np.cumsum(values, axis=-1)
    out = cumsum.copy()
    out[..., window:] = cumsum[..., window:] - cumsum[..., :-window]
    counts = np.minimum(np.arange(1, values.shape[-1] + 1), window)
    return out / counts


def smoothing_window(episodes: int) -> int:
    """1 % of the episodes, but at least 10 (short runs are noisy), and at most all of them."""
    return max(1, min(episodes, max(10, round(SMOOTHING_FRACTION * episodes))))


def final_window(episodes: int) -> int:
    return max(1, math.ceil(FINAL_FRACTION * episodes))


def _number(x) -> float | None:
    x = float(x)
    return None if math.isnan(x) or math.isinf(x) else x


def _std(values: np.ndarray) -> float:
    return float(np.std(values, ddof=1)) if len(values) > 1 else 0.0


def warm_up() -> None:
    """Import scipy.stats (the tests'; most of a summary's time), e.g. in a thread while the
    runs train (``compare``)."""
    from scipy import stats  # noqa: F401


def _tests(a: np.ndarray, b: np.ndarray) -> dict:
    import warnings

    from scipy import stats

    out: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tiny samples: scipy warns; the numbers say enough
        try:
            r = stats.mannwhitneyu(a, b, alternative="two-sided")
            out["mann_whitney_u"] = {"statistic": _number(r.statistic), "p": _number(r.pvalue),
                                     "alternative": "two-sided", "paired": False}
        except ValueError as exc:
            out["mann_whitney_u"] = {"statistic": None, "p": None, "error": str(exc)}
        try:
            r = stats.wilcoxon(a, b, zero_method="wilcox")
            out["wilcoxon"] = {"statistic": _number(r.statistic), "p": _number(r.pvalue),
                               "alternative": "two-sided", "paired": True,
                               "zero_method": "wilcox", "method": "auto (scipy default)"}
        except ValueError as exc:  # e.g. every paired difference is zero
            out["wilcoxon"] = {"statistic": None, "p": None, "zero_method": "wilcox",
                               "paired": True, "error": str(exc)}
    return out


def reach_point(mean_reward: np.ndarray, mean_steps: np.ndarray, episodes: int) -> dict:
    """First episode at which the smoothed mean curve reaches 95 % of its final return."""
    window = smoothing_window(episodes)
    smooth = moving_average(mean_reward, window)
    final = float(np.mean(mean_reward[-final_window(episodes):]))
    threshold = final - (1.0 - REACH_FRACTION) * abs(final)  # = 0.95 × final when final > 0
    hits = np.nonzero(smooth >= threshold)[0]
    hits = hits[hits >= window - 1]  # full windows only: not one lucky first dialogue
    start = float(smooth[window - 1]) if len(smooth) >= window else final
    if len(hits) == 0 or final <= start:  # a curve that never rose was not learnt
        return {"final_return": final, "threshold": threshold, "episode": None,
                "primitive_steps": None}
    at = int(hits[0])
    return {"final_return": round(final, 6), "threshold": round(threshold, 6),
            "episode": at + 1, "primitive_steps": int(round(float(np.sum(mean_steps[:at + 1]))))}


def wilcoxon_min_p(pairs: int) -> float:
    """The smallest two-sided p the exact signed-rank test can give with ``pairs`` pairs:
    every difference of one sign, 2 of the 2^n equally likely sign patterns."""
    return min(1.0, 2.0 / 2 ** pairs)


def too_few_runs(runs: int, controls: int, alpha: float = 0.05) -> str | None:
    if controls < 2 or wilcoxon_min_p(runs) < alpha:
        return None
    need = next(n for n in range(1, 64) if wilcoxon_min_p(n) < alpha)
    return (f"{runs} runs per control: the paired Wilcoxon test cannot reach p < {alpha:g} "
            f"(its smallest p is {wilcoxon_min_p(runs):.3g}); use --runs {need} or more")


def _control_summary(curves: Curves, c: str, initial: int, tail: int, n: int) -> dict:
    """One control's final reward, |S×A|, primitive steps and time to 95 % over its runs."""
    reward = curves.reward[c]
    final = reward[:, -tail:].mean(axis=1)
    space = curves.state_actions[c][:, -1].astype(int)
    mean_steps = curves.steps[c].mean(axis=0)
    outside = curves.outside[c][:, -1].astype(int)
    switch = curves.switch[c][:, -1].astype(int)
    return {
        "final_reward": {"per_run": [round(float(x), 6) for x in final],
                         "mean": round(float(final.mean()), 6),
                         "std": round(_std(final), 6)},
        "state_actions": {"initial": int(initial), "final_per_run": space.tolist(),
                          "final_mean": round(float(space.mean()), 3),
                          "growth_mean": round(float(space.mean()) - initial, 3)},
        "outside_state_actions": {"final_per_run": outside.tolist(),
                                  "final_mean": round(float(outside.mean()), 3)},
        "switch_state_actions": {"final_per_run": switch.tolist(),
                                 "final_mean": round(float(switch.mean()), 3),
                                 "growth": round((initial + float(switch.mean())) / initial, 4)
                                 if initial else None},
        "primitive_steps_per_run": [int(x) for x in curves.steps[c].sum(axis=1)],
        "reach_95": reach_point(reward.mean(axis=0), mean_steps, n),
    }


SWITCH_DEFINITION = (
    "switch state-actions: sum over subtasks m of |switch states of m| x |A^m|, a switch state "
    "being a state outside S^m_0 that m first acted in (in the run, while learning) at a "
    "landing, the first decision of the subtask that a flexible transition gave control to "
    "(the target of a case 1, the subtask pushed by a case 2, the root after a case 2); 0 "
    "under strict control and whenever nobody switches. growth = (|S_0 x A| + switch "
    "state-actions) / |S_0 x A|, the mean over runs")
OUTSIDE_DEFINITION = (
    "outside state-actions: sum over subtasks m of |states outside S^m_0 that m acted in while "
    "learning| x |A^m|, counted alike under every control (a static space counts them without "
    "adding them); the states the grammar leaves out are among them, so it is not a measure of "
    "switching")


def _growth_ratio(controls: dict[str, dict]) -> dict | None:
    """Old counting: flexible/strict of the dynamic |S×A|, when both controls were run."""
    if "flexible" not in controls or "strict" not in controls:
        return None
    f, s = controls["flexible"]["state_actions"], controls["strict"]["state_actions"]
    return {
        "growth": _number(f["growth_mean"] / s["growth_mean"]) if s["growth_mean"] else None,
        "final": _number(f["final_mean"] / s["final_mean"]) if s["final_mean"] else None,
        "definition": "old counting, not a measure of switching: flexible/strict of the mean "
                      "over runs of (final - initial) |S×A| ('growth') and of the final |S×A| "
                      "('final') of the dynamic space, which takes in every state outside S_0 "
                      "the flexible learner acted in, those the grammar leaves out included, "
                      "while the strict one's cannot grow; null when strict's is 0",
    }


def _switch_growth(controls: dict[str, dict]) -> dict:
    """What flexible control added, per control, and the ratio of the outside counts."""
    out: dict = {c: {"switch_state_actions": v["switch_state_actions"]["final_mean"],
                     "growth": v["switch_state_actions"]["growth"],
                     "outside_state_actions": v["outside_state_actions"]["final_mean"]}
                 for c, v in controls.items()}
    if "flexible" in controls and "strict" in controls:
        f = controls["flexible"]["outside_state_actions"]["final_mean"]
        s = controls["strict"]["outside_state_actions"]["final_mean"]
        out["outside_ratio"] = _number(f / s) if s else None
    out["definition"] = SWITCH_DEFINITION
    out["outside_definition"] = OUTSIDE_DEFINITION
    return out


def summarise(config: CompareConfig, curves: Curves, initial: dict[str, int],
              domain_name: str = "") -> dict:
    """Final rewards, |S×A| growth, pairwise tests and time to 95 %, as a JSON-ready dict."""
    import scipy

    n = config.episodes
    tail = final_window(n)
    controls = {c: _control_summary(curves, c, initial[c], tail, n) for c in config.controls}
    finals = {c: curves.reward[c][:, -tail:].mean(axis=1) for c in config.controls}
    growth = _growth_ratio(controls)
    tests = []
    for a, b in combinations(config.controls, 2):
        tests.append({"a": a, "b": b, "mean_difference": round(float(np.mean(finals[a] -
                                                                              finals[b])), 6),
                      **_tests(finals[a], finals[b])})
    return {
        "flexhrl": __version__, "domain": domain_name, "spec_hash": config.spec_hash,
        "config": config.as_dict(),
        "reward_definition": REWARD_DEFINITION,
        "final_reward_definition": f"per run, the mean reward of the last {tail} episodes "
                                   f"({FINAL_FRACTION:.0%} of {n}); mean and std (ddof=1) over "
                                   f"the {config.runs} runs",
        "controls": controls,
        "switch_growth": _switch_growth(controls),
        "all_states_growth_ratio": growth,
        "tests": tests,
        "tests_definition": "on the per-run final rewards: scipy.stats.mannwhitneyu "
                            "(two-sided, unpaired) and scipy.stats.wilcoxon (paired by run "
                            "seed, two-sided, zero_method='wilcox', default method)",
        "scipy": scipy.__version__,
        "reach_95_definition": f"first episode at which the mean curve over runs, smoothed by a "
                               f"{smoothing_window(n)}-episode moving average (full windows "
                               "only), reaches "
                               f"final - {1 - REACH_FRACTION:.2f}·|final| (final = mean of the "
                               "last 10 % of the mean curve); primitive_steps = mean over runs "
                               "of the primitive steps taken up to that episode",
        "smoothing_window": smoothing_window(n),
        "warnings": [w for w in (too_few_runs(config.runs, len(config.controls)),) if w],
    }
