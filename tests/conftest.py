"""Shared fixtures: the bundled domains and small-budget copies of them."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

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
