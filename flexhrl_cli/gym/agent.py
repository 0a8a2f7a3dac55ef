"""A saved flexhrl policy as the agent of a Gymnasium environment.

``Policy.load(path, env).act(obs, info)`` is the greedy action of the policy's θ in the state
``obs``, among the actions ``info["action_mask"]`` allows, ties to the first (``LinearQ.greedy``,
what ``flexhrl evaluate`` does).  A flat policy (``--control flat``) drives
``flexhrl/Dialogue-v0``; a flexible or strict one drives ``flexhrl/Options-v0`` as the θ of the
subtask the environment gives the agent (the root by default), so an SB3 agent and a flexhrl
policy can be run on the same episodes (the same reset seeds).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np


class Policy:
    """The greedy policy of one subtask's θ, read from a ``policy.npz``."""

    def __init__(self, learner, subtask: int, control: str, path: str) -> None:
        self.learner, self.subtask, self.control, self.path = learner, subtask, control, path
        self._task = learner.tasks[subtask]
        self._q = learner.q[subtask]
        self._kb = [0] * len(learner.kb)
        self._vars = tuple(self._task.state_vars)

    @classmethod
    def load(cls, path: str | Path, env) -> "Policy":
        """The policy at ``path`` for ``env`` (a flexhrl environment, wrapped or not)."""
        from ..errors import UsageError
        from ..experiment.policy import load_policy, read_policy_info
        from ..experiment.train import make_learner
        from .env import DialogueEnv
        from .options import OptionsEnv

        inner = getattr(env, "unwrapped", env)
        if not isinstance(inner, (DialogueEnv, OptionsEnv)):
            raise UsageError("not a flexhrl environment", where="env", found=type(inner).__name__,
                             expected="flexhrl/Dialogue-v0 or flexhrl/Options-v0")
        info = read_policy_info(Path(path))
        flat = isinstance(inner, DialogueEnv)
        if (info.control == "flat") != flat:
            raise UsageError("the policy's control does not fit the environment",
                             where=str(path), found=info.control,
                             expected="flat for flexhrl/Dialogue-v0, flexible or strict for "
                                      "flexhrl/Options-v0")
        learner, _ = make_learner(inner.domain, info.control, np.random.default_rng(0),
                                  world=inner.world_name, fitted=inner._fitted, reference=True)
        load_policy(Path(path), learner, inner.domain)
        subtask = 0 if flat else inner.subtask
        task = learner.tasks[subtask]
        outside = sorted({v for t in task.templates for v in t} - set(task.state_vars))
        if outside:  # the observation is the subtask's variables: Q must read no other
            raise UsageError("the subtask's features read variables it does not observe",
                             where=str(path), found=outside, expected="its state variables")
        return cls(learner, subtask, info.control, str(path))

    def act(self, obs: np.ndarray, info: Mapping[str, Any]) -> int:
        """The greedy action in ``obs`` among the allowed ones (the first if none is)."""
        kb = self._kb
        for v, x in zip(self._vars, obs):
            kb[v] = int(x)
        choices = tuple(int(a) for a in np.flatnonzero(info["action_mask"]))
        if not choices:
            return 0
        return self._q.greedy(self._q.offsets(kb), choices)

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q(obs, a) for every action a (equation 5)."""
        kb = self._kb
        for v, x in zip(self._vars, obs):
            kb[v] = int(x)
        offsets = self._q.offsets(kb)
        return np.array([self._q.value(offsets, a) for a in range(len(self._task.actions))])
