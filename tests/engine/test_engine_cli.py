"""The engine seen from the command line: `flexhrl info`'s engine line, FLEXHRL_ENGINE's errors
(one line, exit 2) in the commands that train (tests/cli/test_cli.py checks that --help loads no
compiled code)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.engine import engines

from .fakes import fake_adaptor

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


def last_line(result) -> str:
    assert result.exit_code == 0, result.output
    return result.output.strip().splitlines()[-1]


def one_error_line(result) -> str:
    assert result.exit_code == 2, result.output
    text = result.output.strip()
    assert "Traceback" not in text and len(text.splitlines()) == 1, text
    return text


@pytest.fixture
def taxi(tmp_path: Path) -> Path:
    """The taxi with 5 training dialogues and no learnt world."""
    data = yaml.safe_load(TAXI.read_text(encoding="utf-8"))
    data["learning"]["episodes"] = 5
    data.pop("models")
    data["grammar"] = str((TAXI.parent / data["grammar"]).resolve())
    path = tmp_path / "taxi.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def test_info_says_python_when_asked(monkeypatch, taxi) -> None:
    monkeypatch.setenv(engines.VARIABLE, "python")
    assert last_line(invoke("info", taxi)) == ("engine: declared world: pure Python "
                                               "(FLEXHRL_ENGINE=python)")


def test_info_says_compiled_where_it_runs(monkeypatch, taxi) -> None:
    fake_adaptor(monkeypatch)
    monkeypatch.delenv(engines.VARIABLE, raising=False)
    assert last_line(invoke("info", taxi)).startswith("engine: declared world: compiled (C")


def test_info_says_why_not(monkeypatch, taxi) -> None:
    fake_adaptor(monkeypatch, unsupported="a scripted policy: not compiled")
    monkeypatch.delenv(engines.VARIABLE, raising=False)
    assert last_line(invoke("info", taxi)) == ("engine: declared world: pure Python "
                                               "(a scripted policy: not compiled)")


def test_info_names_flat_control_apart_where_it_differs(monkeypatch, taxi) -> None:
    fake_adaptor(monkeypatch, unsupported=lambda h, env: "sparse weights" if len(h.tasks) == 1
                 else None)  # the flat baseline is one task
    monkeypatch.delenv(engines.VARIABLE, raising=False)
    line = last_line(invoke("info", taxi))
    assert line.startswith("engine: declared world: compiled (C")
    assert line.endswith(", flat control: pure Python (sparse weights)")


def test_info_names_a_learnt_world_it_cannot_know_yet(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv(engines.VARIABLE, "python")
    data = yaml.safe_load(TAXI.read_text(encoding="utf-8"))
    data["grammar"] = str((TAXI.parent / data["grammar"]).resolve())
    data["models"]["output"] = str(tmp_path / "none-yet")
    data["models"]["corpus"] = str((TAXI.parent / data["models"]["corpus"]).resolve())
    path = tmp_path / "taxi.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    line = last_line(invoke("info", path))
    assert line.startswith("engine: declared world")
    assert "learnt world" in line and "not known before its models are fitted" in line


def test_info_reports_a_refused_engine_without_failing(monkeypatch, taxi) -> None:
    fake_adaptor(monkeypatch, available=False)
    monkeypatch.setenv(engines.VARIABLE, "compiled")
    line = last_line(invoke("info", taxi))
    assert line.startswith("engine: declared world: none, training stops: FLEXHRL_ENGINE: the "
                           "compiled engine cannot run here: ")


@pytest.mark.parametrize("command", [("train", "--out", "{tmp}/t"),
                                     ("compare", "--runs", "2", "--controls", "strict",
                                      "--jobs", "1", "--out", "{tmp}/c")])
def test_training_refuses_an_unavailable_compiled_engine(monkeypatch, taxi, tmp_path,
                                                         command) -> None:
    fake_adaptor(monkeypatch, available=False)
    monkeypatch.setenv(engines.VARIABLE, "compiled")
    args = [command[0], taxi, *(a.format(tmp=tmp_path) for a in command[1:])]
    line = one_error_line(invoke(*args))
    assert line.startswith("error: FLEXHRL_ENGINE: the compiled engine cannot run here: ")
    assert line.endswith("(found 'compiled', expected auto or python)")
    assert not (tmp_path / "t").exists() and not (tmp_path / "c" / "summary.json").exists()


def test_training_refuses_an_unknown_engine(monkeypatch, taxi, tmp_path) -> None:
    monkeypatch.setenv(engines.VARIABLE, "turbo")
    assert one_error_line(invoke("train", taxi, "--out", tmp_path / "t")) == (
        "error: FLEXHRL_ENGINE: unknown engine (found 'turbo', expected auto, python or "
        "compiled)")

