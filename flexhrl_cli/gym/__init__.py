"""Gymnasium environments for flexhrl domains (optional extra: ``pip install ".[gym]"``).

``import flexhrl_cli.gym`` registers ``flexhrl/Dialogue-v0``::

    import gymnasium, flexhrl_cli.gym
    env = gymnasium.make("flexhrl/Dialogue-v0", domain="domains/taxi.yaml", world="declared")

The CLI never imports this package; gymnasium is imported only here.
"""

from __future__ import annotations

import gymnasium

from .env import DialogueEnv

ENV_ID = "flexhrl/Dialogue-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="flexhrl_cli.gym.env:DialogueEnv")

__all__ = ["DialogueEnv", "ENV_ID"]
