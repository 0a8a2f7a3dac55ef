"""flexhrl grid: cells and seeds, the table by hand, and a tiny grid that is the same resumed,
with any --jobs and on Ray; bad grid files are one line with file:line and key path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import SpecError
from flexhrl_cli.experiment import grid as g
from flexhrl_cli.experiment.fidelity import _run_population
from flexhrl_cli.experiment.grid_cell import fit_overrides, source_world
from flexhrl_cli.experiment.grid_spec import Cell, cells, read_grid, seeds
from flexhrl_cli.experiment.grid_table import rows

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
POPULATION = ROOT / "domains" / "quiz" / "population.yaml"
TINY = f"""format: flexhrl-grid
version: 1
domain: {QUIZ}
population: {POPULATION}
axes:
  follow: [1.0]
  strict_every: [0, 3]
  size: [5]
  corpus_seed: [0]
  user: [bigram]
  error_rate: [0.2]
budget: {{runs: 2, episodes: 8, dialogues: 4}}
quick:
  axes: {{strict_every: [3]}}
  budget: {{runs: 1, episodes: 4, dialogues: 2}}
"""


def write(tmp_path: Path, text: str = TINY, name: str = "grid.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def outputs(folder: Path) -> dict[str, bytes]:
    """What must be byte-identical: the cells' results and the tables."""
    files = sorted((folder / "cells").glob("*.json")) + [folder / "table.json",
                                                          folder / "table.csv"]
    return {p.name: p.read_bytes() for p in files}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """The uninterrupted tiny grid, in this process (--jobs 1)."""
    folder = tmp_path_factory.mktemp("reference")
    spec = read_grid(write(folder, name="tiny.yaml"))
    g.run_grid(spec, folder / "out", jobs=1)
    return folder / "out"


# --------------------------------------------------------------------------- cells and seeds


def test_the_bundled_grid_has_the_declared_designs_and_a_quick_subset() -> None:
    full = read_grid(ROOT / "domains" / "quiz" / "grid.yaml")
    assert full.axes["follow"] == (1.0, 0.8, 0.5) and full.axes["strict_every"] == (0, 3)
    assert full.axes["size"] == (21, 60) and len(full.axes["corpus_seed"]) == 3
    assert set(full.axes["user"]) == {"bigram", "context-last", "context-pending", "state"}
    assert len(cells(full)) == 144
    quick = read_grid(ROOT / "domains" / "quiz" / "grid.yaml", quick=True)
    assert set(cells(quick)) <= set(cells(full)) and len(cells(quick)) == 16


def test_every_user_model_of_the_grid_names_its_fallback_person() -> None:
    """The quiz's YAML declares the fitted fallback, keep_act and fitted G rules; a grid value
    means one model whatever the YAML says (the documented rows of bigram, context and state
    ran the declared person and the declared G rules)."""
    from flexhrl_cli.experiment.grid_spec import USER_MODELS

    for name, overrides in USER_MODELS.items():
        models = load_domain(QUIZ, overrides=list(overrides)).models
        assert models.fallback == ("fitted" if "fitted-person" in name else "declared")
        kinds = int(name.split("-")[1]) if name.startswith("latent-") else 1
        assert models.kinds == kinds, name
        assert models.keep_act == ("keep-act" in name), name
        assert models.subtask_fallback == ("fitted" if "fitted-g" in name
                                           else "declared"), name
        assert models.keep_choice == (name.endswith("keep-choice") or "repeat-declared" in name
                                      or "insist-declared" in name), name
        assert models.insist_declared == ("insist-declared" in name), name
        assert models.repeat_declared == ("repeat-declared" in name), name
        assert models.repeat_turns == ("same_subtask" if "same-subtask-repeats" in name
                                       else "all"), name
        assert models.initiative == ("events" if "initiative-events" in name
                                     else "user"), name
        assert models.fallback_check == ("changes" if name.endswith("check-changes")
                                         else "sets"), name


def test_seeds_are_paired_and_depend_on_the_index_only(tmp_path: Path) -> None:
    spec = read_grid(write(tmp_path), seed=7)
    a, b = cells(spec)
    assert seeds(spec, a)["training"] == seeds(spec, b)["training"]  # paired across cells
    train, corpus, evaluation = np.random.SeedSequence(7).spawn(3)
    assert seeds(spec, a)["training"] == [int(s.generate_state(1)[0]) for s in train.spawn(2)]
    assert seeds(spec, a)["corpus"] == int(corpus.spawn(1)[0].generate_state(1)[0])
    assert seeds(spec, a)["evaluation"] == int(evaluation.generate_state(1)[0])
    other = Cell(1.0, 0, 5, 3, "bigram", 0.2)  # index 3: the same seed whatever the count
    fresh = np.random.SeedSequence(7).spawn(3)[1]  # spawn counts its children: a fresh one
    assert seeds(spec, other)["corpus"] == int(fresh.spawn(4)[3].generate_state(1)[0])
    assert seeds(read_grid(write(tmp_path), seed=8), a) != seeds(spec, a)


# --------------------------------------------------------------------------- the table by hand


def _policy(control: str, run: int, source: float, fitted: float, support=None) -> dict:
    return {"control": control, "run": run, "seed": run,
            "source": {"reward": source, "success": 1.0, "steps": 10.0},
            "fitted": {"reward": fitted, "success": 0.5, "steps": 10.0}, "support": support}


def test_rows_by_hand() -> None:
    spec = read_grid(ROOT / "domains" / "quiz" / "grid.yaml")

    def result(seed: int, policies: list[dict]) -> dict:
        return {"cell": Cell(1.0, 0, 60, seed, "bigram", 0.2).as_dict(), "policies": policies}

    # seed 0: source says flexible by 10 and 30, fitted says strict by 5 and 15
    # seed 1: source flexible by 20 and 40, fitted flexible by 5 and 25
    results = [result(0, [_policy("strict", 0, 0, 10, {"steps": 100, "off_support": 10}),
                          _policy("flexible", 0, 10, 5, {"steps": 100, "off_support": 30}),
                          _policy("strict", 1, 10, 20, {"steps": 50, "off_support": 0}),
                          _policy("flexible", 1, 40, 5, {"steps": 50, "off_support": 0})]),
               result(1, [_policy("strict", 0, 0, 0, {"steps": 100, "off_support": 0}),
                          _policy("flexible", 0, 20, 5, {"steps": 100, "off_support": 0}),
                          _policy("strict", 1, 0, 0, {"steps": 100, "off_support": 10}),
                          _policy("flexible", 1, 40, 25, {"steps": 100, "off_support": 0})])]
    (row,) = rows(spec, results)
    assert row["samples"] == 4 and row["corpus_seeds"] == 2
    assert row["strict_source"]["mean"] == 2.5 and row["flexible_source"]["mean"] == 27.5
    assert row["strict_fitted"]["mean"] == 7.5 and row["flexible_fitted"]["mean"] == 10.0
    # paired differences: source 10, 30, 20, 40 (mean 25); fitted -5, -15, 5, 25 (mean 2.5)
    source, fitted = row["verdict_source"], row["verdict_fitted"]
    assert source["winner"] == "flexible" and source["gap"]["mean"] == 25.0
    sd = np.std([10, 30, 20, 40], ddof=1)
    assert source["gap"]["high"] - 25.0 == pytest.approx(3.182446 * sd / 2, abs=1e-3)
    assert fitted["winner"] == "flexible" and fitted["gap"]["mean"] == 2.5
    assert row["agree"] and row["agree_seeds"] == 1  # seed 0 disagrees, seed 1 agrees
    assert row["gap_strict"] == 5.0 and row["gap_flexible"] == -17.5
    assert row["off_support_share"] == pytest.approx(50 / 700, abs=1e-4)
    results[0]["policies"][0]["support"] = None  # one world that does not count: missing
    assert rows(spec, results)[0]["off_support_share"] is None
    for p in results[1]["policies"]:
        p["fitted"]["reward"] = -p["fitted"]["reward"]  # the fitted world now says strict
    (row,) = rows(spec, results)
    assert row["verdict_fitted"]["winner"] == "strict" and not row["agree"]


# --------------------------------------------------------------------------- a tiny grid


def test_the_tiny_grid_writes_its_cells_and_tables(reference: Path) -> None:
    names = {p.stem for p in (reference / "cells").glob("*.json")}
    assert len(names) == 2
    for name in names:
        work = reference / "work" / name
        assert (work / "corpus.jsonl").is_file() and (work / "models" / "manifest.json").is_file()
        assert {p.name for p in (work / "policies").iterdir()} == {
            "strict-0.npz", "strict-1.npz", "flexible-0.npz", "flexible-1.npz"}
        data = json.loads((reference / "cells" / f"{name}.json").read_text())
        assert data["corpus"]["dialogues"] == 5 and len(data["policies"]) == 4
    table = json.loads((reference / "table.json").read_text())
    assert len(table["rows"]) == 2
    assert (reference / "table.csv").read_text().count("\n") == 3


def test_jobs_do_not_change_results(reference: Path, tmp_path: Path) -> None:
    spec = read_grid(write(tmp_path, name="tiny.yaml"))
    g.run_grid(spec, tmp_path / "out", jobs=2)
    assert outputs(tmp_path / "out") == outputs(reference)


def test_a_resumed_grid_is_byte_identical(reference: Path, tmp_path: Path) -> None:
    spec = read_grid(write(tmp_path, name="tiny.yaml"))
    folder = tmp_path / "out"

    def stop(cell) -> None:
        raise KeyboardInterrupt

    with pytest.raises(g.GridInterrupted) as caught:
        g.run_grid(spec, folder, jobs=1, on_cell=stop)
    assert (caught.value.kept, caught.value.total) == (1, 2)
    assert len(list((folder / "cells").glob("*.json"))) == 1
    assert not (folder / "table.json").exists()
    resumed, _ = g.plan(None, resume=folder)
    result = g.run_grid(resumed, folder, jobs=1, resume=True)
    assert len(result.kept) == 1 and len(result.computed) == 1
    assert outputs(folder) == outputs(reference)


def test_a_cell_of_another_seed_is_not_kept(reference: Path, tmp_path: Path) -> None:
    spec = read_grid(write(tmp_path, name="tiny.yaml"), seed=3)
    cell = cells(spec)[0]
    other = g.cell_path(reference, cell)
    assert g.read_cell(other, cell, spec) is None  # written with seed 0
    assert g.read_cell(other, cell, read_grid(write(tmp_path, name="tiny.yaml"))) is not None


def test_ray_results_are_the_local_ones(reference: Path, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        g.run_grid(read_grid(write(tmp_path, name="tiny.yaml")), tmp_path / "out",
                   backend="ray")
    finally:
        ray.shutdown()
    assert outputs(tmp_path / "out") == outputs(reference)


def test_the_source_world_is_fidelitys_population_run(reference: Path) -> None:
    from flexhrl_cli.experiment.grid import cell_population
    from flexhrl_cli.experiment.population import read_population

    cell = Cell(1.0, 3, 5, 0, "bigram", 0.2)
    population = cell_population(read_population(POPULATION), cell)
    fit = fit_overrides(cell)
    domain = load_domain(QUIZ, overrides=list(fit))
    policy = reference / "work" / cell.name / "policies" / "flexible-0.npz"
    mine = source_world(lambda o: load_domain(QUIZ, overrides=list(o)), domain, population,
                        policy, "flexible", 11, 6, fit)
    theirs, _ = _run_population(domain, population, 11, 6, policy, 0.0, fit,
                                control="flexible")
    assert mine == {"reward": round(theirs.average_reward, 6),
                    "success": round(theirs.success_rate, 6),
                    "steps": round(theirs.average_length, 6)}


# --------------------------------------------------------------------------- the command


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("change, where", [
    (("version: 1", "version: 2"), ":2 version"),
    (("follow: [1.0]", "follow: [1.5]"), ":6 axes.follow[0]"),
    (("user: [bigram]", "user: [trigram]"), ":10 axes.user[0]"),
    (("size: [5]", "size: [5, 5]"), ":8 axes.size[1]"),
    (("  error_rate: [0.2]\n", "  error_rate: [0.2]\n  colour: [red]\n"), ":12 axes.colour"),
    (("{runs: 2,", "{runs: 0,"), ":12 budget.runs"),
    (("axes: {strict_every: [3]}", "axes: {strict_every: [4]}"), ":14 quick.axes.strict_every[0]"),
    (("population: ", "population: missing/"), ":4 population"),
])
def test_bad_grid_files_are_one_line_with_file_line_and_key_path(tmp_path: Path, change,
                                                                  where: str) -> None:
    path = write(tmp_path, TINY.replace(*change))
    with pytest.raises(SpecError):
        read_grid(path)
    result = invoke("grid", path, "--out", tmp_path / "out")
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and f"{path}{where}" in lines[0].replace("\n", ""), result.output
    assert "Traceback" not in result.output and not (tmp_path / "out").exists()
    assert "found ''" not in result.output  # a value is quoted once


def test_a_bad_grid_value_is_named_as_written(tmp_path: Path) -> None:
    path = write(tmp_path, TINY.replace("user: [bigram]", "user: [trigram]"))
    with pytest.raises(SpecError) as err:
        read_grid(path)
    assert err.value.found == "trigram"
    path = write(tmp_path, TINY.replace("{runs: 2,", "{runs: 0,"))
    with pytest.raises(SpecError) as err:
        read_grid(path)
    assert err.value.found == 0


def test_resume_refuses_options_that_contradict_the_saved_grid(reference: Path,
                                                               tmp_path: Path) -> None:
    result = invoke("grid", "--resume", reference, "--seed", 4)
    assert result.exit_code == 2 and "--seed" in result.output
    other = write(tmp_path, TINY.replace("episodes: 8", "episodes: 9"))
    result = invoke("grid", other, "--resume", reference)
    assert result.exit_code == 2 and "differs from the one being resumed" in result.output
    result = invoke("grid", "--resume", tmp_path / "nothing")
    assert result.exit_code == 2 and "no grid to resume here" in result.output
    result = invoke("grid", write(tmp_path, TINY.split("quick:")[0]), "--quick")
    assert result.exit_code == 2 and "quick" in result.output
