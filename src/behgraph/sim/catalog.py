"""Implementations of the simulated plant (registered as the `sim` catalog)."""

IMPLEMENTATIONS: dict[str, str] = {
    "sim.lauron": "behgraph.sim.plant:LauronPlant",
}
