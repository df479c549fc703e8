"""Contact constraint: each hold's robot points on their world points, its axes aligned."""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from ladderjax.feasibility.holds import Stance
from ladderjax.feasibility.kinematics import Kinematics

# Big value written into padded slots so that min() ignores them.
_FREE = 1e9


class ContactCheck(NamedTuple):
    """Contact errors and margins for one configuration at one stance.

    Attributes:
        point_world_m: (4, K, 3) where the robot points are now.
        position_error_m: (4, K) distance of each robot point from its world point (0 if padded).
        axis_error_rad: (4, A) angle between each pinned link axis and its world direction.
        margin: () min over contacts of ``tol_m - error`` and over axes of ``tol_rad - error``,
            each normalized by its tolerance (so >= 0 means every contact is met).
        ok: () margin >= 0.
    """

    point_world_m: jax.Array
    position_error_m: jax.Array
    axis_error_rad: jax.Array
    margin: jax.Array
    ok: jax.Array


def points_world(xpos: jax.Array, xmat: jax.Array, stance: Stance) -> jax.Array:
    """(4, K, 3) world positions of the stance's robot points, from body poses."""
    rot = xmat[stance.body_id]  # (4, 3, 3)
    pos = xpos[stance.body_id]  # (4, 3)
    return pos[:, None, :] + jnp.einsum("lij,lkj->lki", rot, stance.point_local_m)


def axes_world(xmat: jax.Array, stance: Stance) -> jax.Array:
    """(4, A, 3) world directions of the stance's pinned link axes."""
    return jnp.einsum("lij,laj->lai", xmat[stance.body_id], stance.axis_local)


def robot_points(kin: Kinematics, stance: Stance) -> jax.Array:
    """(4, K, 3) world positions of the stance's robot points."""
    return points_world(kin.xpos, kin.xmat, stance)


def check_contacts(kin: Kinematics, stance: Stance, tol_m: float, tol_rad: float) -> ContactCheck:
    """Position and orientation errors of the stance's holds.

    Args:
        kin: Kinematics of the configuration.
        stance: The stance (inactive holds and padded contacts are ignored).
        tol_m: Allowed distance of a robot point from its world point.
        tol_rad: Allowed angle between a pinned axis and its world direction.

    Returns:
        The contact check.
    """
    points = robot_points(kin, stance)
    err = jnp.linalg.norm(points - stance.point_world_m, axis=-1)
    live = stance.contact_mask & stance.active[:, None]
    err = jnp.where(live, err, 0.0)
    axes = axes_world(kin.xmat, stance)
    cos = jnp.clip(jnp.sum(axes * stance.axis_world, axis=-1), -1.0, 1.0)
    axis_live = stance.axis_mask & stance.active[:, None]
    angle = jnp.where(axis_live, jnp.arccos(cos), 0.0)
    pos_margin = jnp.where(live, (tol_m - err) / tol_m, _FREE)
    ang_margin = jnp.where(axis_live, (tol_rad - angle) / tol_rad, _FREE)
    margin = jnp.minimum(pos_margin.min(), ang_margin.min())
    return ContactCheck(points, err, angle, margin, margin >= 0.0)
