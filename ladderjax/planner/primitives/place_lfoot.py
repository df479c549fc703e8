"""placeLFoot: the left foot from the ground onto rung 0 (lifted straight up first)."""

from ladderjax.planner.primitives.base import one_limb, stepping_posture

PLACE_LFOOT = one_limb(
    "placeLFoot", "left_foot", lambda lay, cycle: 0, (0.0, 0.0, 0.08), stepping_posture("L", "R")
)
