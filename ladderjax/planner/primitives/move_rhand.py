"""moveRHand: the right hand one rung higher (cycle c: mounting rung + 1 + c)."""

from ladderjax.planner.primitives.base import HAND_LIFT_M, one_limb

MOVE_RHAND = one_limb(
    "moveRHand", "right_hand", lambda lay, cycle: lay.hand_rung + 1 + cycle, HAND_LIFT_M
)
