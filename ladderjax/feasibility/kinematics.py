"""Forward kinematics, centre of mass, contact-point Jacobians and gravity forces with MJX.

Everything here is a pure function of a (possibly stacked, then vmapped) ``mjx.Model`` and one
configuration; the model's arrays are traced inputs, so hardware variants batch.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from mujoco import mjx


class Kinematics(NamedTuple):
    """Kinematic quantities of one configuration (world frame).

    Attributes:
        data: The MJX data after kinematics, ``com_pos`` and the zero-velocity bias force.
        xpos: (nbody, 3) body frame origins.
        xmat: (nbody, 3, 3) body orientations.
        geom_xpos: (ngeom, 3) geom centres.
        geom_xmat: (ngeom, 3, 3) geom orientations.
        com_m: (3,) centre of mass of the tree rooted at body 1 (the robot).
        mass_kg: () mass of that tree.
        qfrc_gravity: (nv,) generalized gravity force, MuJoCo's ``qfrc_bias`` at zero velocity.
    """

    data: mjx.Data
    xpos: jax.Array
    xmat: jax.Array
    geom_xpos: jax.Array
    geom_xmat: jax.Array
    com_m: jax.Array
    mass_kg: jax.Array
    qfrc_gravity: jax.Array


def kinematics(m: mjx.Model, qpos: jax.Array, root_body: int = 1) -> Kinematics:
    """Kinematics of configuration ``qpos`` (velocity zero).

    Args:
        m: The MJX model (one variant; vmap over a stacked model at the edge).
        qpos: (nq,) configuration.
        root_body: Body whose subtree is the robot (1: the first body under the world).

    Returns:
        The kinematic quantities.
    """
    d = mjx.make_data(m).replace(qpos=qpos)
    d = mjx.kinematics(m, d)
    d = mjx.com_pos(m, d)
    d = mjx.com_vel(m, d)  # zero velocity: cvel = cdof_dot = 0, needed by rne
    d = mjx.rne(m, d)
    return Kinematics(
        data=d,
        xpos=d.xpos,
        xmat=d.xmat,
        geom_xpos=d.geom_xpos,
        geom_xmat=d.geom_xmat,
        com_m=d.subtree_com[root_body],
        mass_kg=m.body_subtreemass[root_body],
        qfrc_gravity=d.qfrc_bias,
    )


def point_jacobian(
    m: mjx.Model, kin: Kinematics, body_id: jax.Array, point_world_m: jax.Array
) -> jax.Array:
    """(3, nv) translational Jacobian of a world point attached to ``body_id``
    (MuJoCo's ``mj_jac`` jacp, transposed to rows = x, y, z)."""
    jacp, _ = mjx.jac(m, kin.data, point_world_m, body_id)
    return jnp.transpose(jacp)
