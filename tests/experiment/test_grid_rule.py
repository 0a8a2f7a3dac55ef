"""bench/grid_rule.py: the rule's step 2 and 3 figures, issue 19's bound and the noise clause
(docs/user-model-selection.md), on hand-made cell files whose figures are worked out here."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import flexhrl_cli  # imported first, as the suite's earlier tests do: the installed package

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("grid_rule", ROOT / "bench" / "grid_rule.py")
rule = importlib.util.module_from_spec(_spec)
_path = list(sys.path)
_spec.loader.exec_module(rule)  # a bench script: it puts the checkout first on sys.path ...
sys.path[:] = _path  # ... which spawned workers of later tests would import flexhrl_cli from


def _cell(folder: Path, seed: int, user: str, policies, size: int = 60) -> None:
    """A cell file: ``policies`` as (control, fitted reward, source reward)."""
    data = {"cell": {"follow": 1.0, "strict_every": 0, "size": size, "corpus_seed": seed,
                     "user": user, "error_rate": 0.2},
            "policies": [{"control": c, "run": i // 2, "fitted": {"reward": f},
                          "source": {"reward": s}} for i, (c, f, s) in enumerate(policies)]}
    (folder / "cells").mkdir(parents=True, exist_ok=True)
    (folder / "cells" / f"seed{seed}-n{size}-{user}.json").write_text(json.dumps(data))


def test_the_figures_of_one_grid_by_hand(tmp_path):
    a = tmp_path / "a"
    # seed 0: gaps +10 and +40 (strict, flexible); both worlds say flexible
    _cell(a, 0, "m", [("strict", 0.0, -10.0), ("flexible", 50.0, 10.0)])
    # seed 1: gaps -5 and -20; the fitted world says strict (-10), the source flexible (+5)
    _cell(a, 1, "m", [("strict", 20.0, 25.0), ("flexible", 10.0, 30.0)])
    _cell(a, 2, "m", [("strict", 0.0, 500.0), ("flexible", 0.0, 0.0)], size=21)  # left out
    f = rule.figures(rule.read_cells(a), bound=30.0)
    assert f["cells"] == 2 and f["agree"] == 1
    assert math.isclose(f["mean_abs_gap"], (10 + 40 + 5 + 20) / 4)
    assert (f["within"], f["policies"], f["strict_within"], f["flexible_within"]) == (3, 4, 2, 1)
    assert f["cells_all_within"] == 1
    assert math.isclose(f["strict_mean_gap"], 2.5) and math.isclose(f["flexible_mean_gap"], 10.0)


def test_the_paired_difference_and_the_noise_clause_by_hand(tmp_path):
    default, better, close = tmp_path / "d", tmp_path / "b", tmp_path / "c"
    for seed, gap in enumerate((20.0, 30.0, 40.0)):  # the default's per-cell mean |gap|
        _cell(default, seed, "old", [("strict", gap, 0.0), ("flexible", -gap, 0.0)])
    for seed, gap in enumerate((10.0, 19.0, 31.0)):  # lower by 10, 11, 9: a clear win
        _cell(better, seed, "new", [("strict", gap, 0.0), ("flexible", gap, 0.0)])
    for seed, gap in enumerate((0.0, 40.0, 35.0)):  # lower by 20, higher by 10, lower by 5
        _cell(close, seed, "new", [("strict", gap, 0.0), ("flexible", 0.0, gap)])
    d = rule.read_cells(default)
    p = rule.paired(d, rule.read_cells(better))
    assert p["cells"] == 3 and math.isclose(p["mean"], -10.0)
    assert math.isclose(p["sd"], 1.0) and math.isclose(p["se"], 1 / math.sqrt(3))
    assert (p["min"], p["max"]) == (-11.0, -9.0) and p["beats_default"]
    q = rule.paired(d, rule.read_cells(close))
    assert math.isclose(q["mean"], -5.0)  # lower on average, but inside twice its error
    assert math.isclose(q["sd"], math.sqrt(((-15) ** 2 + 15 ** 2 + 0) / 2))
    assert not q["beats_default"]


def _where_flexhrl_is() -> str:
    import flexhrl_cli
    return flexhrl_cli.__file__


def test_loading_the_script_leaves_spawned_workers_the_installed_flexhrl():
    # grid_rule.py puts the checkout first on sys.path; left there, every worker spawned by a
    # later test (compare, grid) imported flexhrl_cli from the checkout instead of the
    # installed package, where a non-editable install has no compiled extension (CI failed so)
    import multiprocessing

    assert str(ROOT) in _path or str(ROOT) not in sys.path  # (other imports may add theirs)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        assert pool.apply(_where_flexhrl_is) == flexhrl_cli.__file__


_cspec = importlib.util.spec_from_file_location("grid_chance", ROOT / "bench" / "grid_chance.py")
chance = importlib.util.module_from_spec(_cspec)
_path_before_chance = list(sys.path)
_cspec.loader.exec_module(chance)  # it loads grid_rule, which puts the checkout first again ...
sys.path[:] = _path_before_chance  # ... and is put back, as above (CI's non-editable install failed without)


def test_bias_and_chance_by_hand(tmp_path):
    from statistics import NormalDist

    a, b = tmp_path / "draw-a", tmp_path / "draw-b"
    # one design, a corpus in each draw; strict gaps 10, 30 and -10, 50 (corpus means 20, 20),
    # flexible gaps 0, 0 and 4, 4 (means 0, 4)
    _cell(a, 0, "m", [("strict", 10.0, 0.0), ("flexible", 0.0, 0.0),
                      ("strict", 30.0, 0.0), ("flexible", 0.0, 0.0)])
    _cell(b, 0, "m", [("strict", -10.0, 0.0), ("flexible", 4.0, 0.0),
                      ("strict", 50.0, 0.0), ("flexible", 4.0, 0.0)])
    _cell(b, 1, "m", [("strict", 900.0, 0.0), ("flexible", 0.0, 0.0)], size=21)  # left out
    d = chance.decompose([a, b], min_size=60, bound=30.0)
    (design, per), = d["designs"].items()
    assert design == (1.0, 0, 60, 0.2)
    s, f = per["strict"], per["flexible"]
    assert (s["corpora"], s["policies"], s["within"]) == (2, 4, 3)
    assert math.isclose(s["bias"], 20.0) and math.isclose(s["se"], 0.0, abs_tol=1e-12)
    sd = math.sqrt((10 ** 2 + 10 ** 2 + 30 ** 2 + 30 ** 2) / 3)
    assert math.isclose(s["spread"], sd)
    n = NormalDist(20.0, sd)
    assert math.isclose(s["expected"], 4 * (n.cdf(30) - n.cdf(-30)))
    z = NormalDist(0.0, sd)
    assert math.isclose(s["unbiased"], 4 * (z.cdf(30) - z.cdf(-30)))
    assert math.isclose(f["bias"], 2.0) and math.isclose(f["se"], math.sqrt(8) / math.sqrt(2))
    assert f["within"] == 4 and math.isclose(f["spread"], math.sqrt(4 * 4 / 3))
    assert d["totals"]["strict"]["within"] == 3 and d["totals"]["flexible"]["policies"] == 4
    # which world the spread comes from: the corpora's mean rewards (all source rewards are 0)
    assert math.isclose(s["fitted_sd"], 0.0, abs_tol=1e-12) and s["source_sd"] == 0.0
    assert math.isclose(f["fitted_sd"], math.sqrt(8)) and f["source_sd"] == 0.0
