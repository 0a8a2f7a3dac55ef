"""Bounded streams (issue 22): only regular files are read (a FIFO or a device is refused in one
line, without waiting), size bounds apply to what the file system says (sparse files too), and
curves and policies have per-file bounds."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flexhrl_cli.errors import SpecError
from flexhrl_cli.readers import read_bytes, read_lines
from flexhrl_cli.readers.limits import (MAX_CORPUS_BYTES, MAX_CURVE_BYTES, MAX_CURVE_ROWS,
                                        MAX_POLICY_META_BYTES)

from . import make
from .cli import invoke, one_line

QUIZ = make.ROOT / "domains" / "quiz.yaml"


def run_cli(*args: object, timeout: float = 120) -> subprocess.CompletedProcess:
    """In a process of its own: a hang is a failed test, not a stuck suite."""
    code = "import sys; from flexhrl_cli.cli.main import run; sys.argv[0] = 'flexhrl'; run()"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


def sparse(path: Path, size: int, head: bytes = b"") -> Path:
    with open(path, "wb") as handle:
        handle.write(head)
        handle.truncate(size)
    return path


# -- special files --------------------------------------------------------------------------
def test_a_fifo_is_refused_without_waiting(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for read in (read_bytes, lambda p, **k: list(read_lines(p, **k))):
        with pytest.raises(SpecError, match="not a regular file.*FIFO"):
            read(fifo, what="domain file")


@pytest.mark.parametrize("what", ["domain", "corpus", "policy", "curve"])
def test_a_fifo_given_to_a_command_is_one_line(tmp_path: Path, what: str) -> None:
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    taxi = make.small_taxi(tmp_path)
    args = {"domain": ("validate", fifo),
            "corpus": ("fit", QUIZ, "--set", f"models.corpus={fifo}", "--set",
                       f"models.output={tmp_path / 'models'}"),
            "policy": ("evaluate", taxi, "--policy", fifo),
            "curve": ("plot", fifo, "--out", tmp_path / "p.png")}[what]
    result = run_cli(*args)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "not a regular file" in lines[0] and "fifo.csv" in lines[0]


def test_a_device_is_refused() -> None:
    one_line(invoke("validate", "/dev/zero"), "/dev/zero", "not a regular file", "device")


# -- sizes on disk, sparse files too ------------------------------------------------------------
def test_a_sparse_corpus_beyond_its_bound_is_refused(tmp_path: Path) -> None:
    corpus = sparse(tmp_path / "corpus.jsonl", MAX_CORPUS_BYTES + 88 * 2**20, b"{}\n")
    one_line(invoke("fit", QUIZ, "--set", f"models.corpus={corpus}", "--set",
                    f"models.output={tmp_path / 'models'}"), "corpus.jsonl", "too large")


def test_a_sparse_curve_beyond_its_bound_is_refused(tmp_path: Path) -> None:
    sparse(tmp_path / "curve.csv", MAX_CURVE_BYTES + 1, b"episode,reward,steps\n")
    one_line(invoke("plot", tmp_path, "--out", tmp_path / "p.png"), "curve.csv", "too large")


def test_a_curve_with_too_many_rows_is_refused(tmp_path: Path, monkeypatch) -> None:
    from flexhrl_cli.experiment import curves

    assert curves.MAX_CURVE_ROWS == MAX_CURVE_ROWS
    monkeypatch.setattr(curves, "MAX_CURVE_ROWS", 1000)  # the same check, on a smaller file
    rows = "\n".join(f"{i},0,1" for i in range(1, 1002))
    (tmp_path / "curve.csv").write_text("episode,reward,state_actions\n" + rows + "\n")
    one_line(invoke("plot", tmp_path, "--out", tmp_path / "p.png"), "too many rows")


def test_a_curve_with_a_line_too_long_is_refused(tmp_path: Path) -> None:
    (tmp_path / "curve.csv").write_text("episode,reward,state_actions\n1,0," + "1" * 10**5)
    one_line(invoke("plot", tmp_path, "--out", tmp_path / "p.png"), "curve.csv:2",
             "too long")


def test_a_line_without_end_is_bounded(tmp_path: Path) -> None:
    path = sparse(tmp_path / "x", 64 * 2**20)  # one 64 MiB line of zero bytes
    with pytest.raises(SpecError, match="line that is too long"):
        list(read_lines(path, max_bytes=2**30, max_line=2**20))


# -- policies -----------------------------------------------------------------------------------
def _policy_with(tmp_path: Path, unseen: list | str) -> Path:
    meta = make.policy_meta()
    if isinstance(unseen, str):  # JSON text, to make a huge list without building it
        text = json.dumps(meta).replace('"states_unseen": []', f'"states_unseen": {unseen}')
        return make.npz(tmp_path / "policy.npz", {"meta": make.meta_bytes(text)})
    meta["subtasks"][0]["states_unseen"] = unseen
    return make.npz(tmp_path / "policy.npz", {"meta": make.meta_bytes(meta)})


def test_a_policy_with_millions_of_repeated_unseen_states_is_refused(tmp_path: Path) -> None:
    count = MAX_POLICY_META_BYTES // 2 + 1  # "7," a state
    path = _policy_with(tmp_path, "[" + "7," * count + "7]")
    one_line(invoke("evaluate", make.small_taxi(tmp_path), "--policy", path),
             "policy.npz meta", "too large")


@pytest.mark.parametrize("unseen", [[3, 3], [5, 2], [1, 2, 2]])
def test_repeated_or_disordered_unseen_states_are_refused(tmp_path: Path, unseen) -> None:
    path = _policy_with(tmp_path, unseen)
    one_line(invoke("evaluate", make.small_taxi(tmp_path), "--policy", path),
             "states_unseen", "increasing order")
