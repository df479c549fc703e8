"""What every motion primitive holds: the moving limbs, the rule for their seed holds, an
expert nominal posture and the moving limbs' waypoints (method.md, "Motion primitives").

The seed holds follow from the ladder's geometry through :class:`Layout`: hands on the rung
nearest ``hand_height_m`` when mounting, feet on rung 0, then everything one rung higher per
climbing cycle. Waypoint offsets are world vectors (x toward the ladder, z up) added to the
moving limb's old hold (lift-off) and new hold (approach), so the limb's end point travels an
arc that backs off a rung, rises and comes down onto the next.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ladderjax.feasibility.holds import Limb
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.holdspec import HoldSpec

# Our choices (the paper's expert values are not published).
HAND_HEIGHT_M = 0.85  # mounting: the hands take the rung whose top is nearest this height
HAND_Y_M = 0.17  # hands at +-17 cm: the arms nearly parallel, elbows clear of the chest
FOOT_Y_M = 0.10  # feet at +-10 cm


@dataclass(frozen=True)
class Layout:
    """Seed holds of a ladder.

    Attributes:
        hand_rung: Rung the hands take when mounting (cycle 0 of ``placeHands``).
        hand_y_m: Lateral distance of each hand from the centre line.
        foot_y_m: Lateral distance of each foot.
        n_rungs: Rungs of the ladder (holds beyond the top one do not exist).
    """

    hand_rung: int
    hand_y_m: float
    foot_y_m: float
    n_rungs: int


def layout(ladder: LadderSpec) -> Layout:
    """The seed layout of a ladder (module docstring)."""
    tops = rung_points(ladder).top_m[:, 2]
    hand_rung = int(np.argmin(np.abs(tops - HAND_HEIGHT_M)))
    return Layout(hand_rung, HAND_Y_M, FOOT_Y_M, ladder.n_rungs)


def lateral(limb: Limb, lay: Layout) -> float:
    """Seed lateral position of a limb (left = +y)."""
    y = lay.hand_y_m if limb.endswith("hand") else lay.foot_y_m
    return y if limb.startswith("left") else -y


TargetRule = Callable[[Layout, int], Mapping[Limb, HoldSpec]]


@dataclass(frozen=True)
class Primitive:
    """One motion primitive.

    Attributes:
        name: The paper's name (``placeHands`` ... ``moveRFoot``).
        limbs: The limbs it moves (both hands for ``placeHands``, else one).
        target: ``(layout, cycle) -> {limb: seed hold}`` for the moved limbs.
        nominal_rad: Expert nominal posture at the destination (body joint name -> rad);
            joints not named keep the previous configuration's values in the seed.
        lift_m: Offset of the lift-off waypoint from the old hold (None: the limb starts free).
        approach_m: Offset of the approach waypoint from the new hold.
        via_m: Offset from the new hold of an extra waypoint before the approach (None: none),
            e.g. to bring the hands up in front of the chest, inside the stringers.
    """

    name: str
    limbs: tuple[Limb, ...]
    target: TargetRule
    nominal_rad: Mapping[str, float]
    lift_m: tuple[float, float, float] | None
    approach_m: tuple[float, float, float]
    via_m: tuple[float, float, float] | None = None


# Nominal postures on the ladder: hips and knees flexed, arms reaching forward and up.
LADDER_POSTURE_RAD: Mapping[str, float] = {
    "RHP": -0.9,
    "LHP": -0.9,
    "RKP": 1.0,
    "LKP": 1.0,
    "RAP": -0.1,
    "LAP": -0.1,
    "RSP": -1.2,
    "LSP": -1.2,
    "REP": -0.6,
    "LEP": -0.6,
}


def stepping_posture(stepping: str, standing: str) -> dict[str, float]:
    """Mounting a foot: the stepping leg (``"L"``/``"R"``) folded up to rung 0, the standing
    leg nearly straight so the hip stays high enough for the fold."""
    return {
        **LADDER_POSTURE_RAD,
        f"{stepping}HP": -1.2,
        f"{stepping}KP": 1.5,
        f"{stepping}AP": -0.3,
        f"{standing}HP": -0.3,
        f"{standing}KP": 0.4,
        f"{standing}AP": -0.1,
    }


# An open hand on a rung spans ~9.4 cm either side of the rung's centre (fingers forward over
# it, thumb behind), so a hand rises well behind the next rung (via), crosses over it high
# enough for the fingertips (approach, nearly above the hold) and comes down onto it.
HAND_LIFT_M = (-0.04, 0.0, 0.06)
HAND_VIA_M = (-0.15, 0.0, 0.03)
HAND_APPROACH_M = (-0.02, 0.0, 0.07)
FOOT_LIFT_M = (-0.10, 0.0, 0.04)
FOOT_APPROACH_M = (-0.12, 0.0, 0.06)


def one_limb(
    name: str,
    limb: Limb,
    rung: Callable[[Layout, int], int],
    lift_m: tuple[float, float, float],
    nominal_rad: Mapping[str, float] | None = None,
) -> Primitive:
    """A primitive that moves one limb onto rung ``rung(layout, cycle)`` at its seed lateral
    position, toward the ladder nominal posture (feet and hands of the climbing cycle, feet of
    the mount)."""

    def target(lay: Layout, cycle: int) -> dict[Limb, HoldSpec]:
        return {limb: HoldSpec("rung", rung(lay, cycle), lateral(limb, lay))}

    hand = limb.endswith("hand")
    return Primitive(
        name=name,
        limbs=(limb,),
        target=target,
        nominal_rad=LADDER_POSTURE_RAD if nominal_rad is None else nominal_rad,
        lift_m=lift_m,
        approach_m=HAND_APPROACH_M if hand else FOOT_APPROACH_M,
        via_m=HAND_VIA_M if hand else None,
    )
