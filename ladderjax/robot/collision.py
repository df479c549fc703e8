"""Collision primitives of the Hubo-II+ fitted to the facts file's hulls (boxes and capsules).

MJX collides boxes and capsules with the ladder's capsules and boxes and with the floor, so the
robot's convex hulls (``collision.*``: AABBs of the OpenRAVE hulls, covers on = "shell", bare
structure = "noshell") become boxes in the body frame:

* thigh and shin (``Body_?HP``, ``Body_?KP``): three boxes each, one per height band, fitted
  to the hull's cross sections (``cross_sections.Body_RKP_shell`` etc.) so that the shin's
  forward taper (knee cap at x = +0.084 m, ankle at +0.046 m) is kept; each box covers every
  section in its band (conservative);
* other bodies: one box per hull piece (``shell_pieces``), or the body's ``shell_aabb``; without
  covers the ``noshell_aabb`` where the file has one;
* the neck column (``collision.Body_Torso.cylinder``) as a capsule of the same radius and length.
"""

from __future__ import annotations

import itertools
from typing import Any, NamedTuple

import numpy as np

from ladderjax.robot.facts import Box, aabb_box, facts, right_name
from ladderjax.robot.names import N_LEG_BANDS

# Band cuts (body-frame z, m) of the thigh and shin boxes: the sections at these heights belong
# to both neighbouring bands so the boxes overlap there and leave no gap. Six bands follow the
# shells' taper toward the knee and the ankle within 1 cm (three bands overstated the thigh
# near the knee by up to 6 cm, the shin above the ankle by 2 cm: the clearance that decides
# whether a leg passes the rung above its foot).
_BAND_CUTS_Z_M = (0.0, -0.06, -0.12, -0.20, -0.26)
assert len(_BAND_CUTS_Z_M) + 1 == N_LEG_BANDS


class CollisionBox(NamedTuple):
    """A named collision box in a body frame."""

    suffix: str
    box: Box


def _banded_boxes(
    sections: list[list[float]], z_top: float, z_bottom: float, left: bool
) -> list[Box]:
    """Boxes covering the cross sections ``[z, xmin, xmax, ymin, ymax]`` in height bands."""
    sec = np.array(sections, dtype=float)
    edges = [z_top, *_BAND_CUTS_Z_M, z_bottom]
    boxes = []
    for hi, lo in itertools.pairwise(edges):
        band = sec[(sec[:, 0] <= hi + 1e-9) & (sec[:, 0] >= lo - 1e-9)]
        x_lo, x_hi = band[:, 1].min(), band[:, 2].max()
        y_lo, y_hi = band[:, 3].min(), band[:, 4].max()
        if left:
            y_lo, y_hi = -y_hi, -y_lo
        lo_v = np.array([x_lo, y_lo, lo])
        hi_v = np.array([x_hi, y_hi, hi])
        boxes.append(Box(centre_m=(lo_v + hi_v) / 2, half_m=(hi_v - lo_v) / 2))
    return boxes


def body_boxes(body: str, covers: bool) -> list[CollisionBox]:
    """Collision boxes of one body (empty if the facts file has no hull for it).

    Args:
        body: Body name (a ``bodies`` key); left bodies mirror their right twin.
        covers: True for the robot as built ("shell"), False for the bare structure.

    Returns:
        Boxes in the body frame, with name suffixes (``shin0``.. for the lower leg).
    """
    f = facts()
    twin = right_name(body)
    left = twin != body
    entry: dict[str, Any] | None = f["collision"].get(twin)
    if entry is None:
        return []
    kind = {"Body_RKP": "shin", "Body_RHP": "thigh"}.get(twin)
    if kind is not None:
        key = f"{twin}_{'shell' if covers else 'noshell'}"
        aabb = entry["shell_aabb" if covers else "noshell_aabb"]
        boxes = _banded_boxes(f["cross_sections"][key], aabb["max"][2], aabb["min"][2], left)
        return [CollisionBox(f"{kind}{i}", b) for i, b in enumerate(boxes)]
    if not covers and "noshell_aabb" in entry:
        return [CollisionBox("hull", aabb_box(entry["noshell_aabb"], left))]
    if "shell_pieces" in entry:
        return [
            CollisionBox(f"hull{i}", aabb_box(p, left)) for i, p in enumerate(entry["shell_pieces"])
        ]
    return [CollisionBox("hull", aabb_box(entry["shell_aabb"], left))]


class NeckCapsule(NamedTuple):
    """The neck column as a capsule along the torso's z axis."""

    centre_m: np.ndarray  # (3,) in the torso frame
    radius_m: float
    half_length_m: float  # of the capsule's cylindrical part


def neck_capsule() -> NeckCapsule:
    """Capsule with the radius and overall length of ``collision.Body_Torso.cylinder``."""
    cyl = facts()["collision"]["Body_Torso"]["cylinder"]
    radius = float(cyl["radius"])
    return NeckCapsule(
        centre_m=np.array(cyl["pos"], dtype=float),
        radius_m=radius,
        half_length_m=max(float(cyl["length"]) / 2 - radius, 1e-4),
    )
