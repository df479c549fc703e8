"""moveLHand: the left hand one rung higher (cycle c: mounting rung + 1 + c)."""

from ladderjax.planner.primitives.base import HAND_LIFT_M, one_limb

MOVE_LHAND = one_limb(
    "moveLHand", "left_hand", lambda lay, cycle: lay.hand_rung + 1 + cycle, HAND_LIFT_M
)
