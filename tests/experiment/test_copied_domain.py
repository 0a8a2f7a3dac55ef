"""A copied domain is its own (issue 23, item 6): its models go where its own YAML says, a line
says where before they are fitted, a missing corpus is called missing, and another domain's
models are not overwritten."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment import runs

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def copy_taxi(tmp_path: Path, *, corpus: bool = True, name: str = "mytaxi") -> Path:
    """domains/taxi.yaml copied into a folder of its own, with the grammar beside it."""
    (tmp_path / "grammars").symlink_to(ROOT / "grammars")
    (tmp_path / "domains" / "taxi").mkdir(parents=True)
    if corpus:
        shutil.copy(ROOT / "domains" / "taxi" / "corpus.jsonl", tmp_path / "domains" / "taxi")
    text = (ROOT / "domains" / "taxi.yaml").read_text().replace("name: taxi", f"name: {name}", 1)
    path = tmp_path / "domains" / f"{name}.yaml"
    path.write_text(text)
    return path


def one_line(result) -> str:
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    return lines[0]


def test_models_resolve_beside_the_yaml_that_names_them(tmp_path: Path, monkeypatch) -> None:
    path = copy_taxi(tmp_path)
    monkeypatch.chdir(ROOT)  # wherever the command runs from
    domain = load_domain(path)
    assert Path(domain.models.output) == (tmp_path / "domains" / "taxi" / "models").resolve()
    assert Path(domain.models.corpus).parent == Path(domain.models.output).parent
    import flexhrl_cli.models.fit as fit

    fitted, said = [], []
    monkeypatch.setattr(fit, "fit_models", lambda d, progress=None: fitted.append(d))
    assert runs.ensure_models(domain, said.append) == "no fitted models yet"
    assert fitted == [domain]
    assert said == [f"fitting the models (no fitted models yet) into {domain.models.output} "
                    f"(models.output of {path})"]


def test_a_missing_corpus_is_called_missing(tmp_path: Path, monkeypatch) -> None:
    path = copy_taxi(tmp_path, corpus=False)
    monkeypatch.chdir(tmp_path)
    text = one_line(runner.invoke(app, ["train", str(path), "--world", "learnt",
                                        "--episodes", "5", "--out", str(tmp_path / "run")]))
    assert "models.corpus: the corpus is missing" in text
    assert "found 'domains/taxi/corpus.jsonl'" in text
    assert not (tmp_path / "run").exists()
    # also when models fitted earlier are still there (it used to say "the corpus changed")
    models = tmp_path / "domains" / "taxi" / "models"
    models.mkdir()
    (models / "manifest.json").write_text(json.dumps({"domain": "mytaxi"}))
    text = one_line(runner.invoke(app, ["simulate", str(path), "--world", "learnt"]))
    assert "the corpus is missing" in text and "changed" not in text


def test_another_domains_models_are_not_overwritten(tmp_path: Path, monkeypatch) -> None:
    """A copy renamed but still naming the original's models.output is stopped, in one line,
    before anything is fitted over the original's models."""
    path = copy_taxi(tmp_path).relative_to(tmp_path)
    monkeypatch.chdir(tmp_path)
    models = Path("domains") / "taxi" / "models"
    models.mkdir()
    original = json.dumps({"format": "flexhrl-models", "domain": "taxi"})
    (models / "manifest.json").write_text(original)
    text = one_line(runner.invoke(app, ["train", str(path), "--world", "learnt",
                                        "--episodes", "5", "--out", "run"]))
    assert "models.output: the models folder holds another domain's models" in text
    assert "found 'domains/taxi/models (fitted for 'taxi')'" in text and "models.output: mytaxi/models" in text
    assert (models / "manifest.json").read_text() == original
    assert sorted(p.name for p in models.iterdir()) == ["manifest.json"]


@pytest.mark.parametrize("manifest", ["[1, 2]", "{not json", '{"domain": 3}'])
def test_a_damaged_manifest_is_left_to_the_refit(tmp_path: Path, manifest: str) -> None:
    path = copy_taxi(tmp_path)
    models = tmp_path / "domains" / "taxi" / "models"
    models.mkdir()
    (models / "manifest.json").write_text(manifest)
    runs.check_models_folder(load_domain(path))  # no refusal: models_status says what is wrong
