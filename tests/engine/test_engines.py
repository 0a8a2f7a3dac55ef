"""FLEXHRL_ENGINE and the choice between the compiled loop and the reference FlexHSMQ.

The fake adaptor below stands in for ``engine/compiled.py`` where the test is about the choice
alone; the tests that need the real extension are skipped where it is not built."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.domain.loader import load_domain
from flexhrl_cli.engine import FlexHSMQ, engines
from flexhrl_cli.errors import UsageError
from flexhrl_cli.experiment import train as train_mod
from flexhrl_cli.experiment.policy import policy_bytes
from flexhrl_cli.experiment.train import TrainConfig, make_learner, train
from flexhrl_cli.world.world import build, kb_radices

from .fakes import FakeCompiled, fake_adaptor

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"


def built() -> bool:
    try:
        from flexhrl_cli.engine import compiled
    except ImportError:
        return False
    return compiled.available()


needs_extension = pytest.mark.skipif(not built(), reason="the compiled extension is not built")


@pytest.fixture(scope="module")
def taxi():
    return load_domain(TAXI)


@pytest.fixture
def hierarchy(taxi):
    h, env, _ = build(taxi)
    return h, env


@pytest.fixture
def kw(taxi):
    """FlexHSMQ's keyword arguments but ``flexible``."""
    return dict(alpha=0.1, rng=np.random.default_rng(0), max_steps=50,
                kb_radices=kb_radices(taxi))


@pytest.mark.parametrize("raw, value", [(None, "auto"), ("", "auto"), ("  ", "auto"),
                                        ("python", "python"), (" Python ", "python"),
                                        ("COMPILED", "compiled"), ("auto", "auto")])
def test_the_variable_is_read(monkeypatch, raw, value) -> None:
    if raw is None:
        monkeypatch.delenv(engines.VARIABLE, raising=False)
    else:
        monkeypatch.setenv(engines.VARIABLE, raw)
    assert engines.requested() == value


@pytest.mark.parametrize("raw", ["fast", "c", "pure python", "python3"])
def test_an_unknown_value_is_one_usage_line(monkeypatch, raw) -> None:
    monkeypatch.setenv(engines.VARIABLE, raw)
    with pytest.raises(UsageError) as caught:
        engines.requested()
    line = caught.value.line()
    assert line == (f"FLEXHRL_ENGINE: unknown engine (found '{raw}', "
                    "expected auto, python or compiled)")


def test_python_gives_the_reference_even_where_compiled_runs(monkeypatch, hierarchy, kw) -> None:
    fake_adaptor(monkeypatch)
    monkeypatch.setenv(engines.VARIABLE, "python")
    learner = engines.make_learner(*hierarchy, flexible=True, **kw)
    assert type(learner) is FlexHSMQ
    assert engines.engine_name(*hierarchy) == "pure Python (FLEXHRL_ENGINE=python)"


@pytest.mark.parametrize("wanted", ["auto", "compiled"])
def test_auto_and_compiled_take_the_compiled_engine_where_it_runs(monkeypatch, hierarchy, kw,
                                                                  wanted) -> None:
    fake_adaptor(monkeypatch)
    monkeypatch.setenv(engines.VARIABLE, wanted)
    learner = engines.make_learner(*hierarchy, flexible=False, **kw)
    assert type(learner) is FakeCompiled and not learner.flexible
    assert engines.engine_name(*hierarchy).startswith("compiled (C")


def test_auto_falls_back_with_the_adaptors_reason(monkeypatch, hierarchy, kw) -> None:
    fake_adaptor(monkeypatch, unsupported="learnt world: not compiled yet")
    monkeypatch.delenv(engines.VARIABLE, raising=False)
    learner = engines.make_learner(*hierarchy, flexible=True, **kw)
    assert type(learner) is FlexHSMQ
    assert engines.engine_name(*hierarchy) == "pure Python (learnt world: not compiled yet)"
    assert engines.engine_name().startswith("compiled")  # in general it runs; not this case


def test_compiled_refuses_a_case_it_cannot_run(monkeypatch, hierarchy, kw) -> None:
    fake_adaptor(monkeypatch, unsupported="learnt world: not compiled yet")
    monkeypatch.setenv(engines.VARIABLE, "compiled")
    with pytest.raises(UsageError) as caught:
        engines.make_learner(*hierarchy, flexible=True, **kw)
    assert caught.value.line() == ("FLEXHRL_ENGINE: the compiled engine cannot run here: learnt "
                                   "world: not compiled yet (found 'compiled', expected auto or "
                                   "python)")


def test_unbuilt_extension_auto_is_python_and_compiled_is_an_error(monkeypatch,
                                                                   hierarchy) -> None:
    fake_adaptor(monkeypatch, available=False)
    real = engines.find_spec
    monkeypatch.setattr(engines, "find_spec", lambda name: (
        object() if name.endswith(".compiled") else None if "._cloop" in name else real(name)))
    monkeypatch.delenv(engines.VARIABLE, raising=False)
    why = ("the extension is not built: no working C compiler when the package was installed "
           "(install again with one: pip install .)")
    assert engines.engine_name(*hierarchy) == f"{engines.PYTHON} ({why})"
    monkeypatch.setenv(engines.VARIABLE, "compiled")
    with pytest.raises(UsageError, match="cannot run here: the extension is not built"):
        engines.choose(*hierarchy)


def test_the_reference_is_kept_for_traces_whatever_the_variable(monkeypatch, hierarchy, kw) -> None:
    fake_adaptor(monkeypatch)
    monkeypatch.setenv(engines.VARIABLE, "compiled")
    learner = engines.make_learner(*hierarchy, reference=True, flexible=True, **kw)
    assert type(learner) is FlexHSMQ
    monkeypatch.setenv(engines.VARIABLE, "fast")  # but a wrong value is wrong everywhere
    with pytest.raises(UsageError):
        engines.make_learner(*hierarchy, reference=True, flexible=True, **kw)


def test_train_goes_through_the_choice(monkeypatch, taxi) -> None:
    fake_adaptor(monkeypatch)
    monkeypatch.delenv(engines.VARIABLE, raising=False)
    assert type(make_learner(taxi, "strict", np.random.default_rng(0))[0]) is FakeCompiled
    assert type(make_learner(taxi, "strict", np.random.default_rng(0),
                             reference=True)[0]) is FlexHSMQ
    assert type(train(taxi, TrainConfig(episodes=2)).learner) is FakeCompiled
    assert type(train(taxi, TrainConfig(episodes=2), reference=True).learner) is FlexHSMQ
    monkeypatch.setenv(engines.VARIABLE, "python")
    result = train(taxi, TrainConfig(control="flexible", episodes=3))
    assert type(result.learner) is FlexHSMQ


def test_python_really_runs_without_the_extension(tmp_path) -> None:
    """FLEXHRL_ENGINE=python trains without even loading the extension or its adaptor."""
    code = ("import sys; from flexhrl_cli.domain.loader import load_domain;"
            "from flexhrl_cli.experiment.train import TrainConfig, train;"
            f"r = train(load_domain({str(TAXI)!r}), TrainConfig(episodes=3));"
            "print(type(r.learner).__name__, sorted(m for m in sys.modules if '_cloop' in m"
            " or m.endswith('engine.compiled')))")
    env = {"FLEXHRL_ENGINE": "python", "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env, cwd=tmp_path)
    assert out.stdout.strip() == "FlexHSMQ []"


class Batched(FlexHSMQ):
    """The reference with a ``run_episodes`` in Python, as the compiled contract states it."""

    def run_episodes(self, epsilons, learn=True):
        cols: dict[str, list] = {k: [] for k in (
            "reward", "steps", "success", "case1", "case2", "discounted_return", "end",
            "state_actions", "unseen_states", "outside_state_actions", "switch_state_actions")}
        for eps in epsilons:
            ep = self.run_episode(float(eps), learn=learn)
            for k in ("reward", "steps", "success", "case1", "case2", "discounted_return", "end"):
                cols[k].append(getattr(ep, k))
            for k in ("state_actions", "unseen_states", "outside_state_actions",
                      "switch_state_actions"):
                cols[k].append(getattr(self, "state_action_size" if k == "state_actions"
                                       else k)())
        floats = ("reward", "discounted_return")
        return {k: v if k == "end" else np.asarray(v, np.float64 if k in floats else np.int64)
                for k, v in cols.items()}


class Stops:
    may_stop = True

    def __init__(self, at: int) -> None:
        self.at, self.rows = at, 0

    def on_start(self, episodes): pass
    def on_end(self): pass

    def on_episode(self, row) -> bool:
        self.rows += 1
        return self.rows < self.at


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_batched_episodes_give_the_same_rows(monkeypatch, taxi, control) -> None:
    """train's batched path (BATCH episodes a call) builds the rows the per-episode path does."""
    monkeypatch.setattr(train_mod, "BATCH", 7)
    config = TrainConfig(control=control, episodes=40, seed=3)
    reference = train(taxi, config, record_every=3, reference=True)
    monkeypatch.setattr(engines, "make_learner", lambda h, env, reference=False, **kw: (
        FlexHSMQ if reference else Batched)(h, env, **kw))
    batched = train(taxi, config, record_every=3)
    assert type(batched.learner) is Batched
    assert batched.curve_dicts() == reference.curve_dicts()
    assert [type(v) for v in batched.curve_dicts()[-1].values()] == \
        [type(v) for v in reference.curve_dicts()[-1].values()]
    assert batched.primitive_steps == reference.primitive_steps
    assert policy_bytes(batched.learner) == policy_bytes(reference.learner)
    stopper = Stops(at=11)  # a callback that may stop: episode by episode, stopped at 11
    stopped = train(taxi, config, callback=stopper)
    assert len(stopped.curve) == 11 and stopper.rows == 11
    again = train(taxi, config, callback=Stops(at=11), reference=True)
    assert type(stopped.learner) is Batched and type(again.learner) is FlexHSMQ
    assert stopped.curve_dicts() == again.curve_dicts()
    assert policy_bytes(stopped.learner) == policy_bytes(again.learner)


@needs_extension
@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_compiled_trains_the_taxi_byte_for_byte(monkeypatch, taxi, tmp_path, control) -> None:
    from flexhrl_cli.experiment.policy import save_policy

    runs = {}
    for engine in ("python", "compiled", "python", "compiled"):
        monkeypatch.setenv(engines.VARIABLE, engine)
        result = train(taxi, TrainConfig(control=control, episodes=300, seed=5))
        path = tmp_path / f"{engine}.npz"
        save_policy(path, result.learner, taxi, control=control, seed=5, episodes=300)
        runs.setdefault(engine, []).append((result.curve_dicts(), path.read_bytes(),
                                            policy_bytes(result.learner)))
    assert type(result.learner) is not FlexHSMQ
    assert runs["python"][0] == runs["python"][1] == runs["compiled"][0] == runs["compiled"][1]
