"""Joint-limit constraint of the (traced) model's variant."""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx


class LimitCheck(NamedTuple):
    """Joint-limit margins of one configuration.

    Attributes:
        margin_rad: (n_hinge,) ``min(q - lo, hi - q)`` per limited hinge joint.
        margin: () the smallest of them (rad).
        worst: () index into ``hinge_qpos_adr`` of the joint with the smallest margin.
        ok: () margin >= 0.
    """

    margin_rad: jax.Array
    margin: jax.Array
    worst: jax.Array
    ok: jax.Array


def hinge_joints(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """Static ids and qpos addresses of the limited hinge joints of a compiled model."""
    hinge = model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    ids = np.flatnonzero(hinge & (model.jnt_limited > 0)).astype(np.int32)
    return ids, model.jnt_qposadr[ids].astype(np.int32)


def check_limits(
    m: mjx.Model, qpos: jax.Array, joint_ids: np.ndarray, qpos_adr: np.ndarray
) -> LimitCheck:
    """Margins of ``qpos`` to the joint ranges of the model's variant.

    Args:
        m: MJX model (``jnt_range`` is traced: variants differ in it).
        qpos: (nq,) configuration.
        joint_ids: (n,) static hinge joint ids (:func:`hinge_joints`).
        qpos_adr: (n,) their static qpos addresses.

    Returns:
        The limit check.
    """
    q = qpos[qpos_adr]
    rng = m.jnt_range[joint_ids]
    margin = jnp.minimum(q - rng[:, 0], rng[:, 1] - q)
    worst = jnp.argmin(margin)
    return LimitCheck(margin, margin[worst], worst, margin[worst] >= 0.0)
