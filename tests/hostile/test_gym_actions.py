"""The Gymnasium env refuses actions that are not integers of its space (issue 22), as
Gymnasium's own envs do: a ValueError naming the action space, and nothing is done."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import flexhrl_cli.gym  # noqa: F401  (registers flexhrl/Dialogue-v0)
from flexhrl_cli.gym import ENV_ID

from . import make


@pytest.fixture
def env():
    env = gymnasium.make(ENV_ID, domain=str(make.ROOT / "domains" / "taxi.yaml"),
                         world="declared", disable_env_checker=True)
    env.reset(seed=0)
    yield env
    env.close()


@pytest.mark.parametrize("action", [1.5, 1.0, "3", b"3", True, None, [1], np.array([1]),
                                    np.float64(2.0), -1, 10**6, np.int64(-1), 1 + 0j])
def test_a_non_integer_action_is_refused(env, action) -> None:
    before = env.unwrapped._steps
    with pytest.raises(ValueError, match=r"Discrete\(") as info:
        env.step(action)
    assert "expected an integer from 0 to" in str(info.value)
    assert env.unwrapped._steps == before  # nothing was done


@pytest.mark.parametrize("action", [0, np.int64(0), np.array(0), np.int8(0)])
def test_integer_actions_are_taken(env, action) -> None:
    _, _, _, _, info = env.step(action)
    assert env.unwrapped._steps == 1
