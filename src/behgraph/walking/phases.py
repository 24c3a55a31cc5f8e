"""The phases of a leg's step cycle, as carried on the walk level's `phase` ports (int)."""

SUPPORT = 0  # on the ground, carrying the body (balance and ground contact move it)
LIFT = 1  # rising from the ground (the step behaviour commands it)
TRANSFER = 2  # moving horizontally to its AEP (the step behaviour commands it)
DESCEND = 3  # lowering until it touches the ground (ground contact commands it)

NAMES = ("support", "lift", "transfer", "descend")
STEPPING = (LIFT, TRANSFER)  # the phases in which the step behaviour commands the foot
