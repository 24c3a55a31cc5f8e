"""The physics time step of the simulated world (dartpy-free, so the CLI can check rates).

2 ms: a physics step costs about the same at 1 and at 2 ms (the constraint solve of 18 SERVO
rows and the contacts dominates), so 2 ms halves the physics' share of a run. The walking
figures hold at 2 ms (docs/robot.md, "Physics time step": flat, blocks and obstacle runs
against 1 ms, `benchmarks/physics_fidelity.py`). `Simulation.create(time_step=0.001)` still
gives the 1 kHz world.
"""

PHYSICS_TIME_STEP = 0.002  # s
PHYSICS_HZ = 1.0 / PHYSICS_TIME_STEP  # a controller rate must divide it
