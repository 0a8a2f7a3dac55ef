"""The compiled loop over a learnt world (the fitted user, T and G, and the support's declared
steps), whose step runs in C (engine/compiled_learnt.py): byte-identical to the reference, as
the declared world is (tests/engine/test_compiled_equal.py), for the quiz and the taxi, every
control.

Small corpora, fitted in a temporary folder, with the support rule on so that both the fitted
and the declared steps run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ, Hierarchy  # noqa: E402
from flexhrl_cli.engine import compiled, qfunction  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.world.world import build, build_flat, kb_radices  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402

pytestmark = needs_cloop
CORPUS = {"quiz": (30, 5, 0.2, 0.3), "taxi": (30, 5, 0.3)}  # make_corpus.generate's arguments


def fitted_domain(name: str, folder: Path):
    module = make_corpus(name)
    header, turns = module.generate(*CORPUS[name])
    overrides = [f"models.corpus={folder / 'corpus.jsonl'}", f"models.output={folder / 'models'}",
                 "models.support.min_count=5"]
    domain = load_domain(ROOT / "domains" / f"{name}.yaml", overrides=overrides)
    write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
    fit_models(domain)
    return domain, read_fitted(domain)


@pytest.fixture(scope="module")
def learnt(tmp_path_factory):
    return {name: fitted_domain(name, tmp_path_factory.mktemp(name)) for name in CORPUS}


def make(cls, domain, fitted, control: str, seed: int):
    maker = build_flat if control == "flat" else build
    hierarchy, env, _ = maker(domain, learnt=True, fitted=fitted)
    return cls(hierarchy, env, flexible=control == "flexible", alpha=domain.learning.alpha,
               rng=np.random.default_rng(seed), max_steps=domain.max_steps,
               kb_radices=kb_radices(domain))


@pytest.mark.parametrize("name,control,sparse", [(n, c, False) for n in ("quiz", "taxi")
                                                 for c in ("strict", "flexible", "flat")]
                         + [("quiz", "flexible", True), ("taxi", "flat", True)])
def test_training_and_evaluation_over_the_learnt_world_are_identical(learnt, name, control,
                                                                     sparse, monkeypatch):
    """``sparse``: every subtask's θ sparse (as the quiz's flat learner's is anyway)."""
    if sparse:
        monkeypatch.setattr(qfunction, "DENSE_LIMIT", 0)
    domain, fitted = learnt[name]
    hierarchy, world, _ = build(domain, learnt=True, fitted=fitted)
    assert compiled.unsupported(Hierarchy(hierarchy.tasks, hierarchy.gamma), world) is None
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, fitted, control, seed=4)
        if cls is not FlexHSMQ:  # the world's step runs in C (compiled_learnt.py)
            assert learner._learnt is not None and not learner._calls
        rows, keys = train(learner, domain, control, 150)
        learner.reseed(np.random.default_rng(9))
        greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(30)]
        out.append((rows, keys, greedy, state_of(learner), learner.env.support_tally()))
        assert not sparse or all(not q.dense for q in learner.q)
    assert out[0] == out[1]
    steps, off = out[0][4]
    assert 0 < off < steps  # both the fitted and the declared steps ran


def test_the_compiled_evidence_answers_as_the_reference(learnt):
    """Evidence.least in C against the Python one, on the fitted T and G, at random steps."""
    rng = np.random.default_rng(0)
    for name, (domain, fitted) in learnt.items():
        hierarchy, world, _ = build(domain, learnt=True, fitted=fitted)
        radices = kb_radices(domain)
        for evidence in (world._t_evidence, world._g_evidence):
            fast = compiled._evidence(evidence)
            for _ in range(300):
                before = [int(rng.integers(r)) for r in radices]
                after = [int(rng.integers(r)) for r in radices]
                a, h = int(rng.integers(len(world.action_names))), int(rng.integers(3))
                m = int(rng.integers(len(hierarchy.tasks)))
                assert fast.least(before, after, a, h, m) == evidence.least(before, after, a, h, m)
