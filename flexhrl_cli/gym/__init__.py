"""Gymnasium environments for flexhrl domains (optional extra: ``pip install ".[gym]"``).

``import flexhrl_cli.gym`` registers ``flexhrl/Dialogue-v0`` (the flat view) and
``flexhrl/Options-v0`` (the hierarchy: one subtask's actions, its children run by flexhrl)::

    import gymnasium, flexhrl_cli.gym
    env = gymnasium.make("flexhrl/Dialogue-v0", domain="domains/taxi.yaml", world="declared")
    env = gymnasium.make("flexhrl/Options-v0", domain="domains/taxi.yaml", policy="policy.npz")

``agent.Policy`` runs a saved flexhrl policy as the agent of either.  The CLI never imports this
package; gymnasium is imported only here.
"""

from __future__ import annotations

import gymnasium

from .agent import Policy
from .env import DialogueEnv
from .options import OptionsEnv

ENV_ID = "flexhrl/Dialogue-v0"
OPTIONS_ID = "flexhrl/Options-v0"

for _id, _entry in ((ENV_ID, "flexhrl_cli.gym.env:DialogueEnv"),
                    (OPTIONS_ID, "flexhrl_cli.gym.options:OptionsEnv")):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_entry)

__all__ = ["DialogueEnv", "ENV_ID", "OPTIONS_ID", "OptionsEnv", "Policy"]
