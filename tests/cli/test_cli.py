"""The CLI through typer's CliRunner, with tiny budgets."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli import __version__
from flexhrl_cli.cli.main import app

runner = CliRunner()


def invoke(*args: str):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


def one_error_line(result) -> str:
    """A failing command prints exactly one line and exits 2, never a traceback."""
    assert result.exit_code == 2, result.output
    text = result.output.strip()
    assert "Traceback" not in text
    assert len(text.splitlines()) == 1, text
    return text


def test_help_and_version() -> None:
    assert invoke("--help").exit_code == 0
    result = invoke("--version")
    assert result.exit_code == 0 and __version__ in result.output
    for command in ("validate", "info", "states", "train", "simulate"):
        assert invoke(command, "--help").exit_code == 0


HEAVY = ("numpy", "yaml", "pgmpy", "pandas", "scipy", "matplotlib", "ray", "markdown_it",
         "pygments")


@pytest.mark.parametrize("args", [["--help"], [], ["--version"]], ids=["help", "none", "version"])
def test_startup_imports_nothing_heavy(args) -> None:
    """``flexhrl --help`` (and ``flexhrl`` alone, ``--version``): no numpy or yaml (the readers
    load them when a name is asked for), no typer.rich_utils (cli/group_help.py draws the help),
    no compiled engine."""
    code = ("import sys; from typer.testing import CliRunner; from flexhrl_cli.cli.main import app;"
            f"r = CliRunner().invoke(app, {args!r}); assert r.exit_code == 0, r.output;"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in"
            f" {HEAVY!r} or '_cloop' in m or m in ('typer.rich_utils', 'rich.markdown')"
            " or m.endswith('.compiled') or m.endswith('.engines')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_readers_give_every_name_they_list() -> None:
    import flexhrl_cli.readers as readers

    for name in readers.__all__:
        assert callable(getattr(readers, name)), name
    assert set(readers.__all__) <= set(dir(readers))
    with pytest.raises(AttributeError):
        readers.read_everything  # noqa: B018


def test_info_shows_table_one(taxi_path: Path) -> None:
    result = invoke("info", taxi_path)
    assert result.exit_code == 0, result.output
    text = result.output
    for figure in ("= 2,250", "= 1,250", "= 6,250", "50 × 4 = 200", "5 × 4 × 4 = 80", "10,710",
                   "6,000,000"):
        assert figure in text
    assert text.count("50 × 4 = 200") == 4
    assert text.count("5 × 4 × 4 = 80") == 2


def test_validate_and_states(taxi_path: Path) -> None:
    result = invoke("validate", taxi_path)
    assert result.exit_code == 0 and "is valid" in result.output
    result = invoke("states", taxi_path)
    assert result.exit_code == 0
    for name, count in (("root", "114"), ("get", "250"), ("put", "1,000"), ("where", "9")):
        assert any(name in line and count in line for line in result.output.splitlines())
    result = invoke("states", taxi_path, "--subtask", "where")
    assert "destination(unrequested) ∧ confScore(none)" in result.output
    one_error_line(invoke("states", taxi_path, "--subtask", "nowhere"))


def test_train_then_simulate(taxi_path: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = invoke("train", taxi_path, "--episodes", "60", "--evaluate", "5", "--quiet",
                    "--out", out, "--seed", "3")
    assert result.exit_code == 0, result.output
    assert {p.name for p in out.iterdir()} == {"policy.npz", "curve.csv", "summary.json"}
    lines = (out / "curve.csv").read_text().splitlines()
    assert lines[0].startswith("episode,reward,steps,success") and len(lines) == 61
    result = invoke("simulate", taxi_path, "--policy", out / "policy.npz", "--dialogues", "3")
    assert result.exit_code == 0, result.output
    assert "push root" in result.output and "success rate" in result.output
    result = invoke("simulate", taxi_path, "--policy", out / "policy.npz", "--dialogues", "3",
                    "--summary-only")
    assert "push root" not in result.output and "success rate" in result.output


def test_simulate_without_policy_says_what_it_runs(small_taxi: Path) -> None:
    result = invoke("simulate", small_taxi, "--dialogues", "2", "--summary-only")
    assert result.exit_code == 0, result.output
    assert "no --policy given" in result.output and "training" in result.output


def test_same_seed_same_files(taxi_path: Path, tmp_path: Path) -> None:
    for name in ("a", "b"):
        invoke("train", taxi_path, "--episodes", "40", "--evaluate", "3", "--quiet", "--out",
               tmp_path / name, "--seed", "5")
    curves = [(tmp_path / name / "curve.csv").read_bytes() for name in ("a", "b")]
    assert curves[0] == curves[1]
    with np.load(tmp_path / "a" / "policy.npz") as a, np.load(tmp_path / "b" / "policy.npz") as b:
        assert a.files == b.files
        for key in a.files:
            assert np.array_equal(a[key], b[key])


# -- bad input ---------------------------------------------------------------------------------
def test_missing_and_broken_domain(tmp_path: Path) -> None:
    text = one_error_line(invoke("info", tmp_path / "nope.yaml"))
    assert "nope.yaml" in text and "not found" in text
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: x\nsubtasks: [a, b\n")
    text = one_error_line(invoke("validate", broken))
    assert "broken.yaml:" in text and "does not parse" in text


def test_bad_options(taxi_path: Path) -> None:
    result = invoke("train", taxi_path, "--control", "sideways")
    assert result.exit_code == 2
    result = invoke("train", taxi_path, "--episodes", "0")
    assert result.exit_code == 2


def test_corrupt_and_foreign_policy(taxi_path: Path, small_taxi: Path, tmp_path: Path) -> None:
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"this is not a zip file")
    text = one_error_line(invoke("simulate", taxi_path, "--policy", junk))
    assert "junk.npz" in text and "not a policy file: it is text" in text
    text = one_error_line(invoke("simulate", taxi_path, "--policy", tmp_path / "missing.npz"))
    assert "not found" in text
    out = tmp_path / "small"
    invoke("train", small_taxi, "--episodes", "5", "--evaluate", "0", "--quiet", "--out", out)
    text = one_error_line(invoke("simulate", taxi_path, "--policy", out / "policy.npz"))
    assert "another version of domain" in text


def test_failed_write_keeps_the_earlier_policy(taxi_path: Path, tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "run"
    invoke("train", taxi_path, "--episodes", "10", "--evaluate", "0", "--quiet", "--out", out)
    before = (out / "policy.npz").read_bytes()

    def half_write(handle, **arrays):
        handle.write(b"PK\x03\x04 half a file")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez_compressed", half_write)
    result = invoke("train", taxi_path, "--episodes", "10", "--evaluate", "0", "--quiet",
                    "--out", out, "--seed", "9")
    text = one_error_line(result)
    assert "No space left" in text and "policy.npz" in text
    assert (out / "policy.npz").read_bytes() == before
    assert sorted(os.listdir(out)) == ["curve.csv", "policy.npz", "summary.json"]


# -- the quiz robot ----------------------------------------------------------------------------
QUIZ = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"


def test_quiz_info_and_states() -> None:
    result = invoke("info", QUIZ)
    assert result.exit_code == 0, result.output
    assert "30,294,360,391,680" in result.output  # flat |S×A| over Table IV: more than 10^12
    result = invoke("states", QUIZ)
    for name, count in (("root", "152"), ("RobotAsks", "67"), ("UserAsks", "67")):
        assert any(name in line and count in line for line in result.output.splitlines())


def test_quiz_declared_world_train_and_conversation_layout(tmp_path: Path) -> None:
    out = tmp_path / "quiz"
    result = invoke("train", QUIZ, "--world", "declared", "--episodes", "80", "--evaluate", "5",
                    "--quiet", "--out", out, "--seed", "2")
    assert result.exit_code == 0, result.output
    assert "branching" in result.output and "declared" in result.output
    result = invoke("simulate", QUIZ, "--policy", out / "policy.npz", "--dialogues", "2")
    assert result.exit_code == 0, result.output
    assert "Agent" in result.output and "Dialogue Action" in result.output  # Table V layout
    assert "Salutation(Greet)" in result.output or "Salutation(Regreet)" in result.output


@pytest.mark.skipif(importlib.util.find_spec("pgmpy") is None, reason="needs pgmpy")
def test_fit_command_writes_models(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("make_corpus",
                                                  QUIZ.parent / "quiz" / "make_corpus.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    corpus, out = tmp_path / "corpus.jsonl", tmp_path / "models"
    assert script.main(["--dialogues", "6", "--out", str(corpus)]) == 0
    result = invoke("fit", QUIZ, "--set", f"models.output={out}", "--set",
                    f"models.corpus={corpus}", "--set", "models.structure.max_indegree=2")
    assert result.exit_code == 0, result.output
    assert {p.name for p in out.iterdir()} == {"user.json", "transitions.bif", "subtasks.bif",
                                               "compiled.npz", "manifest.json",
                                               "fallback.json", "rules.json"}
    # fallback.json: the quiz's fallback: fitted; rules.json: its subtask_fallback: fitted
    assert "T" in result.output and "hill climbing" in result.output


def test_bad_corpus_is_one_line(tmp_path: Path) -> None:
    corpus = tmp_path / "broken.jsonl"
    corpus.write_text('{"format": "flexhrl-corpus"\n')
    text = one_error_line(invoke("fit", QUIZ, "--set", f"models.corpus={corpus}",
                                 "--set", f"models.output={tmp_path / 'm'}"))
    assert "broken.jsonl:1" in text


# -- flexhrl report (Table VI) -----------------------------------------------------------------
def test_report_prints_table_six_from_fixture_sessions(tmp_path: Path) -> None:
    from datetime import datetime, timedelta, timezone

    from flexhrl_cli.dialogue.questionnaire import QUESTIONNAIRE, Session, save_session

    start = datetime(2026, 12, 1, 10, tzinfo=timezone.utc)
    rng = np.random.default_rng(3)
    for u in range(6):
        for k, control in enumerate(("strict", "flexible")):
            session = Session.new(f"user{u}", control, now=start + timedelta(hours=u, minutes=k))
            for item in QUESTIONNAIRE:
                base = 3 if control == "strict" else 4
                session.set_answer(item.id, int(np.clip(base + rng.integers(-1, 2), 1, 5)))
            save_session(session, tmp_path)
    result = invoke("report", tmp_path)
    assert result.exit_code == 0, result.output
    for item in QUESTIONNAIRE:
        assert item.text in result.output
    assert "Flexible" in result.output and "Non-Flexible" in result.output
    assert "zero_method='wilcox'" in result.output and "All" in result.output


def test_report_on_a_bad_folder_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "broken.json").write_text("{not json")
    text = one_error_line(invoke("report", tmp_path))
    assert "broken.json" in text
    one_error_line(invoke("report", tmp_path / "missing"))


# -- flexhrl play ------------------------------------------------------------------------------
@pytest.mark.skipif(importlib.util.find_spec("pgmpy") is None, reason="needs pgmpy")
def test_play_reads_a_piped_conversation_and_survives_odd_input(tmp_path: Path) -> None:
    policy = tmp_path / "p"
    assert invoke("train", QUIZ, "--world", "declared", "--episodes", "300", "--evaluate", "0",
                  "--quiet", "--out", policy).exit_code == 0
    lines = ["", "Hi, I am Maria", "asdkjh qwpoe", "x" * 5000, "sure", "ok", "you ask me",
             "ok", "2", "¿qué? 🤖", "I want to stop"]
    result = runner.invoke(app, ["play", str(QUIZ), "--policy", str(policy / "policy.npz"),
                                 "--user", "Maria", "--data-dir", str(tmp_path / "data")],
                           input="\n".join(lines) + "\n", env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "NAO:" in result.output and "you>" in result.output
    assert "Traceback" not in result.output
    assert list((tmp_path / "data" / "sessions").glob("*.json"))
    assert (tmp_path / "data" / "profiles").is_dir()
    import yaml

    data = yaml.safe_load(QUIZ.read_text(encoding="utf-8"))
    del data["play"]  # a domain without a `play:` section
    data["grammar"] = str((QUIZ.parent / data["grammar"]).resolve())
    unplayable = tmp_path / "unplayable.yaml"
    unplayable.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    text = one_error_line(invoke("play", unplayable, "--data-dir", tmp_path / "never"))
    assert "cannot be played" in text and not (tmp_path / "never").exists()
