"""Seed configurations of a ladder's primitives, by differential IK with mink.

For each primitive instance of the sequence, in order, mink moves the previous seed (the
standing start first) until every hold of the destination stance is met: a ``FrameTask`` per
held limb (the hand's push site on the rung top, the ball of the foot on the rung, the sole on
the ground, each frame level and facing the ladder), a posture task toward the primitive's
expert nominal posture, a torso orientation task, a CoM task over the feet where the support is
the feet on the ground alone, the configuration limits and a collision-avoidance limit that
keeps the legs, the torso and the forearms off the ladder. These seeds are the "ideal" poses of
the paper's primitives; the planner samples around them. Seeds are computed once per ladder
(with the stock robot's model) and reused by every hardware variant, whose own IK and checks
then adapt them.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence

import mink
import mujoco
import numpy as np

from ladderjax.feasibility.holds import Limb, limb_side
from ladderjax.feasibility.pairs import self_pairs, subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.primitives import Step
from ladderjax.planner.primitives.base import HAND_APPROACH_M
from ladderjax.planner.sagittal import Search
from ladderjax.robot.names import (
    ARM_JOINTS,
    BODY_JOINTS,
    FOOT_BODY,
    ROOT_BODY,
    ROOT_JOINT,
    foot_site,
    hand_site,
)

# Our choices, tuned on the paper's range: enough steps for the warm-started chain to converge.
MINK_STEPS = 150
MINK_DT = 0.05
WAYPOINT_STEPS = 60  # mink steps toward each waypoint of the moving limbs
POSTURE_COST = 1e-2
COM_COST = 5.0
TORSO_COST = 0.1  # draws the torso upright, facing the ladder
LEG_CLEARANCE_M = 0.01
ARM_RESTARTS = 4  # perturbed arm starts, beside the previous and the standing arms
ARM_PERTURB_RAD = 0.6
ARM_SEED = 0  # the perturbations are reproducible
# Joints a sagittal pose sets besides the root: the waist and every leg joint (hip yaw and ankle
# roll at their standing values).
LEG_POSE_JOINTS = (
    "TSY",
    *(f"{s}{j}" for s in "LR" for j in ("HY", "HR", "HP", "KP", "AP", "AR")),
)


def _frame(limb: Limb, spec: HoldSpec, ladder: LadderSpec) -> tuple[str, np.ndarray, float]:
    """(site, target position, yaw) of a hold for mink."""
    side = limb_side(limb)
    if spec.kind == "ground":
        return foot_site(side, "sole"), np.array([spec.x_m, spec.y_m, 0.0]), spec.yaw_rad
    top = rung_points(ladder).top_m[spec.rung] + np.array([0.0, spec.y_m, 0.0])
    site = hand_site(side, "push") if limb.endswith("hand") else foot_site(side, "ball")
    return site, top, 0.0


def avoid_pairs(model: mujoco.MjModel) -> list[tuple[list[str], list[str]]]:
    """Geom groups kept apart in the seeds: the legs above the feet, the torso and the arms
    against the ladder; and the self collisions the climbing postures invite (one leg against
    the other, the elbows and hands against the torso, the hands against the thighs)."""
    feet = set()
    for side in "LR":
        foot = model.body(FOOT_BODY[side]).id
        feet |= {foot, int(model.body_parentid[foot])}
    ladder = [
        model.geom(g).name for g in range(model.ngeom) if model.geom(g).name.startswith("ladder")
    ]
    robot_bodies = subtree_bodies(model, model.body(ROOT_BODY).id)
    robot = []
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        name = model.geom(g).name
        if body not in robot_bodies or body in feet or not name:
            continue
        bname = model.body(body).name
        if any(k in bname for k in ("HP", "KP", "AP", "Torso", "Hip", "SY", "EP", "WY")):
            robot.append(name)
    legs = {side: set(subtree_bodies(model, model.body(f"Body_{side}HY").id)) for side in "LR"}
    arms = {side: set(subtree_bodies(model, model.body(f"Body_{side}EP").id)) for side in "LR"}
    hands = {side: set(subtree_bodies(model, model.body(f"Body_{side}WP").id)) for side in "LR"}
    torso = {model.body(ROOT_BODY).id, model.body("Body_Hip").id}
    thighs = {model.body(f"Body_{s}HP").id for s in "LR"}
    groups = [
        (legs["L"], legs["R"]),
        (torso, arms["L"] | arms["R"]),
        (hands["L"] | hands["R"], thighs),
        (legs["L"], legs["L"]),
        (legs["R"], legs["R"]),
    ]
    # The check's self pairs (pairs that touch at rest are not among them) in these groups.
    checked = self_pairs(model)
    body = model.geom_bodyid
    pairs: list[tuple[list[str], list[str]]] = [(robot, ladder)]
    for g1, g2 in zip(checked.geom1.tolist(), checked.geom2.tolist(), strict=True):
        b1, b2 = int(body[g1]), int(body[g2])
        if any((b1 in a and b2 in b) or (b2 in a and b1 in b) for a, b in groups):
            pairs.append(([model.geom(g1).name], [model.geom(g2).name]))
    return pairs


def _mink_model(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of the scene whose robot geoms pass mink's contype/conaffinity filter against
    each other too (the scene leaves robot-robot contacts to the planner's own check)."""
    out = copy.deepcopy(model)
    robot = np.isin(out.geom_bodyid, sorted(subtree_bodies(model, model.body(ROOT_BODY).id)))
    out.geom_contype[robot] |= out.geom_conaffinity[robot]
    return out


def _with_arms(q: np.ndarray, arms_from: np.ndarray, arm_adr: np.ndarray) -> np.ndarray:
    out = np.array(q)
    out[arm_adr] = arms_from[arm_adr]
    return out


def _hand_error_m(
    model: mujoco.MjModel, ladder: LadderSpec, stance: Mapping[Limb, HoldSpec], q: np.ndarray
) -> float:
    """Largest distance from a held hand's push point to its hold."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    worst = 0.0
    for limb, spec in stance.items():
        if limb.endswith("hand") and spec.kind == "rung":
            site, target, _ = _frame(limb, spec, ladder)
            worst = max(worst, float(np.linalg.norm(data.site(site).xpos - target)))
    return worst


def _nominal(model: mujoco.MjModel, q: np.ndarray, joints: Mapping[str, float]) -> np.ndarray:
    out = np.array(q)
    for name, value in joints.items():
        out[model.joint(name).qposadr[0]] = value
    return out


def _tasks(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    step: Step,
    stance: Mapping[Limb, HoldSpec],
    q_now: np.ndarray,
    moving: Mapping[str, np.ndarray],
    nominal: np.ndarray | None = None,
) -> list[mink.Task]:
    """mink tasks toward ``stance``, with the limbs in ``moving`` sent to those points (a
    waypoint, position only) instead of their holds."""
    tasks: list[mink.Task] = []
    for limb, spec in stance.items():
        site, pos, yaw = _frame(limb, spec, ladder)
        waypoint = moving.get(limb)
        task = mink.FrameTask(
            site, "site", position_cost=1.0, orientation_cost=0.5 if waypoint is None else 0.05
        )
        rot = mink.SO3.from_rpy_radians(0.0, 0.0, yaw)
        task.set_target(
            mink.SE3.from_rotation_and_translation(rot, pos if waypoint is None else waypoint)
        )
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
    posture.set_target(
        _nominal(model, q_now, step.primitive.nominal_rad) if nominal is None else nominal
    )
    tasks.append(posture)
    return tasks


class _Chain:
    """mink's state for one ladder's chain of seeds: the configuration, the limits, and which
    degrees of freedom move (the fingers never do; with the body held at a sagittal pose only
    the arms do)."""

    def __init__(self, model: mujoco.MjModel, ladder: LadderSpec, q_start: np.ndarray):
        self.model = model
        self.ladder = ladder
        self.cfg = mink.Configuration(model, np.array(q_start))
        self.limits = [
            mink.ConfigurationLimit(model),
            mink.CollisionAvoidanceLimit(
                model,
                avoid_pairs(model),
                minimum_distance_from_collisions=LEG_CLEARANCE_M,
                collision_detection_distance=0.05,
            ),
        ]
        moved = {int(model.joint(ROOT_JOINT).id)} | {int(model.joint(j).id) for j in BODY_JOINTS}
        arms = {int(model.joint(j).id) for side in "LR" for j in ARM_JOINTS[side]}
        jnt = model.dof_jntid
        fingers = np.array([int(jnt[i]) not in moved for i in range(model.nv)], dtype=bool)
        not_arms = np.array([int(jnt[i]) not in arms for i in range(model.nv)], dtype=bool)
        self.frozen = {False: fingers, True: fingers | not_arms}
        # Frozen in mink's QP (zeroing their velocities afterwards leaves the others with a
        # step computed as if they had moved).
        self.freeze = {
            k: mink.DofFreezingTask(model, np.flatnonzero(v).tolist())
            for k, v in self.frozen.items()
        }
        self.arm_adr = np.array([int(model.jnt_qposadr[j]) for j in sorted(arms)])

    def run(
        self,
        q_from: np.ndarray,
        step: Step,
        stance: Mapping[Limb, HoldSpec],
        targets: Sequence[tuple[Mapping[str, np.ndarray], int]],
        arms_only: bool,
        nominal: np.ndarray | None,
    ) -> np.ndarray:
        """mink from ``q_from`` through ``targets`` (moving limbs' waypoints, steps each). The
        arms alone move without the collision limit: started wherever the torso's move left
        them, a hand inside a rung could not leave it otherwise."""
        cfg = self.cfg
        cfg.update(q_from)
        limits = self.limits[:1] if arms_only else self.limits
        for moving, steps_here in targets:
            tasks = _tasks(self.model, self.ladder, step, stance, cfg.q, moving, nominal)
            for _ in range(steps_here):
                vel = mink.solve_ik(
                    cfg,
                    tasks,
                    MINK_DT,
                    "daqp",
                    damping=1e-3,
                    limits=limits,
                    constraints=[self.freeze[arms_only]],
                )
                vel[self.frozen[arms_only]] = 0.0
                cfg.integrate_inplace(vel, MINK_DT)
        return np.array(cfg.q)


def _targets(
    step: Step,
    stance: Mapping[Limb, HoldSpec],
    prev: Mapping[Limb, HoldSpec],
    ladder: LadderSpec,
    on_rung: bool,
    n_steps: int,
) -> list[tuple[Mapping[str, np.ndarray], int]]:
    """The waypoints of a seed's chain: the moving limbs go through the primitive's lift-off,
    via and approach points, held there for a few steps, so the seed comes from above the
    rung, not through it. With the body at a sagittal pose (``on_rung``) the feet are placed
    already, and every held hand first goes to its approach point above its rung (the arms kept
    their joint values, not their hands' places)."""
    prim = step.primitive
    moving: list[Limb] = [limb for limb in prim.limbs if not (on_rung and limb.endswith("foot"))]
    targets: list[tuple[Mapping[str, np.ndarray], int]] = []
    old = {limb: _frame(limb, prev[limb], ladder)[1] for limb in moving if limb in prev}
    new = {limb: _frame(limb, stance[limb], ladder)[1] for limb in moving}
    if on_rung:
        held = {
            limb: _frame(limb, spec, ladder)[1] + np.asarray(HAND_APPROACH_M)
            for limb, spec in stance.items()
            if limb.endswith("hand") and spec.kind == "rung" and limb not in moving
        }
        if held:
            targets.append((held, WAYPOINT_STEPS))
    if moving:
        if prim.lift_m is not None and old:
            targets.append(({k: v + prim.lift_m for k, v in old.items()}, WAYPOINT_STEPS))
        if prim.via_m is not None:
            targets.append(({k: v + prim.via_m for k, v in new.items()}, WAYPOINT_STEPS))
        targets.append(({k: v + prim.approach_m for k, v in new.items()}, WAYPOINT_STEPS))
    targets.append(({}, n_steps))
    return targets


def primitive_seeds(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    steps: Sequence[Step],
    holds: Sequence[Mapping[Limb, HoldSpec]],
    q_start: np.ndarray,
    n_steps: int = MINK_STEPS,
) -> np.ndarray:
    """Seed configuration of every step's destination stance.

    Stances with a foot on a rung start from the sagittal pose (:mod:`.sagittal`) whose legs
    clear the rungs: the root, the waist and the legs take it and only the arms move in mink
    (mink moving the legs as well folds them back into the rung above the foot; the planner's
    IK closes the pose's few millimetres at the feet), from a few starts of the arms, keeping
    the one whose hands end nearest their holds.

    Args:
        model: The scene (this robot variant + this ladder).
        ladder: The ladder.
        steps: The primitive instances.
        holds: For each step, every limb's hold at its destination stance.
        q_start: The standing configuration the chain starts from.
        n_steps: mink steps per seed.

    Returns:
        (len(steps), nq) seeds.
    """
    model = _mink_model(model)
    chain = _Chain(model, ladder, q_start)
    search = Search(model, ladder, q_start)
    rng = np.random.default_rng(ARM_SEED)
    body_adr = np.array([int(model.joint(j).qposadr[0]) for j in LEG_POSE_JOINTS], dtype=int)
    seeds = []
    q = np.array(q_start)
    prev: Mapping[Limb, HoldSpec] = {}
    for step, stance in zip(steps, holds, strict=True):
        on_rung = any(s.kind == "rung" for limb, s in stance.items() if limb.endswith("foot"))
        targets = _targets(step, stance, prev, ladder, on_rung, n_steps)
        if not on_rung:
            q = chain.run(q, step, stance, targets, arms_only=False, nominal=None)
        else:
            pose = search.search(stance)
            q = np.array(q)
            q[:7] = pose.qpos[:7]
            q[body_adr] = pose.qpos[body_adr]
            # The arms from their previous joint values, the standing arms, and perturbations.
            starts = [q, _with_arms(q, q_start, chain.arm_adr)]
            for k in range(ARM_RESTARTS):
                start = np.array(starts[k % 2])
                start[chain.arm_adr] += rng.uniform(
                    -ARM_PERTURB_RAD, ARM_PERTURB_RAD, len(chain.arm_adr)
                )
                starts.append(start)
            results = [
                chain.run(x, step, stance, targets, arms_only=True, nominal=q) for x in starts
            ]
            errors = [_hand_error_m(model, ladder, stance, x) for x in results]
            q = results[int(np.argmin(errors))]
        seeds.append(np.array(q))
        prev = stance
    return np.stack(seeds)
