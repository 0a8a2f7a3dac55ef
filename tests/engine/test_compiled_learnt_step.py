"""The learnt world's step in C (engine/compiled_learnt.py, _cloop_learnt*.h): for every user
model (context, state, bigram), with and without the support rule, and through each of its
fallbacks (T's entries not kept, T's mixture asked of Python, the world's methods called),
byte-identical to the reference; and the world's own state (support tallies, the user's
memory) handed back and forth where a run switches between the engines."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ  # noqa: E402
from flexhrl_cli.engine import compiled, compiled_learnt  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_fallback import Recorder  # noqa: E402
from .test_compiled_learnt import CORPUS, make  # noqa: E402

pytestmark = needs_cloop
USERS = ("context", "state", "bigram")


def _generate(name: str):
    module = make_corpus(name)
    return module.generate(*CORPUS[name])


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    """Per user model: (folder, its overrides), fitted once on a small corpus."""
    header, turns = _generate("quiz")
    out = {}
    for user in USERS:
        folder = tmp_path_factory.mktemp(f"quiz_{user}")
        overrides = [f"models.corpus={folder / 'corpus.jsonl'}",
                     f"models.output={folder / 'models'}", f"models.user={user}"]
        domain = load_domain(ROOT / "domains" / "quiz.yaml",
                             overrides=overrides + ["models.support.min_count=5"])
        write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
        fit_models(domain)
        out[user] = overrides
    return out


def domain_of(quiz, user: str, support: int):
    domain = load_domain(ROOT / "domains" / "quiz.yaml",
                         overrides=quiz[user] + [f"models.support.min_count={support}"])
    return domain, read_fitted(domain)


def world_state(world) -> tuple:
    return (world.support_tally(), world._memory, world._fresh, world._declared_step,
            world._last)


def run(cls, domain, fitted, control: str, episodes: int = 120) -> tuple:
    learner = make(cls, domain, fitted, control, seed=5)
    rows, keys = train(learner, domain, control, episodes)
    learner.reseed(np.random.default_rng(8))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(20)]
    return learner, (rows, keys, greedy, state_of(learner), world_state(learner.env))


@pytest.mark.parametrize("user", USERS)
@pytest.mark.parametrize("support", [0, 5])
@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_every_user_model_with_and_without_the_support_is_the_reference(quiz, user, support,
                                                                         control):
    domain, fitted = domain_of(quiz, user, support)
    _, reference = run(FlexHSMQ, domain, fitted, control)
    fast, out = run(compiled.CompiledLearner, domain, fitted, control)
    assert fast._learnt is not None and not fast._calls  # the step ran in C
    assert out == reference
    steps, off = reference[4][0]
    assert 0 < off < steps


@pytest.mark.parametrize("fallback", ["nothing kept", "mixture in Python", "methods called"])
def test_each_fallback_is_the_reference(quiz, monkeypatch, fallback):
    domain, fitted = domain_of(quiz, "context", 5)
    _, reference = run(FlexHSMQ, domain, fitted, "flexible")
    if fallback == "nothing kept":
        monkeypatch.setattr(compiled_learnt, "KEEP", 0)
    elif fallback == "mixture in Python":
        monkeypatch.setattr(compiled_learnt, "_mixture", lambda *args: 0)
    else:
        def refuse(*args):
            raise ValueError("not packable")
        monkeypatch.setattr(compiled_learnt, "pack", refuse)
    fast, out = run(compiled.CompiledLearner, domain, fitted, "flexible")
    assert (fast._learnt is None) == (fallback == "methods called") == fast._calls
    if fast._learnt is not None:
        kept, outcomes = fast._learnt.kept()
        assert (kept == 0) == (fallback == "nothing kept")
    assert out == reference


def test_a_run_that_switches_engines_keeps_the_world_state(quiz):
    """A traced episode (the reference, in the same object) and a tally reset between the C
    loop's runs: each side hands the other the tallies, the memory and the flags."""
    domain, fitted = domain_of(quiz, "state", 5)
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        learner = make(cls, domain, fitted, "flexible", seed=2)
        first, _ = train(learner, domain, "flexible", 60)
        tally = learner.env.support_tally()
        learner.env.reset_support_tally()
        trace = Recorder()
        traced = episode_key(learner.run_episode(0.3, trace=trace))
        middle = world_state(learner.env)
        if cls is FlexHSMQ:
            more = [episode_key(learner.run_episode(0.2)) for _ in range(40)]
            more = [(k[0], k[1]) for k in more]
        else:  # the compiled batch
            batch = learner.run_episodes([0.2] * 40)
            more = [(np.float64(r).tobytes(), int(s)) for r, s in zip(batch["reward"],
                                                                     batch["steps"])]
        out.append((first, tally, trace.events, traced, middle, more, world_state(learner.env),
                    state_of(learner)))
    assert out[0] == out[1]
    assert out[0][1][1] > 0 and out[0][2]  # steps off the support ran; the trace saw some


def test_a_world_that_acts_otherwise_has_its_methods_called(quiz):
    """A LearntWorld subclass may act otherwise than the tables say: its methods are called."""
    from flexhrl_cli.world.learnt import LearntWorld
    from flexhrl_cli.world.world import build, kb_radices

    class Mine(LearntWorld):
        pass
    domain, fitted = domain_of(quiz, "context", 5)
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        hierarchy, world, _ = build(domain, learnt=True, fitted=fitted)
        world.__class__ = Mine
        learner = cls(hierarchy, world, flexible=False, alpha=domain.learning.alpha,
                      rng=np.random.default_rng(7), max_steps=domain.max_steps,
                      kb_radices=kb_radices(domain))
        if cls is not FlexHSMQ:
            assert learner._learnt is None and learner._calls
        rows, keys = train(learner, domain, "strict", 40)
        out.append((rows, keys, state_of(learner), world_state(world)))
    assert out[0] == out[1]


FAMILY_OF_FOUR = ["models.recognition.families.0=[Confirm(yes), Confirm(no), "
                  "Confirm(PlayGame=yes), Confirm(PlayGame=no)]",
                  "models.recognition.families.1=[Provide(Asker=robot)]",
                  "models.recognition.families.2=[Provide(Asker=user)]"]


@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_a_family_of_more_than_two_acts_is_the_reference(quiz, control):
    """A misheard act becomes one of its family's others: the bundled families have two acts
    each (one other), so which other it becomes is seen only with a larger family."""
    domain = load_domain(ROOT / "domains" / "quiz.yaml", overrides=quiz["context"] + [
        "models.support.min_count=5", *FAMILY_OF_FOUR])
    fitted = read_fitted(domain)
    _, reference = run(FlexHSMQ, domain, fitted, control, episodes=200)
    fast, out = run(compiled.CompiledLearner, domain, fitted, control, episodes=200)
    assert fast._learnt is not None and not fast._calls  # the step ran in C
    assert out == reference
