"""placeRFoot: the right foot from the ground onto rung 0 (lifted straight up first), both
legs folded at the end."""

from ladderjax.planner.primitives.base import LADDER_POSTURE_RAD, one_limb

PLACE_RFOOT = one_limb(
    "placeRFoot",
    "right_foot",
    lambda lay, cycle: 0,
    (0.0, 0.0, 0.08),
    {**LADDER_POSTURE_RAD, "RHP": -1.2, "RKP": 1.5, "LHP": -1.2, "LKP": 1.5},
)
