"""Tampered ``compare --resume`` folders (issue 22): compare.json is checked as strictly as the
command line, the folder is read through the bounded reader, and a curve holding a number that
is not finite is trained again, never summarised."""

from __future__ import annotations

import json
import math
import os
import shutil
from pathlib import Path

import pytest


from . import make
from .cli import invoke, one_line



@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("resume")
    taxi = make.small_taxi(folder)
    result = invoke("compare", taxi, "--controls", "strict,flexible", "--runs", 2,
                    "--episodes", 8, "--jobs", 1, "--world", "declared", "--out", folder / "cmp")
    assert result.exit_code == 0, result.output
    return folder / "cmp"


@pytest.fixture
def copy(finished: Path, tmp_path: Path) -> Path:
    out = tmp_path / "cmp"
    shutil.copytree(finished, out)
    return out


def _tamper(folder: Path, **changes) -> None:
    path = folder / "compare.json"
    data = json.loads(path.read_text())
    data.update(changes)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("changes, key", [
    ({"world": "imagined"}, "world"),
    ({"world": 3}, "world"),
    ({"seed": -1}, "seed"),
    ({"seed": 2**40}, "seed"),
    ({"seed": "5"}, "seed"),
    ({"runs": -3}, "runs"),
    ({"runs": 0}, "runs"),
    ({"runs": 1_000_000_000}, "runs"),
    ({"runs": True}, "runs"),
    ({"runs": 2.5}, "runs"),
    ({"episodes": 0}, "episodes"),
    ({"controls": "strict"}, "controls"),
    ({"controls": []}, "controls"),
    ({"controls": ["strict", "sideways"]}, "controls"),
    ({"controls": ["strict", "strict"]}, "controls"),
    ({"controls": [1]}, "controls"),
    ({"overrides": "x=1"}, "overrides"),
    ({"domain": None}, "domain"),
    ({"world": "declared\x1b]0;owned\x07"}, "world"),
])
def test_a_tampered_comparison_file_is_one_line(copy: Path, changes, key) -> None:
    _tamper(copy, **changes)
    text = one_line(invoke("compare", "--resume", copy, "--jobs", 1), "compare.json", key)
    assert "\x1b" not in text and "\x07" not in text


def test_a_missing_key_is_named(copy: Path) -> None:
    data = json.loads((copy / "compare.json").read_text())
    del data["episodes"]
    (copy / "compare.json").write_text(json.dumps(data))
    one_line(invoke("compare", "--resume", copy), "compare.json", "episodes")


def test_a_comparison_file_that_is_a_fifo_is_refused(copy: Path) -> None:
    (copy / "compare.json").unlink()
    os.mkfifo(copy / "compare.json")
    one_line(invoke("compare", "--resume", copy), "compare.json", "not a regular file")


def test_a_sparse_comparison_file_is_refused_by_its_size(copy: Path) -> None:
    with open(copy / "compare.json", "r+b") as handle:
        handle.truncate(64 * 2**20)  # sparse: no bytes on disk, but 64 MiB long
    one_line(invoke("compare", "--resume", copy), "compare.json", "too large")


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "1e999"])
def test_a_curve_with_a_number_not_finite_is_trained_again(copy: Path, bad: str) -> None:
    path = copy / "runs" / "flexible-1.csv"
    good = path.read_text()
    lines = good.splitlines()
    cells = lines[3].split(",")
    cells[1] = bad  # the reward of the third dialogue
    lines[3] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    result = invoke("compare", "--resume", copy, "--jobs", 1)
    assert result.exit_code == 0, result.output
    assert "3 runs kept" in result.output
    assert path.read_text() == good  # trained again, with its own seed: the same curve
    summary = json.loads((copy / "summary.json").read_text())

    def numbers(value):
        if isinstance(value, dict):
            for v in value.values():
                yield from numbers(v)
        elif isinstance(value, list):
            for v in value:
                yield from numbers(v)
        elif isinstance(value, float):
            yield value

    assert all(math.isfinite(v) for v in numbers(summary))


def test_a_curve_that_is_a_fifo_is_trained_again(copy: Path) -> None:
    path = copy / "runs" / "strict-0.csv"
    good = path.read_text()
    path.unlink()
    os.mkfifo(path)
    result = invoke("compare", "--resume", copy, "--jobs", 1)
    assert result.exit_code == 0, result.output
    assert path.is_file() and path.read_text() == good
