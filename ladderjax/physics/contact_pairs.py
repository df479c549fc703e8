"""Explicit contact pairs for physics validation (``PhysicsSettings.contacts = "pairs"``).

MJX evaluates every candidate geom pair at every step, so the collision set sets its speed
(../shared/notes/platform.md). The planner's feasibility check keeps the torso, arms and thighs
clear of the ladder, so the contacts that decide a climb are the ones listed here:

* each hand (wrist housing, palm plate, every finger box and tip) vs every rung;
* each lower leg (the thigh's two knee bands, the shin's bands), ankle and foot vs every rung and
  both stringers (the paper's failure: lower legs pushing the robot off the ladder);
* each sole vs the floor.

Anything else (a torso or an elbow touching the ladder) is not simulated with this set: use
``contacts = "all"`` (the MuJoCo C default) to see it.
"""

from __future__ import annotations

import mujoco

from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.build import LadderNames
from ladderjax.models.scene import FLOOR_GEOM
from ladderjax.robot.names import (
    FOOT_BODY,
    N_LEG_BANDS,
    SHIN_BODY,
    SIDES,
    THIGH_BODY,
    WRIST_BODY,
)

# The thigh's two lowest bands (the knee) and the ankle bodies' housings touch rungs when
# climbing.
_KNEE_SUFFIXES = tuple(f"thigh{b}" for b in (N_LEG_BANDS - 2, N_LEG_BANDS - 1))
_ANKLE_BODIES = {"R": ("Body_RAP", "Body_RAR"), "L": ("Body_LAP", "Body_LAR")}


def _body_geoms(model: mujoco.MjModel, bodies: set[int]) -> list[str]:
    return [model.geom(g).name for g in range(model.ngeom) if int(model.geom_bodyid[g]) in bodies]


def contact_pairs(spec: mujoco.MjSpec, ladder: LadderNames) -> list[tuple[str, str]]:
    """The (robot geom, world geom) name pairs of the module docstring.

    Args:
        spec: A scene spec (robot + floor + ladder), not yet edited for pairs.
        ladder: Names of the scene's ladder.

    Returns:
        Pairs in a fixed order (the same for every ladder of one rung count and every variant).
    """
    model = spec.copy().compile()
    rungs = list(ladder.rung_geoms)
    rails = [*rungs, *ladder.stringer_geoms]
    pairs: list[tuple[str, str]] = []
    for side in SIDES:
        hand = subtree_bodies(model, model.body(WRIST_BODY[side]).id)
        pairs += [(g, r) for g in _body_geoms(model, hand) for r in rungs]
    for side in SIDES:
        leg = [f"{THIGH_BODY[side]}_{suffix}" for suffix in _KNEE_SUFFIXES]
        leg += _body_geoms(model, {model.body(SHIN_BODY[side]).id})
        ankle = {model.body(b).id for b in _ANKLE_BODIES[side]}
        leg += _body_geoms(model, ankle | {model.body(FOOT_BODY[side]).id})
        pairs += [(g, r) for g in leg for r in rails]
        pairs += [(g, FLOOR_GEOM) for g in _body_geoms(model, {model.body(FOOT_BODY[side]).id})]
    return pairs


def use_pairs(spec: mujoco.MjSpec, ladder: LadderNames, friction: float) -> int:
    """Replace MuJoCo's contact filter by explicit pairs (edits ``spec`` in place).

    Every geom's contype and conaffinity go to 0 (no automatic contacts); each pair gets
    ``friction`` (sliding, both tangent directions) and MuJoCo's default torsional and rolling
    friction, condim 3 as the automatic contacts.

    Returns:
        The number of pairs added.
    """
    pairs = contact_pairs(spec, ladder)
    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
    for robot_geom, world_geom in pairs:
        pair = spec.add_pair(geomname1=robot_geom, geomname2=world_geom)
        pair.condim = 3
        pair.friction = [friction, friction, 0.005, 0.0001, 0.0001]
    return len(pairs)
