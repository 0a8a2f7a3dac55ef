"""What both environments share: the world a domain is run in, SB3's conventions, pickling.

* ``action_masks()``: the mask as Stable-Baselines3's MaskablePPO looks for it (no wrapper).
* ``spec.max_episode_steps``: the domain's bound on the episode, kept when ``gymnasium.make``
  installs its own spec (it writes ``max_episode_steps=None``), so ``TimeAwareObservation``
  works.
* ``info["is_success"]``: at the end of an episode only, as SB3's ``EvalCallback`` reads it.
* ``pickle``: the world is compiled into generated functions, which do not pickle; an
  environment pickles as the arguments it was made from (the loaded ``Domain`` and, for the
  learnt world, the fitted models in memory, never their paths) and its episode's state,
  and is built again from them when unpickled.  This is the same transport ``compare`` uses
  for its workers: pickle between processes, never a file a user loads.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Sequence

import gymnasium
import numpy as np

from ..domain.model import Domain

SCALARS = (bool, int, float, str, type(None))


def resolve(domain: str | Path | Domain, world: str | None, overrides: Sequence[str],
            fitted=None):
    """(domain, world name, fitted models or None): the world a domain's environment runs in;
    the learnt world's models are fitted first when missing or stale (as ``train`` does)."""
    from ..domain import load_domain
    from ..errors import UsageError
    from ..experiment.runs import default_world, ensure_models
    from ..models.fit import read_fitted

    if not isinstance(domain, Domain):
        domain = load_domain(domain, overrides=tuple(overrides))
    world = world or default_world(domain)
    if world not in ("declared", "learnt"):
        raise UsageError("unknown world", where="world", found=world,
                         expected="declared or learnt")
    if world == "learnt" and fitted is None:
        if domain.models is None:
            raise UsageError("the domain has no 'models:' section, so no learnt world",
                             where=f"{domain.source}: models", expected="world='declared'")
        ensure_models(domain)
        fitted = read_fitted(domain)
    return domain, world, fitted if world == "learnt" else None


def world_state(world: Any) -> dict[str, Any]:
    """The plain values a world keeps between steps (e.g. the learnt user's memory): every
    attribute that is a number, string, flag or tuple of them.  What it compiled is rebuilt."""
    def plain(v):
        return isinstance(v, SCALARS) or (isinstance(v, tuple) and all(plain(x) for x in v))
    return {k: v for k, v in vars(world).items() if plain(v)}


def restore_world(world: Any, state: dict[str, Any]) -> None:
    """Put :func:`world_state`'s values back, then let the world set what follows from them
    (``restored()``, where it has one: a latent user's kind of person and its rates)."""
    vars(world).update(state)
    restored = getattr(world, "restored", None)
    if callable(restored):
        restored()


class FlexEnv(gymnasium.Env):
    """The conventions and the pickling of ``DialogueEnv`` and ``OptionsEnv``."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}
    _spec = None
    episode_bound = 0  # spec.max_episode_steps: set by the subclass

    def _check_render_mode(self, render_mode: str | None) -> None:
        from ..errors import UsageError

        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UsageError("unknown render mode", where="render_mode", found=render_mode,
                             expected="ansi or None")

    # -- SB3's conventions --------------------------------------------------------------------
    @property
    def spec(self):
        """The registered spec with ``max_episode_steps`` the episode's bound."""
        return self._spec

    @spec.setter
    def spec(self, value) -> None:
        if value is not None and value.max_episode_steps is None and self.episode_bound:
            value = dataclasses.replace(value, max_episode_steps=self.episode_bound)
        self._spec = value

    def action_masks(self) -> np.ndarray:
        """The actions that may be chosen now, as booleans (MaskablePPO calls this)."""
        return self.action_mask().astype(bool)

    def action_mask(self) -> np.ndarray:  # pragma: no cover - every subclass has one
        raise NotImplementedError

    # -- pickling -----------------------------------------------------------------------------
    def _arguments(self) -> dict[str, Any]:  # pragma: no cover - every subclass has one
        raise NotImplementedError

    def _episode_state(self) -> dict[str, Any]:  # pragma: no cover
        raise NotImplementedError

    def _restore(self, state: dict[str, Any]) -> None:  # pragma: no cover
        raise NotImplementedError

    def __getstate__(self) -> dict[str, Any]:
        return {"arguments": self._arguments(), "spec": self._spec,
                "np_random": self._np_random, "np_random_seed": self._np_random_seed,
                "episode": self._episode_state()}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state["arguments"])
        self._spec = state["spec"]
        self._np_random = state["np_random"]
        self._np_random_seed = state["np_random_seed"]
        self._restore(state["episode"])
