"""Sets of files replaced whole: train --out, fit's models, and what is left after a kill."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.writers import files
from flexhrl_cli.writers.files import (STAGING, replace_folder, staging_folder, text_writer,
                                          tidy, write_set)

from . import make

THREE = ("policy.npz", "curve.csv", "summary.json")


def writers(tag: str) -> dict:
    return {name: text_writer(f"{tag} {name}") for name in THREE}


def contents(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted(folder.iterdir())}


def test_a_set_replaces_the_old_one_whole(tmp_path):
    out = tmp_path / "run"
    write_set(out, writers("old"))
    write_set(out, writers("new"))
    assert contents(out) == {name: f"new {name}" for name in THREE}
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no staging, no old set


def test_a_failing_writer_leaves_the_old_set_and_no_staging(tmp_path):
    out = tmp_path / "run"
    write_set(out, writers("old"))

    def broken(handle):
        handle.write(b"half")
        raise OSError(28, "No space left on device")

    new = writers("new")
    new["summary.json"] = broken
    with pytest.raises(Exception, match="No space left"):
        write_set(out, new)
    assert contents(out) == {name: f"old {name}" for name in THREE}
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_without_the_exchange_the_two_renames_are_repaired(tmp_path, monkeypatch):
    out = tmp_path / "run"
    write_set(out, writers("old"))
    monkeypatch.setattr(files, "_exchange", lambda a, b: False)
    write_set(out, writers("new"))
    assert contents(out) == {name: f"new {name}" for name in THREE}
    # a kill between the two renames: the old set is aside and the target is missing
    aside = tmp_path / f".run{files.ASIDE}999999999"
    out.rename(aside)
    tidy(out)
    assert contents(out) == {name: f"new {name}" for name in THREE} and not aside.exists()


def test_leftovers_of_dead_runs_are_removed_and_live_ones_kept(tmp_path):
    out = tmp_path / "run"
    write_set(out, writers("old"))
    dead = tmp_path / f".run{STAGING}999999999"
    live = tmp_path / f".run{STAGING}{os.getppid()}"
    dead.mkdir()
    live.mkdir()
    (out / f".curve.csv.999999999-abc.tmp").write_text("x")
    tidy(out)
    assert not dead.exists() and live.exists() and sorted(contents(out)) == sorted(THREE)
    live.rmdir()


def test_a_folder_with_other_files_gets_each_file_replaced(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    write_set(out, writers("new"))
    assert contents(out)["notes.txt"] == "keep me" and contents(out)["curve.csv"] == "new curve.csv"


def test_staged_files_are_not_reported_as_written_until_the_set_is_in_place(tmp_path):
    files.WRITTEN.clear()
    staging = staging_folder(tmp_path / "models")
    files.write_atomic(staging / "user.json", text_writer("{}"))
    assert files.WRITTEN == []
    replace_folder(staging, tmp_path / "models")
    assert files.WRITTEN == [str(tmp_path / "models")]


def test_train_out_holds_one_runs_files(tmp_path):
    taxi = make.small_taxi(tmp_path)
    out = tmp_path / "run"
    for episodes in ("3", "5"):
        result = CliRunner().invoke(app, ["train", str(taxi), "--episodes", episodes,
                                          "--evaluate", "0", "-q", "--out", str(out)])
        assert result.exit_code == 0, result.output
    import json

    import numpy as np

    summary = json.loads((out / "summary.json").read_text())
    with np.load(out / "policy.npz") as data:
        meta = json.loads(data["meta"].tobytes())
    rows = (out / "curve.csv").read_text().splitlines()
    assert summary["episodes"] == meta["episodes"] == 5 == len(rows) - 1
    assert sorted(p.name for p in out.iterdir()) == sorted(THREE)


def test_compare_workers_end_with_their_parent(tmp_path):
    """kill -9 of compare's main process: its workers (and so the resource tracker) end too."""
    taxi = make.small_taxi(tmp_path)
    code = ("import sys; from flexhrl_cli.cli.main import app; sys.argv=['flexhrl', 'compare', "
            f"{str(taxi)!r}, '--runs', '2', '--episodes', '1000000', '--jobs', '2', '--out', "
            f"{str(tmp_path / 'cmp')!r}]; app()")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        # workers past their start-up (a worker killed while starting ends anyway): each has
        # spent 3 s of CPU, i.e. it is training
        workers = _wait_for(lambda: _busy(_children(parent.pid)), tries=1200)
        assert workers, "compare started no workers"
    finally:
        parent.kill()
        parent.wait()
    _wait_for(lambda: not any(_exists(pid) for pid in workers) or None)
    orphans = [pid for pid in workers if _exists(pid)]
    for pid in orphans:  # a failing test leaves nothing behind either
        os.kill(pid, signal.SIGKILL)
    assert not orphans, "workers outlived their parent"


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(entry.name))
    return out


def _busy(pids: list[int]) -> list[int] | None:
    ticks = os.sysconf("SC_CLK_TCK")
    busy = []
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[11]) >= 3 * ticks:  # utime
            busy.append(pid)
    return busy if len(busy) >= 2 else None


def _exists(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait_for(probe, tries: int = 600):
    """Poll ``probe`` every 0.1 s until it gives something (a bound for a busy machine)."""
    import time

    for _ in range(tries):
        value = probe()
        if value:
            return value
        time.sleep(0.1)
    return None


def test_a_new_compare_removes_the_old_summary_and_figures_first(tmp_path):
    from flexhrl_cli.experiment import compare as cmp, comparison

    for name in ("summary.json", "reward.png", "state_actions.png"):
        (tmp_path / name).write_text("from an earlier comparison")
    config = comparison.make_config(make.small_taxi(tmp_path), controls=("strict",), runs=1,
                             episodes=3, seed=0)
    cmp.compare(config, tmp_path, jobs=1)
    assert not (tmp_path / "reward.png").exists() and not (tmp_path / "state_actions.png").exists()
    assert "earlier" not in (tmp_path / "summary.json").read_text()


def test_ctrl_c_says_what_was_already_written(tmp_path, capsys):
    import typer

    from flexhrl_cli.cli.common import guarded

    files.WRITTEN.clear()

    @guarded
    def command(stop_after: bool):
        if stop_after:
            files.write_text_atomic(tmp_path / "a.txt", "a")
        raise KeyboardInterrupt

    for wrote in (False, True):
        with pytest.raises(typer.Exit):
            command(wrote)
        said = capsys.readouterr().err
        assert ("already written before that" in said and "a.txt" in said) if wrote else \
            "nothing was written" in said, said
