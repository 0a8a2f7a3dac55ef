"""The simulated world: compiled effects of declared domains, the user simulator and G.

``declared`` is the world the YAML declares, ``learnt`` the one whose user, T and G are fitted
models (handed in as ``FittedModels``: the world opens no model file), ``human`` the one where a
person's act chooses the effects; ``world`` builds any of them with the engine's hierarchy.
"""
