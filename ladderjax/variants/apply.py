"""Apply a :class:`HardwareVariant` to a robot MjSpec as typed edits.

Each field of the variant edits named elements of the spec (never indices); the spec is then
compiled, so derived quantities (subtree masses, actuator lengths, the bodies' inertia
weights) are computed by MuJoCo rather than patched. Every edit is parametric: it keeps the
model's structure, so variants stack (see :mod:`.stack`).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.robot.names import (
    BODY_JOINTS,
    FINGER_ACTUATORS,
    LEG_PITCH_JOINTS,
    ROOT_BODY,
    SHIN_GEOMS,
    SIDES,
    THUMB,
)
from ladderjax.variants.hardware import HardwareVariant

# Robot geoms whose friction the variant sets: every robot geom (they all can touch the world).
_ROBOT_CONTYPE = 2


def _widen_leg_pitch(spec: mujoco.MjSpec, extra_deg: float) -> None:
    extra = math.radians(extra_deg)
    for name in LEG_PITCH_JOINTS:
        joint = spec.joint(name)
        lo, hi = float(joint.range[0]) - extra, float(joint.range[1]) + extra
        if lo >= hi:
            raise field_error(
                SpecError, "leg_pitch_extra_deg", extra_deg, f"a value that leaves {name} a range"
            )
        joint.range = [lo, hi]
        spec.actuator(name).ctrlrange = [lo, hi]


def _thin_shins(spec: mujoco.MjSpec, delta_m: float) -> None:
    # Move each shin box's front face (+x of the shin frame) by delta, keeping its back face.
    for name in SHIN_GEOMS:
        geom = spec.geom(name)
        size = np.array(geom.size, dtype=float)
        pos = np.array(geom.pos, dtype=float)
        size[0] += delta_m / 2
        pos[0] += delta_m / 2
        if size[0] <= 0.005:
            raise field_error(
                SpecError,
                "shin_thickness_delta_m",
                delta_m,
                f"a value that leaves {name} over 1 cm thick",
            )
        geom.size = size
        geom.pos = pos


def _set_finger_torques(spec: mujoco.MjSpec, finger_nm: float, thumb_nm: float) -> None:
    for side in SIDES:
        for name in FINGER_ACTUATORS[side]:
            torque = thumb_nm if name.endswith(THUMB) else finger_nm
            spec.actuator(name).forcerange = [-torque, torque]


def _scale_joint_torques(spec: mujoco.MjSpec, scale: float) -> None:
    for name in BODY_JOINTS:
        act = spec.actuator(name)
        act.forcerange = np.array(act.forcerange, dtype=float) * scale


def _set_friction(spec: mujoco.MjSpec, friction: float) -> None:
    for geom in spec.geoms:
        if geom.contype == _ROBOT_CONTYPE:
            fr = np.array(geom.friction, dtype=float)
            fr[0] = friction
            geom.friction = fr


def apply_variant(spec: mujoco.MjSpec, variant: HardwareVariant) -> mujoco.MjSpec:
    """Edit a robot (or scene) spec in place to realize ``variant``; returns the same spec.

    Args:
        spec: A spec from :func:`ladderjax.robot.hubo.build_hubo_spec` (possibly with a world
            added), not yet edited by another variant.
        variant: The hardware variant.

    Returns:
        ``spec``, edited.

    Raises:
        SpecError: If an edit would make a limit empty or a geom degenerate (the variant's own
            validation keeps its fields in range, so this means an unusual build).
    """
    if variant.leg_pitch_extra_deg:
        _widen_leg_pitch(spec, variant.leg_pitch_extra_deg)
    if variant.shin_thickness_delta_m:
        _thin_shins(spec, variant.shin_thickness_delta_m)
    _set_finger_torques(spec, variant.finger_torque_nm, variant.thumb_torque_resolved_nm)
    if variant.joint_torque_scale != 1.0:
        _scale_joint_torques(spec, variant.joint_torque_scale)
    _set_friction(spec, variant.friction)
    if variant.torso_payload_kg:
        # A point mass at the torso's centre of mass adds mass, not inertia about that point.
        body = spec.body(ROOT_BODY)
        body.mass = float(body.mass) + variant.torso_payload_kg
    return spec
