"""The physics time step of the simulated world (dartpy-free, so the CLI can check rates).

1 ms. A 2 ms step halves the physics' cost per simulated second (a step costs about the same
at either size: the constraint solve of 18 SERVO rows and the contacts dominates) and keeps the
flat, blocks and obstacle figures (docs/robot.md, "Physics time step";
`benchmarks/physics_fidelity.py`), but not the rotation experiment's: its coordinated variant's
worst foot slip grows from 8.8 to 10.4 mm (actuator seeds 0-4), over the paper's 1 cm, and its
uncoordinated variant stalls on actuator seed 0.
Set PHYSICS_TIME_STEP to 0.002 to switch everything (the world, the culling period, the
`--rate` check) at once; `Simulation.create(time_step=...)` chooses per world.
"""

PHYSICS_TIME_STEP = 0.001  # s
PHYSICS_HZ = 1.0 / PHYSICS_TIME_STEP  # a controller rate must divide it
