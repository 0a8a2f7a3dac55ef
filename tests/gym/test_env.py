"""The Gymnasium environment: the checker, the flat learner's own episodes, seeds, limits."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import gymnasium  # in the test extra: the suite runs Gymnasium's checker
import numpy as np
import pytest

import flexhrl_cli.gym  # noqa: F401  (registers flexhrl/Dialogue-v0)
from flexhrl_cli.errors import FlexHRLError
from flexhrl_cli.experiment.train import make_learner
from flexhrl_cli.gym import ENV_ID
from flexhrl_cli.domain import load_domain

ROOT = Path(__file__).resolve().parents[2]
TAXI, QUIZ = ROOT / "domains" / "taxi.yaml", ROOT / "domains" / "quiz.yaml"


@pytest.fixture(scope="module")
def small_quiz(tmp_path_factory) -> tuple[str, ...]:
    """Overrides giving the quiz a small corpus (8 dialogues) and models fitted in a temp dir."""
    directory = tmp_path_factory.mktemp("quiz-gym")
    spec = importlib.util.spec_from_file_location("quiz_make_corpus",
                                                  ROOT / "domains" / "quiz" / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from flexhrl_cli.models.corpus import write_corpus

    overrides = (f"models.corpus={directory / 'corpus.jsonl'}",
                 f"models.output={directory / 'models'}", "models.structure.max_indegree=2")
    header, turns = module.generate(8, 3, 0.2, 0.3)
    write_corpus(directory / "corpus.jsonl", header, turns,
                 domain=load_domain(QUIZ, overrides=overrides))
    return overrides


@pytest.fixture(scope="module")
def small_taxi(tmp_path_factory) -> tuple[str, ...]:
    """Overrides fitting the taxi's models from its bundled corpus into a temp dir (once)."""
    from flexhrl_cli.experiment.runs import ensure_models

    directory = tmp_path_factory.mktemp("taxi-gym")
    overrides = (f"models.output={directory / 'models'}", "models.structure.max_indegree=2")
    assert ensure_models(load_domain(TAXI, overrides=overrides)) is not None  # fitted here
    return overrides


def make(domain, world, overrides=()):
    return gymnasium.make(ENV_ID, domain=str(domain), world=world, overrides=overrides)


WORLDS = ["taxi-declared", "taxi-learnt", "quiz-declared", "quiz-learnt"]


@pytest.mark.parametrize("case", WORLDS)
def test_the_gymnasium_checker_passes(case, small_quiz, small_taxi) -> None:
    from gymnasium.utils.env_checker import check_env

    name, world = case.split("-")
    overrides = small_quiz if name == "quiz" else small_taxi
    env = make(TAXI if name == "taxi" else QUIZ, world, overrides)
    assert env.unwrapped.world_name == world
    check_env(env.unwrapped, skip_render_check=False)
    assert isinstance(env.observation_space, gymnasium.spaces.MultiDiscrete)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete)


def test_spaces_are_the_flat_view() -> None:
    env = make(TAXI, "declared").unwrapped
    domain = load_domain(TAXI)
    observed = domain.observed_variables
    assert list(env.observation_space.nvec) == [len(v.values) for v in observed]
    assert env.action_space.n == len(domain.actions)
    flat_size = int(np.prod(env.observation_space.nvec)) * env.action_space.n
    learner, _ = make_learner(domain, "flat", np.random.default_rng(0))
    assert flat_size == learner.state_action_size()


def test_a_domain_without_models_has_no_learnt_world() -> None:
    with pytest.raises(FlexHRLError) as error:
        make(ROOT / "domains" / "booking.yaml", "learnt")
    assert "models" in error.value.line() and "\n" not in error.value.line()


def test_the_taxi_is_declared_by_default_and_learnt_when_asked(small_taxi) -> None:
    """models.world: declared keeps the taxi's default world; world='learnt' is the fitted one."""
    assert make(TAXI, None, small_taxi).unwrapped.world_name == "declared"
    learnt = make(TAXI, "learnt", small_taxi).unwrapped
    assert learnt._world.t is not None and learnt._world.user is not None


class _Recorder:
    """Engine trace: the knowledge base before each primitive step, and the action taken."""

    def __init__(self) -> None:
        self.steps: list[tuple[list[int], int]] = []

    def push(self, *args) -> None: ...
    def pop(self, *args) -> None: ...
    def flexible(self, *args) -> None: ...

    def step(self, task, kb_before, action, said_system, said) -> None:
        if action >= 0:
            self.steps.append((list(kb_before), action))


def play(env, seed: int, chooser_seed: int):
    """One episode choosing uniformly among the masked actions; what was seen and done."""
    chooser = np.random.default_rng(chooser_seed)
    obs, info = env.reset(seed=seed)
    seen, actions, rewards = [obs], [], []
    while True:
        allowed = np.flatnonzero(info["action_mask"])
        a = int(chooser.choice(allowed))
        obs, reward, terminated, truncated, info = env.step(a)
        actions.append(a)
        rewards.append(reward)
        seen.append(obs)
        if terminated or truncated:
            return seen, actions, rewards, info, terminated, truncated


@pytest.mark.parametrize("case", WORLDS)
def test_episodes_are_the_flat_learners_own(case, small_quiz, small_taxi) -> None:
    """The engine's flat learner, given the same choices and seed, lives the same episode."""
    name, world = case.split("-")
    path, overrides = (TAXI, small_taxi) if name == "taxi" else (QUIZ, small_quiz)
    env = make(path, world, overrides).unwrapped
    domain = env.domain
    won = 0
    for seed in range(1, 8):
        seen, actions, rewards, info, _, _ = play(env, seed, chooser_seed=seed + 10)
        learner, _ = make_learner(domain, "flat", np.random.default_rng(seed), world=world)
        recorder = _Recorder()
        learner.policy = lambda m, available, kb, u: actions[len(recorder.steps)]
        episode = learner.run_episode(0.0, learn=False, trace=recorder)
        assert [a for _, a in recorder.steps] == actions
        observed = env._vars
        assert [[kb[v] for v in observed] for kb, _ in recorder.steps] == \
               [list(o) for o in seen[:-1]]
        assert episode.steps == len(actions) == info["steps"]
        assert episode.success == info["success"]
        # the environment's per-step rewards add up to the dialogue reward, and discounted
        # they are the flat learner's own return
        assert sum(rewards) == pytest.approx(episode.reward, abs=1e-9)
        discounted = sum(r * domain.discount ** t for t, r in enumerate(rewards))
        assert discounted == pytest.approx(episode.discounted_return, abs=1e-9)
        won += episode.success and rewards[-1] != 0
    if case == "quiz-declared":  # the root's goal reward is paid on the last step
        assert won >= 2


def test_reset_with_a_seed_reproduces_an_episode() -> None:
    env = make(TAXI, "declared").unwrapped
    first = play(env, seed=7, chooser_seed=0)
    again = play(env, seed=7, chooser_seed=0)
    assert [list(o) for o in first[0]] == [list(o) for o in again[0]]
    assert first[2] == again[2]
    other = play(env, seed=8, chooser_seed=0)
    assert [list(o) for o in other[0]] != [list(o) for o in first[0]]


def test_truncated_exactly_at_max_steps() -> None:
    env = make(TAXI, "declared", ("episode.max_steps=5",)).unwrapped
    obs, info = env.reset(seed=0)
    chooser = np.random.default_rng(0)
    for k in range(1, 6):
        moves = [a for a in np.flatnonzero(info["action_mask"])
                 if env.action_names[a].startswith(("north", "south", "east", "west"))]
        obs, _, terminated, truncated, info = env.step(int(chooser.choice(moves)))
        assert not terminated
        assert truncated == (k == 5), k
    with pytest.raises(RuntimeError):
        env.step(0)


def test_an_action_outside_the_mask_does_nothing() -> None:
    env = make(TAXI, "declared").unwrapped
    obs, info = env.reset(seed=3)
    blocked = int(np.flatnonzero(info["action_mask"] == 0)[0])
    after, reward, terminated, truncated, info2 = env.step(blocked)
    assert list(after) == list(obs) and info2["allowed"] is False and info2["steps"] == 1
    assert not terminated and not truncated


def test_the_cli_never_imports_gymnasium() -> None:
    code = ("import sys; from flexhrl_cli.cli.main import app\n"
            "from typer.testing import CliRunner\n"
            "r = CliRunner().invoke(app, ['validate', sys.argv[1]]); assert r.exit_code == 0\n"
            "print('gymnasium' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(TAXI)], capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_documented_q_learning_example_runs(tmp_path) -> None:
    script = ROOT / "docs" / "examples" / "gym_q_learning.py"
    out = subprocess.run([sys.executable, str(script), "--episodes", "30", "--test", "3",
                          "--figure", str(tmp_path / "q.png"), "--csv", str(tmp_path / "q.csv")],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    assert "greedy policy on 3 new episodes" in out.stdout
    assert (tmp_path / "q.png").read_bytes()[:4] == b"\x89PNG"
    rows = (tmp_path / "q.csv").read_text().splitlines()
    assert rows[0] == "episode,success" and len(rows) == 31
    assert [r.split(",")[0] for r in rows[1:]] == [str(k) for k in range(1, 31)]
    assert {r.split(",")[1] for r in rows[1:]} <= {"0", "1"}


def test_the_committed_q_learning_figure_is_the_documented_run() -> None:
    """docs/gymnasium.md shows the figure and links its CSV; the CSV is of the default run."""
    doc = (ROOT / "docs" / "gymnasium.md").read_text(encoding="utf-8")
    assert "(figures/gym-taxi-q-learning.png)" in doc and "(figures/gym-taxi-q-learning.csv)" in doc
    png = ROOT / "docs" / "figures" / "gym-taxi-q-learning.png"
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size < 150_000
    rows = (ROOT / "docs" / "figures" / "gym-taxi-q-learning.csv").read_text().splitlines()
    assert len(rows) == 20_001  # the script's default --episodes
    last = [int(r.split(",")[1]) for r in rows[-2000:]]
    assert f"| 20,000 | {round(100 * sum(last) / 2000)} % |" in doc  # the table is this CSV's


def test_ansi_render_names_the_observed_values() -> None:
    env = gymnasium.make(ENV_ID, domain=str(TAXI), world="declared", render_mode="ansi")
    obs, _ = env.reset(seed=0)
    text = env.render()
    domain = env.unwrapped.domain
    for value, variable in zip(obs, domain.observed_variables):
        assert f"{variable.name}={variable.values[value]}" in text
    assert text.startswith("step 0:")
    with pytest.raises(FlexHRLError):
        make_bad = gymnasium.make(ENV_ID, domain=str(TAXI), world="declared",
                                  render_mode="human")
        make_bad.reset()
