"""A comparison over the learnt world keeps each worker's built world (engine/kept.py) and its
runs' curves in memory: its files are those of runs over worlds built whole, read back from
disk, under either engine and any number of workers."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.engine import compiled, kept  # noqa: E402
from flexhrl_cli.experiment import compare as cmp, comparison  # noqa: E402
from flexhrl_cli.experiment.train import CURVE_COLUMNS, TrainConfig, train  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models  # noqa: E402
from flexhrl_cli.writers.files import csv_writer  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
EPISODES = 40


@pytest.fixture(scope="module")
def overrides(tmp_path_factory) -> tuple[str, ...]:
    import importlib.util

    folder = tmp_path_factory.mktemp("quiz")
    spec = importlib.util.spec_from_file_location("mc_kept", ROOT / "domains" / "quiz" /
                                                  "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    header, turns = module.generate(20, 4, 0.2, 0.3)
    sets = (f"models.corpus={folder / 'corpus.jsonl'}", f"models.output={folder / 'models'}",
            "models.support.min_count=5", "models.structure.max_indegree=2")
    domain = load_domain(QUIZ, overrides=sets)
    write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
    fit_models(domain)
    return sets


def files_of(folder: Path) -> dict[str, bytes]:
    names = ["compare.json", "summary.json", *(f"runs/{p.name}" for p in
                                                sorted((folder / "runs").glob("*.csv")))]
    return {n: (folder / n).read_bytes() for n in names}


def test_workers_and_engines_give_the_files_of_whole_builds(overrides, tmp_path, monkeypatch):
    config = comparison.make_config(QUIZ, controls=("strict", "flexible", "flat"), runs=2,
                                    episodes=EPISODES, seed=7, world="learnt",
                                    overrides=overrides)
    monkeypatch.setenv("FLEXHRL_ENGINE", "python")
    kept.clear()
    cmp.compare(config, tmp_path / "one", jobs=1)  # in this process: worlds kept here
    assert kept._kept.get("learnt world"), "the runs kept their worlds"
    kept.clear()
    # the other engine where it is built (a machine without a compiler has only the reference)
    monkeypatch.setenv("FLEXHRL_ENGINE", "compiled" if compiled.available() else "python")
    cmp.compare(config, tmp_path / "two", jobs=2)
    one, two = files_of(tmp_path / "one"), files_of(tmp_path / "two")
    assert one == two and len(one) == 2 + 6
    domain = load_domain(QUIZ, overrides=overrides)
    for spec in comparison.run_specs(config):  # a world built whole, outside kept.keeping()
        rows = train(domain, TrainConfig(control=spec.control, world="learnt",
                                         episodes=EPISODES, seed=spec.seed)).curve_dicts()
        path = comparison.curve_path(tmp_path / "two", spec)
        assert path.read_bytes() == written(rows)
        read = comparison.read_curve(path, EPISODES)
        assert read is not None
        for name in CURVE_COLUMNS:
            assert np.array_equal(read[name], [float(r[name]) for r in rows]), name
    assert json.loads(one["compare.json"])["world"] == "learnt"


def written(rows, header=CURVE_COLUMNS) -> bytes:
    buffer = io.BytesIO()
    csv_writer(header, rows)(buffer)
    return buffer.getvalue()


def dict_writer(rows, header=CURVE_COLUMNS) -> bytes:
    """What csv_writer wrote before its fast path: csv.DictWriter's lines."""
    buffer = io.StringIO()
    out = csv.DictWriter(buffer, fieldnames=list(header), lineterminator="\n")
    out.writeheader()
    for row in rows:
        out.writerow(row)
    return buffer.getvalue().encode("utf-8")


def curve_rows(n: int = 5) -> list[dict]:
    rows = []
    for i in range(n):
        row = {name: (i * 7 + k) % 5 for k, name in enumerate(CURVE_COLUMNS)}
        row.update(episode=i + 1, reward=round(0.1 * i - 1 / 3, 6), epsilon=1 / (i + 3),
                   discounted_return=-0.0 if i == 0 else 1e-7 * i)
        rows.append(row)
    return rows


def test_the_csv_writer_writes_what_dictwriter_wrote():
    rows = curve_rows()
    assert written(rows) == dict_writer(rows)
    shuffled = [dict(reversed(list(r.items()))) for r in rows]  # keys in another order
    assert written(shuffled) == dict_writer(rows)
    missing = [dict(r) for r in rows]
    del missing[2]["steps"]
    assert written(missing) == dict_writer(missing)  # restval: an empty field
    assert written([{"a": 1}], ("a",)) == dict_writer([{"a": 1}], ("a",))
    extra = [dict(r, more=1) for r in rows]
    with pytest.raises(ValueError):
        written(extra)


def test_columns_in_memory_are_those_read_back(tmp_path):
    spec = comparison.RunSpec("flexible", 0, 1)
    rows = curve_rows(6)
    path = comparison.write_curve(tmp_path, spec, rows)
    read = comparison.read_curve(path, 6)
    known = comparison.curve_columns(rows, 6)
    assert read is not None and known is not None and list(known) == list(read)
    for name in CURVE_COLUMNS:
        assert known[name].dtype == read[name].dtype == np.float64
        assert known[name].tobytes() == read[name].tobytes(), name
    bad = [dict(r) for r in rows]
    bad[3]["reward"] = float("nan")
    assert comparison.curve_columns(bad, 6) is None
    bad[3]["reward"] = True  # "True" in the file: read_curve refuses it
    assert comparison.curve_columns(bad, 6) is None
    assert comparison.curve_columns(rows[:5], 6) is None
    assert comparison.curve_columns(rows[:1] + rows[:5], 6) is None  # episodes out of order
