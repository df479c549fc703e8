"""moveLFoot: the left foot one rung higher (cycle c: rung 1 + c)."""

from ladderjax.planner.primitives.base import FOOT_LIFT_M, one_limb

MOVE_LFOOT = one_limb("moveLFoot", "left_foot", lambda lay, cycle: 1 + cycle, FOOT_LIFT_M)
