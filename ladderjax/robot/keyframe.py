"""The standing keyframe of the Hubo-II+.

Our choice (not in the sources): knees bent 0.4 rad with hip and ankle pitch at -0.2 rad each,
so the feet are flat (hip + knee + ankle pitch = 0), the torso upright and the hip straight above
the ankle; arm joints at 0 (15 deg shoulder abduction and 10 deg elbow flexion relative to the
CAD pose, which keeps the hands clear of the thighs); fingers open. The root height puts the
lowest sole corner on z = 0.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ladderjax.robot.names import FOOT_BODY, ROOT_JOINT, SIDES, foot_site

KEYFRAME_NAME = "stand"
STANDING_JOINTS_RAD = {
    "RHP": -0.2,
    "LHP": -0.2,
    "RKP": 0.4,
    "LKP": 0.4,
    "RAP": -0.2,
    "LAP": -0.2,
}


def standing_qpos(model: mujoco.MjModel) -> np.ndarray:
    """The standing configuration of a compiled robot (or scene) model.

    Args:
        model: A model holding the robot's joints (names of :mod:`.names`).

    Returns:
        qpos (nq,): root on the origin, soles on z = 0, joints as in the module docstring
        (others at 0, i.e. fingers open).
    """
    data = mujoco.MjData(model)
    qpos = np.zeros(model.nq)
    for j in range(model.njnt):
        adr = model.jnt_qposadr[j]
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            continue
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        qpos[adr] = STANDING_JOINTS_RAD.get(name or "", 0.0)
    root = model.joint(ROOT_JOINT)
    adr = int(root.qposadr[0])
    qpos[adr : adr + 7] = [0, 0, 1.0, 1, 0, 0, 0]
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    corner_z = [data.site(foot_site(s, i)).xpos[2] for s in SIDES for i in range(4)]
    qpos[adr + 2] -= min(corner_z)
    assert all(model.body(FOOT_BODY[s]).id > 0 for s in SIDES)
    return qpos


def standing_ctrl(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """Servo targets that hold ``qpos``: each actuator's joint value."""
    ctrl = np.zeros(model.nu)
    for a in range(model.nu):
        joint = model.actuator_trnid[a, 0]
        ctrl[a] = qpos[model.jnt_qposadr[joint]]
    return ctrl


def add_standing_keyframe(spec: mujoco.MjSpec) -> None:
    """Add the keyframe ``"stand"`` (qpos and servo targets) to a robot spec."""
    model = spec.copy().compile()
    qpos = standing_qpos(model)
    spec.add_key(name=KEYFRAME_NAME, qpos=qpos, ctrl=standing_ctrl(model, qpos))
