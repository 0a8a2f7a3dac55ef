"""The compiled loop over a learnt world with ``models.support.keep_act``: the step is the
learnt world's Python methods, called by the loop, and trains and evaluates byte-identically to
the reference; and the option matters (without it the same corpus trains otherwise)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402

from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import make  # noqa: E402

pytestmark = needs_cloop


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    import importlib.util

    folder = tmp_path_factory.mktemp("quiz-keep-act-c")
    spec = importlib.util.spec_from_file_location("mc_quiz_keep",
                                                  ROOT / "domains" / "quiz" / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    header, turns = module.generate(30, 5, 0.2, 0.3)
    base = [f"models.corpus={folder / 'corpus.jsonl'}", f"models.output={folder / 'models'}",
            "models.support.min_count=5", "models.user=context", "models.fallback=fitted"]
    # the quiz's own models.support.keep_act is true: the plain domain says false
    domain = load_domain(ROOT / "domains" / "quiz.yaml",
                         overrides=[*base, "models.support.keep_act=false"])
    write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
    fit_models(domain)
    kept = load_domain(ROOT / "domains" / "quiz.yaml",
                       overrides=[*base, "models.support.keep_act=true"])
    return domain, kept, read_fitted(domain)


def _run(cls, domain, fitted, control):
    learner = make(cls, domain, fitted, control, seed=4)
    rows, keys = train(learner, domain, control, 150)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(30)]
    return rows, keys, greedy, state_of(learner), learner.env.support_tally()


@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_keep_act_trains_identically_in_the_loop_and_the_reference(quiz, control):
    plain, kept, fitted = quiz
    loop = make(compiled.CompiledLearner, kept, fitted, control, seed=4)
    assert loop._learnt is not None  # the learnt step, kept act and all, runs in C
    assert make(compiled.CompiledLearner, plain, fitted, control, seed=4)._learnt is not None
    reference = _run(FlexHSMQ, kept, fitted, control)
    assert reference == _run(compiled.CompiledLearner, kept, fitted, control)
    assert _run(compiled.CompiledLearner, plain, fitted, control)[1] != reference[1]
