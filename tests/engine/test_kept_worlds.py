"""Worlds kept between runs (engine/kept.py): inside ``kept.keeping()`` a learnt world's fitted
part and its packed tables are built once per content and reused; every run over a kept world
is byte-identical to one over a world built whole, under both engines and every control, and
the world's own state (support tallies, the user's memory, the step's flags) starts fresh."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ, compiled, kept  # noqa: E402
from flexhrl_cli.world.declared import DeclaredWorld  # noqa: E402
from flexhrl_cli.world.learnt import FittedModels, LearntWorld  # noqa: E402
from flexhrl_cli.world.world import build, build_flat  # noqa: E402

from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import fitted_domain, make  # noqa: E402

CONTROLS = ("strict", "flexible", "flat")


@pytest.fixture(scope="module")
def learnt(tmp_path_factory):
    return {name: fitted_domain(name, tmp_path_factory.mktemp(name)) for name in ("quiz", "taxi")}


@pytest.fixture(autouse=True)
def nothing_kept():
    kept.clear()
    yield
    kept.clear()


def outcome(learner, domain, control: str) -> tuple:
    rows, keys = train(learner, domain, control, 120)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(20)]
    own = {name: getattr(learner.env, name) for name in LearntWorld.MUTABLE}
    return rows, keys, greedy, state_of(learner), learner.env.support_tally(), own


@needs_cloop
@pytest.mark.parametrize("name", ("quiz", "taxi"))
@pytest.mark.parametrize("control", CONTROLS)
def test_runs_over_a_kept_world_are_those_over_a_whole_one(learnt, name, control):
    domain, fitted = learnt[name]
    whole = {cls: outcome(make(cls, domain, fitted, control, seed=4), domain, control)
             for cls in (FlexHSMQ, compiled.CompiledLearner)}
    assert whole[FlexHSMQ] == whole[compiled.CompiledLearner]
    assert not kept._kept, "nothing is kept outside kept.keeping()"
    worlds = []
    with kept.keeping():  # built, then reused twice, by one engine after the other
        for cls in (compiled.CompiledLearner, FlexHSMQ, compiled.CompiledLearner):
            learner = make(cls, domain, fitted, control, seed=4)
            worlds.append(learner.env)
            assert outcome(learner, domain, control) == whole[cls]
    assert worlds[0].t is worlds[1].t is worlds[2].t  # the fitted part was reused
    assert len(kept._kept["learnt world"]) == 1
    packed = kept._kept.get("learnt tables", {})
    assert len(packed) == 1 and all(not a.flags.writeable for p in packed.values() for a in p)


def test_a_kept_world_starts_as_a_world_built_whole(learnt):
    domain, fitted = learnt["quiz"]
    whole = build(domain, learnt=True, fitted=fitted)[1]
    with kept.keeping():
        # the compiled learner hands the world's state to C and back; without it, the reference
        learner = compiled.CompiledLearner if compiled.available() else FlexHSMQ
        first = make(learner, domain, fitted, "flexible", seed=1)
        train(first, domain, "flexible", 60)
        env = first.env
        assert env.support_tally()[0] > 0
        again = build(domain, learnt=True, fitted=fitted)[1]
    assert again is not env and again.support_tally() == (0, 0)
    for name in LearntWorld.MUTABLE:
        assert getattr(again, name) == getattr(whole, name), name
    for name in LearntWorld.FITTED:
        assert getattr(again, name) is getattr(env, name), name
    assert set(vars(again)) == set(vars(whole))


def test_every_attribute_of_a_learnt_world_is_fitted_its_own_or_the_declared_worlds(learnt):
    """A new attribute must be said to be shared (FITTED) or each world's own (MUTABLE)."""
    for name, (domain, fitted) in learnt.items():
        for maker in (build, build_flat):
            world = maker(domain, learnt=True, fitted=fitted)[1]
            declared = maker(domain)[1]
            assert isinstance(declared, DeclaredWorld) and not isinstance(declared, LearntWorld)
            extra = set(vars(world)) - set(vars(declared))
            assert extra == set(LearntWorld.FITTED) | set(LearntWorld.MUTABLE) | {"content_key"}
            assert not set(LearntWorld.FITTED) & set(LearntWorld.MUTABLE)


def test_the_key_is_the_content_not_the_path(learnt, tmp_path):
    domain, fitted = learnt["quiz"]
    arrays = {k: v.copy() for k, v in fitted.arrays.items()}
    same = FittedModels(dict(fitted.manifest), fitted.user, arrays, fitted.fallback,
                        fitted.rules)
    name = next(k for k in sorted(arrays) if k.startswith("support/transitions/"))
    changed = dict(arrays)
    changed[name] = arrays[name].copy()
    changed[name][int(np.argmax(changed[name]))] -= 1  # one corpus turn less behind a context
    other = FittedModels(fitted.manifest, fitted.user, changed, fitted.fallback, fitted.rules)
    assert same.digest == fitted.digest and other.digest != fitted.digest
    overrides = [f"models.corpus={domain.models.corpus}", f"models.output={domain.models.output}"]
    stricter = load_domain(ROOT / "domains" / "quiz.yaml",
                           overrides=overrides + ["models.support.min_count=6"])
    assert stricter.models.output == domain.models.output  # the same models' folder
    with kept.keeping():
        base = build(domain, learnt=True, fitted=fitted)[1]
        assert build(domain, learnt=True, fitted=same)[1].t is base.t  # equal content: reused
        flat = build_flat(domain, learnt=True, fitted=fitted)[1]
        refitted = build(domain, learnt=True, fitted=other)[1]
        moved = build(stricter, learnt=True, fitted=fitted)[1]
    for world in (flat, refitted, moved):
        assert world.content_key != base.content_key and world.t is not base.t
    assert refitted._t_evidence.tables != base._t_evidence.tables
    assert moved.min_support == 6 != base.min_support
    whole = build(domain, learnt=True, fitted=other)[1]
    assert refitted._t_evidence.tables == whole._t_evidence.tables


def test_fitted_models_digest_travels_and_is_their_contents(learnt):
    import pickle

    _, fitted = learnt["quiz"]
    assert fitted.user is not None
    assert pickle.loads(pickle.dumps(fitted)).digest == fitted.digest
    assert dataclasses.replace(fitted, digest="").digest == fitted.digest
    user = {**fitted.user, "extra": 1}
    same = FittedModels(fitted.manifest, fitted.user, fitted.arrays, fitted.fallback,
                        fitted.rules)
    assert same.digest == fitted.digest  # so that each change below is the only one
    assert FittedModels(fitted.manifest, user, fitted.arrays, fitted.fallback,
                        fitted.rules).digest != fitted.digest
    manifest = {**fitted.manifest, "extra": 1}
    assert FittedModels(manifest, fitted.user, fitted.arrays, fitted.fallback,
                        fitted.rules).digest != fitted.digest
    if fitted.rules is not None:  # the quiz's G rules fitted (models.subtask_fallback: fitted)
        rules = {**fitted.rules, "extra": 1}
        assert FittedModels(fitted.manifest, fitted.user, fitted.arrays, fitted.fallback,
                            rules).digest != fitted.digest


def test_nothing_is_looked_up_or_kept_outside_keeping():
    kept.put("x", "k", 1)
    assert kept.get("x", "k") is None and not kept._kept
    with kept.keeping():
        kept.put("x", "k", 1)
        with kept.keeping():
            assert kept.get("x", "k") == 1
        for i in range(kept.LIMIT + 1):
            kept.put("x", i, i)
        assert kept.get("x", "k") is None and kept.get("x", kept.LIMIT) == kept.LIMIT
        assert kept.get("x", None) is None
    assert not kept.active() and kept.get("x", kept.LIMIT) is None


@needs_cloop
def test_worlds_of_other_contents_kept_together_each_run_as_built_whole(learnt):
    """Refitted models and another --set, kept in one process one after the other: each run's
    world and packed tables are its own content's (never another's under the same path)."""
    domain, fitted = learnt["quiz"]
    changed = {k: v.copy() for k, v in fitted.arrays.items()}
    for name in changed:
        if name.startswith("support/"):
            changed[name] = changed[name] // 2  # half the evidence everywhere
    other = FittedModels(fitted.manifest, fitted.user, changed, fitted.fallback, fitted.rules)
    overrides = [f"models.corpus={domain.models.corpus}", f"models.output={domain.models.output}"]
    stricter = load_domain(ROOT / "domains" / "quiz.yaml",
                           overrides=overrides + ["models.support.min_count=9"])
    cases = [(domain, fitted), (domain, other), (stricter, fitted), (domain, fitted)]
    whole = [outcome(make(compiled.CompiledLearner, d, f, "flexible", seed=2), d, "flexible")
             for d, f in cases]
    assert whole[0] != whole[1] and whole[0] != whole[2]
    with kept.keeping():
        for (d, f), expected in zip(cases, whole):
            learner = make(compiled.CompiledLearner, d, f, "flexible", seed=2)
            assert learner._learnt is not None
            assert outcome(learner, d, "flexible") == expected
    assert len(kept._kept["learnt tables"]) == 3
