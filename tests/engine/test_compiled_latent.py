"""The compiled loop over a learnt world whose user is the latent user model (``models.user:
latent``; engine/compiled_user.py): the kind of person drawn at reset as LatentUser.start draws
it (one u(), none when K = 1), that kind's rows to the dialogue's end, the support's evidence
pooled, and with ``models.fallback: fitted`` the fallback person's rates of that kind.  Training
and greedy evaluation are byte-identical to the reference (the world's methods in Python), for
K = 2 and K = 1, with and without fitted rates, over the state base (as fitted) and the context
base (the same kinds' context models)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ, Hierarchy  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.experiment.train import engine_for  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.world.latentuser import LatentUser  # noqa: E402
from flexhrl_cli.world.world import build  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import make  # noqa: E402

pytestmark = needs_cloop
CASES = [(2, "declared"), (2, "fitted"), (1, "declared"), (1, "fitted")]


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    """Per (K, fallback): the domain and its fitted models, on one small corpus."""
    folder = tmp_path_factory.mktemp("quiz-latent-c")
    module = make_corpus("quiz")
    header, turns = module.generate(30, 5, 0.2, 0.3)
    out = {}
    for kinds, fallback in CASES:
        overrides = [f"models.corpus={folder / 'corpus.jsonl'}",
                     f"models.output={folder / f'{kinds}-{fallback}'}",
                     "models.support.min_count=5", "models.user=latent",
                     f"models.kinds={kinds}", f"models.fallback={fallback}"]
        domain = load_domain(ROOT / "domains" / "quiz.yaml", overrides=overrides)
        if not (folder / "corpus.jsonl").exists():
            write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
        fit_models(domain)
        out[kinds, fallback] = (domain, read_fitted(domain))
    return out


def as_context(fitted):
    """The same fitted models with the latent user's kinds as context models."""
    user = LatentUser.from_dict(fitted.user)
    mixed = LatentUser([k.context for k in user.kinds], user.weights, user.pooled.context, user.em)
    return dataclasses.replace(fitted, user=mixed.to_dict(), digest="")


def world_state(env) -> tuple:
    kind = env.user.kind
    return (env.support_tally(), kind, env._memory, env._last,
            [e.probability for es in env._events for e in es])


def _run(cls, domain, fitted, control, episodes=150):
    learner = make(cls, domain, fitted, control, seed=4)
    if cls is not FlexHSMQ:
        assert learner._learnt is not None and not learner._calls  # the step runs in C
    rows, keys = train(learner, domain, control, episodes)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(30)]
    return rows, keys, greedy, state_of(learner), world_state(learner.env)


def kinds_met(domain, fitted, episodes=60) -> set[int]:
    """The kinds the reference's dialogues draw (LatentUser.start's answers)."""
    learner = make(FlexHSMQ, domain, fitted, "flexible", seed=4)
    met = set()
    start = learner.env.user.start

    def counted(u):
        kind = start(u)
        met.add(kind)
        return kind
    learner.env.user.start = counted
    try:
        train(learner, domain, "flexible", episodes)
    finally:
        del learner.env.user.start
    return met


@pytest.mark.parametrize("base", ["state", "context"])
@pytest.mark.parametrize("kinds,fallback", CASES)
@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_latent_user_trains_identically_in_c_and_python(quiz, kinds, fallback, base, control):
    domain, fitted = quiz[kinds, fallback]
    if base == "context":
        fitted = as_context(fitted)
    hierarchy, world, _ = build(domain, learnt=True, fitted=fitted)
    assert isinstance(world.user, LatentUser) and world.user.base == base
    assert len(world.user.kinds) == kinds
    assert compiled.unsupported(Hierarchy(hierarchy.tasks, hierarchy.gamma), world) is None
    reference = _run(FlexHSMQ, domain, fitted, control)
    assert reference == _run(compiled.CompiledLearner, domain, fitted, control)
    steps, off = reference[4][0]
    assert 0 < off < steps  # both the fitted and the declared steps ran


def test_the_cases_are_what_they_claim(quiz):
    """K = 2 meets both kinds; the kinds' rows and the kinds' fallback rates differ."""
    domain, fitted = quiz[2, "fitted"]
    _, world, _ = build(domain, learnt=True, fitted=fitted)
    assert kinds_met(domain, fitted) == {0, 1}
    first, second = world.user.kinds
    assert first._rows != second._rows
    rates = [[e.probability for es in events for e in es] for events in world._kind_events]
    pooled = [e.probability for es in world._events for e in es]
    assert rates[0] != rates[1] and pooled not in rates
    domain1, fitted1 = quiz[1, "fitted"]
    _, world1, _ = build(domain1, learnt=True, fitted=fitted1)
    assert len(world1._kind_events) == 1  # K = 1 keeps its kind's rates too


def test_kind_is_handed_back_and_forth(quiz):
    """After C episodes the world holds the dialogue's kind (and its rates), as the reference."""
    domain, fitted = quiz[2, "fitted"]
    for seed in range(6):
        out = []
        for cls in (FlexHSMQ, compiled.CompiledLearner):
            learner = make(cls, domain, fitted, "strict", seed=seed)
            learner.run_episode(0.5)
            env = learner.env
            out.append((env.user.kind, env._events is env._kind_events[env.user.kind]))
        assert out[0] == out[1] and out[0][1]


def test_info_says_the_latent_step_runs_in_c(quiz, monkeypatch):
    monkeypatch.delenv("FLEXHRL_ENGINE", raising=False)
    for case in CASES:
        domain, _ = quiz[case]
        said = engine_for(domain)
        assert "compiled" in said and "in Python" not in said, said
