"""moveRFoot: the right foot one rung higher (cycle c: rung 1 + c)."""

from ladderjax.planner.primitives.base import FOOT_LIFT_M, one_limb

MOVE_RFOOT = one_limb("moveRFoot", "right_foot", lambda lay, cycle: 1 + cycle, FOOT_LIFT_M)
