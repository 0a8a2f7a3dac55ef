"""The hierarchy as a Gymnasium environment: the agent chooses one subtask's actions (options).

A step is one decision of the chosen subtask (the root by default): one of its actions.  A
primitive action is one step of the world; a composite action runs its child subtask to its end
under flexhrl's own policy (the θ of a saved ``policy.npz``, or learnt as it goes with
ε-greedy and equation (7)) before the agent is asked again.  This is lines 4-29 of Algorithm 1
for the chosen subtask, with the agent in place of line 5; everything else is the engine's own
``FlexHSMQ`` (the children's ``_run``, G and the flexible transitions of ``control="flexible"``).

* observation: the chosen subtask's variables (``MultiDiscrete``, ``Task.state_vars`` order);
* action: its actions (``Discrete``, ``env.unwrapped.action_names``), those that may be chosen
  in ``info["action_mask"]`` and ``action_masks()``: the available ones, less the children that
  could not take one action (``FlexHSMQ._choices``);
* reward: the dialogue reward of the decision (engine.learner.REWARD_DEFINITION: every R^m
  given during it, at every level, undiscounted), plus the root's goal or terminal reward at
  its end; with ``pseudo_rewards=True`` also the pseudo-reward of the chosen child when it
  ends in its goal or terminal state, and a non-root subtask's own at its end;
* ``info["option_steps"]``: the primitive steps τ the decision took (0 for a composite action
  whose child did nothing), ``info["option_reward"]`` its SMDP reward (the discounted total of
  Algorithm 1's line 22, as the engine's own update sees it);
* terminated: the subtask reached its goal or a terminal state, or has no choice left;
  truncated: ``episode.max_steps`` primitive steps, or ten times as many decisions.

A non-root subtask is run as an episode of its own from the dialogue's start state, at the
bottom of the stack: the levels above it do not exist.  ``reset(seed=s)`` reproduces an episode
exactly; the agent and flexhrl's children draw from the environment's one generator, so a
flexhrl policy acting as the agent (``agent.Policy``) has the same dialogues as
``flexhrl evaluate --seed s``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np
from gymnasium import spaces

from ..domain.model import Domain
from ..engine.hierarchy import CONTINUE, GOAL
from ..engine.learner import (DECISION_LIMIT, GOAL_STATE, STEP_LIMIT, TERMINAL_STATE, Episode,
                              _end_reason)
from ..engine.randomness import RandomStream
from ..engine.stack import SubtaskStack
from .base import FlexEnv, resolve, restore_world, world_state

CONTROLS = ("flexible", "strict")


class OptionsEnv(FlexEnv):
    """A flexhrl domain as options: one subtask's actions in, its children run by flexhrl.

    ``policy``: a saved ``policy.npz`` of this domain whose θ runs the children (greedy, not
    learning); without one the children learn as they go (ε-greedy with ``epsilon``, step size
    ``alpha``, the domain's by default).  ``control``: ``"flexible"`` (G and its transitions, as
    ``--control flexible``) or ``"strict"``; default: the policy's control, else flexible.
    """

    def __init__(self, domain: str | Path | Domain, world: str | None = None,
                 overrides: Sequence[str] = (), render_mode: str | None = None, *,
                 subtask: str | None = None, policy: str | Path | None = None,
                 control: str | None = None, pseudo_rewards: bool = False,
                 epsilon: float = 0.1, alpha: float | None = None, fitted=None) -> None:
        from ..errors import UsageError
        from ..experiment.policy import load_policy, read_policy_info
        from ..experiment.train import make_learner

        self._check_render_mode(render_mode)
        domain, world, fitted = resolve(domain, world, overrides, fitted)
        info = read_policy_info(Path(policy)) if policy is not None else None
        if info is not None and info.control not in CONTROLS:
            raise UsageError("a flat policy has no subtasks to run", where=str(policy),
                             found=info.control, expected="a flexible or strict policy")
        control = control or (info.control if info is not None else "flexible")
        if control not in CONTROLS:
            raise UsageError("unknown control", where="control", found=control,
                             expected="flexible or strict")
        if not 0.0 <= epsilon <= 1.0:
            raise UsageError("not a probability", where="epsilon", found=epsilon,
                             expected="a number from 0 to 1")
        learner, self._world = make_learner(domain, control, np.random.default_rng(0), alpha,
                                            world=world, fitted=fitted, reference=True)
        names = [t.name for t in learner.tasks]
        subtask = subtask or names[0]
        if subtask not in names:
            raise UsageError("unknown subtask", where="subtask", found=subtask,
                             expected=", ".join(names))
        if policy is not None:
            load_policy(Path(policy), learner, domain)
        learner.learn, learner.epsilon = policy is None, 0.0 if policy is not None else epsilon
        self.learner, self.domain, self.world_name = learner, domain, world
        self.render_mode, self.control, self.pseudo_rewards = render_mode, control, pseudo_rewards
        self.policy = None if policy is None else str(policy)
        self._fitted, self._epsilon, self._alpha = fitted, epsilon, alpha
        self.subtask = names.index(subtask)
        task = self._task = learner.tasks[self.subtask]
        self.max_steps = domain.max_steps
        self.episode_bound = learner.max_decisions  # every decision counts against it
        self.observation_space = spaces.MultiDiscrete(np.array(task.radices, dtype=np.int64))
        self.action_space = spaces.Discrete(len(task.actions))
        self.action_names = tuple(task.actions)
        self._u: RandomStream | None = None
        self._choices: tuple[int, ...] = ()
        self._look: tuple = ()
        self._outcome, self._discount, self._with_pseudo = CONTINUE, 1.0, 0.0
        self._done, self._end = True, ""

    # -- gymnasium ----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        learner, m = self.learner, self.subtask
        if seed is not None or self._u is None:
            self._u = RandomStream(self.np_random)
        learner.u = self._u
        kb = learner.kb
        for i in range(len(kb)):
            kb[i] = 0
        learner.env.reset(kb, self._u)
        learner.stack = SubtaskStack()
        learner.steps = 0
        learner._decisions_left = learner.max_decisions
        learner._holder = -1
        learner._episode = Episode(0.0, 0, False)
        learner.stack.push(m)
        learner._announce(m)
        offsets, state, outside, self._outcome, self._choices = learner._look(m)
        self._look = (offsets, state, outside)
        self._discount, self._with_pseudo, self._done, self._end = 1.0, 0.0, False, ""
        if self._outcome != CONTINUE or not self._choices:
            self._finish()
        return self._observation(), self._info(True, 0, 0.0)

    def step(self, action):
        if self._done:
            raise RuntimeError("step() after the episode ended: call reset() first")
        a = int(action)
        if not 0 <= a < self.action_space.n:
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        learner, task, m = self.learner, self._task, self.subtask
        episode, kb = learner._episode, learner.kb
        before, steps_before = episode.reward, learner.steps
        learner._decisions_left -= 1
        allowed = a in self._choices
        if not allowed:  # nothing happens; the decision counts
            reward = task.reward(a, True, CONTINUE, kb)
            option_reward = reward
        else:
            reward, option_reward = self._decide(a)
        if not self._done and (learner._decisions_left <= 0 or learner.steps >= self.max_steps):
            self._finish()
        reward += episode.reward - before
        if self._done and m != 0 and self.pseudo_rewards and self._outcome != CONTINUE:
            reward += task.pseudo[0] if self._outcome == GOAL else task.pseudo[1]
        terminated = self._done and self._end not in (STEP_LIMIT, DECISION_LIMIT)
        truncated = self._done and not terminated
        return (self._observation(), float(reward), terminated, truncated,
                self._info(allowed, learner.steps - steps_before, option_reward))

    def _decide(self, a: int) -> tuple[float, float]:
        """One pass of lines 5-29 for the chosen subtask with action ``a``: (the pseudo-reward
        paid to the agent, the SMDP reward r + pseudo of line 25)."""
        learner, task, m, u = self.learner, self._task, self.subtask, self._u
        kb = learner.kb
        stack, env = learner.stack, learner.env
        offsets, state, outside = self._look
        learner.decisions += 1
        learner.options += len(self._choices)
        if outside:
            learner.spaces[m].unseen.add(state)
        child, r, tau, extra = task.children[a], 0.0, 1, 0.0
        if child >= 0:
            r, tau, why = learner._run(child, "invoke")
            if stack.focus == 0 and learner._holder != m:
                learner._announce(m)
            if self.pseudo_rewards and why in (GOAL_STATE, TERMINAL_STATE):
                extra = learner.tasks[child].pseudo[0 if why == GOAL_STATE else 1]
        else:
            env.execute(task.primitives[a], kb, u, None)
            learner.steps += 1
            env.react(m, kb, u, None)
        _, _, nxt_state, _ = learner._observe(m, kb)
        outcome = task.outcome(kb)
        own = task.reward(a, nxt_state == state, outcome, kb)
        learner._episode.reward += own
        r += own
        if learner.flexible and stack.focus == 0:
            target = env.focus(m, kb, u)
            if target != m:
                r, tau = learner._flexible_transition(m, target, r, tau)
        offsets, state, outside, outcome, self._choices = learner._look(m)
        self._look, self._outcome = (offsets, state, outside), outcome
        pseudo = (0.0, task.pseudo[1], task.pseudo[0])[outcome]
        self._with_pseudo += self._discount * (r + pseudo)
        self._discount *= learner.gamma
        if outcome != CONTINUE or not self._choices:
            self._finish()
        return extra, r + pseudo

    def _finish(self) -> None:
        """The chosen subtask's loop ended (line 4): so did the episode."""
        learner, m = self.learner, self.subtask
        why = _end_reason(False, self._outcome, learner.steps >= self.max_steps, self._choices)
        learner.stack.pop()
        if m == 0:  # the root's own goal and terminal rewards are real rewards
            learner._end_episode(why, self._with_pseudo, self._outcome, self._task.pseudo)
        episode = learner._episode
        episode.end, episode.steps = why, learner.steps
        episode.success = bool(learner.env.success(learner.kb))
        self._done, self._end = True, why

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        kb, names = self.learner.kb, self.domain.variables
        values = ", ".join(f"{names[v].name}={names[v].values[kb[v]]}"
                           for v in self._task.state_vars)
        return f"{self._task.name}, step {self.learner.steps}: {values}\n"

    # -- helpers ------------------------------------------------------------------------------
    @property
    def episode(self) -> Episode:
        """flexhrl's own record of the episode (dialogue reward, steps, success, transitions)."""
        return self.learner._episode

    def action_mask(self) -> np.ndarray:
        mask = np.zeros(self.action_space.n, dtype=np.int8)
        if not self._done:
            mask[list(self._choices)] = 1
        return mask

    def _observation(self) -> np.ndarray:
        kb = self.learner.kb
        return np.array([kb[v] for v in self._task.state_vars], dtype=np.int64)

    def _info(self, allowed: bool, tau: int, option_reward: float) -> dict[str, Any]:
        episode = self.learner._episode
        info = {"action_mask": self.action_mask(), "allowed": allowed,
                "success": bool(self.learner.env.success(self.learner.kb)),
                "steps": self.learner.steps, "option_steps": tau,
                "option_reward": float(option_reward),
                "flexible_transitions": episode.case1 + episode.case2}
        if self._done:
            info["is_success"], info["end"] = info["success"], self._end
        return info

    # -- pickling (base.FlexEnv) --------------------------------------------------------------
    def _arguments(self) -> dict[str, Any]:
        return {"domain": self.domain, "world": self.world_name, "render_mode": self.render_mode,
                "subtask": self._task.name, "control": self.control,
                "pseudo_rewards": self.pseudo_rewards, "epsilon": self._epsilon,
                "alpha": self._alpha, "fitted": self._fitted}

    def _episode_state(self) -> dict[str, Any]:
        learner = self.learner
        return {"kb": learner.kb, "u": self._u, "weights": [q.weights for q in learner.q],
                "unseen": [s.unseen for s in learner.spaces], "learn": learner.learn,
                "epsilon": learner.epsilon, "policy": self.policy,
                "stack": (learner.stack.items, learner.stack.focus), "steps": learner.steps,
                "left": learner._decisions_left, "holder": learner._holder,
                "episode": learner._episode, "counts": (learner.decisions, learner.options),
                "env": (self._choices, self._outcome, self._discount, self._with_pseudo,
                        self._done, self._end), "world": world_state(self._world)}

    def _restore(self, s: dict[str, Any]) -> None:
        learner = self.learner
        learner.kb[:] = s["kb"]
        self._u = learner.u = s["u"]
        for q, w in zip(learner.q, s["weights"]):
            q.weights = w
        for space, unseen in zip(learner.spaces, s["unseen"]):
            space.unseen = unseen
        learner.learn, learner.epsilon, self.policy = s["learn"], s["epsilon"], s["policy"]
        learner.stack.items, learner.stack.focus = s["stack"]
        learner.steps, learner._decisions_left = s["steps"], s["left"]
        learner._holder, learner._episode = s["holder"], s["episode"]
        learner.decisions, learner.options = s["counts"]
        (self._choices, self._outcome, self._discount, self._with_pseudo, self._done,
         self._end) = s["env"]
        restore_world(self._world, s["world"])
        offsets, state, outside, _, _ = learner._look(self.subtask)
        self._look = (offsets, state, outside)

