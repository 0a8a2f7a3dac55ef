"""flexhrl/Options-v0, the policy as an agent, SB3's conventions and pickling."""

from __future__ import annotations

import pickle
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import flexhrl_cli.gym  # noqa: F401  (registers the environments)
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import FlexHRLError
from flexhrl_cli.experiment.evaluate import evaluate_policy
from flexhrl_cli.experiment.policy import save_policy
from flexhrl_cli.experiment import train as train_module
from flexhrl_cli.experiment.train import TrainConfig, train
from flexhrl_cli.gym import ENV_ID, OPTIONS_ID, Policy

from .test_env import QUIZ, ROOT, TAXI, small_quiz  # noqa: F401  (a fixture)

BOOKING = ROOT / "domains" / "booking.yaml"
DOMAINS = {"taxi": TAXI, "quiz": QUIZ, "booking": BOOKING}
EPISODES = {"taxi": 300, "quiz": 100, "booking": 100}


def _trained(folder: Path, name: str, control: str, world: str = "declared",
             overrides=(), episodes: int | None = None) -> Path:
    domain = load_domain(DOMAINS[name], overrides=overrides)
    n = episodes or EPISODES[name]
    if world == "learnt":
        from flexhrl_cli.experiment.runs import ensure_models

        ensure_models(domain)
    result = train(domain, TrainConfig(control=control, world=world, episodes=n, seed=0))
    path = folder / f"{name}-{control}-{world}.npz"
    save_policy(path, result.learner, domain, control=control, seed=0, episodes=n, world=world)
    return path


@pytest.fixture(scope="module")
def policies(tmp_path_factory) -> dict[str, Path]:
    """Short flexible runs of the three domains (declared world), and a flat taxi."""
    folder = tmp_path_factory.mktemp("options-policies")
    out = {name: _trained(folder, name, "flexible") for name in DOMAINS}
    out["taxi-strict"] = _trained(folder, "taxi", "strict")
    out["taxi-flat"] = _trained(folder, "taxi", "flat", episodes=200)
    return out


def options(name: str, policy: Path | None, **kw):
    return gymnasium.make(OPTIONS_ID, domain=str(DOMAINS[name]), world=kw.pop("world", "declared"),
                          policy=None if policy is None else str(policy), **kw)


def play(env, agent, seed: int, dialogues: int):
    """Episodes of ``agent`` from ``reset(seed=seed)`` then ``reset()``: flexhrl's records."""
    out, obs, info = [], *env.reset(seed=seed)
    for k in range(dialogues):
        if k:
            obs, info = env.reset()
        done, total = False, 0.0
        while not done:
            obs, reward, terminated, truncated, info = env.step(agent(obs, info))
            done, total = terminated or truncated, total + reward
        out.append((total, info["steps"], info["is_success"]))
    return out


def evaluated(domain, policy: Path, seed: int, dialogues: int, world="declared"):
    """``flexhrl evaluate``'s own dialogues, one record each, from whichever engine it runs
    (the learner ``make_learner`` gives: the compiled loop's or the reference's)."""
    records, original = [], train_module.make_learner

    def making(*args, **kwargs):
        learner, env = original(*args, **kwargs)
        run = learner.run_episode

        def recording(*a, **kw):
            episode = run(*a, **kw)
            records.append((episode.reward, episode.steps, episode.success))
            return episode
        learner.run_episode = recording
        return learner, env
    train_module.make_learner = making
    try:
        evaluation = evaluate_policy(domain, policy, dialogues=dialogues, seed=seed, world=world)
    finally:
        train_module.make_learner = original
    return evaluation, records


@pytest.mark.parametrize("name", list(DOMAINS))
def test_the_gymnasium_checker_passes_on_the_options_env(name, policies) -> None:
    from gymnasium.utils.env_checker import check_env

    env = options(name, policies[name])
    check_env(env.unwrapped, skip_render_check=False)
    assert env.action_space.n == len(env.unwrapped.action_names)


def test_sb3s_checker_passes_on_both_envs(policies) -> None:
    checker = pytest.importorskip("stable_baselines3.common.env_checker")  # not in the test extra
    for name in DOMAINS:
        checker.check_env(options(name, policies[name]).unwrapped, warn=True)
        checker.check_env(gymnasium.make(ENV_ID, domain=str(DOMAINS[name]),
                                         world="declared").unwrapped, warn=True)


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_a_flexhrl_policy_through_the_env_has_evaluates_dialogues(control, policies) -> None:
    """200 dialogues from the same seed: the same success, reward and length, one by one."""
    path = policies["taxi" if control == "flexible" else "taxi-strict"]
    env = options("taxi", path)
    agent = Policy.load(path, env)
    mine = play(env, agent.act, seed=5, dialogues=200)
    evaluation, theirs = evaluated(env.unwrapped.domain, path, 5, 200)
    assert sum(s for _, _, s in mine) == evaluation.successes
    assert [(pytest.approx(r), n, s) for r, n, s in theirs] == mine
    assert env.unwrapped.control == control


def test_a_flat_policy_through_the_flat_env_has_evaluates_dialogues(policies) -> None:
    path = policies["taxi-flat"]
    env = gymnasium.make(ENV_ID, domain=str(TAXI), world="declared")
    agent = Policy.load(path, env)
    mine = play(env, agent.act, seed=2, dialogues=200)
    evaluation, theirs = evaluated(env.unwrapped.domain, path, 2, 200)
    assert sum(s for _, _, s in mine) == evaluation.successes
    assert [(pytest.approx(r), n, s) for r, n, s in theirs] == mine


def test_the_learnt_quiz_through_the_env_is_evaluates(tmp_path, small_quiz) -> None:  # noqa: F811
    path = _trained(tmp_path, "quiz", "flexible", "learnt", small_quiz, episodes=60)
    env = options("quiz", path, world="learnt", overrides=small_quiz)
    mine = play(env, Policy.load(path, env).act, seed=1, dialogues=40)
    _, theirs = evaluated(env.unwrapped.domain, path, 1, 40, world="learnt")
    assert [(pytest.approx(r), n, s) for r, n, s in theirs] == mine


def test_a_policy_of_the_wrong_kind_is_refused(policies) -> None:
    with pytest.raises(FlexHRLError, match="control does not fit"):
        Policy.load(policies["taxi-flat"], options("taxi", policies["taxi"]))
    with pytest.raises(FlexHRLError, match="flat policy has no subtasks"):
        options("taxi", policies["taxi-flat"])
    with pytest.raises(FlexHRLError, match="unknown subtask"):
        options("taxi", policies["taxi"], subtask="nowhere")


def _steps(env, seed: int, chooser: int, n: int):
    """Reset, then up to n random allowed steps; ``info`` is None when the episode ended."""
    rng = np.random.default_rng(chooser)
    obs, info = env.reset(seed=seed)
    for _ in range(n):
        obs, _, terminated, truncated, info = env.step(
            int(rng.choice(np.flatnonzero(info["action_mask"]))))
        if terminated or truncated:
            return rng, None
    return rng, info


def _same_continuation(env, copy, rng, info, n: int = 60) -> int:
    """Both envs take the same actions from here; every return is the same.  Steps taken."""
    for k in range(n):
        action = int(rng.choice(np.flatnonzero(info["action_mask"])))
        a, b = env.step(action), copy.step(action)
        assert (a[0] == b[0]).all() and a[1:4] == b[1:4], k
        assert {k: v for k, v in a[4].items() if k != "action_mask"} == \
               {k: v for k, v in b[4].items() if k != "action_mask"}
        info = a[4]
        if a[2] or a[3]:
            return k + 1
    return n


@pytest.mark.parametrize("kind", ["options", "flat"])
def test_an_env_pickled_mid_episode_goes_on_as_the_original(kind, policies,
                                                            small_quiz) -> None:  # noqa: F811
    """The learnt quiz: the user's memory of its last act is part of what is carried."""
    if kind == "options":
        path = _trained(policies["taxi"].parent, "quiz", "flexible", "learnt", small_quiz,
                        episodes=30)
        env = options("quiz", path, world="learnt", overrides=small_quiz)
    else:
        env = gymnasium.make(ENV_ID, domain=str(QUIZ), world="learnt", overrides=small_quiz)
    taken = 0
    for seed in range(6):
        rng, info = _steps(env, seed, chooser=seed, n=3 + seed)
        if info is None:  # ended before the pickling: nothing to go on from
            continue
        copy = pickle.loads(pickle.dumps(env))
        taken += _same_continuation(env, copy, rng, info)
    assert taken > 30


def test_children_learning_as_they_go_pickle_with_what_they_learnt() -> None:
    env = options("taxi", None, epsilon=0.2)
    for seed in range(3):
        _steps(env, seed, chooser=seed, n=50)
    learnt = env.unwrapped.learner
    assert any(any(w != 0 for w in (q.weights if q.dense else q.weights.values()))
               for q in learnt.q[1:])
    rng, info = _steps(env, 9, chooser=9, n=2)
    assert info is not None
    copy = pickle.loads(pickle.dumps(env))
    assert [list(q.weights) for q in copy.unwrapped.learner.q] == \
           [list(q.weights) for q in learnt.q]
    _same_continuation(env, copy, rng, info)


def test_sb3s_conventions(policies) -> None:
    from gymnasium.wrappers import TimeAwareObservation

    for env in (options("taxi", policies["taxi"]),
                gymnasium.make(ENV_ID, domain=str(TAXI), world="declared")):
        inner = env.unwrapped
        assert env.spec.max_episode_steps == inner.episode_bound > 0
        assert TimeAwareObservation(env).reset(seed=0)[0] is not None
        obs, info = env.reset(seed=3)
        while True:
            assert (inner.action_masks() == info["action_mask"].astype(bool)).all()
            assert inner.action_masks().dtype == bool
            action = int(np.flatnonzero(info["action_mask"])[0])
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
            assert "is_success" not in info
        assert info["is_success"] == info["success"]
    assert options("taxi", policies["taxi"]).spec.max_episode_steps == 10 * 400


def test_an_option_runs_its_child_to_its_end(policies) -> None:
    env = options("taxi", policies["taxi"])
    names = env.unwrapped.action_names
    obs, info = env.reset(seed=0)
    agent = Policy.load(policies["taxi"], env)
    composite = 0
    while True:
        action = agent.act(obs, info)
        steps = info["steps"]
        obs, _, terminated, truncated, info = env.step(action)
        assert info["steps"] - steps == info["option_steps"]
        if names[action] in ("get", "put"):
            composite += info["option_steps"] > 1  # a navigation is more than one step
        if terminated or truncated:
            break
    assert composite >= 1 and info["is_success"]
    assert env.unwrapped.learner.stack.items == []


def test_pseudo_rewards_on_request_are_the_childrens(policies) -> None:
    path = policies["taxi"]
    plain, shaped = options("taxi", path), options("taxi", path, pseudo_rewards=True)
    pseudo = {t.name: t.pseudo for t in plain.unwrapped.learner.tasks}
    agent = Policy.load(path, plain)
    extra = 0.0
    for env in (plain, shaped):
        env.reset(seed=4)
    obs, info = plain.reset(seed=4)
    shaped.reset(seed=4)
    while True:
        action = agent.act(obs, info)
        obs, r0, te, tr, info = plain.step(action)
        r1 = shaped.step(action)[1]
        name = plain.unwrapped.action_names[action]
        if r1 != r0:
            assert r1 - r0 in pseudo[name]
        extra += r1 - r0
        if te or tr:
            break
    assert extra > 0


def test_strict_control_makes_no_flexible_transition(policies) -> None:
    counts = {}
    for control in ("strict", "flexible"):
        env = options("taxi", policies["taxi"], control=control)
        agent, total = Policy.load(policies["taxi"], env), 0
        obs, info = env.reset(seed=0)
        for k in range(20):
            if k:
                obs, info = env.reset()
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
                done = terminated or truncated
            total += info["flexible_transitions"]
        counts[control] = total
    assert counts["strict"] == 0 < counts["flexible"]


def test_an_action_outside_the_mask_does_nothing(policies) -> None:
    env = options("taxi", policies["taxi"]).unwrapped
    obs, info = env.reset(seed=0)
    masked = int(np.flatnonzero(info["action_mask"] == 0)[0])
    after, _, terminated, truncated, info2 = env.step(masked)
    assert (after == obs).all() and not info2["allowed"] and info2["option_steps"] == 0
    assert not terminated and not truncated


def test_a_non_root_subtask_is_an_episode_of_its_own(policies) -> None:
    from gymnasium.utils.env_checker import check_env

    env = options("taxi", policies["taxi"], subtask="nav(R)", pseudo_rewards=True)
    check_env(env.unwrapped)
    assert env.observation_space.nvec.tolist() == [50]
    rewards = [r for r, _, _ in play(env, Policy.load(policies["taxi"], env).act, 0, 5)]
    assert max(rewards) >= 100 - 50  # the navigation's goal pseudo-reward, on request


def test_maskable_ppo_runs_on_both_envs_without_a_wrapper(policies) -> None:
    contrib = pytest.importorskip("sb3_contrib")  # not in the test extra (torch)
    from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported

    for env in (options("taxi", policies["taxi"]),
                gymnasium.make(ENV_ID, domain=str(TAXI), world="declared")):
        assert is_masking_supported(env)
        model = contrib.MaskablePPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0)
        model.learn(64)
        obs, info = env.reset(seed=0)
        masks = get_action_masks(env)
        action, _ = model.predict(obs, action_masks=masks)
        assert masks[int(action)]


def test_the_committed_sb3_curve_is_the_documented_run() -> None:
    import csv

    rows = list(csv.DictReader((ROOT / "docs" / "examples" / "sb3-options-taxi.csv")
                               .read_text(encoding="utf-8").splitlines()))
    ppo = [r for r in rows if r["algorithm"] == "ppo"]
    masked = [r for r in rows if r["algorithm"] == "maskable"]
    first = next(int(r["root_decisions"]) for r in ppo if float(r["greedy_success"]) >= 0.9)
    assert first == 25_000 <= 100_000 and float(ppo[-1]["greedy_success"]) == 1.0
    assert int(ppo[-1]["root_decisions"]) == int(masked[-1]["root_decisions"]) == 100_000
    assert all(float(r["greedy_success"]) == 1.0 for r in masked)
    page = (ROOT / "docs" / "gymnasium.md").read_text(encoding="utf-8")
    assert "| **25,000** | **100 %**" in page


def test_the_sb3_example_runs(tmp_path, policies) -> None:
    pytest.importorskip("sb3_contrib")  # not in the test extra (torch)
    import subprocess
    import sys

    script = ROOT / "docs" / "examples" / "sb3_options_taxi.py"
    done = subprocess.run([sys.executable, str(script), "--policy", str(policies["taxi"]),
                           "--decisions", "128", "--eval-every", "64", "--eval-dialogues", "3",
                           "--csv", str(tmp_path / "c.csv"), "--figure", str(tmp_path / "f.png")],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = (tmp_path / "c.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("algorithm,root_decisions") and len(lines) == 1 + 2 * 3
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")
