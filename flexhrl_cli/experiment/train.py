"""Training runs: ε schedule, a learning curve row per episode, progress through callbacks."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..engine import FlexHSMQ, engines
from ..domain.model import Domain
from ..models.fit import read_fitted
from ..world.declared import DeclaredWorld
from ..world.world import build, build_flat, kb_radices

CONTROLS = ("flexible", "strict", "flat")


@dataclass(frozen=True)
class TrainConfig:
    """How to train; fields left ``None`` take the domain's ``learning`` defaults."""

    control: str = "flexible"
    world: str = "declared"  # or "learnt": user, T and G fitted to the domain's corpus
    episodes: int | None = None
    seed: int = 0
    alpha: float | None = None
    epsilon_start: float | None = None
    epsilon_end: float | None = None
    epsilon_decay: float | None = None

    def resolved(self, domain: Domain) -> "TrainConfig":
        d = domain.learning
        pick = lambda mine, default: default if mine is None else mine  # noqa: E731
        return TrainConfig(self.control, self.world, pick(self.episodes, d.episodes), self.seed,
                           pick(self.alpha, d.alpha), pick(self.epsilon_start, d.epsilon_start),
                           pick(self.epsilon_end, d.epsilon_end),
                           pick(self.epsilon_decay, d.epsilon_decay))


def epsilon_at(episode: int, config: TrainConfig) -> float:
    """Linear decay from start to end over the first ``decay`` fraction of the episodes."""
    assert config.episodes is not None and config.epsilon_start is not None
    span = max(1.0, config.epsilon_decay * config.episodes)
    frac = min(1.0, episode / span)
    return config.epsilon_start + frac * (config.epsilon_end - config.epsilon_start)


@dataclass
class CurveRow:
    """One training episode of the learning curve (CSV columns)."""

    episode: int
    reward: float  # the dialogue reward (engine.learner.REWARD_DEFINITION)
    steps: int
    success: int
    epsilon: float
    state_actions: int
    unseen_states: int
    case1: int
    case2: int
    discounted_return: float  # what the learner optimises: the root's discounted return
    # growth counted alike under every control (engine.learner.StateSpace): Σ_m |states acted in
    # outside S^m_0| × |A^m|, and the part of it first reached at a switch (a landing after a
    # flexible transition; 0 under strict control).  ``state_actions`` is the dynamic |S×A|.
    outside_state_actions: int = 0
    switch_state_actions: int = 0


CURVE_COLUMNS = tuple(CurveRow.__dataclass_fields__)


class TrainCallback(Protocol):
    """Progress of a training run.  A callback whose class sets ``may_stop = False`` promises
    that ``on_episode`` never stops training, which lets the compiled loop run its episodes in
    batches (``BATCH``); any other callback sees each row as soon as its episode ends."""

    def on_start(self, episodes: int) -> None: ...
    def on_episode(self, row: CurveRow) -> bool: ...  # False stops training early
    def on_end(self) -> None: ...


@dataclass
class TrainResult:
    learner: FlexHSMQ
    world: DeclaredWorld
    config: TrainConfig
    curve: list[CurveRow] = field(default_factory=list)
    seconds: float = 0.0
    primitive_steps: int = 0

    def curve_dicts(self) -> list[dict]:
        # asdict's deep copy, for rows of numbers: 3,000 rows took longer than the training;
        # a row's __dict__ holds its fields in their order (dataclass __init__), nothing else
        rows = [dict(vars(r)) for r in self.curve]
        if any(len(row) != len(CURVE_COLUMNS) for row in rows):  # an attribute added later
            return [{name: getattr(r, name) for name in CURVE_COLUMNS} for r in self.curve]
        return rows


def make_learner(domain: Domain, control: str, rng: np.random.Generator,
                 alpha: float | None = None, world: str = "declared", fitted=None, *,
                 reference: bool = False) -> tuple[FlexHSMQ, DeclaredWorld]:
    """The learner for ``control`` ('flexible' or 'strict') over ``domain``'s hierarchy.

    ``fitted``: the learnt world's models already in memory (``world.learnt.FittedModels``);
    read now when not given.  The engine is ``FLEXHRL_ENGINE``'s choice (``engine.engines``):
    the compiled loop where it runs this exactly, else ``FlexHSMQ``; ``reference=True`` always
    gives ``FlexHSMQ``, for traces and for callers that drive it a step at a time.
    """
    if control not in CONTROLS:
        raise ValueError(f"control must be one of {CONTROLS}, not {control!r}")
    if world == "learnt" and fitted is None:
        fitted = read_fitted(domain)
    maker = build_flat if control == "flat" else build
    hierarchy, env, _ = maker(domain, learnt=world == "learnt", fitted=fitted)
    learner = engines.make_learner(hierarchy, env, reference=reference,
                                   flexible=control == "flexible",
                                   alpha=domain.learning.alpha if alpha is None else alpha,
                                   rng=rng, max_steps=domain.max_steps,
                                   kb_radices=kb_radices(domain))
    return learner, env


def engine_for(domain: Domain) -> str:
    """Which engine training ``domain`` would use, and why, in each world it can train in (and
    for flat control where that differs).

    Never raises for the engine: a ``FLEXHRL_ENGINE`` training would refuse is said as such.
    """
    from ..errors import FlexHRLError, UsageError

    worlds = ["declared"] + (["learnt"] if domain.models is not None else [])
    default = domain.models.world if domain.models is not None else "declared"
    said = []
    for world in worlds:
        label = f"{world} world" + (" (the default)" if world == default and len(worlds) > 1
                                    else "")
        try:
            fitted = read_fitted(domain) if world == "learnt" else None
        except FlexHRLError:
            said.append(f"{label}: not known before its models are fitted")
            continue
        named = []
        for maker in (build, build_flat):  # strict and flexible control, then flat control
            hierarchy, env, _ = maker(domain, learnt=world == "learnt", fitted=fitted)
            try:
                named.append(engines.engine_name(hierarchy, env) + _learnt_step(env))
            except UsageError as exc:
                named.append(f"none, training stops: {exc.line()}")
        said.append(f"{label}: {named[0]}" + ("" if named[1] == named[0]
                                               else f", flat control: {named[1]}"))
    return "; ".join(said)


def _learnt_step(env) -> str:
    """For a learnt world the compiled loop cannot run in C: which part runs in Python."""
    if not getattr(env, "loop_step", False) or getattr(env, "user", None) is None:
        return ""
    from ..engine.compiled_learnt import declared_tables

    why = declared_tables(env)
    return f" (the learnt world's step in Python: {why})" if isinstance(why, str) else ""


BATCH = 256  # episodes per call of the compiled loop's run_episodes


def _episodes(learner, config: TrainConfig, batched: bool):
    """The curve row of each episode, in order; ``batched``: ``BATCH`` episodes a call."""
    assert config.episodes is not None
    if not batched:
        for episode in range(config.episodes):
            eps = epsilon_at(episode, config)
            ep = learner.run_episode(eps)
            yield CurveRow(episode + 1, round(ep.reward, 6), ep.steps, int(ep.success),
                           round(eps, 6), learner.state_action_size(), learner.unseen_states(),
                           ep.case1, ep.case2, round(ep.discounted_return, 6),
                           learner.outside_state_actions(), learner.switch_state_actions())
        return
    for first in range(0, config.episodes, BATCH):
        epsilons = [epsilon_at(e, config) for e in range(first, min(config.episodes,
                                                                    first + BATCH))]
        out = {k: v.tolist() if hasattr(v, "tolist") else list(v)  # Python ints and floats
               for k, v in learner.run_episodes(epsilons).items()}
        for i, eps in enumerate(epsilons):
            yield CurveRow(first + i + 1, round(out["reward"][i], 6), out["steps"][i],
                           int(out["success"][i]), round(eps, 6), out["state_actions"][i],
                           out["unseen_states"][i], out["case1"][i], out["case2"][i],
                           round(out["discounted_return"][i], 6),
                           out["outside_state_actions"][i], out["switch_state_actions"][i])


def train(domain: Domain, config: TrainConfig, callback: TrainCallback | None = None,
          record_every: int = 1, fitted=None, init=None, *, reference: bool = False
          ) -> TrainResult:
    """Train a hierarchy of Q-functions; one seeded Generator drives every draw of the run.

    ``init``: a saved policy (path) of the same domain and control to continue from: its θ
    and grown state spaces are the starting point (``runs.check_init`` checks it first).
    ``reference``: train with ``FlexHSMQ`` whatever ``FLEXHRL_ENGINE`` says (``make_learner``).
    """
    config = config.resolved(domain)
    assert config.episodes is not None
    rng = np.random.default_rng(config.seed)
    learner, world = make_learner(domain, config.control, rng, config.alpha, config.world,
                                  fitted, reference=reference)
    if init is not None:
        from .policy import load_policy

        load_policy(init, learner, domain, reuse=True)
    result = TrainResult(learner, world, config)
    if callback is not None:
        callback.on_start(config.episodes)
    start = time.perf_counter()
    batched = hasattr(learner, "run_episodes") and (
        callback is None or getattr(callback, "may_stop", True) is False)
    try:
        for row in _episodes(learner, config, batched):
            result.primitive_steps += row.steps
            if (row.episode - 1) % record_every == 0 or row.episode == config.episodes:
                result.curve.append(row)
            if callback is not None and callback.on_episode(row) is False:
                break
    finally:
        result.seconds = time.perf_counter() - start
        if callback is not None:
            callback.on_end()
    return result
