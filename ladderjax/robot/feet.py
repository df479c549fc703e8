"""Feet of the Hubo-II+: the sole and the planner's foot contact sites.

Facts used: ``feet.equivalent_single_box_right`` (the sole plate as one box, relative to the
ankle centre), ``feet.ankle_centre_in_foot_frame``, ``feet.right_sole_polygon_rel_ankle_centre``
and ``bodies.rightFoot|leftFoot.mass``. The foot body's frame lies on the sole plane (z = 0 is
the bottom face), axis-aligned with the ankle-roll body; the left foot mirrors the right (y -> -y).

Ground contact uses four sole corners: the largest axis-aligned rectangle whose heel corners are
the sole polygon's heel-chamfer vertices and whose toe corners lie inside the polygon's toe
chamfers (so the four points are on the real sole: a conservative support polygon). A rung is
stood on with the ball of the foot (``BALL_FROM_TOE_M`` behind the toe on the sole's centre
line), as people climb; the mid-foot point is the centre of the sole's bounding box.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from ladderjax.robot.facts import facts
from ladderjax.robot.hands import box_inertia
from ladderjax.robot.names import Side, foot_site


class SoleGeometry(NamedTuple):
    """Sole box and contact points in the foot frame (m)."""

    box_centre_m: np.ndarray  # (3,)
    box_half_m: np.ndarray  # (3,)
    corners_m: np.ndarray  # (4, 3): heel-out, heel-in, toe-out, toe-in; z = 0
    mid_m: np.ndarray  # (3,) z = 0
    ball_m: np.ndarray  # (3,) z = 0: the ball of the foot, which stands on a rung


# Our choice: a climber stands on a rung with the ball of the foot, this far behind the toe
# (the ankle then sits ~9 cm behind the rung, which keeps the shin clear of the rung above).
BALL_FROM_TOE_M = 0.05


def _toe_x_at(polygon: np.ndarray, y: float) -> float:
    """Largest x of the convex sole polygon on the line at lateral offset ``y``."""
    xs = []
    n = len(polygon)
    for i in range(n):
        (x0, y0), (x1, y1) = polygon[i], polygon[(i + 1) % n]
        if (y0 - y) * (y1 - y) <= 0 and y0 != y1:
            xs.append(x0 + (x1 - x0) * (y - y0) / (y1 - y0))
    return max(xs)


def sole_geometry(side: Side) -> SoleGeometry:
    """The sole box, its four support corners and the mid-foot point (see module docstring)."""
    feet = facts()["feet"]
    ankle = np.array(feet["ankle_centre_in_foot_frame"], dtype=float)
    box = feet["equivalent_single_box_right"]
    centre = ankle + np.array(box["centre_rel_ankle_centre"], dtype=float)
    half = np.array(box["half"], dtype=float)
    poly = np.array(feet["right_sole_polygon_rel_ankle_centre"], dtype=float)
    # Heel chamfer vertices: the two vertices next to the heel edge's ends (2nd and 2nd-to-last).
    heel_out, heel_in = poly[1], poly[-2]
    x_heel = max(heel_out[0], heel_in[0])
    y_out, y_in = heel_out[1], heel_in[1]
    x_toe = min(_toe_x_at(poly, y_out), _toe_x_at(poly, y_in))
    rect = np.array([[x_heel, y_out], [x_heel, y_in], [x_toe, y_out], [x_toe, y_in]])
    corners = np.column_stack([rect + ankle[:2], np.zeros(4)])
    mid = np.array([centre[0], centre[1], 0.0])
    ball = np.array(
        [_toe_x_at(poly, centre[1] - ankle[1]) + ankle[0] - BALL_FROM_TOE_M, centre[1], 0.0]
    )
    if side == "L":
        flip = np.array([1, -1, 1])
        centre, corners, mid, ball = centre * flip, corners * flip, mid * flip, ball * flip
    return SoleGeometry(centre, half, corners, mid, ball)


def add_sole(foot: mujoco.MjsBody, side: Side, mass_scale: float) -> None:
    """Give the foot body its mass (spread over the sole box), sole geom and contact sites."""
    name = "rightFoot" if side == "R" else "leftFoot"
    sole = sole_geometry(side)
    mass = float(facts()["bodies"][name]["mass"]) * mass_scale
    foot.mass = mass
    foot.ipos = sole.box_centre_m
    foot.inertia = box_inertia(mass, sole.box_half_m)
    foot.explicitinertial = True
    foot.add_geom(
        name=f"{name}_sole",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=sole.box_half_m,
        pos=sole.box_centre_m,
        rgba=[0.1, 0.1, 0.1, 1],
    )
    for i, corner in enumerate(sole.corners_m):
        foot.add_site(name=foot_site(side, i), pos=corner, size=[0.005, 0, 0], rgba=[1, 0.5, 0, 1])
    foot.add_site(
        name=foot_site(side, "mid"), pos=sole.mid_m, size=[0.006, 0, 0], rgba=[1, 0, 0, 1]
    )
    foot.add_site(
        name=foot_site(side, "ball"), pos=sole.ball_m, size=[0.006, 0, 0], rgba=[1, 0, 1, 1]
    )
    foot.add_site(
        name=foot_site(side, "sole"), pos=sole.mid_m, size=[0.004, 0, 0], rgba=[0, 0, 1, 1]
    )
