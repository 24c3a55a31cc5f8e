"""The physics time step of the simulated world (dartpy-free, so the CLI can check rates).

1 ms. A 2 ms step halves the physics' cost per simulated second (a step costs about the same
at either size: the constraint solve of 18 SERVO rows and the contacts dominates) and keeps the
flat, blocks and obstacle figures (docs/robot.md, "Physics time step";
`benchmarks/physics_fidelity.py`), but not yet every experiment's: the rotation experiment's
uncoordinated variant stalls on actuator seed 0 at 2 ms, as it does on seed 1 at both steps.
Set PHYSICS_TIME_STEP to 0.002 to switch everything (the world, the culling period, the
`--rate` check) at once; `Simulation.create(time_step=...)` chooses per world.
"""

PHYSICS_TIME_STEP = 0.001  # s
PHYSICS_HZ = 1.0 / PHYSICS_TIME_STEP  # a controller rate must divide it
