"""One voice for every error, and help a person reads (issue 22's option values, issue 23's
usage errors and metavars): every option value is checked at the edge, in one line naming it."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
TAXI = ROOT / "domains" / "taxi.yaml"
QUIZ = ROOT / "domains" / "quiz.yaml"
COMMANDS = tuple(c.name for c in app.registered_commands)  # every command, as registered


def test_every_command_is_in_the_help_test() -> None:
    assert set(COMMANDS) >= {"validate", "info", "states", "train", "simulate", "fit", "play",
                             "report", "study", "compare", "evaluate", "plot", "fidelity",
                             "grid"}


def invoke(*args: object):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


def one_line(result, *names: str) -> str:
    """Exit 2, exactly one line in the project's format, naming each of ``names``."""
    assert result.exit_code == 2, result.output
    text = result.output.strip()
    assert "Traceback" not in text and "╭" not in text and "Usage:" not in text, text
    assert len(text.splitlines()) == 1, text
    assert text.startswith("error: "), text
    for name in names:
        assert name in text, (name, text)
    return text


# -- help ----------------------------------------------------------------------------------------
PYTHON_TYPES = re.compile(r"<[a-z]|\{[a-z]+\}|list\[|\brange\b|x>=|x<=|<=x|\bbool\b|\bint\b|"
                          r"\bfloat\b|\bPath\b")


@pytest.mark.parametrize("command", ("",) + COMMANDS)
def test_help_names_values_as_a_person_would(command: str) -> None:
    result = invoke(*([command] if command else []), "--help")
    assert result.exit_code == 0, result.output
    assert not PYTHON_TYPES.search(result.output), PYTHON_TYPES.search(result.output)


def test_help_uses_metavars() -> None:
    text = invoke("train", "--help").output
    assert "flexhrl train [OPTIONS] DOMAIN" in text
    for metavar in ("SEED", "flexible|strict|flat", "DIR", "POLICY", "KEY=VALUE"):
        assert metavar in text
    assert "flexhrl plot [OPTIONS] RUN..." in invoke("plot", "--help").output
    assert "[DOMAIN]" in invoke("compare", "--help").output  # optional with --resume
    assert "FILE" in invoke("fidelity", "--help").output


# -- values refused at the edge ------------------------------------------------------------------
BAD_VALUES = [
    (("train", TAXI, "--control", "sideways"), "--control", "sideways"),
    (("simulate", TAXI, "--layout", "table"), "--layout", "table"),
    (("train", TAXI, "--world", "imagined"), "--world", "imagined"),
    (("train", TAXI, "--episodes", "0"), "--episodes", "1 to"),
    (("compare", TAXI, "--backend", "slurm"), "--backend", "slurm"),
    (("compare", TAXI, "--runs", "0"), "--runs", "'0'"),
    (("compare", TAXI, "--runs", "-3"), "--runs", "'-3'"),
    (("compare", TAXI, "--runs", "1000000000"), "--runs", "1,000"),
    (("compare", TAXI, "--controls", "strict,sideways"), "--controls", "sideways"),
    (("compare", TAXI, "--controls", "strict,,flat"), "--controls", "''"),
    (("compare", TAXI, "--controls", "Strict"), "--controls", "Strict"),
    (("compare", TAXI, "--controls", "strict,strict"), "--controls", "twice"),
    (("compare", TAXI, "--controls", "strict\nflat"), "--controls", "\\n"),
    (("compare", TAXI, "--jobs", "0"), "--jobs", "'0'"),
    (("plot", "x", "--window", "1e23"), "--window", "1e23"),
    (("plot", "x", "--window", "0"), "--window", "'0'"),
    (("train", TAXI, "--alpha", "nan"), "--alpha", "nan"),
    (("train", TAXI, "--alpha", "2"), "--alpha", "0 to 1"),
    (("evaluate", TAXI, "--policy", "p.npz", "--min-success", "inf"), "--min-success", "inf"),
    (("evaluate", TAXI, "--policy", "p.npz", "--dialogues", "0"), "--dialogues", "'0'"),
    (("simulate", TAXI, "--show", "-1"), "--show", "'-1'"),
    (("states", TAXI, "--limit", "x"), "--limit", "'x'"),
    (("validate", TAXI, "--grammar-limit", "0"), "--grammar-limit", "'0'"),
    (("fidelity", QUIZ, "--wizard", "-0.5"), "--wizard", "-0.5"),
    (("train", TAXI, "--evaluate", "1.5"), "--evaluate", "1.5"),
]
BAD_VALUES += [((command, TAXI, "--seed", "-1") + extra, "--seed", "'-1'")
               for command, extra in (("train", ()), ("simulate", ()),
                                      ("evaluate", ("--policy", "p.npz")), ("compare", ()),
                                      ("fidelity", ()), ("play", ()))]
BAD_VALUES += [(("train", TAXI, "--seed", "4294967296"), "--seed", "4,294,967,295"),
               (("train", TAXI, "--seed", "1" * 5000), "--seed", "not a whole number")]


@pytest.mark.parametrize("args, option, found", BAD_VALUES,
                         ids=[" ".join(map(str, a[0]))[:60] for a in BAD_VALUES])
def test_a_bad_value_is_one_line_naming_the_option(args, option, found) -> None:
    text = one_line(invoke(*args), option, found)
    assert text.startswith(f"error: {option}: "), text


# -- the usage errors of typer and click ----------------------------------------------------------
USAGE = [
    (("train", TAXI, "--frob"), ("flexhrl train", "unknown option", "--frob")),
    (("train", TAXI, "--episode", "5"), ("did you mean", "--episodes")),
    (("train",), ("flexhrl train", "missing argument DOMAIN", "domain YAML file")),
    (("evaluate", TAXI), ("flexhrl evaluate", "missing option --policy")),
    (("train", TAXI, "--seed"), ("--seed", "needs a value")),
    (("train", TAXI, "extra"), ("flexhrl train", "extra argument")),
    (("nope",), ("flexhrl", "no such command", "train")),
]


@pytest.mark.parametrize("args, words", USAGE, ids=[" ".join(map(str, a[0])) for a in USAGE])
def test_a_usage_error_is_one_line(args, words) -> None:
    one_line(invoke(*args), *words)


def test_no_arguments_shows_the_help() -> None:
    result = invoke()
    assert result.exit_code == 0 and "Usage: flexhrl" in result.output


def test_good_values_still_pass(tmp_path: Path) -> None:
    result = invoke("validate", TAXI, "--grammar-limit", "1000000")
    assert result.exit_code == 0, result.output
    result = invoke("states", TAXI, "--limit", "3", "--subtask", "where")
    assert result.exit_code == 0, result.output


# -- nothing printed before an error is known; policies named in words ---------------------------
def test_play_says_nothing_before_a_missing_policy(tmp_path: Path) -> None:
    one_line(invoke("play", QUIZ, "--policy", tmp_path / "nope.npz", "--data-dir", tmp_path),
             "nope.npz", "not found")


def test_compare_draws_no_bar_before_a_missing_ray(tmp_path: Path, monkeypatch) -> None:
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("no ray here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    one_line(invoke("compare", TAXI, "--controls", "strict", "--runs", 1, "--episodes", 5,
                    "--backend", "ray", "--out", tmp_path / "ray"), "--backend ray", "pip install")
    assert not (tmp_path / "ray").exists()


def test_a_folder_as_policy_points_at_the_file_inside(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    np.savez(run / "policy.npz", x=np.zeros(1))
    one_line(invoke("evaluate", TAXI, "--policy", run), "is a folder", str(run / "policy.npz"))


@pytest.mark.parametrize("content, words", [
    (TAXI.read_bytes(), "it is text, not an .npz archive"),
    (b"", "the file is empty"),
    (bytes(range(256)) * 4, "binary data"),
    (b"PK\x03\x04" + bytes(100), "damaged"),
])
def test_a_file_that_is_not_a_policy_says_so(tmp_path: Path, content: bytes, words: str) -> None:
    path = tmp_path / "policy.npz"
    path.write_bytes(content)
    text = one_line(invoke("evaluate", TAXI, "--policy", path), words)
    assert "BadZipFile" not in text
