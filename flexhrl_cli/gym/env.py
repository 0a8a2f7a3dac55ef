"""The flat view of a domain as a Gymnasium environment.

It is the MDP of ``--control flat`` (``world.build_flat``): the observation is every observed
variable's value index (``MultiDiscrete``), the actions are the domain's primitive actions
(``Discrete``), ``info["action_mask"]`` marks those whose preconditions hold, and the reward of a
step is the root's reward for it (its ``goal`` and ``terminal`` rewards included), the
transitions the declared or the learnt world's. An episode is ``terminated`` at the root's goal
or terminal state (or when no action is available) and ``truncated`` after the domain's
``episode.max_steps`` steps. ``reset(seed=s)`` reproduces an episode exactly: every draw of the
world comes from the environment's one seeded Generator, as in a training run.

An action outside the mask does nothing: the state stays, the step counts, and the reward is the
domain's for that action leaving the state unchanged (``info["allowed"]`` is False).

SB3's conventions (``action_masks()``, ``info["is_success"]`` at the end,
``spec.max_episode_steps``) and pickling are ``base.FlexEnv``'s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np
from gymnasium import spaces

from ..engine.hierarchy import CONTINUE, GOAL
from ..engine.randomness import RandomStream
from ..domain.model import Domain
from .base import FlexEnv, resolve, restore_world, world_state


class DialogueEnv(FlexEnv):
    """A flexhrl domain, flat: observed variables in, primitive actions out.

    ``fitted``: the learnt world's models already in memory (``world.learnt.FittedModels``);
    read from the domain's ``models.output`` when not given.
    """

    def __init__(self, domain: str | Path | Domain, world: str | None = None,
                 overrides: Sequence[str] = (), render_mode: str | None = None,
                 fitted=None) -> None:
        from ..world.world import build_flat

        self._check_render_mode(render_mode)
        domain, world, fitted = resolve(domain, world, overrides, fitted)
        hierarchy, self._world, _ = build_flat(domain, learnt=world == "learnt", fitted=fitted)
        self.domain, self.world_name, self.render_mode = domain, world, render_mode
        self._fitted = fitted
        self._task = hierarchy.tasks[0]
        self._vars = list(self._task.state_vars)
        self._names = [domain.variables[v] for v in self._vars]
        self.max_steps = self.episode_bound = domain.max_steps
        self.observation_space = spaces.MultiDiscrete(np.array(self._task.radices,
                                                               dtype=np.int64))
        self.action_space = spaces.Discrete(len(self._task.actions))
        self.action_names = tuple(self._task.actions)
        self._kb = [0] * self._world.n_vars
        self._u: RandomStream | None = None
        self._steps = 0
        self._available: tuple[int, ...] = ()
        self._done = True

    # -- gymnasium ----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or self._u is None:
            self._u = RandomStream(self.np_random)
        kb = self._kb
        for i in range(len(kb)):
            kb[i] = 0
        self._world.reset(kb, self._u)
        self._world.on_focus(0, kb)
        self._steps = 0
        self._available = self._task.available(kb)
        self._done = False
        return self._observation(), self._info(allowed=True)

    def step(self, action):
        if self._done:
            raise RuntimeError("step() after the episode ended: call reset() first")
        task, kb, u = self._task, self._kb, self._u
        # as Gymnasium's own envs: only an integer of the space (a Python or numpy integer,
        # a 0-d integer array), never a float, a bool or a string that int() would take
        if isinstance(action, bool) or not self.action_space.contains(action):
            raise ValueError(f"action {action!r} ({type(action).__name__}) is not in "
                             f"{self.action_space}: expected an integer from 0 to "
                             f"{self.action_space.n - 1}")
        a = int(action)
        state = task.state_key(kb)
        allowed = a in self._available
        if allowed:
            self._world.execute(task.primitives[a], kb, u, None)
            self._world.react(0, kb, u, None)
        self._steps += 1
        outcome = task.outcome(kb)
        goal, terminal = task.pseudo
        reward = task.reward(a, task.state_key(kb) == state, outcome, kb)
        if outcome != CONTINUE:
            reward += goal if outcome == GOAL else terminal
        self._available = task.available(kb)
        terminated = outcome != CONTINUE or not self._available
        truncated = not terminated and self._steps >= self.max_steps
        self._done = terminated or truncated
        return self._observation(), float(reward), terminated, truncated, self._info(allowed)

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        values = ", ".join(f"{v.name}={v.values[self._kb[i]]}"
                           for i, v in zip(self._vars, self._names))
        return f"step {self._steps}: {values}\n"

    # -- helpers ------------------------------------------------------------------------------
    def action_mask(self) -> np.ndarray:
        mask = np.zeros(self.action_space.n, dtype=np.int8)
        mask[list(self._available)] = 1
        return mask

    def _observation(self) -> np.ndarray:
        return np.array([self._kb[v] for v in self._vars], dtype=np.int64)

    def _info(self, allowed: bool) -> dict[str, Any]:
        info = {"action_mask": self.action_mask(), "allowed": allowed,
                "success": bool(self._world.success(self._kb)), "steps": self._steps}
        if self._done:
            info["is_success"] = info["success"]
        return info

    # -- pickling (base.FlexEnv) --------------------------------------------------------------
    def _arguments(self) -> dict[str, Any]:
        return {"domain": self.domain, "world": self.world_name,
                "render_mode": self.render_mode, "fitted": self._fitted}

    def _episode_state(self) -> dict[str, Any]:
        return {"kb": self._kb, "u": self._u, "steps": self._steps, "done": self._done,
                "available": self._available, "world": world_state(self._world)}

    def _restore(self, state: dict[str, Any]) -> None:
        self._kb[:] = state["kb"]
        self._u, self._steps, self._done = state["u"], state["steps"], state["done"]
        self._available = state["available"]
        restore_world(self._world, state["world"])
