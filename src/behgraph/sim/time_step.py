"""The physics time step of the simulated world (dartpy-free, so the CLI can check rates).

2 ms. A step costs about the same at 1 or 2 ms (the constraint solve of 18 SERVO rows and the
contacts dominates), so 2 ms halves the physics' cost per simulated second, and the walking and
rotation figures stay within the scatter between seeds (docs/robot.md, "Physics time step";
`benchmarks/physics_fidelity.py`, `benchmarks/physics_rotation.py`). The rotation slip that
once kept 1 ms (actuator seeds 0-4, worst of five: 8.8 mm at 1 ms, 10.4 mm at 2 ms) is no drift
of the step: on twenty seeds no run had seen (30-49) the coordinated variant's median slip is
4.5 / 4.8 / 4.7 mm and its worst 10.2 / 11.3 / 9.7 mm at 0.5 / 1 / 2 ms.
Set PHYSICS_TIME_STEP to switch everything (the world, the culling period, the `--rate`
check) at once; `Simulation.create(time_step=...)` chooses per world (0.001 for the old step).
"""

PHYSICS_TIME_STEP = 0.002  # s
PHYSICS_HZ = 1.0 / PHYSICS_TIME_STEP  # a controller rate must divide it
