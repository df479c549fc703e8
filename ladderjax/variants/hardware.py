"""Hardware variants of the Hubo-II+: frozen, validated dataclasses (no MuJoCo here).

A variant is a small typed edit of the stock robot. Every field below is *parametric*: it
changes limits, sizes, positions, force ranges or friction but never the model's structure, so
any set of variants compiles to models of one tree structure that stack into one batched
``mjx.Model`` (see :mod:`ladderjax.variants.stack`). How each field is applied to the MjSpec is
in :mod:`ladderjax.variants.apply`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ladderjax.errors import SpecError, field_error

_NAME_RE = re.compile(r"^[A-Za-z0-9_.+-]{1,64}$")


def _finite_in(name: str, value: object, lo: float, hi: float) -> None:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not math.isfinite(value)
        or not (lo <= value <= hi)
    ):
        raise field_error(SpecError, name, value, f"a number in [{lo}, {hi}]")


@dataclass(frozen=True)
class HardwareVariant:
    """One hardware configuration of the robot.

    Attributes:
        name: Identifier used in result tables (letters, digits, ``_.+-``).
        leg_pitch_extra_deg: Widens both ends of the hip, knee and ankle pitch ranges (stock:
            ``leg_pitch_limits_comparison.*.stock``) by this many degrees; +10 reproduces the
            data's ``expanded_10deg`` limits (the paper's variant 1).
        shin_thickness_delta_m: Moves the front surface of the lower leg (shin box and knee
            cap) by this much along the shin's forward axis; -0.015 is the paper's "knees 1.5
            cm thinner" (variant 2). The back of the shin stays where it is.
        finger_torque_nm: Torque limit of each finger motor (index..pinky), N m at the joint.
            The real hand: about 0.8 N m.
        thumb_torque_nm: Torque limit of the thumb motor; ``None`` = same as the fingers. The
            real hand: about 1.6 N m.
        friction: Sliding friction of the robot's contact surfaces (soles, palms, fingers,
            shins). 0.4 for planning as in the paper; 2.0 for its physics validation.
        joint_torque_scale: Multiplies every body joint's torque limit (fingers excluded), to
            ask what stronger or weaker actuators would change.
        torso_payload_kg: Extra point mass at the torso's centre of mass (a backpack, a
            battery): the body's mass and inertia are recompiled, not patched.
    """

    name: str = "stock"
    leg_pitch_extra_deg: float = 0.0
    shin_thickness_delta_m: float = 0.0
    finger_torque_nm: float = 0.8
    thumb_torque_nm: float | None = 1.6
    friction: float = 0.4
    joint_torque_scale: float = 1.0
    torso_payload_kg: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME_RE.match(self.name):
            raise field_error(SpecError, "name", self.name, "1-64 characters of [A-Za-z0-9_.+-]")
        _finite_in("leg_pitch_extra_deg", self.leg_pitch_extra_deg, -30.0, 30.0)
        _finite_in("shin_thickness_delta_m", self.shin_thickness_delta_m, -0.03, 0.03)
        _finite_in("finger_torque_nm", self.finger_torque_nm, 0.0, 100.0)
        if self.thumb_torque_nm is not None:
            _finite_in("thumb_torque_nm", self.thumb_torque_nm, 0.0, 100.0)
        _finite_in("friction", self.friction, 0.0, 10.0)
        _finite_in("joint_torque_scale", self.joint_torque_scale, 0.05, 20.0)
        _finite_in("torso_payload_kg", self.torso_payload_kg, 0.0, 50.0)

    @property
    def thumb_torque_resolved_nm(self) -> float:
        """The thumb's torque limit with the ``None`` default resolved."""
        return self.finger_torque_nm if self.thumb_torque_nm is None else self.thumb_torque_nm
