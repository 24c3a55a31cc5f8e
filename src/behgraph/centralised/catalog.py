"""Implementations of the centralised baseline and of the experiments' own behaviours.

Registered as the `centralised` catalog (entry point in pyproject.toml).
"""

IMPLEMENTATIONS: dict[str, str] = {
    "centralised.cycle": "behgraph.centralised.cycle:CentralCycle",
    "centralised.leg_trajectory": "behgraph.centralised.trajectory:LegTrajectory",
    "experiments.body_yaw_sweep": "behgraph.experiments.sweep:BodyYawSweep",
}
