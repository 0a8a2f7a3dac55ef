"""The compiled loop over a learnt world whose fallback person has fitted rates
(``models.fallback: fitted``): the step still runs in C (the rates are the declared events'
probabilities, packed as they are) and trains and evaluates byte-identically to the reference."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ, Hierarchy  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.world.world import build  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import make  # noqa: E402

pytestmark = needs_cloop


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    folder = tmp_path_factory.mktemp("quiz-fallback-c")
    module = make_corpus("quiz")
    header, turns = module.generate(30, 5, 0.2, 0.3)
    out = {}
    for fallback in ("declared", "fitted"):
        overrides = [f"models.corpus={folder / 'corpus.jsonl'}",
                     f"models.output={folder / fallback}", "models.support.min_count=5",
                     f"models.fallback={fallback}"]
        domain = load_domain(ROOT / "domains" / "quiz.yaml", overrides=overrides)
        write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
        fit_models(domain)
        out[fallback] = (domain, read_fitted(domain))
    return out


def _run(cls, domain, fitted, control):
    learner = make(cls, domain, fitted, control, seed=4)
    if cls is not FlexHSMQ:
        assert learner._learnt is not None and not learner._calls  # the step runs in C
    rows, keys = train(learner, domain, control, 150)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(30)]
    return rows, keys, greedy, state_of(learner), learner.env.support_tally()


@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_fitted_rates_train_identically_in_c_and_python(quiz, control):
    domain, fitted = quiz["fitted"]
    hierarchy, world, _ = build(domain, learnt=True, fitted=fitted)
    assert compiled.unsupported(Hierarchy(hierarchy.tasks, hierarchy.gamma), world) is None
    declared = build(domain)[1]._events
    assert any(a.probability != b.probability for x, y in zip(world._events, declared)
               for a, b in zip(x, y))  # some rate is not the YAML's
    reference = _run(FlexHSMQ, domain, fitted, control)
    assert reference == _run(compiled.CompiledLearner, domain, fitted, control)
    # and the rates matter: the declared fallback trains otherwise, in C too
    domain_d, fitted_d = quiz["declared"]
    assert _run(compiled.CompiledLearner, domain_d, fitted_d, control)[1] != reference[1]
