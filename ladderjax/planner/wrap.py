"""A leg around a rung: the rung's axis inside the triangle of the leg's hip, knee and ankle, in
the sagittal plane (the rungs run along y), so the thigh passes over the rung and the shin under
it (or the reverse).

Such a configuration can meet every constraint of the check, and still no plan reaches it: a
foot comes onto its hold from behind the ladder, and no collision-free motion carries a rung
into that triangle (it would cross the thigh or the shin; the third side, hip to ankle, stays
behind the rung above the foot). The planner drops destination samples of this kind
(:func:`ladderjax.planner.stages.plan_primitive`). Measured on 75 deg / 0.25 m, stock robot: every
feasible placeLFoot destination of two rounds of 50 samples had the left knee 11-17 cm in front
of rung 1 at its height, and the landing path to them failed in every attempt (thigh or shin
1-5 mm from rung 1, the bisection jumping between the two sides of the rung).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.robot.names import Side

LEG_JOINTS = ("HP", "KP", "AP")  # hip pitch, knee, ankle pitch: the triangle's corners


def wrapped(
    hip_xz: np.ndarray, knee_xz: np.ndarray, ankle_xz: np.ndarray, rung_xz: np.ndarray
) -> np.ndarray:
    """Whether a leg wraps a rung (module docstring).

    Args:
        hip_xz: (..., 2) hip pitch axis (world x, z) of each leg.
        knee_xz: (..., 2) knee axis.
        ankle_xz: (..., 2) ankle pitch axis.
        rung_xz: (r, 2) rung axes (world x, z).

    Returns:
        (..., r) True where the rung's axis lies strictly inside the leg's triangle.
    """
    h, k, a = (np.asarray(v, dtype=float)[..., None, :] for v in (hip_xz, knee_xz, ankle_xz))
    p = np.asarray(rung_xz, dtype=float)

    def side(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        du, dp = v - u, p - u
        return du[..., 0] * dp[..., 1] - du[..., 1] * dp[..., 0]

    d1, d2, d3 = side(h, k), side(k, a), side(a, h)
    return ((d1 > 0) & (d2 > 0) & (d3 > 0)) | ((d1 < 0) & (d2 < 0) & (d3 < 0))


def leg_axes_xz(model: mujoco.MjModel, data: mujoco.MjData, side: Side) -> np.ndarray:
    """(3, 2) the hip pitch, knee and ankle pitch axes (world x, z) of leg ``side`` at
    ``data``'s kinematics."""
    return np.stack([data.xanchor[model.joint(f"{side}{j}").id][[0, 2]] for j in LEG_JOINTS])


def legs_around_rungs(model: mujoco.MjModel, data: mujoco.MjData, rung_xz: np.ndarray) -> list[str]:
    """``"<left|right> leg / ladder_rung<i>"`` for each leg and rung it wraps at ``data``'s
    kinematics (empty: none)."""
    out = []
    legs: tuple[tuple[Side, str], ...] = (("L", "left"), ("R", "right"))
    for side, name in legs:
        hip, knee, ankle = leg_axes_xz(model, data, side)
        for i in np.flatnonzero(wrapped(hip, knee, ankle, rung_xz)):
            out.append(f"{name} leg / ladder_rung{i}")
    return out


def rungs_xz(ladder: LadderSpec) -> np.ndarray:
    """(r, 2) the rung axes (world x, z) of ``ladder``."""
    return rung_points(ladder).center_m[:, [0, 2]]


def wraps_at(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    qpos: np.ndarray,
    data: mujoco.MjData | None = None,
) -> list[str]:
    """:func:`legs_around_rungs` at configuration ``qpos`` of ``model`` (a scene of ``ladder``);
    ``data`` (scratch, overwritten) saves an allocation when called in a loop."""
    d = mujoco.MjData(model) if data is None else data
    d.qpos[:] = qpos
    mujoco.mj_kinematics(model, d)
    return legs_around_rungs(model, d, rungs_xz(ladder))
