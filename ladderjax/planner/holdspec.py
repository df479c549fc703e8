"""Hold specifications: which rung (or ground spot) a limb holds, as small frozen values.

A :class:`HoldSpec` is what the planner reasons about (rung index, lateral position, offsets);
:func:`to_hold` turns it into the fixed-shape :class:`~ladderjax.feasibility.holds.Hold` of a
compiled scene. Keeping the two apart lets primitives state their rules without a model.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Literal

import mujoco
import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.feasibility.holds import (
    Hold,
    Limb,
    Stance,
    foot_on_ground,
    foot_on_rung,
    hand_on_rung,
    limb_side,
    make_stance,
    no_hold,
)
from ladderjax.ladder.spec import LadderSpec

HoldKind = Literal["rung", "ground"]


@dataclass(frozen=True)
class HoldSpec:
    """Where one limb holds.

    Attributes:
        kind: ``"rung"`` (hand or foot on a rung) or ``"ground"`` (a foot flat on the floor).
        rung: Rung index (``"rung"``).
        y_m: Lateral position (world y) of the hand centre or the foot's mid point.
        x_m: Sole centre x (``"ground"``).
        yaw_rad: Heading of a foot on the ground.
        toward_mid: A foot on a rung: where the sole meets the rung, from the ball of the foot
            (0) to the mid-foot (1).
    """

    kind: HoldKind
    rung: int = 0
    y_m: float = 0.0
    x_m: float = 0.0
    yaw_rad: float = 0.0
    toward_mid: float = 0.0

    def shifted(self, dy_m: float) -> HoldSpec:
        """The same hold moved ``dy_m`` along the rung (or sideways on the ground)."""
        return replace(self, y_m=self.y_m + dy_m)

    def on_foot(self, toward_mid: float) -> HoldSpec:
        """The same hold with the rung under another point of the foot (see ``toward_mid``)."""
        return replace(self, toward_mid=toward_mid)


def to_hold(
    model: mujoco.MjModel, ladder: LadderSpec, limb: Limb, spec: HoldSpec, mu: float
) -> Hold:
    """The fixed-shape hold of ``spec`` for ``limb`` in a compiled scene."""
    side = limb_side(limb)
    if spec.kind == "ground":
        if limb.endswith("hand"):
            raise field_error(SpecError, f"{limb} hold", "ground", "a rung (hands hold rungs)")
        return foot_on_ground(model, side, spec.x_m, spec.y_m, spec.yaw_rad, mu)
    if limb.endswith("hand"):
        return hand_on_rung(model, ladder, side, spec.rung, spec.y_m, mu)
    return foot_on_rung(model, ladder, side, spec.rung, spec.y_m, mu, toward_mid=spec.toward_mid)


def touching(hold: Hold) -> Hold:
    """The hold made or about to be broken: the link touches its geom (the pairs stay
    intended) but carries no load and its contacts are not required."""
    return hold._replace(
        contact_mask=np.zeros_like(hold.contact_mask), axis_mask=np.zeros_like(hold.axis_mask)
    )


def offset(hold: Hold, delta_m: np.ndarray | tuple[float, float, float]) -> Hold:
    """The hold's world points moved by ``delta_m`` (a waypoint of the moving limb)."""
    return hold._replace(point_world_m=hold.point_world_m + np.asarray(delta_m, dtype=float))


def stance_of(holds: Mapping[Limb, Hold] | Mapping[str, Hold]) -> Stance:
    """Stack a limb -> hold mapping (missing limbs free) into a stance."""
    return make_stance(
        holds.get("left_hand"),
        holds.get("right_hand"),
        holds.get("left_foot"),
        holds.get("right_foot"),
    )


def free_stance() -> Stance:
    """A stance of four free limbs (no goal)."""
    h = no_hold()
    return make_stance(h, h, h, h)
