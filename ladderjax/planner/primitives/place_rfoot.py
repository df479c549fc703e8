"""placeRFoot: the right foot from the ground onto rung 0 (lifted straight up first)."""

from ladderjax.planner.primitives.base import one_limb

PLACE_RFOOT = one_limb("placeRFoot", "right_foot", lambda lay, cycle: 0, (0.0, 0.0, 0.08))
