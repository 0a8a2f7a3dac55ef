"""Outputs never overwrite inputs (issue 22): a table beside a figure gets its own name, and no
command writes over a file it has read."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from flexhrl_cli.errors import UsageError
from flexhrl_cli.readers import not_an_input, read_text

from . import make
from .cli import invoke, one_line



@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("outputs")
    taxi = make.small_taxi(folder)
    result = invoke("train", taxi, "--episodes", 30, "--evaluate", 0, "--quiet", "--out",
                    folder / "run")
    assert result.exit_code == 0, result.output
    return folder / "run"


def test_plot_into_its_run_folder_keeps_the_curve(run: Path) -> None:
    curve = (run / "curve.csv").read_bytes()
    for name in ("curve.png", "x.png"):
        result = invoke("plot", run, "--out", run / name)
        assert result.exit_code == 0, result.output
        assert (run / "curve.csv").read_bytes() == curve
        assert (run / name.replace(".png", "-plotted.csv")).is_file()


def test_plot_refuses_a_table_over_the_curve_it_read(run: Path, tmp_path: Path,
                                                    monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # short names: a long value is shown shortened in the middle
    curve = tmp_path / "x-plotted.csv"
    shutil.copy(run / "curve.csv", curve)
    before = curve.read_bytes()
    one_line(invoke("plot", "x-plotted.csv", "--out", "x.png"), "--out", "x-plotted.csv",
             "would write over a file this command read")
    assert curve.read_bytes() == before and not (tmp_path / "x.png").exists()


def test_train_does_not_replace_the_policy_it_continues_from(run: Path, tmp_path: Path) -> None:
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    before = (copy / "policy.npz").read_bytes()
    taxi = make.small_taxi(tmp_path)
    one_line(invoke("train", taxi, "--episodes", 5, "--quiet", "--init", copy / "policy.npz",
                    "--out", copy), "--out", "--init")
    assert (copy / "policy.npz").read_bytes() == before


def test_what_an_earlier_command_read_is_not_this_commands_input(tmp_path: Path) -> None:
    """A file an earlier command of the same process read, and a new file that has its inode
    (as one made after it was deleted may get), are not inputs of the next command."""
    earlier = tmp_path / "earlier.csv"
    earlier.write_text("x")
    read_text(earlier)
    out = tmp_path / "run"
    out.mkdir()
    os.link(earlier, out / "curve.csv")  # the same inode, as a reused one would be
    result = invoke("train", make.small_taxi(tmp_path), "--episodes", 2, "--evaluate", 0,
                    "--quiet", "--out", out)
    assert result.exit_code == 0, result.output
    assert (out / "policy.npz").is_file() and earlier.read_text() == "x"


def test_compare_does_not_write_over_its_domain(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # short names: a long value is shown shortened in the middle
    domain = tmp_path / "summary.json"
    shutil.copy(make.small_taxi(tmp_path), domain)
    before = domain.read_bytes()
    one_line(invoke("compare", "summary.json", "--runs", 1, "--episodes", 3, "--out", "."),
             "--out", "summary.json")
    assert domain.read_bytes() == before


def test_a_file_read_by_any_name_is_an_input(tmp_path: Path) -> None:
    path = tmp_path / "a.txt"
    path.write_text("x")
    (tmp_path / "link.txt").symlink_to(path)
    not_an_input(path, "--out")  # not read yet
    read_text(tmp_path / "link.txt")
    with pytest.raises(UsageError):
        not_an_input(path, "--out")


def test_file_names_printed_are_sanitised(run: Path, tmp_path: Path) -> None:
    out = tmp_path / "a\x1b]0;owned\x07\x1b[2J.png"
    result = invoke("plot", run, "--out", out)
    assert result.exit_code == 0, result.output
    assert out.is_file()  # the data is left as it is: only what is printed is escaped
    assert "\x1b" not in result.output and "\x07" not in result.output
    assert "a\\x1b]0;owned\\x07" in result.output
