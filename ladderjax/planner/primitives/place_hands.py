"""placeHands: from standing on the ground, both hands onto the mounting rung."""

from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.primitives.base import (
    Layout,
    Primitive,
    lateral,
)

# From the sides, the hands come up in front of the chest well behind the ladder (the fingers
# clear the stringers' back faces by ~10 cm), then cross over the rung.
PLACE_HANDS_VIA_M = (-0.15, 0.0, 0.10)
PLACE_HANDS_APPROACH_M = (-0.02, 0.0, 0.10)


def _target(lay: Layout, cycle: int) -> dict:
    del cycle
    return {
        limb: HoldSpec("rung", lay.hand_rung, lateral(limb, lay))
        for limb in ("left_hand", "right_hand")
    }


PLACE_HANDS = Primitive(
    name="placeHands",
    limbs=("left_hand", "right_hand"),
    target=_target,
    nominal_rad={"RHP": -0.5, "LHP": -0.5, "RKP": 0.5, "LKP": 0.5, "RSP": -1.3, "LSP": -1.3},
    lift_m=None,
    approach_m=PLACE_HANDS_APPROACH_M,
    via_m=PLACE_HANDS_VIA_M,
)
