"""Hostile input through the CLI: each case exits 2 with one line naming the place, no traceback.

Every file is generated here. Each case runs under a generous alarm (a hang guard for a busy
machine, not a timing assertion): the bounds it tests are what keeps it from hanging.
"""

from __future__ import annotations

import json
import signal
from pathlib import Path
from typing import Callable

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.readers.limits import MAX_GRAMMAR_RULES, MAX_GRID_CELLS

from . import make

GUARD_SECONDS = 120

Case = Callable[[Path], tuple[list[str], str]]  # folder -> (argv, text the line must name)
CASES: dict[str, Case] = {}


def case(name: str):
    def register(build: Case) -> Case:
        CASES[name] = build
        return build
    return register


# ------------------------------------------------------------------------------------ YAML

@case("list-alias-bomb")
def _(d):
    return ["validate", make.taxi_with(d, make.list_bomb())], "taxi.yaml:"


@case("mapping-alias-bomb")
def _(d):
    return ["validate", make.taxi_with(d, make.map_bomb(8, 10))], "taxi.yaml:"


@case("self-referencing-list")
def _(d):
    return ["train", make.taxi_with(d, "x-rec: &r [*r]\n")], "taxi.yaml:"


@case("self-referencing-mapping")
def _(d):
    return ["validate", make.taxi_with(d, "x-rec: &r {a: [1, *r]}\n")], "taxi.yaml:"


@case("deep-flow-nesting")
def _(d):
    return ["validate", make.taxi_with(d, "x-deep: " + make.deep_json(100_000) + "\n")], \
        "taxi.yaml:"


@case("deep-alias-chain")
def _(d):
    text = "x-deep:\n  a0: &a0 " + "[" * 60 + "]" * 60 + "\n" + "".join(
        f"  a{i}: &a{i} [[[*a{i - 1}]]]\n" for i in range(1, 20))
    return ["validate", make.taxi_with(d, text)], "taxi.yaml:"


@case("nan-discount")
def _(d):
    return ["validate", make.taxi_replacing(d, "discount: 0.95", "discount: .nan")], \
        "taxi.yaml:10 discount"


@case("minus-nan-alpha")
def _(d):
    return ["train", make.taxi_replacing(d, "alpha: 0.2", "alpha: -.NaN")], "learning.alpha"


@case("infinite-probability")
def _(d):
    return ["validate", make.taxi_replacing(d, "probability: 0.08", "probability: .Inf")], \
        "probability"


@case("overflowing-choose-weight")
def _(d):
    return ["validate", make.taxi_replacing(d, "high: 0.3", "high: 1e400")], "confScore.high"


@case("absurd-integer")
def _(d):
    return ["validate", make.taxi_replacing(d, "episodes: 20", "episodes: " + "9" * 5000)], \
        "learning.episodes"


@case("nan-reward")
def _(d):
    return ["validate", make.taxi_replacing(d, "goal: 100", "goal: .nan")], "rewards.goal"


@case("python-tag")
def _(d):
    return ["validate", make.taxi_with(d, "x-evil: !!python/object/apply:os.system [ls]\n")], \
        "taxi.yaml:"


@case("set-nan")
def _(d):
    return ["validate", make.small_taxi(d), "--set", "discount=.nan"], "--set discount=.nan"


@case("set-self-reference")
def _(d):
    return ["validate", make.small_taxi(d), "--set", "discount=&a [*a]"], "--set discount="


@case("set-overflow")
def _(d):
    return ["train", make.small_taxi(d), "--set", "discount=1.0e+400"], "--set discount=1.0e+400"


@case("set-name-escapes")
def _(d):
    return ["train", make.small_taxi(d), "--set", "name=../../evil"], "name"


@case("name-escapes")
def _(d):
    return ["train", make.taxi_replacing(d, "name: taxi", 'name: "../../x"')], "taxi.yaml:"


@case("name-absolute")
def _(d):
    # an absolute path no other program uses (the check below looks for evil* beside the case)
    absolute = d.parent / "evil-absolute"
    return ["train", make.taxi_replacing(d, "name: taxi", f'name: "{absolute}"')], "name"


@case("huge-grid")
def _(d):
    return ["validate", make.taxi_replacing(d, "width: 10", "width: 100000").parent /
            "taxi.yaml", "--set", "variables.taxiLoc.grid.height=100000"], "grid"


@case("grid-just-over-the-bound")
def _(d):
    side = int(MAX_GRID_CELLS ** 0.5)
    return ["validate", make.taxi_replacing(d, "width: 10", f"width: {side + 1}"), "--set",
            f"variables.taxiLoc.grid.height={side}"], "grid"


@case("not-utf8")
def _(d):
    path = d / "taxi.yaml"
    path.write_bytes(make.taxi_text().encode() + b"x-bad: \xff\xfe\n")
    return ["validate", path], "taxi.yaml:"


@case("too-large-yaml")
def _(d):
    path = d / "taxi.yaml"
    with open(path, "wb") as handle:  # sparse: the bound is checked before reading
        handle.truncate(64 * 2**20)
    return ["validate", path], "taxi.yaml"


# --------------------------------------------------------------------------------- grammars

@case("grammar-too-many-rules")
def _(d):
    grammar = d / "g.cfg"
    rules = [f"<$root> ::= <taxiLoc(0,0)>"] + [f"<r{i}> ::= <x>" for i in range(MAX_GRAMMAR_RULES)]
    grammar.write_text("\n".join(rules) + "\n", encoding="utf-8")
    path = d / "taxi.yaml"
    path.write_text(make.taxi_text(grammar=str(grammar)), encoding="utf-8")
    return ["validate", path], "g.cfg:"


# ------------------------------------------------------------------------------- policies

def _policy(d: Path, members: dict[str, bytes]) -> list[str]:
    path = make.npz(d / "policy.npz", members)
    return ["simulate", make.small_taxi(d), "--policy", path, "--dialogues", "1"]


@case("policy-truncated")
def _(d):
    good = make.npz(d / "good.npz", {"meta": make.meta_bytes(make.policy_meta()),
                                     "theta/0": make.npy(np.zeros(1000))})
    path = d / "policy.npz"
    path.write_bytes(good.read_bytes()[:-40])
    return ["simulate", make.small_taxi(d), "--policy", path], "policy.npz"


@case("policy-declares-600M-floats")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.policy_meta()),
                       "theta/0": make.npy_header((600_000_000,)) + bytes(4_000_000)}), \
        "policy.npz"


@case("policy-declares-10GB")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.policy_meta()),
                       "theta/0": make.npy_header((1_250_000_000,))}), "policy.npz"


@case("policy-object-array")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.policy_meta()),
                       "theta/0": make.npy(np.array([{"a": 1}], dtype=object))}), "policy.npz"


@case("policy-control-bogus")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.policy_meta(control="bogus"))}), \
        "policy.npz control"


@case("policy-unseen-strings")
def _(d):
    meta = make.policy_meta()
    meta["subtasks"][0]["states_unseen"] = ["a", "b"]
    return _policy(d, {"meta": make.meta_bytes(meta)}), "states_unseen"


@case("policy-deep-meta")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.deep_json(200_000))}), "policy.npz"


@case("policy-nan-meta")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(json.dumps(make.policy_meta()).replace(
        '"seed": 0', '"seed": NaN'))}), "policy.npz"


@case("policy-nan-weights")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.policy_meta()),
                       "theta/0": make.npy(np.array([np.nan]))}), "theta/0"


@case("policy-of-another-domain")
def _(d):
    return _policy(d, {"meta": make.meta_bytes(make.policy_meta(domain="quiz", world="learnt"))}), \
        "policy.npz"


@case("policy-float-sparse-index")
def _(d):
    return ["simulate", make.small_taxi(d), "--policy", _real_policy(d, sparse_float=True),
            "--dialogues", "1"], "odd.npz"


def _real_policy(d: Path, *, sparse_float: bool) -> Path:
    """A policy trained for a few episodes, its first weights made sparse with float indices."""
    runner = CliRunner()
    out = d / "run"
    done = runner.invoke(app, ["train", str(make.small_taxi(d)), "--episodes", "2", "--evaluate",
                               "0", "-q", "--out", str(out)])
    assert done.exit_code == 0, done.output
    with np.load(out / "policy.npz") as data:
        arrays = {k: data[k] for k in data.files}
    dense = arrays.pop("theta/0")
    arrays["theta/0/index"] = np.arange(dense.size, dtype=np.float64)
    arrays["theta/0/value"] = dense
    np.savez(d / "odd.npz", **arrays)
    return d / "odd.npz"


# --------------------------------------------------------------------------------- corpora

def _fit_corpus(d: Path, edit: Callable[[dict], str]) -> list[str]:
    """The first turns of the bundled corpus, the third turn's line replaced by ``edit``."""
    lines = (make.ROOT / "domains" / "quiz" / "corpus.jsonl").read_text().splitlines()[:30]
    lines[3] = edit(json.loads(lines[3]))
    corpus = d / "corpus.jsonl"
    corpus.write_text("\n".join(lines) + "\n")
    return ["fit", make.ROOT / "domains" / "quiz.yaml", "--set", f"models.corpus={corpus}",
            "--set", f"models.output={d / 'models'}"]


@case("corpus-deep-field")
def _(d):
    return _fit_corpus(d, lambda turn: json.dumps(turn).replace(
        '"user_text": ', '"user_text": ' + make.deep_json(100_000) + ', "x": ', 1)), \
        "corpus.jsonl:4"


@case("corpus-nan-confidence")
def _(d):
    return _fit_corpus(d, lambda turn: json.dumps({**turn, "confidence": 0.5}).replace(
        '"confidence": 0.5', '"confidence": NaN')), "corpus.jsonl:4 confidence"


@case("corpus-header-only")
def _(d):
    corpus = d / "corpus.jsonl"
    corpus.write_text((make.ROOT / "domains" / "quiz" / "corpus.jsonl").read_text()
                      .splitlines()[0] + "\n")
    return ["fit", make.ROOT / "domains" / "quiz.yaml", "--set", f"models.corpus={corpus}",
            "--set", f"models.output={d / 'models'}"], "too few turns"


# --------------------------------------------------------------------- sessions, compare

@case("session-deep-json")
def _(d):
    folder = d / "sessions"
    folder.mkdir()
    (folder / "s.json").write_text('{"format": ' + make.deep_json(100_000) + "}")
    return ["report", folder], "s.json:1"


@case("session-nan")
def _(d):
    folder = d / "sessions"
    folder.mkdir()
    (folder / "s.json").write_text('{"format": "flexhrl-session", "version": NaN}')
    return ["report", folder], "s.json:1 version"


@case("compare-config-deep")
def _(d):
    (d / "compare.json").write_text(make.deep_json(100_000))
    return ["compare", "--resume", d], "compare.json"


@case("learnt-world-without-models")
def _(d):
    return ["train", make.small_taxi(d), "--world", "learnt", "-q"], "taxi.yaml"


@case("simulate-learnt-without-models")
def _(d):
    return ["simulate", make.small_taxi(d), "--world", "learnt"], "taxi.yaml"


# ---------------------------------------------------------------------------------- the test

@pytest.fixture
def guard():
    def stop(*_):
        raise TimeoutError(f"a hostile case ran over {GUARD_SECONDS} s: a bound is missing")
    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(GUARD_SECONDS)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_input_gives_one_line_and_exit_2(name, tmp_path, monkeypatch, guard):
    monkeypatch.chdir(tmp_path)  # nothing may be written outside the case's folder
    argv, place = CASES[name](tmp_path)
    result = CliRunner().invoke(app, [str(a) for a in argv], env={"COLUMNS": "400"})
    text = result.output.strip()
    assert result.exit_code == 2, (result.exit_code, text, result.exception)
    assert "Traceback" not in text
    assert len(text.splitlines()) == 1, text
    assert place in text, text
    assert not list(tmp_path.parent.glob("evil*"))
