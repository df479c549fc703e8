"""Static geom pair lists of a scene and their signed distances for one configuration.

Two lists, built once from a compiled ``mujoco.MjModel`` (numpy, static):

* environment pairs (:func:`environment_pairs`): every robot geom (the subtree of
  ``Body_Torso``) against every world geom (geoms of the world body or of bodies welded to it:
  the floor, the ladder's rungs and stringers);
* self-collision pairs (:func:`self_pairs`): robot geom pairs, without the pairs that touch by
  construction, like an SRDF's disabled "Adjacent" and "Default" pairs:

  - geoms of one body, and of a parent and its child ("Adjacent");
  - geoms of bodies two links apart (siblings, or grandparent and grandchild) that are closer
    than ``rest_margin_m`` at the reference pose ``qpos0`` or in the standing keyframe
    (``"Default"``). The coarse hull boxes of Hubo's multi-axis joints overlap there by
    construction: hip yaw-roll-pitch (``Body_Hip`` vs ``Body_?HR``, ``Body_?HY`` vs the thigh),
    ankle pitch-roll (shin vs ``Body_?AR``), shoulder (torso vs ``Body_?SR``) and the neck
    (torso neck capsule vs ``Body_NK2`` through the geom-less ``Body_NK1``);
  - finger geoms against their own hand (any geom of the wrist-pitch subtree ``Body_?WP``:
    housing, palm plate, the other fingers): the hand's internal clearances are the hand
    designer's business, and its coarse boxes touch at every finger position;
  - :data:`EXPLICIT_EXCLUSIONS`: the thumb against the forearm (wrist-yaw body), whose coarse
    hull swallows the thumb base (5.6 mm overlap in ``"stand"``), and bodies across the hip,
    shoulder and ankle compound joints, whose boxes meet at flexions the real robot reaches.

Pairs are grouped by type pair so that each group is one vmapped call of
:func:`ladderjax.feasibility.distance.pair_function`. In a pair, ``geom1`` has the smaller
``mjtGeom`` type (MuJoCo's order); on a tie the robot geom (environment pairs) or the smaller
geom id (self pairs) comes first. Groups are listed by ascending ``(type1, type2)``; within a
group pairs keep the order in which they were enumerated (robot geom id, then world geom id;
self pairs by ascending ``(id_low, id_high)``). :func:`pair_distances` returns distances in
exactly this order.

Margins: distances are raw signed distances (``geom_margin`` is ignored). Resting contacts are
the caller's business: in ``"stand"`` the soles lie on the floor at distance 0 up to rounding
(|d| < 1e-12 m), so a check should accept a small tolerance (e.g. -1 mm) for the contact geoms
of a stance (soles on the floor or a rung, palms and fingers on a rung) and demand d > 0 from
every other pair.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.errors import ModelError, field_error
from ladderjax.feasibility.distance import PairFn, pair_function
from ladderjax.robot.keyframe import KEYFRAME_NAME
from ladderjax.robot.names import (
    FINGER_KEYS,
    FINGER_SEGMENTS,
    FOOT_BODY,
    HAND_BODY,
    ROOT_BODY,
    SIDES,
    WRIST_BODY,
    finger_body,
)

# Body pairs excluded from self collision whatever the poses (see the module docstring).
EXPLICIT_EXCLUSIONS: tuple[tuple[str, str], ...] = (
    *(
        (f"Body_{side}WY", finger_body(side, "F5", segment))
        for side in SIDES
        for segment in FINGER_SEGMENTS
    ),
    # Bodies across a compound joint (axes through one point): the pelvis and the hip yaw
    # body against the thigh (hip yaw-roll-pitch), the torso and the shoulder pitch bodies
    # against the upper arm (shoulder pitch-roll-yaw) and the shin and the ankle roll body
    # (pitch-roll). Their coarse hull boxes overlap at flexions the real
    # shells clear (e.g. hip pitch past ~50 deg of the stock -85..92 deg range).
    *(("Body_Hip", f"Body_{side}HP") for side in SIDES),
    *((f"Body_{side}HY", f"Body_{side}HP") for side in SIDES),
    *((f"Body_{side}SP", f"Body_{side}SY") for side in SIDES),
    *(("Body_Torso", f"Body_{side}SY") for side in SIDES),
    *((f"Body_{side}KP", f"Body_{side}AR") for side in SIDES),
)
# Geoms closer than this at a rest pose count as touching there (the "Default" rule).
REST_MARGIN_M = 1e-3


class GeomPairs(NamedTuple):
    """Geom pairs grouped by type pair (static numpy data; close over it, do not trace it).

    Attributes:
        geom1: (n_pairs,) int geom ids; ``geom_type[geom1] <= geom_type[geom2]``.
        geom2: (n_pairs,) int geom ids.
        group_types: (n_groups, 2) int ``mjtGeom`` types ``(type1, type2)`` of each group,
            ascending.
        group_starts: (n_groups + 1,) int; group ``k`` is pairs
            ``group_starts[k]:group_starts[k + 1]``.
    """

    geom1: np.ndarray
    geom2: np.ndarray
    group_types: np.ndarray
    group_starts: np.ndarray

    @property
    def size(self) -> int:
        """Number of pairs."""
        return int(self.geom1.shape[0])


def _group(model: mujoco.MjModel, pairs: list[tuple[int, int]]) -> GeomPairs:
    """Order each pair by geom type, then group by type pair (stable within a group)."""
    types = model.geom_type
    ordered = [(g1, g2) if types[g1] <= types[g2] else (g2, g1) for g1, g2 in pairs]
    keys = [(int(types[g1]), int(types[g2])) for g1, g2 in ordered]
    groups = sorted(set(keys))
    for key in groups:
        pair_function(*key)  # raises ModelError on a type pair without a distance function
    order = sorted(range(len(ordered)), key=lambda i: keys[i])  # stable
    counts = [keys.count(key) for key in groups]
    return GeomPairs(
        geom1=np.array([ordered[i][0] for i in order], dtype=np.int32),
        geom2=np.array([ordered[i][1] for i in order], dtype=np.int32),
        group_types=np.array(groups, dtype=np.int32).reshape(-1, 2),
        group_starts=np.concatenate([[0], np.cumsum(counts)]).astype(np.int32),
    )


def _body_id(model: mujoco.MjModel, name: str) -> int:
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body < 0:
        raise field_error(ModelError, "body", name, "the name of a body of the model")
    return int(body)


def subtree_bodies(model: mujoco.MjModel, root: int) -> set[int]:
    """Bodies of the subtree rooted at ``root`` (parents have smaller ids than children)."""
    bodies = {root}
    for b in range(root + 1, model.nbody):
        if int(model.body_parentid[b]) in bodies:
            bodies.add(b)
    return bodies


def link_bodies(model: mujoco.MjModel, limb: str) -> set[int]:
    """Bodies of a limb's holding link, as a hold counts them: a hand's wrist pitch subtree
    (housing, palm, fingers) and its palm body; a foot and its ankle roll body."""
    side = "L" if limb.startswith("left") else "R"
    if limb.endswith("hand"):
        bodies = subtree_bodies(model, model.body(WRIST_BODY[side]).id)
        bodies.add(model.body(HAND_BODY[side]).id)
        return bodies
    foot = model.body(FOOT_BODY[side]).id
    return {foot, int(model.body_parentid[foot])}


def robot_geoms(model: mujoco.MjModel, root_body: str = ROOT_BODY) -> np.ndarray:
    """Ids (ascending) of the geoms on ``root_body`` and its descendants."""
    bodies = subtree_bodies(model, _body_id(model, root_body))
    return np.array([g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies], int)


def world_geoms(model: mujoco.MjModel) -> np.ndarray:
    """Ids (ascending) of the geoms of the world body and of bodies welded to it."""
    weld = model.body_weldid[model.geom_bodyid]
    return np.flatnonzero(weld == 0)


def environment_pairs(model: mujoco.MjModel, root_body: str = ROOT_BODY) -> GeomPairs:
    """Every robot geom against every world geom (floor, rungs, stringers).

    Args:
        model: The compiled scene.
        root_body: Root body of the robot.

    Returns:
        The pairs, grouped by type pair.

    Raises:
        ModelError: ``root_body`` is missing, or a pair has no distance function.
    """
    world = world_geoms(model)
    pairs = [(int(r), int(w)) for r in robot_geoms(model, root_body) for w in world]
    return _group(model, pairs)


def _rest_distances(
    model: mujoco.MjModel, pairs: list[tuple[int, int]], keyframe: str
) -> np.ndarray:
    """MuJoCo's signed distances (n, 2) of ``pairs`` at ``qpos0`` and at ``keyframe``."""
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, keyframe)
    if key < 0:
        raise field_error(ModelError, "keyframe", keyframe, "the name of a keyframe of the model")
    data = mujoco.MjData(model)
    out = np.empty((len(pairs), 2))
    for column in range(2):
        if column == 0:
            data.qpos[:] = model.qpos0
        else:
            mujoco.mj_resetDataKeyframe(model, data, key)
        mujoco.mj_kinematics(model, data)
        for i, (g1, g2) in enumerate(pairs):
            out[i, column] = mujoco.mj_geomDistance(model, data, g1, g2, 1.0, None)
    return out


def _hand_of(model: mujoco.MjModel) -> dict[int, str]:
    """Side of every body in a hand (the wrist-pitch subtree)."""
    hand = {}
    for side in SIDES:
        for b in subtree_bodies(model, _body_id(model, WRIST_BODY[side])):
            hand[b] = side
    return hand


def _finger_bodies(model: mujoco.MjModel) -> set[int]:
    return {
        _body_id(model, finger_body(side, finger, segment))
        for side in SIDES
        for finger in FINGER_KEYS
        for segment in FINGER_SEGMENTS
    }


def self_pairs(
    model: mujoco.MjModel,
    root_body: str = ROOT_BODY,
    keyframe: str = KEYFRAME_NAME,
    rest_margin_m: float = REST_MARGIN_M,
    exclusions: tuple[tuple[str, str], ...] = EXPLICIT_EXCLUSIONS,
) -> GeomPairs:
    """Robot geom pairs checked for self collision (exclusion rules: module docstring).

    Args:
        model: The compiled scene (or robot) model.
        root_body: Root body of the robot.
        keyframe: The second rest pose (besides ``qpos0``) of the "Default" rule.
        rest_margin_m: Geoms of bodies two links apart closer than this at a rest pose are
            excluded.
        exclusions: Body-name pairs excluded whatever the poses.

    Returns:
        The pairs, grouped by type pair.

    Raises:
        ModelError: A named body or the keyframe is missing.
    """
    geoms = [int(g) for g in robot_geoms(model, root_body)]
    body = model.geom_bodyid
    parent = model.body_parentid
    hand = _hand_of(model)
    fingers = _finger_bodies(model)
    excluded = {frozenset((_body_id(model, a), _body_id(model, b))) for a, b in exclusions}

    def kept_before_rest(g1: int, g2: int) -> bool:
        b1, b2 = int(body[g1]), int(body[g2])
        if b1 == b2 or parent[b1] == b2 or parent[b2] == b1:
            return False
        same_hand = b1 in hand and b2 in hand and hand[b1] == hand[b2]
        if same_hand and (b1 in fingers or b2 in fingers):
            return False
        return frozenset((b1, b2)) not in excluded

    def two_links_apart(g1: int, g2: int) -> bool:
        b1, b2 = int(body[g1]), int(body[g2])
        return parent[b1] == parent[b2] or parent[parent[b1]] == b2 or parent[parent[b2]] == b1

    candidates = [
        (g1, g2) for g1, g2 in itertools.combinations(geoms, 2) if kept_before_rest(g1, g2)
    ]
    near = [p for p in candidates if two_links_apart(*p)]
    rest = _rest_distances(model, near, keyframe)
    touching = {p for p, d in zip(near, rest, strict=True) if d.min() < rest_margin_m}
    return _group(model, [p for p in candidates if p not in touching])


def pair_distances(
    m: mjx.Model,
    geom_xpos: jax.Array,
    geom_xmat: jax.Array,
    pairs: GeomPairs,
    overrides: Mapping[tuple[int, int], PairFn] | None = None,
) -> jax.Array:
    """Signed distances of ``pairs`` for one configuration.

    Args:
        m: The MJX model; only ``geom_size`` is read, so a stacked model's sizes (hardware
            variants) are traced inputs. vmap over a stacked model at the edge.
        geom_xpos: (ngeom, 3) world geom positions (e.g. ``mjx.kinematics`` output).
        geom_xmat: (ngeom, 3, 3) world geom orientations.
        pairs: Static pairs (numpy; close over them instead of passing them through ``jit``).
        overrides: Distance functions to use instead of :func:`pair_function` for some type
            pairs, e.g. ``{(BOX, BOX): box_box_sat}`` (a faster function with the exact sign).

    Returns:
        (pairs.size,) signed distances, in the order of ``pairs`` (group by group).
    """
    geom_xmat = geom_xmat.reshape(-1, 3, 3)
    out = []
    for k, (type1, type2) in enumerate(pairs.group_types.tolist()):
        lo, hi = int(pairs.group_starts[k]), int(pairs.group_starts[k + 1])
        g1, g2 = pairs.geom1[lo:hi], pairs.geom2[lo:hi]
        first = (m.geom_size[g1], geom_xpos[g1], geom_xmat[g1])
        second = (m.geom_size[g2], geom_xpos[g2], geom_xmat[g2])
        fn = (overrides or {}).get((type1, type2)) or pair_function(type1, type2)
        out.append(jax.vmap(fn)(*first, *second))
    if not out:
        return jnp.zeros((0,), dtype=geom_xpos.dtype)
    return jnp.concatenate(out)
