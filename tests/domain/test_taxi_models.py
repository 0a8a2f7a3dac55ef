"""The taxi's learnt world: its synthetic corpus (regenerable byte for byte) and models.world."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import FlexHRLError
from flexhrl_cli.experiment.runs import default_world
from flexhrl_cli.models.corpus import corpus_summary, corpus_variables, load_corpus

ROOT = Path(__file__).resolve().parents[2]
TAXI = ROOT / "domains" / "taxi.yaml"
CORPUS = ROOT / "domains" / "taxi" / "corpus.jsonl"


def _generator():
    spec = importlib.util.spec_from_file_location("taxi_make_corpus",
                                                  ROOT / "domains" / "taxi" / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_taxi_corpus_is_regenerated_byte_for_byte(tmp_path) -> None:
    out = tmp_path / "corpus.jsonl"
    assert _generator().main(["--out", str(out)]) == 0
    assert out.read_bytes() == CORPUS.read_bytes()
    assert CORPUS.stat().st_size < 300_000


def test_the_taxi_corpus_is_what_its_header_says() -> None:
    domain = load_domain(TAXI)
    corpus = load_corpus(CORPUS, domain)  # every name and value checked against the domain
    header = json.loads(CORPUS.read_text(encoding="utf-8").splitlines()[0])
    assert header["synthetic"] is True and header["generator"].startswith(
        "domains/taxi/make_corpus.py --dialogues 10 --seed 2014")
    assert header["variables"] == list(corpus_variables(domain))
    assert set(domain.models.logged) <= set(header["variables"])
    summary = corpus_summary(corpus)
    assert summary["dialogues"] == 10 and summary["user_turns"] > 0
    lines = [json.loads(line) for line in CORPUS.read_text(encoding="utf-8").splitlines()[1:]]
    personas = {line["dialogue"].split("-")[1] for line in lines}
    assert personas == {"steady", "average", "fickle"}
    # the destination the passenger names is their wanted one; recognition lives in heardDest
    spoken = [t for t in lines if t["user_act"] == "Provide(Destination)"]
    assert spoken and all(t["recognised_act"] == t["user_act"] for t in spoken)
    assert any(t["after"]["heardDest"] != t["after"]["wantedDest"] for t in spoken)
    assert any(t["user_act"] == "ChangeDestination" for t in lines)


def test_the_taxi_driver_drives_towards_the_landmark(tmp_path) -> None:
    """With no randomness every move the driver chooses brings the taxi closer."""
    header, turns = _generator().generate(3, 5, 0.0)
    landmark = dict(dict(load_domain(TAXI).maps)["landmark"])
    moves = [t for t in turns if t["subtask"].startswith("nav(")]
    assert moves
    for t in moves:
        x, y = (int(c) for c in t["before"]["taxiLoc"].split(","))
        tx, ty = (int(c) for c in landmark[t["subtask"][4]].split(","))
        assert {"east": tx > x, "west": tx < x, "north": ty > y, "south": ty < y}[t["system_act"]]
    assert all(t["system_act"] != "pickup" or t["after"]["passengerLoc"] == "Taxi" for t in turns)


def test_models_world_chooses_the_default_world(tmp_path) -> None:
    assert default_world(load_domain(TAXI)) == "declared"
    assert default_world(load_domain(ROOT / "domains" / "quiz.yaml")) == "learnt"
    assert default_world(load_domain(TAXI, overrides=["models.world=learnt"])) == "learnt"
    with pytest.raises(FlexHRLError) as error:
        load_domain(TAXI, overrides=["models.world=fitted"])
    line = error.value.line()
    assert "models.world" in line and "fitted" in line and "\n" not in line
    result = CliRunner().invoke(app, ["train", str(TAXI), "--episodes", "2", "--evaluate", "2",
                                      "-q", "--out", str(tmp_path / "run")])
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["world"] == "declared"
