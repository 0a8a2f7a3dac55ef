"""The synthetic quiz corpus that ships with flexhrl: big enough, valid, and reproducible."""

from __future__ import annotations

import importlib.util
import shlex
from pathlib import Path

from flexhrl_cli.models.corpus import corpus_summary, load_corpus
from flexhrl_cli.domain import load_domain

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "domains" / "quiz" / "corpus.jsonl"
SCRIPT = ROOT / "domains" / "quiz" / "make_corpus.py"


def _script():
    spec = importlib.util.spec_from_file_location("make_corpus", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bundled_corpus_is_valid_and_large_enough() -> None:
    corpus = load_corpus(CORPUS, load_domain(ROOT / "domains" / "quiz.yaml"))
    summary = corpus_summary(corpus)
    assert corpus.header.synthetic is True
    assert summary["dialogues"] >= 21  # the paper's Wizard-of-Oz corpus: 21 dialogues
    assert summary["user_turns"] >= 900  # ... and about 900 user turns
    # users of varied initiative: role switches, stops and "I don't know" all occur
    acts = {t.user_act for t in corpus.turns}
    assert {"SwitchRole(Asker=user)", "SwitchRole(Asker=robot)", "Stop(Game)",
            "Provide(IDontKnow)", "Request(Repeat)"} <= acts
    assert any(t.next_subtask != t.subtask for t in corpus.turns)  # flexible transitions


def test_the_header_command_regenerates_the_file(tmp_path: Path) -> None:
    header = load_corpus(CORPUS).header
    args = shlex.split(header.generator)[1:]  # drop the script's path
    out = tmp_path / "corpus.jsonl"
    assert _script().main(args + ["--out", str(out)]) == 0
    assert out.read_bytes() == CORPUS.read_bytes()
