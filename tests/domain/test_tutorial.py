"""The tutorial of docs/domain-spec.md runs as written: its file, its commands, what they print."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOMAIN_SPEC = ROOT / "docs" / "domain-spec.md"
FLEXHRL = Path(sys.executable).with_name("flexhrl")  # the console script of this install


def tutorial() -> str:
    text = DOMAIN_SPEC.read_text(encoding="utf-8")
    start = text.index("## Tutorial: a new domain from scratch")
    return text[start:text.index("\n## ", start + 1)]


def console_blocks(section: str) -> list[tuple[str, list[str]]]:
    """(command, documented output lines) for each ``$ `` line of the console blocks."""
    out = []
    for block in re.findall(r"^```console\n(.*?)^```", section, re.MULTILINE | re.DOTALL):
        for line in block.splitlines():
            if line.startswith("$ "):
                out.append((line[2:], []))
            else:
                out[-1][1].append(line)
    return out


def squash(text: str) -> str:
    return " ".join(text.split())


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    section = tutorial()
    block = re.search(r"^```yaml\n(# file: (\S+)\n.*?)^```", section,
                      re.MULTILINE | re.DOTALL)
    assert block, "the tutorial has no ```yaml block starting with '# file: NAME'"
    folder = tmp_path_factory.mktemp("tutorial")
    (folder / block.group(2)).write_text(block.group(1), encoding="utf-8")
    env = dict(os.environ, COLUMNS="100", TERM="dumb", NO_COLOR="1")
    results = []
    for command, documented in console_blocks(section):
        argv = shlex.split(command)
        assert argv[0] == "flexhrl"
        done = subprocess.run([str(FLEXHRL), *argv[1:]], cwd=folder, env=env, text=True,
                              capture_output=True, timeout=300)
        results.append((command, documented, done))
    return results


def test_the_tutorial_shows_every_step(runs):
    commands = [c.split()[1] for c, _, _ in runs]
    assert commands == ["validate", "validate", "validate", "info", "train", "simulate",
                        "evaluate", "evaluate"]


def test_the_tutorial_domain_makes_a_flexible_transition(runs):
    """The point of the tool: the printed dialogue follows the traveller (case 2)."""
    simulate = next(done for command, _, done in runs if command.split()[1] == "simulate")
    assert "case 2 × 1" in simulate.stdout and "case 2: payment is not on the" in simulate.stdout


def test_it_ends_with_evaluate_and_play(runs, tmp_path):
    """The last console command is evaluate; then play, for a domain with a play: section,
    run as shown from a checkout (its input piped)."""
    assert runs[-1][0].split()[1] == "evaluate"
    section = tutorial()
    play = re.search(r"^```text\n\$ (printf .*? \| flexhrl play .*?)\n(.*?)^```", section,
                     re.MULTILINE | re.DOTALL)
    assert play, "the tutorial shows no piped flexhrl play"
    command = play.group(1).replace("flexhrl play", f"{shlex.quote(str(FLEXHRL))} play")
    command = command.replace("/tmp/flexhrl-play", shlex.quote(str(tmp_path / "play")))
    env = dict(os.environ, COLUMNS="100", TERM="dumb", NO_COLOR="1")
    done = subprocess.run(["bash", "-c", command], cwd=ROOT, env=env, text=True,
                          capture_output=True, timeout=600)
    assert done.returncode == 0, done.stderr
    printed = squash(done.stdout + done.stderr)
    for line in play.group(2).splitlines():
        for piece in (p for p in line.split("…") if p.strip()):
            assert squash(piece) in printed, piece
    assert list((tmp_path / "play" / "sessions").glob("*.json"))


def test_every_command_runs_and_prints_what_the_tutorial_shows(runs):
    for command, documented, done in runs:
        wanted = 2 if any(line.startswith("error:") for line in documented) else 0
        assert done.returncode == wanted, (command, done.stderr)
        printed = squash(done.stdout + done.stderr)
        for line in documented:
            pieces = [p for p in line.split("…") if p.strip()]  # … stands for what varies
            for piece in pieces:
                assert squash(piece) in printed, (command, piece)
