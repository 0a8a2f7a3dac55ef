"""The comparison figures are readable: what is drawn is checked on the matplotlib objects."""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.experiment.summary import Curves, smoothing_window
from flexhrl_cli.render import figures


@pytest.fixture
def drawn(monkeypatch):
    """The figures that would be saved, kept open for inspection."""
    kept: list = []
    monkeypatch.setattr(figures, "_save", lambda fig, path, dpi=None: kept.append(fig))
    monkeypatch.setattr(figures, "_pyplot", _keep_open(figures._pyplot))
    yield kept
    import matplotlib.pyplot as plt

    plt.close("all")


def _keep_open(real):
    def pyplot():
        plt = real()

        class Open:
            def __getattr__(self, name):
                return (lambda *a, **k: None) if name == "close" else getattr(plt, name)

        return Open()

    return pyplot


def curves(controls=("strict", "flexible", "flat"), runs=3, episodes=400) -> Curves:
    rng = np.random.default_rng(0)
    x = np.arange(1, episodes + 1)
    reward, space, steps = {}, {}, {}
    for k, c in enumerate(controls):
        base = np.minimum(x / 100, 1.0) * (20 + 10 * k)
        noisy = base + rng.normal(0, 2, size=(runs, episodes))
        noisy[:, :3] = -500.0  # a wild start: the first window must not set the y-axis
        reward[c] = noisy
        size = 3e7 if c == "flat" else 7000 + 100 * k
        space[c] = np.tile(size + x * (k + 1), (runs, 1)).astype(float)
        steps[c] = np.full((runs, episodes), 30.0)
    return Curves(x, reward, space, steps)


def test_each_control_has_its_own_colour_line_style_and_marker(drawn, tmp_path) -> None:
    figures.reward_figure(curves(), tmp_path / "r.png", title="quiz (learnt world)")
    (ax,) = drawn[0].axes
    lines = [line for line in ax.get_lines() if line.get_label() in figures.LABELS.values()]
    assert len(lines) == 3
    for attribute in ("get_color", "get_linestyle", "get_marker"):
        values = [getattr(line, attribute)() for line in lines]
        assert len(set(values)) == 3, (attribute, values)
    assert all(line.get_markevery() for line in lines)
    colours = {line.get_color().lower() for line in lines}
    assert colours <= {c.lower() for c in figures.OKABE_ITO}
    assert "quiz (learnt world)" in ax.get_title()


def test_the_reward_axis_holds_every_point_and_the_bands_stay_in_range(drawn, tmp_path) -> None:
    """The first dialogues' swing is drawn, not cut off the axis; no band leaves the range the
    dialogue rewards were seen in."""
    c = curves()
    figures.reward_figure(c, tmp_path / "r.png")
    ax = drawn[0].axes[0]
    low, high = ax.get_ylim()
    window = smoothing_window(len(c.episodes))
    means = [figures.moving_average(r, window).mean(axis=0) for r in c.reward.values()]
    assert low <= min(m.min() for m in means) and high >= max(m.max() for m in means)
    floor = min(r.min() for r in c.reward.values())
    ceiling = max(r.max() for r in c.reward.values())
    for band in ax.collections:
        y = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
        assert floor - 1e-9 <= y.min() and y.max() <= ceiling + 1e-9
        assert low <= y.min() and y.max() <= high


def test_a_short_run_loses_no_point_off_the_reward_axis(drawn, tmp_path) -> None:
    c = curves(runs=2, episodes=12)
    figures.reward_figure(c, tmp_path / "r.png")
    low, high = drawn[0].axes[0].get_ylim()
    for line in drawn[0].axes[0].get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        assert low <= y.min() and y.max() <= high


def test_bands_of_a_bounded_reward_stop_at_its_bounds(drawn, tmp_path) -> None:
    """Success-like rewards (0 or 1): mean ± std would pass 1 and 0; the band does not."""
    rng = np.random.default_rng(1)
    x = np.arange(1, 201)
    reward = {"flexible": (rng.random((5, 200)) < 0.9).astype(float)}
    space = {"flexible": np.full((5, 200), 100.0)}
    figures.reward_figure(Curves(x, reward, space, space), tmp_path / "r.png")
    (band,) = drawn[0].axes[0].collections
    y = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
    assert y.min() >= 0.0 and y.max() <= 1.0


def test_a_constant_space_is_drawn_constant(drawn, tmp_path) -> None:
    x = np.arange(1, 101)
    flat = np.full((3, 100), 3.0375e13)
    grow = np.tile(7000.0 + x, (3, 1))
    figures.state_actions_figure(Curves(x, {"flexible": grow, "flat": flat},
                                        {"flexible": grow, "flat": flat}, {}), tmp_path / "s.png")
    right = drawn[0].axes[1]
    low, high = right.get_ylim()
    assert low == 0.0 and high == pytest.approx(3.0375e13 * 1.15)
    labels = [t.get_text() for t in right.get_yticklabels()]
    assert "3.15" not in labels and "2.90" not in labels
    columns = {"episode": x, "reward": np.zeros(100), "state_actions": flat[0]}
    figures.runs_figure([("flat", columns)], tmp_path / "p.png", window=7)
    assert drawn[1].axes[1].get_ylim()[0] == 0.0


def test_flat_has_its_own_panel(drawn, tmp_path) -> None:
    figures.state_actions_figure(curves(), tmp_path / "s.png", title="taxi (declared world)")
    left, right = drawn[0].axes
    assert {line.get_label() for line in left.get_lines()} == {figures.LABELS["strict"],
                                                               figures.LABELS["flexible"]}
    assert {line.get_label() for line in right.get_lines()} == {figures.LABELS["flat"]}
    assert left.get_ylim()[1] < 1e5, "the hierarchies are not squeezed by flat's size"
    assert "taxi (declared world)" in left.get_title()
    figures.state_actions_figure(curves(("strict", "flexible")), tmp_path / "t.png")
    assert len(drawn[1].axes) == 1


def test_single_runs_side_by_side(drawn, tmp_path) -> None:
    c = curves(("strict",), runs=1, episodes=50)
    columns = {"episode": c.episodes, "reward": c.reward["strict"][0],
               "state_actions": c.state_actions["strict"][0]}
    figures.runs_figure([("a", columns), ("b", columns)], tmp_path / "p.png", window=7)
    axes = drawn[0].axes
    assert len(axes) == 4
    top = axes[0]
    for a, b in ((axes[0], axes[1]), (axes[2], axes[3])):  # one y scale per row
        assert a.get_shared_y_axes().joined(a, b)
    assert axes[0].get_shared_x_axes().joined(axes[0], axes[2])  # one x scale per column
    smooth = [line for line in top.get_lines() if "moving average of 7" in line.get_label()]
    assert len(smooth) == 1
    assert np.allclose(smooth[0].get_ydata(), figures.moving_average(columns["reward"], 7))


def test_compare_titles_name_the_domain_and_the_world(monkeypatch, tmp_path) -> None:
    from pathlib import Path

    from flexhrl_cli.experiment import compare as cmp, comparison

    titles: list[str] = []
    for name in ("reward_figure", "state_actions_figure"):
        monkeypatch.setattr(figures, name, lambda c, path, title="", dpi=None: titles.append(title))
    taxi = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
    config = comparison.make_config(taxi, controls=("strict",), runs=1, episodes=3, world="declared")
    figures.comparison_figures(cmp.compare(config, tmp_path, jobs=1))
    assert titles == ["taxi (declared world)"] * 2
