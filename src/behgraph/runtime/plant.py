"""The plant boundary: what the executor talks to at the bottom of the graph.

A plant is a behaviour (declared in a .beh file with `plant` instead of `behaviour`) whose
sensor outputs are the robot's sensors and whose control inputs are its actuator commands:

- `sense()` is the schedule's `plant_read` step, first in every cycle: write the sensor outputs.
- `control()` is the `plant_write` step, last in every cycle: read the control inputs.
- `advance(seconds)` is called by the runner between cycles: move the world on by one
  controller period (the DART plant steps physics at its own rate, e.g. 5 x 2 ms).

Implementations: the DART hexapod (behgraph.sim), a recorded log (replay), and scripted plants
in the tests. The runner, not the executor, owns the loop: read -> passes -> write -> advance.
"""

from __future__ import annotations

from behgraph.runtime.behaviour import Behaviour


class Plant(Behaviour):
    """Base class for plants."""

    def advance(self, seconds: float) -> None:
        """Advance the plant's world by `seconds` of simulated time."""
