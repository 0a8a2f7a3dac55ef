"""flexhrl compare: paired multi-run comparisons, independent of --jobs, resumable, with figures."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.experiment import compare as cmp, comparison, summary as csummary
from flexhrl_cli.render.figures import comparison_figures
from flexhrl_cli.experiment.train import CURVE_COLUMNS, TrainConfig, train
from flexhrl_cli.domain import load_domain

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
RUNS, EPISODES = 2, 30
CONTROLS = ("strict", "flexible")


def config(controls=CONTROLS, runs=RUNS, episodes=EPISODES, seed=5) -> comparison.CompareConfig:
    return comparison.make_config(TAXI, controls=controls, runs=runs, episodes=episodes, seed=seed,
                           world="declared")


def curves_of(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((folder / "runs").glob("*.csv"))}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """The uninterrupted comparison, in this process (--jobs 1)."""
    folder = tmp_path_factory.mktemp("reference")
    comparison_figures(cmp.compare(config(), folder, jobs=1))
    return folder


def test_seeds_are_paired_and_spawned() -> None:
    specs = comparison.run_specs(config())
    assert len(specs) == RUNS * len(CONTROLS)
    expected = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(5).spawn(RUNS)]
    for control in CONTROLS:
        assert [s.seed for s in specs if s.control == control] == expected


def test_jobs_do_not_change_results(reference: Path, tmp_path: Path) -> None:
    cmp.compare(config(), tmp_path, jobs=2)
    assert curves_of(tmp_path) == curves_of(reference)
    assert len(curves_of(reference)) == RUNS * len(CONTROLS)
    assert (tmp_path / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()


def test_a_run_is_a_pure_function_of_its_seed(reference: Path) -> None:
    spec = comparison.run_specs(config())[1]
    rows = train(load_domain(TAXI), TrainConfig(control=spec.control, episodes=EPISODES,
                                                seed=spec.seed)).curve_dicts()
    read = comparison.read_curve(comparison.curve_path(reference, spec), EPISODES)
    assert read is not None
    assert np.allclose(read["reward"], [r["reward"] for r in rows])


def test_resume_after_interruption(reference: Path, tmp_path: Path, monkeypatch) -> None:
    def stop_after_first(spec) -> None:
        raise KeyboardInterrupt  # Ctrl-C while the other runs are still being trained

    with pytest.raises(cmp.CompareInterrupted) as stopped:
        cmp.compare(config(), tmp_path, jobs=2, on_run=stop_after_first)
    assert (stopped.value.kept, stopped.value.total) == (1, RUNS * len(CONTROLS))
    assert len(curves_of(tmp_path)) == 1
    assert not list(tmp_path.rglob("*.tmp")), "no partial file is left"
    assert not (tmp_path / "summary.json").exists()

    calls: list[tuple] = []
    real = cmp.run_one

    def counting(*args):
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(cmp, "run_one", counting)
    saved = comparison.read_config(tmp_path)
    result = cmp.compare(saved, tmp_path, jobs=1, resume=True)
    assert len(calls) == RUNS * len(CONTROLS) - 1 and len(result.kept) == 1
    assert curves_of(tmp_path) == curves_of(reference)
    assert (tmp_path / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()

    # a lost (or truncated) run is the only one trained again; the others are not touched
    lost = tmp_path / "runs" / "flexible-1.csv"
    lost.unlink()
    truncated = tmp_path / "runs" / "strict-0.csv"
    truncated.write_text("\n".join(truncated.read_text().splitlines()[:5]) + "\n")
    others = {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*.csv")
              if p != truncated}
    calls.clear()
    cmp.compare(saved, tmp_path, jobs=1, resume=True)
    assert sorted((c[1], c[2]) for c in calls) == sorted(
        (s.control, s.seed) for s in comparison.run_specs(saved) if s.name in ("flexible-1", "strict-0"))
    assert all(p.stat().st_mtime_ns == t for p, t in others.items())
    assert curves_of(tmp_path) == curves_of(reference)


def test_files_are_written_and_readable(reference: Path) -> None:
    import matplotlib.image

    for name in ("reward.png", "state_actions.png"):
        path = reference / name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        image = matplotlib.image.imread(path)
        assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 300
        assert image.std() > 0.01  # something is drawn
    for path in (reference / "runs").glob("*.csv"):
        lines = path.read_text().splitlines()
        assert tuple(lines[0].split(",")) == CURVE_COLUMNS and len(lines) == EPISODES + 1
    saved = json.loads((reference / "compare.json").read_text())
    assert saved["controls"] == list(CONTROLS) and saved["runs"] == RUNS
    assert saved["episodes"] == EPISODES and saved["seed"] == 5 and saved["world"] == "declared"
    assert Path(saved["domain"]) == TAXI


def test_summary_fields(reference: Path) -> None:
    s = json.loads((reference / "summary.json").read_text())
    assert set(s["controls"]) == set(CONTROLS)
    for control, c in s["controls"].items():
        per_run = c["final_reward"]["per_run"]
        assert len(per_run) == RUNS
        assert c["final_reward"]["mean"] == pytest.approx(np.mean(per_run), abs=1e-5)
        assert c["final_reward"]["std"] == pytest.approx(np.std(per_run, ddof=1), abs=1e-5)
        assert len(c["state_actions"]["final_per_run"]) == RUNS
        assert c["state_actions"]["initial"] > 0
        assert {"episode", "primitive_steps", "final_return"} <= set(c["reach_95"])
        # final reward = mean of the last 10 % of episodes, read back from the CSV
        curve = comparison.read_curve(reference / "runs" / f"{control}-0.csv", EPISODES)
        assert per_run[0] == pytest.approx(curve["reward"][-3:].mean(), abs=1e-5)
    assert {"growth", "final", "definition"} <= set(s["all_states_growth_ratio"])
    for control, c in s["controls"].items():
        switch = c["switch_state_actions"]
        assert len(switch["final_per_run"]) == len(c["outside_state_actions"]["final_per_run"])
        assert 0 <= switch["final_mean"] <= c["outside_state_actions"]["final_mean"]
    assert s["switch_growth"]["strict"]["switch_state_actions"] == 0
    assert "landing" in s["switch_growth"]["definition"]
    (test,) = s["tests"]
    assert (test["a"], test["b"]) == CONTROLS
    assert {"statistic", "p"} <= set(test["mann_whitney_u"])
    assert test["wilcoxon"]["zero_method"] == "wilcox" and test["wilcoxon"]["paired"] is True


def test_moving_average() -> None:
    x = np.array([[1.0, 3.0, 5.0, 7.0]])
    assert np.allclose(csummary.moving_average(x, 2), [[1.0, 2.0, 4.0, 6.0]])
    assert np.allclose(csummary.moving_average(x, 1), x)


def test_flat_control(tmp_path: Path) -> None:
    result = cmp.compare(config(controls=("strict", "flat"), runs=1, episodes=10), tmp_path,
                         jobs=1)
    assert set(result.summary["controls"]) == {"strict", "flat"}
    assert (tmp_path / "runs" / "flat-0.csv").exists()


runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


def test_cli_compare_and_resume(tmp_path: Path, reference: Path) -> None:
    out = tmp_path / "cmp"
    result = invoke("compare", TAXI, "--controls", "strict,flexible", "--runs", RUNS,
                    "--episodes", EPISODES, "--seed", 5, "--jobs", 1, "--world", "declared",
                    "--out", out)
    assert result.exit_code == 0, result.output
    for text in ("final avg reward", "growth by switching", "old counting", "Mann–Whitney",
                 "Wilcoxon", "strict vs flexible"):
        assert text in result.output
    assert curves_of(out) == curves_of(reference)
    (out / "runs" / "strict-1.csv").unlink()
    result = invoke("compare", "--resume", out, "--jobs", 1)
    assert result.exit_code == 0, result.output
    assert "3 runs kept" in result.output
    assert curves_of(out) == curves_of(reference)
    bad = invoke("compare", "--resume", out, "--runs", 3)
    assert bad.exit_code == 2 and "--runs" in bad.output and "Traceback" not in bad.output
    assert len(bad.output.strip().splitlines()) == 1


def test_cli_errors_are_one_line(tmp_path: Path, monkeypatch) -> None:
    for args in (("compare", TAXI, "--controls", "strict,sideways"),
                 ("compare", "--resume", tmp_path),
                 ("compare",)):
        result = invoke(*args)
        assert result.exit_code == 2, result.output
        assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("no ray here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    result = invoke("compare", TAXI, "--controls", "strict", "--runs", 1, "--episodes", 5,
                    "--backend", "ray", "--out", tmp_path / "ray")
    assert result.exit_code == 2, result.output
    assert "pip install .[ray]" in result.output and "Traceback" not in result.output


def test_ray_backend(reference: Path, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        cmp.compare(config(), tmp_path, backend="ray")
    finally:
        ray.shutdown()
    assert curves_of(tmp_path) == curves_of(reference)
    assert (tmp_path / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()


def test_progress_moves_during_runs_and_changes_nothing(reference: Path, tmp_path: Path) -> None:
    seen: list[dict] = []
    cmp.compare(config(), tmp_path / "one", jobs=1, on_progress=seen.append)
    every = cmp.PROGRESS_EVERY["local"]
    for spec in comparison.run_specs(config()):  # in-process: every 10 dialogues, then the last one
        counts = [u[spec.name] for u in seen if spec.name in u]
        assert counts == list(range(every, EPISODES + 1, every)), spec.name
    assert curves_of(tmp_path / "one") == curves_of(reference)
    assert ((tmp_path / "one" / "summary.json").read_bytes()
            == (reference / "summary.json").read_bytes())
    seen.clear()
    cmp.compare(config(), tmp_path / "two", jobs=2, on_progress=seen.append)
    names = {s.name for s in comparison.run_specs(config())}
    assert all(set(u) <= names and all(0 <= n <= EPISODES for n in u.values()) for u in seen)
    assert curves_of(tmp_path / "two") == curves_of(reference)


def test_the_progress_bar_counts_dialogues_of_all_runs() -> None:
    from flexhrl_cli.render.compare import CompareProgress

    bar = CompareProgress("taxi", episodes=100)
    bar.on_start(total=4, kept=1)
    task = bar.progress.tasks[0]
    assert (task.total, task.completed) == (400, 100)
    bar.on_progress({"strict-1": 30, "flexible-1": 50, "strict-2": 0})
    assert task.completed == 180 and len(bar.progress.tasks) == 3  # the bar + a line per run
    # in progress; a queued run gets no line
    bar.on_run(comparison.RunSpec("strict", 1, 0))
    assert task.completed == 250 and len(bar.progress.tasks) == 2
    assert "runs 2/4" in task.fields["unit"]
    bar.stop()


def test_too_few_runs_for_the_wilcoxon_test_are_warned(reference: Path) -> None:
    from scipy import stats

    for n in range(1, 9):  # the exact test's smallest p, every difference positive
        assert csummary.wilcoxon_min_p(n) == pytest.approx(
            stats.wilcoxon(np.arange(1, n + 1), np.zeros(n), method="exact").pvalue)
    assert csummary.too_few_runs(5, 2) is not None and "--runs 6" in csummary.too_few_runs(5, 2)
    assert csummary.too_few_runs(6, 2) is None and csummary.too_few_runs(2, 1) is None
    summary = json.loads((reference / "summary.json").read_text())
    assert len(summary["warnings"]) == 1 and "p < 0.05" in summary["warnings"][0]
