"""Scenes: the Hubo-II+ (one hardware variant) standing on a floor in front of a ladder.

The robot starts at the world origin facing +x in its standing keyframe; the ladder's foot is
``LadderSpec.foot_distance_m`` ahead. The floor has the ladder's friction.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco

from ladderjax.ladder.build import LadderNames, add_ladder
from ladderjax.ladder.spec import LadderSpec
from ladderjax.robot.hubo import RobotBuild, build_hubo_spec
from ladderjax.variants.apply import apply_variant
from ladderjax.variants.hardware import HardwareVariant

FLOOR_GEOM = "floor"
# The floor collides with the robot (contype 2 / conaffinity 1) through its conaffinity bit 2.
_FLOOR_CONTYPE = 1
_FLOOR_CONAFFINITY = 1


def robot_spec(
    variant: HardwareVariant | None = None, build: RobotBuild | None = None
) -> mujoco.MjSpec:
    """The robot alone (no world), with ``variant`` applied (stock by default)."""
    return apply_variant(build_hubo_spec(build), variant or HardwareVariant())


def add_floor(spec: mujoco.MjSpec, friction: float) -> None:
    """Add a floor plane at z = 0 and a light to ``spec``'s world body."""
    spec.worldbody.add_light(
        name="sun", pos=[0, 0, 4], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    spec.worldbody.add_geom(
        name=FLOOR_GEOM,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[5, 5, 0.05],
        friction=[friction, 0.005, 0.0001],
        contype=_FLOOR_CONTYPE,
        conaffinity=_FLOOR_CONAFFINITY,
        rgba=[0.6, 0.65, 0.6, 1],
    )


class Scene(NamedTuple):
    """A scene spec and the names of its ladder's elements."""

    spec: mujoco.MjSpec
    ladder: LadderNames | None


def scene_spec(
    ladder: LadderSpec | None,
    variant: HardwareVariant | None = None,
    build: RobotBuild | None = None,
) -> Scene:
    """Robot (``variant`` applied) + floor + ``ladder`` (none: flat ground only).

    Args:
        ladder: The ladder, or None.
        variant: Hardware variant (stock by default).
        build: Robot build options.

    Returns:
        The scene's spec (not compiled) and its ladder's names.
    """
    spec = robot_spec(variant, build)
    friction = ladder.friction if ladder is not None else 0.4
    # One model name for every scene of a structure: MJX keeps names as static data, so a name
    # per ladder would stop scenes from stacking.
    spec.modelname = f"{spec.modelname}_scene"
    add_floor(spec, friction)
    names = add_ladder(spec, ladder) if ladder is not None else None
    return Scene(spec=spec, ladder=names)
