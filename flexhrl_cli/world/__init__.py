"""The simulated world: compiled effects of declared domains, the user simulator and G."""
