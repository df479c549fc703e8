"""Seed configurations of a ladder's primitives, by differential IK with mink.

For each primitive instance of the sequence, in order, mink moves the previous seed (the
standing start first) until every hold of the destination stance is met: a ``FrameTask`` per
held limb (the hand's push site on the rung top, the foot's mid site on the rung, the sole on
the ground, each frame level and facing the ladder), a posture task toward the primitive's
expert nominal posture, a torso orientation task, a CoM task over the feet where the support is
the feet on the ground alone, the configuration limits and a collision-avoidance limit that
keeps the legs, the torso and the forearms off the ladder. These seeds are the "ideal" poses of
the paper's primitives; the planner samples around them. Seeds are computed once per ladder
(with the stock robot's model) and reused by every hardware variant, whose own IK and checks
then adapt them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mink
import mujoco
import numpy as np

from ladderjax.feasibility.holds import Limb, limb_side
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.primitives import Step
from ladderjax.robot.names import FOOT_BODY, ROOT_BODY, foot_site, hand_site

# Our choices, tuned on the paper's range: enough steps for the warm-started chain to converge.
MINK_STEPS = 150
MINK_DT = 0.05
POSTURE_COST = 1e-2
COM_COST = 5.0
TORSO_COST = 0.1  # draws the torso upright, facing the ladder
LEG_CLEARANCE_M = 0.01


def _frame(limb: Limb, spec: HoldSpec, ladder: LadderSpec) -> tuple[str, np.ndarray, float]:
    """(site, target position, yaw) of a hold for mink."""
    side = limb_side(limb)
    if spec.kind == "ground":
        return foot_site(side, "sole"), np.array([spec.x_m, spec.y_m, 0.0]), spec.yaw_rad
    top = rung_points(ladder).top_m[spec.rung] + np.array([0.0, spec.y_m, 0.0])
    site = hand_site(side, "push") if limb.endswith("hand") else foot_site(side, "mid")
    return site, top, 0.0


def _avoid_geoms(model: mujoco.MjModel) -> tuple[list[str], list[str]]:
    """Robot geoms kept off the ladder (legs above the feet, torso) and the ladder's geoms."""
    feet = set()
    for side in "LR":
        foot = model.body(FOOT_BODY[side]).id
        feet |= {foot, int(model.body_parentid[foot])}
    robot, ladder = [], []
    robot_bodies = subtree_bodies(model, model.body(ROOT_BODY).id)
    for g in range(model.ngeom):
        name = model.geom(g).name
        body = int(model.geom_bodyid[g])
        if name.startswith("ladder"):
            ladder.append(name)
            continue
        if body not in robot_bodies or body in feet or not name:
            continue
        bname = model.body(body).name
        if any(k in bname for k in ("HP", "KP", "AP", "Torso", "Hip", "SY", "EP", "WY")):
            robot.append(name)
    return robot, ladder


def _nominal(model: mujoco.MjModel, q: np.ndarray, joints: Mapping[str, float]) -> np.ndarray:
    out = np.array(q)
    for name, value in joints.items():
        out[model.joint(name).qposadr[0]] = value
    return out


def primitive_seeds(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    steps: Sequence[Step],
    holds: Sequence[Mapping[Limb, HoldSpec]],
    q_start: np.ndarray,
    n_steps: int = MINK_STEPS,
) -> np.ndarray:
    """Seed configuration of every step's destination stance.

    Args:
        model: The scene (stock robot + this ladder).
        ladder: The ladder.
        steps: The primitive instances.
        holds: For each step, every limb's hold at its destination stance.
        q_start: The standing configuration the chain starts from.
        n_steps: mink steps per seed.

    Returns:
        (len(steps), nq) seeds.
    """
    cfg = mink.Configuration(model, np.array(q_start))
    robot, ladder_geoms = _avoid_geoms(model)
    limits = [
        mink.ConfigurationLimit(model),
        mink.CollisionAvoidanceLimit(
            model,
            [(robot, ladder_geoms)],
            minimum_distance_from_collisions=LEG_CLEARANCE_M,
            collision_detection_distance=0.05,
        ),
    ]
    seeds = []
    for step, stance in zip(steps, holds, strict=True):
        tasks: list[mink.Task] = []
        for limb, spec in stance.items():
            site, pos, yaw = _frame(limb, spec, ladder)
            task = mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=0.5)
            rot = mink.SO3.from_rpy_radians(0.0, 0.0, yaw)
            task.set_target(mink.SE3.from_rotation_and_translation(rot, pos))
            tasks.append(task)
        ground = [
            _frame(limb, spec, ladder)[1]
            for limb, spec in stance.items()
            if spec.kind == "ground" and limb not in step.primitive.limbs
        ]
        if len(ground) == len(stance) - len(step.primitive.limbs) and ground:
            # Supported by the feet on the ground alone (the mount): the moved limbs must be
            # able to let go, so the CoM goes over the feet.
            com = mink.ComTask(cost=np.array([COM_COST, COM_COST, 0.0]))
            com.set_target(np.mean(ground, axis=0))
            tasks.append(com)
        torso = mink.FrameTask(ROOT_BODY, "body", position_cost=0.0, orientation_cost=TORSO_COST)
        torso.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.identity(), np.zeros(3)))
        tasks.append(torso)
        posture = mink.PostureTask(model, cost=POSTURE_COST)
        posture.set_target(_nominal(model, cfg.q, step.primitive.nominal_rad))
        tasks.append(posture)
        for _ in range(n_steps):
            vel = mink.solve_ik(cfg, tasks, MINK_DT, "daqp", damping=1e-3, limits=limits)
            cfg.integrate_inplace(vel, MINK_DT)
        seeds.append(np.array(cfg.q))
    return np.stack(seeds)
