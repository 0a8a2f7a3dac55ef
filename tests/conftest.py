"""Shared fixtures: the bundled domains and small-budget copies of them."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

# Every run prints at the width CI's piped output gets (render/console.py gives it 140 columns),
# whatever the terminal pytest runs in and in pytest-xdist's workers, which are handed
# COLUMNS=80: a test reading a printed path must not depend on where it was wrapped.
os.environ["COLUMNS"] = "140"

ROOT = Path(__file__).resolve().parent.parent
TAXI = ROOT / "domains" / "taxi.yaml"


@pytest.fixture
def taxi_path() -> Path:
    return TAXI


@pytest.fixture
def small_taxi(tmp_path: Path) -> Path:
    """The taxi with a tiny default training budget (for commands that train on their own)."""
    data = yaml.safe_load(TAXI.read_text(encoding="utf-8"))
    data["learning"]["episodes"] = 40
    data["grammar"] = str((TAXI.parent / data["grammar"]).resolve())
    path = tmp_path / "taxi-small.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture
def quiz_on_first_dialogues(tmp_path: Path):
    """A factory: the quiz domain with its corpus cut to the bundled corpus's first ``count``
    dialogues (a file in ``tmp_path``) and its models to ``tmp_path / "models"``, loaded with
    ``overrides``: quick fits."""
    import json
    from dataclasses import replace

    from flexhrl_cli.domain import load_domain

    def make(count: int, overrides=()):
        lines = (ROOT / "domains" / "quiz" / "corpus.jsonl").read_text(
            encoding="utf-8").splitlines()
        first = list(dict.fromkeys(json.loads(x)["dialogue"] for x in lines[1:]))[:count]
        small = tmp_path / f"first-{count}.jsonl"
        small.write_text("\n".join([lines[0]] + [x for x in lines[1:]
                                                 if json.loads(x)["dialogue"] in first]) + "\n",
                         encoding="utf-8")
        base = load_domain(ROOT / "domains" / "quiz.yaml", overrides=list(overrides))
        return replace(base, models=replace(base.models, corpus=str(small),
                                            output=str(tmp_path / "models")))
    return make
