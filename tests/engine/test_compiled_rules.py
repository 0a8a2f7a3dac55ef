"""The compiled loop over a learnt world with ``models.subtask_fallback: fitted``: G's rules'
fitted probabilities are what the loop packs (the world's ``_rules``), so a few hundred
flexible dialogues and 40 greedy ones are byte-identical to the reference's, and differ from
those with the declared rules."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import make  # noqa: E402

pytestmark = needs_cloop


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    folder = tmp_path_factory.mktemp("quiz-rules-c")
    module = make_corpus("quiz")
    header, turns = module.generate(30, 5, 0.2, 0.3)
    base = [f"models.corpus={folder / 'corpus.jsonl'}", "models.user=context"]
    out = {}
    for option in ("declared", "fitted"):
        domain = load_domain(ROOT / "domains" / "quiz.yaml", overrides=[
            *base, f"models.output={folder / option}", f"models.subtask_fallback={option}"])
        if not (folder / "corpus.jsonl").exists():
            write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
        fit_models(domain)
        out[option] = domain, read_fitted(domain)
    return out


def _run(cls, domain, fitted):
    learner = make(cls, domain, fitted, "flexible", seed=4)
    if cls is not FlexHSMQ:  # the learnt step runs in C
        assert learner._learnt is not None and not learner._calls
    rows, keys = train(learner, domain, "flexible", 300)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(40)]
    return rows, keys, greedy, state_of(learner), learner.env.support_tally()


def test_the_fitted_rules_train_identically_in_the_loop_and_the_reference(quiz):
    domain, fitted = quiz["fitted"]
    assert fitted.rules is not None and any(
        r["probability"] < 0.9 for r in fitted.rules["rules"])
    reference = _run(FlexHSMQ, domain, fitted)
    assert reference == _run(compiled.CompiledLearner, domain, fitted)
    assert _run(compiled.CompiledLearner, *quiz["declared"])[1] != reference[1]
