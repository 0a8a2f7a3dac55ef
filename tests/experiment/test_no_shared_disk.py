"""compare ships the domain to its workers: they never open the driver's paths.

The domain (YAML, grammar, corpus and fitted models) is copied into a temporary folder that is
removed as soon as the driver has read it (``on_start``), before any worker starts a run. The
runs must still complete, with the same curves as runs that could read the folder.
"""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

from flexhrl_cli.experiment import compare as cmp, comparison

ROOT = Path(__file__).resolve().parents[2]
TAXI_EPISODES, QUIZ_EPISODES = 30, 4


def curves_of(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((folder / "runs").glob("*.csv"))}


def make_copy(where: Path) -> Path:
    """domains/{taxi,quiz}.yaml and grammars/ under ``where``, a small quiz corpus beside."""
    (where / "domains").mkdir(parents=True)
    shutil.copytree(ROOT / "grammars", where / "grammars")
    for name in ("taxi.yaml", "quiz.yaml"):
        shutil.copy(ROOT / "domains" / name, where / "domains" / name)
    spec = importlib.util.spec_from_file_location("quiz_make_corpus",
                                                  ROOT / "domains" / "quiz" / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from flexhrl_cli.models.corpus import write_corpus
    from flexhrl_cli.domain import load_domain

    (where / "domains" / "quiz").mkdir()
    header, turns = module.generate(8, 3, 0.2, 0.3)
    write_corpus(where / "domains" / "quiz" / "corpus.jsonl", header, turns,
                 domain=load_domain(where / "domains" / "quiz.yaml", overrides=QUIZ_SET))
    return where


QUIZ_SET = ("models.structure.max_indegree=2",)  # a small T: fitted in a few seconds


def configs(where: Path) -> tuple[comparison.CompareConfig, comparison.CompareConfig]:
    taxi = comparison.make_config(where / "domains" / "taxi.yaml", controls=("strict", "flexible"),
                           runs=2, episodes=TAXI_EPISODES, seed=5, world="declared")
    quiz = comparison.make_config(where / "domains" / "quiz.yaml", controls=("flexible",), runs=1,
                           episodes=QUIZ_EPISODES, seed=3, world="learnt", overrides=QUIZ_SET)
    return taxi, quiz


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """The same comparisons in this process, with the domain folder in place."""
    where = make_copy(tmp_path_factory.mktemp("readable"))
    out = tmp_path_factory.mktemp("reference")
    taxi, quiz = configs(where)
    cmp.compare(taxi, out / "taxi", jobs=1)
    cmp.compare(quiz, out / "quiz", jobs=1)
    return out


def removed_after_reading(where: Path):
    def on_start(total: int, kept: int) -> None:
        shutil.rmtree(where)  # the driver has read everything it needs

    return on_start


def copied_config(where: Path, name: str) -> comparison.CompareConfig:
    return dict(zip(("taxi", "quiz"), configs(make_copy(where))))[name]


@pytest.mark.parametrize("name", ["taxi", "quiz"])
def test_local_workers_need_no_domain_files(references: Path, tmp_path: Path, name) -> None:
    where = tmp_path / "dom"
    config = copied_config(where, name)
    cmp.compare(config, tmp_path / name, jobs=2,
                on_start=removed_after_reading(where))
    assert not where.exists()
    assert curves_of(tmp_path / name) == curves_of(references / name)


def test_ray_without_a_shared_disk(references: Path, tmp_path: Path, monkeypatch) -> None:
    """flexhrl compare --backend ray on a local cluster; the folder goes once it is shipped."""
    import ray  # the suite is run with .[test,ray], as in CI
    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    real = cmp.make_shipment

    def ship_then_remove(domain, config):
        shipment = real(domain, config)
        shutil.rmtree(Path(config.domain).parents[1])  # <copy>/domains/X.yaml: all of <copy>
        return shipment

    monkeypatch.setattr(cmp, "make_shipment", ship_then_remove)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        for name in ("taxi", "quiz"):
            where = tmp_path / f"dom-{name}"
            c = copied_config(where, name)
            args = ["compare", c.domain, "--controls", ",".join(c.controls), "--runs", c.runs,
                    "--episodes", c.episodes, "--seed", c.seed, "--world", c.world,
                    "--backend", "ray", "--out", tmp_path / name]
            for override in c.overrides:
                args += ["--set", override]
            result = CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})
            assert result.exit_code == 0, result.output
            assert not where.exists()
            assert curves_of(tmp_path / name) == curves_of(references / name)
    finally:
        ray.shutdown()
