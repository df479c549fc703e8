"""The floating base's coordinates in a qpos vector.

The root (free) joint is the model's first joint (``tests/test_robot.py`` checks it), so
``qpos[ROOT_POS]`` is the torso's position (m, world frame) and ``qpos[ROOT_QUAT]`` its
orientation (unit quaternion w, x, y, z); ``ROOT_QPOS`` is both. The root's velocity-space
coordinates (``qvel``, ``nv``) are ``ROOT_POS`` (linear) and ``slice(3, 6)`` (angular).
"""

from __future__ import annotations

import numpy as np

ROOT_POS = slice(0, 3)
ROOT_QUAT = slice(3, 7)
ROOT_QPOS = slice(0, 7)


def blend_quat(qa: np.ndarray, qb: np.ndarray, t: float) -> np.ndarray:
    """The unit quaternion a fraction ``t`` of the way from ``qa`` to ``qb`` (normalized linear
    interpolation, ``qb`` taken in ``qa``'s hemisphere)."""
    qb = qb if np.dot(qa, qb) >= 0.0 else -qb
    quat = (1.0 - t) * qa + t * qb
    return quat / np.linalg.norm(quat)
