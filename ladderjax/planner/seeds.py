"""Seed configurations of a ladder's primitives, by differential IK with mink.

For each primitive instance of the sequence, in order, mink moves the previous seed (the
standing start first) until every hold of the destination stance is met: a ``FrameTask`` per
held limb (the hand's push site on the rung top, the ball of the foot on the rung, the sole on
the ground, each frame level and facing the ladder), a posture task toward the primitive's
expert nominal posture, a torso orientation task, a CoM task over the feet where the support is
the feet on the ground alone, the configuration limits and a collision-avoidance limit that
keeps the legs, the torso and the forearms off the ladder (and the hands off every ladder geom
but the rung each holds). Where only the arms move (a foot on a rung), a second collision limit
keeps the arms and hands off the stringers, the other rungs, the torso and each other.

Every seed is then measured with MuJoCo C (:func:`seed_quality`: hold error, deepest
penetration into the ladder and between robot geoms); a seed that is itself infeasible is
logged (WARNING) with its numbers and its worst geom pair, so a ladder whose seeds start the
planner from a colliding pose is visible before any sampling. These seeds are the "ideal" poses
of the paper's primitives; the planner samples around them. Seeds are computed once per ladder
(with the stock robot's model) and reused by every hardware variant, whose own IK and checks
then adapt them.
"""

from __future__ import annotations

import copy
import itertools
import logging
from collections.abc import Iterator, Mapping, Sequence
from typing import NamedTuple

import mink
import mujoco
import numpy as np
from mink.limits.collision_avoidance_limit import compute_contact_normal_jacobian

from ladderjax.feasibility.holds import Limb, limb_side
from ladderjax.feasibility.pairs import (
    GeomPairs,
    link_bodies,
    robot_geoms,
    self_pairs,
    subtree_bodies,
    world_geoms,
)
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
from ladderjax.robot.root import ROOT_POS, ROOT_QPOS, ROOT_QUAT, blend_quat

log = logging.getLogger(__name__)

# Seeds per step: the best measured one and the best arms-only one (see primitive_seeds).
SEED_ALTERNATIVES = 2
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
# Where the best of those starts still misses a hand's hold or leaves an arm in a collision,
# up to this many more perturbed starts, stopping at the first that is clean.
EXTRA_ARM_RESTARTS = 6
ARM_CLEARANCE_M = 0.005  # arms and hands vs the ladder and the body in the arms-only step
ARM_DETECTION_M = 0.04  # the arm pairs' limit acts from this distance on
# The previous seed's body goes to the sagittal pose in this many stages, the arms following
# their hands' previous holds for a few mink steps at each: the arms-only step's first start.
POLISH_STEPS = 150  # whole-body mink steps after the arms-only step (all collision limits)
FOLLOW_STAGES = 8
FOLLOW_STEPS = 15
# A seed is reported as infeasible beyond these (hold error; penetration of any checked pair).
HOLD_TOL_M = 0.005
PENETRATION_TOL_M = 0.0
QUALITY_DISTMAX_M = 1e-3  # mj_geomDistance resolves distances up to this (penetration only)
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


def _geom_ids(model: mujoco.MjModel, bodies: set[int]) -> list[int]:
    return np.flatnonzero(np.isin(model.geom_bodyid, sorted(bodies))).tolist()


def _link_geoms(model: mujoco.MjModel, limb: Limb) -> list[int]:
    """Geoms of a limb's holding link, as the feasibility check counts them: a hand's wrist
    pitch subtree (housing, palm, fingers), a foot and its ankle roll body."""
    return _geom_ids(model, link_bodies(model, limb))


def _held_geom(model: mujoco.MjModel, spec: HoldSpec) -> int:
    """The world geom a hold touches: its rung, or the floor."""
    name = "floor" if spec.kind == "ground" else f"ladder_rung{spec.rung}"
    return int(model.geom(name).id)


def _intended(model: mujoco.MjModel, stance: Mapping[Limb, HoldSpec]) -> set[tuple[int, int]]:
    """(robot geom, world geom) pairs a stance's holds touch on purpose."""
    out = set()
    for limb, spec in stance.items():
        world = _held_geom(model, spec)
        out |= {(g, world) for g in _link_geoms(model, limb)}
    return out


def _arm_geoms(model: mujoco.MjModel) -> list[int]:
    """Geoms of both arms: the shoulder pitch subtrees (upper arm, forearm, hand, fingers)."""
    bodies = set()
    for side in "LR":
        bodies |= subtree_bodies(model, model.body(f"Body_{side}SP").id)
    return _geom_ids(model, bodies)


def _ladder_geoms(model: mujoco.MjModel) -> list[int]:
    return [g for g in range(model.ngeom) if model.geom(g).name.startswith("ladder")]


def arm_avoid_pairs(
    model: mujoco.MjModel, stance: Mapping[Limb, HoldSpec], checked: GeomPairs | None = None
) -> list[tuple[list[int], list[int]]]:
    """Geom pairs kept apart where only the arms move: every arm and hand geom against the
    stringers and the rungs (a hand's own rung excepted for that hand's link), and the checked
    self pairs (:func:`~ladderjax.feasibility.pairs.self_pairs`) with an arm geom in them
    (arms vs torso, pelvis, thighs, head and each other); ``checked``: those self pairs if
    already built."""
    arms = _arm_geoms(model)
    intended = _intended(model, stance)
    pairs: list[tuple[list[int], list[int]]] = [
        ([g], [w]) for g in arms for w in _ladder_geoms(model) if (g, w) not in intended
    ]
    arm_set = set(arms)
    checked = self_pairs(model) if checked is None else checked
    for g1, g2 in zip(checked.geom1.tolist(), checked.geom2.tolist(), strict=True):
        if g1 in arm_set or g2 in arm_set:
            pairs.append(([g1], [g2]))
    return pairs


class SeedQuality(NamedTuple):
    """How far a seed is from being feasible by itself (MuJoCo C's distances).

    Attributes:
        hold_error_m: Largest distance from a held limb's contact site (a hand's push point,
            a foot's ball on a rung, a sole on the ground) to its hold.
        env_penetration_m: Deepest penetration (>= 0) of a robot geom into the floor or the
            ladder, the pairs the stance's holds intend excepted.
        self_penetration_m: Deepest penetration (>= 0) among the checked self pairs.
        worst_pair: (geom, geom) names of the deepest pair of either kind; empty names if
            nothing penetrates.
    """

    hold_error_m: float
    env_penetration_m: float
    self_penetration_m: float
    worst_pair: tuple[str, str]

    @property
    def penetration_m(self) -> float:
        """The deeper of the two penetrations."""
        return max(self.env_penetration_m, self.self_penetration_m)

    def feasible(
        self, hold_tol_m: float = HOLD_TOL_M, penetration_tol_m: float = PENETRATION_TOL_M
    ) -> bool:
        """Whether every hold is met within ``hold_tol_m`` and nothing penetrates deeper than
        ``penetration_tol_m``."""
        return self.hold_error_m <= hold_tol_m and self.penetration_m <= penetration_tol_m


class _Probe:
    """The geom pairs :func:`seed_quality` measures in one scene (built once: the self pairs
    take a while), and a ``MjData`` to measure them in."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = mujoco.MjData(model)
        world = world_geoms(model).tolist()
        self.env = [(int(r), int(w)) for r in robot_geoms(model).tolist() for w in world]
        checked = self_pairs(model)
        self.self_ = list(zip(checked.geom1.tolist(), checked.geom2.tolist(), strict=True))
        self.arms = set(_arm_geoms(model))

    def _deepest(
        self, pairs: Sequence[tuple[int, int]], skip: set[tuple[int, int]]
    ) -> tuple[float, tuple[int, int] | None]:
        depth, worst = 0.0, None
        for g1, g2 in pairs:
            if (g1, g2) in skip:
                continue
            d = mujoco.mj_geomDistance(self.model, self.data, g1, g2, QUALITY_DISTMAX_M, None)
            if -d > depth:
                depth, worst = -d, (g1, g2)
        return depth, worst

    def _names(self, pair: tuple[int, int] | None) -> tuple[str, str]:
        if pair is None:
            return ("", "")
        return (self.model.geom(pair[0]).name, self.model.geom(pair[1]).name)

    def _pose(self, q: np.ndarray) -> None:
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)

    def quality(
        self, ladder: LadderSpec, stance: Mapping[Limb, HoldSpec], q: np.ndarray
    ) -> SeedQuality:
        self._pose(q)
        error = 0.0
        for limb, spec in stance.items():
            site, target, _ = _frame(limb, spec, ladder)
            error = max(error, float(np.linalg.norm(self.data.site(site).xpos - target)))
        env, env_pair = self._deepest(self.env, _intended(self.model, stance))
        own, own_pair = self._deepest(self.self_, set())
        worst = env_pair if env >= own else own_pair
        return SeedQuality(error, env, own, self._names(worst))

    def arm_penetration_m(self, stance: Mapping[Limb, HoldSpec], q: np.ndarray) -> float:
        """Deepest penetration of a pair with an arm geom in it (what the arms can change)."""
        self._pose(q)
        arms = self.arms
        env = [p for p in self.env if p[0] in arms]
        own = [p for p in self.self_ if p[0] in arms or p[1] in arms]
        return max(
            self._deepest(env, _intended(self.model, stance))[0], self._deepest(own, set())[0]
        )


def seed_quality(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    stance: Mapping[Limb, HoldSpec],
    q: np.ndarray,
) -> SeedQuality:
    """Measure a seed with MuJoCo C: how far its held limbs are from their holds and how deep
    its geoms are inside the ladder, the floor or each other.

    The environment pairs are every robot geom against every world geom, without the pairs a
    hold intends (a hand's wrist, palm and fingers on its rung, a foot and its ankle on its
    rung or on the floor), as in :mod:`ladderjax.feasibility.check`; the self pairs are
    :func:`~ladderjax.feasibility.pairs.self_pairs`. Distances come from ``mj_geomDistance``
    with a 1 mm ``distmax`` (only penetrations are resolved).

    Args:
        model: The scene.
        ladder: The ladder.
        stance: Every held limb's hold.
        q: The configuration.

    Returns:
        The measurement.
    """
    return _Probe(model).quality(ladder, stance, q)


def infeasible_note(
    ladder: LadderSpec, step: Step, quality: SeedQuality, hold_tol_m: float = HOLD_TOL_M
) -> str | None:
    """One line on a seed that is itself infeasible (``None`` for a feasible one)."""
    if quality.feasible(hold_tol_m):
        return None
    first, second = quality.worst_pair
    return (
        f"seed of {step.primitive.name} (cycle {step.cycle}) on {ladder.label} is infeasible: "
        f"hold error {quality.hold_error_m * 1e3:.1f} mm, ladder penetration "
        f"{quality.env_penetration_m * 1e3:.1f} mm, self penetration "
        f"{quality.self_penetration_m * 1e3:.1f} mm (worst pair {first or '-'} / {second or '-'})"
    )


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


class _Clearance(mink.Limit):
    """Keeps geom pairs apart in mink's QP, in displacement units.

    mink 1.3.0's ``CollisionAvoidanceLimit`` bounds the approach of a pair by
    ``gain * (d - d_min) / dt`` while its QP's unknown is the displacement ``dq`` (not the
    velocity), so a pair farther than ``d_min`` may close ``1 / dt`` times its margin in one
    step (a shin at 14 mm from a rung ends 14 mm inside it after one step), and a pair closer
    than ``d_min`` gets a bound of 0, which the curvature of the geoms' surfaces lets drift
    into penetration step after step. Here a pair may close ``gain`` of its margin per step,
    and a pair inside ``d_min`` (or penetrating) must open by ``gain`` of its deficit, at most
    ``push_m`` per step; :meth:`compute_qp_inequalities` with ``push`` off bounds it by 0
    instead (the fallback where pushing out leaves the QP without a solution). The pairs and
    their filtering (same body or weld, parent and child, contype) are mink's; only pairs
    within detection distance (bounding spheres first) become rows."""

    def __init__(
        self,
        model: mujoco.MjModel,
        pairs: Sequence[tuple[Sequence[int | str], Sequence[int | str]]],
        minimum_m: float,
        detection_m: float,
        gain: float = 0.5,
        push_m: float = 0.002,
    ):
        ids = mink.CollisionAvoidanceLimit(model, pairs).geom_id_pairs
        self.model = model
        self.g1 = np.array([p[0] for p in ids], dtype=int)
        self.g2 = np.array([p[1] for p in ids], dtype=int)
        rbound = model.geom_rbound
        self.rsum = rbound[self.g1] + rbound[self.g2]
        self.unbounded = (rbound[self.g1] <= 0.0) | (rbound[self.g2] <= 0.0)
        self.minimum_m, self.detection_m = minimum_m, detection_m
        self.gain, self.push_m = gain, push_m
        self.push = True
        self._fromto = np.empty(6)
        self._normal = np.empty(3)
        self._jac = (np.empty((3, model.nv)), np.empty((3, model.nv)))

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.Constraint:
        del dt  # bounds on the displacement
        model, data = self.model, configuration.data
        diff = data.geom_xpos[self.g1] - data.geom_xpos[self.g2]
        reach = self.rsum + self.detection_m
        near = self.unbounded | (np.einsum("ij,ij->i", diff, diff) <= reach * reach)
        rows, bounds = [], []
        floor = -self.push_m if self.push else 0.0
        for g1, g2 in zip(self.g1[near].tolist(), self.g2[near].tolist(), strict=True):
            dist = mujoco.mj_geomDistance(model, data, g1, g2, self.detection_m, self._fromto)
            if dist >= self.detection_m - 1e-12:
                continue
            row = compute_contact_normal_jacobian(
                model, data, g1, g2, self._fromto, self._normal, *self._jac
            )
            rows.append(-row if dist >= 0.0 else row)
            bounds.append(max(self.gain * (dist - self.minimum_m), floor))
        if not rows:
            return mink.Constraint()
        return mink.Constraint(G=np.array(rows), h=np.array(bounds))


def _body_at(q_from: np.ndarray, q_to: np.ndarray, body_adr: np.ndarray, t: float) -> np.ndarray:
    """``q_from`` with its root and ``body_adr`` joints a fraction ``t`` of the way to
    ``q_to``'s (the root orientation by normalized linear interpolation)."""
    out = np.array(q_from)
    out[ROOT_POS] = (1.0 - t) * q_from[ROOT_POS] + t * q_to[ROOT_POS]
    out[ROOT_QUAT] = blend_quat(q_from[ROOT_QUAT], q_to[ROOT_QUAT], t)
    out[body_adr] = (1.0 - t) * q_from[body_adr] + t * q_to[body_adr]
    return out


class _Chain:
    """mink's state for one ladder's chain of seeds: the configuration, the limits, and which
    degrees of freedom move (the fingers never do; with the body held at a sagittal pose only
    the arms do)."""

    def __init__(self, model: mujoco.MjModel, ladder: LadderSpec, q_start: np.ndarray):
        self.model = model
        self.ladder = ladder
        self.cfg = mink.Configuration(model, np.array(q_start))
        self.config_limit = mink.ConfigurationLimit(model)
        self.body_pairs = avoid_pairs(model)
        self.checked = self_pairs(model)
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
        self.arm_range = np.array([model.jnt_range[j] for j in sorted(arms)])

    def limits(self, stance: Mapping[Limb, HoldSpec], arms_only: bool) -> list[mink.Limit]:
        """The limits of a seed toward ``stance``: the configuration limits and collision
        limits (:class:`_Clearance`). The arms and hands stay ``ARM_CLEARANCE_M`` off the
        ladder (but a hand's own rung) and the body (:func:`arm_avoid_pairs`); with the whole
        body moving, the legs, the torso and the forearms also stay ``LEG_CLEARANCE_M`` off
        the ladder (:func:`avoid_pairs`)."""
        arms = _Clearance(
            self.model,
            arm_avoid_pairs(self.model, stance, self.checked),
            ARM_CLEARANCE_M,
            ARM_DETECTION_M,
        )
        if arms_only:
            return [self.config_limit, arms]
        body = _Clearance(self.model, self.body_pairs, LEG_CLEARANCE_M, 0.05)
        return [self.config_limit, body, arms]

    def _step(
        self, tasks: Sequence[mink.Task], limits: Sequence[mink.Limit], arms_only: bool
    ) -> np.ndarray | None:
        """One mink velocity; where pushing penetrating pairs out leaves the QP without a
        solution, the step that only keeps them from getting deeper; ``None`` if neither."""
        clearances = [limit for limit in limits if isinstance(limit, _Clearance)]
        for push in (True, False):
            for limit in clearances:
                limit.push = push
            try:
                return mink.solve_ik(
                    self.cfg,
                    tasks,
                    MINK_DT,
                    "daqp",
                    damping=1e-3,
                    limits=list(limits),
                    constraints=[self.freeze[arms_only]],
                )
            except mink.NoSolutionFound:
                continue
            finally:
                for limit in clearances:
                    limit.push = True
        return None

    def follow(
        self,
        q_prev: np.ndarray,
        q_body: np.ndarray,
        body_adr: np.ndarray,
        step: Step,
        prev: Mapping[Limb, HoldSpec],
    ) -> np.ndarray:
        """The arms carried along while the body goes from the previous seed ``q_prev`` to
        ``q_body``'s root and ``body_adr`` joints in ``FOLLOW_STAGES`` stages, the hands kept
        on their previous holds under the arms' collision limit of ``prev``: a start of the
        arms that comes out of no collision the body's jump would have put it in (the arms
        keeping their joint values while the torso moves by centimetres end inside the
        stringers or the chest, which a collision limit cannot undo)."""
        hands: dict[Limb, HoldSpec] = {k: v for k, v in prev.items() if k.endswith("hand")}
        limits = self.limits(prev, arms_only=True)
        q = np.array(q_prev)
        for t in np.linspace(0.0, 1.0, FOLLOW_STAGES + 1)[1:]:
            arms = q[self.arm_adr]
            q = _body_at(q_prev, q_body, body_adr, float(t))
            q[self.arm_adr] = arms
            q = self.run(q, step, hands, [({}, FOLLOW_STEPS)], True, q, limits)
        return q

    def run(
        self,
        q_from: np.ndarray,
        step: Step,
        stance: Mapping[Limb, HoldSpec],
        targets: Sequence[tuple[Mapping[str, np.ndarray], int]],
        arms_only: bool,
        nominal: np.ndarray | None,
        limits: Sequence[mink.Limit],
    ) -> np.ndarray:
        """mink from ``q_from`` through ``targets`` (moving limbs' waypoints, steps each), the
        last of them (the holds) under ``limits`` (:meth:`limits` of this stance), the others
        under the configuration limits alone: the waypoints lead the moving limbs around the
        rungs, where a collision limit would wedge a hand under the rung it passes, and the
        last stage pushes whatever they leave in a collision out (:class:`_Clearance`)."""
        cfg = self.cfg
        cfg.update(q_from)
        for k, (moving, steps_here) in enumerate(targets):
            tasks = _tasks(self.model, self.ladder, step, stance, cfg.q, moving, nominal)
            limits_here = limits if k == len(targets) - 1 else [self.config_limit]
            for _ in range(steps_here):
                vel = self._step(tasks, limits_here, arms_only)
                if vel is None:
                    # Stuck (the limits leave no step): this start ends here, and the
                    # caller's measurement judges where it got.
                    return np.array(cfg.q)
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


def _score(quality: SeedQuality) -> tuple[bool, float]:
    """Order of finished seeds: feasible ones first, then by hold error plus penetration."""
    return (not quality.feasible(), quality.hold_error_m + quality.penetration_m)


def _rank(probe: _Probe, ladder: LadderSpec, stance: Mapping[Limb, HoldSpec], q: np.ndarray):
    """Order of an arms-only result among restarts: clean ones (hands within ``HOLD_TOL_M``,
    no arm in a collision) first, then by hand error, then by the arms' penetration."""
    hand = _hand_error_m(probe.model, ladder, stance, q)
    depth = probe.arm_penetration_m(stance, q)
    return (hand > HOLD_TOL_M or depth > PENETRATION_TOL_M, round(hand, 4), depth, hand)


def _perturbed(
    bases: Sequence[np.ndarray],
    arm_adr: np.ndarray,
    arm_range: np.ndarray,
    rng: np.random.Generator,
) -> Iterator[np.ndarray]:
    """Arm starts: the bases in turn with their arm joints moved by up to ``ARM_PERTURB_RAD``,
    within the joint ranges (a start outside them leaves mink's QP with the collision rows no
    step)."""
    for k in itertools.count():
        start = np.array(bases[k % len(bases)])
        start[arm_adr] += rng.uniform(-ARM_PERTURB_RAD, ARM_PERTURB_RAD, len(arm_adr))
        start[arm_adr] = np.clip(start[arm_adr], arm_range[:, 0], arm_range[:, 1])
        yield start


def primitive_seeds(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    steps: Sequence[Step],
    holds: Sequence[Mapping[Limb, HoldSpec]],
    q_start: np.ndarray,
    n_steps: int = MINK_STEPS,
    notes: list[str] | None = None,
) -> np.ndarray:
    """Seed configuration of every step's destination stance.

    Stances with a foot on a rung start from the sagittal pose (:mod:`.sagittal`) whose legs
    clear the rungs: the root, the waist and the legs take it and only the arms move in mink
    (mink moving the legs as well folds them back into the rung above the foot; the planner's
    IK closes the pose's few millimetres at the feet), under a collision limit that keeps the
    arms and hands off the stringers, the other rungs and the body, from a few starts of the
    arms (more where none is clean), keeping the best by hand error, then penetration. Every
    seed is measured (:func:`seed_quality`); one that is itself infeasible is noted
    (:func:`infeasible_note`: appended to ``notes`` and logged at DEBUG).

    Args:
        model: The scene (this robot variant + this ladder).
        ladder: The ladder.
        steps: The primitive instances.
        holds: For each step, every limb's hold at its destination stance.
        q_start: The standing configuration the chain starts from.
        n_steps: mink steps per seed.
        notes: Where the notes on infeasible seeds go (``None``: logged only).

    Returns:
        (len(steps), SEED_ALTERNATIVES, nq) seeds: per step the best measured seed first, then
        the best arms-only result (the sagittal pose's legs kept; the same seed again for a
        stance with both feet on the ground). The planner draws its samples around both:
        the whole-body polish fixes the arms and the hands but may fold the stepping shin into
        the rung above (placeLFoot on 80 deg / 0.25 m: 0.8 mm hand error, shin 20 mm in rung
        1), where the sagittal legs clear it (benchmarks/RESULTS.md, "Destinations").
    """
    model = _mink_model(model)
    chain = _Chain(model, ladder, q_start)
    search = Search(model, ladder, q_start)
    probe = _Probe(model)
    rng = np.random.default_rng(ARM_SEED)
    body_adr = np.array([int(model.joint(j).qposadr[0]) for j in LEG_POSE_JOINTS], dtype=int)
    seeds = []
    q = np.array(q_start)
    prev: Mapping[Limb, HoldSpec] = {}
    for step, stance in zip(steps, holds, strict=True):
        on_rung = any(s.kind == "rung" for limb, s in stance.items() if limb.endswith("foot"))
        targets = _targets(step, stance, prev, ladder, on_rung, n_steps)
        limits = chain.limits(stance, arms_only=on_rung)
        if not on_rung:
            q = chain.run(q, step, stance, targets, False, None, limits)
            alternative = q
        else:
            pose = search.search(stance)
            q_prev = q
            q = np.array(q)
            q[ROOT_QPOS] = pose.qpos[ROOT_QPOS]
            q[body_adr] = pose.qpos[body_adr]
            # The arms carried along from the previous seed, from their previous joint values,
            # the standing arms, and perturbations of the latter two.
            bases = [q, _with_arms(q, q_start, chain.arm_adr)]
            fixed = [chain.follow(q_prev, q, body_adr, step, prev)] if prev else []
            fixed += bases
            perturbed = _perturbed(bases, chain.arm_adr, chain.arm_range, rng)
            best, best_rank = q, None
            for k in range(len(fixed) + ARM_RESTARTS + EXTRA_ARM_RESTARTS):
                if k >= len(fixed) + ARM_RESTARTS and best_rank is not None and not best_rank[0]:
                    break  # the further restarts only run while no result is clean
                start = fixed[k] if k < len(fixed) else next(perturbed)
                result = chain.run(start, step, stance, targets, True, q, limits)
                rank = _rank(probe, ladder, stance, result)
                if best_rank is None or rank < best_rank:
                    best, best_rank = result, rank
            # The whole body, under every collision limit, from there and from the sagittal
            # pose: the torso and the legs may give the arms the room the sagittal pose left
            # them without, and the feet close the pose's few millimetres. The best measured
            # of the three is kept.
            full = chain.limits(stance, False)
            polished = chain.run(best, step, stance, [({}, POLISH_STEPS)], False, best, full)
            whole = chain.run(q, step, stance, [({}, 2 * POLISH_STEPS)], False, q, full)
            q = min((best, polished, whole), key=lambda x: _score(probe.quality(ladder, stance, x)))
            alternative = best
        note = infeasible_note(ladder, step, probe.quality(ladder, stance, q))
        if note is not None:
            log.debug("%s", note)
            if notes is not None:
                notes.append(note)
        seeds.append(np.stack([q, alternative]))
        prev = stance
    return np.stack(seeds)
