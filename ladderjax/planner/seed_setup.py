"""What a seed set is computed from, and the job that computes one (a worker process's unit).

A seed set of one ladder for robots of one leg geometry: the start pose (standing before the
ladder with the hands ready), the feet's start holds, every step's destination holds and the
mink seeds of every destination stance (:func:`ladderjax.planner.seeds.primitive_seeds`). The
seed cache (:mod:`ladderjax.planner.seed_cache`) keys its entries on the code this module
imports, and on nothing else of the package, so an edit of the planner's IK or descent keeps
the cached seeds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import mujoco
import numpy as np

from ladderjax.feasibility.holds import Limb, sole_poses
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.primitives import Step, layout, sequence
from ladderjax.planner.seeds import primitive_seeds
from ladderjax.robot.keyframe import standing_qpos
from ladderjax.robot.names import Side
from ladderjax.variants.apply import apply_variant
from ladderjax.variants.hardware import HardwareVariant

# Our choices: where the robot stands when it starts (it has walked up to the ladder; walking is
# not planned). The sole centres go HAND_REACH_M behind the mounting rung, so the arms reach it
# without leaning, kept within [START_GAP_MIN_M, START_GAP_MAX_M] behind rung 0's front so that
# a foot can step onto rung 0 with the knee clear of rung 1.
HAND_REACH_M = 0.42
START_GAP_MIN_M = 0.12
START_GAP_MAX_M = 0.25
# It comes with its hands ready: upper arms down, elbows flexed 80 deg, forearms turned in by
# the shoulder yaw, so the hands are in front of the chest at the hold's lateral position, about
# 0.19 m behind and 0.05 m below a hold at 0.85 m, inside the stringers (from arms hanging at its
# sides, the hands would swing through the stringers on the way up).
READY_ARMS_RAD = {"LSY": -0.3, "RSY": 0.3, "LEP": -1.4, "REP": -1.4}
# Where the ready hands would come within this of the ladder (a vertical ladder's rung plane
# lies only ~0.23 m ahead of the soles), the arms are lowered toward hanging in steps.
READY_CLEARANCE_M = 0.03
READY_BLEND_STEPS = (1.0, 0.75, 0.5, 0.25, 0.0)


def _ladder_clearance_m(model: mujoco.MjModel, q: np.ndarray) -> float:
    """Smallest distance of the robot's arm and hand geoms to the ladder (capped at 0.1 m)."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    ladder = [g for g in range(model.ngeom) if (model.geom(g).name or "").startswith("ladder_")]
    arm_bodies: set[int] = set()
    for side in "LR":
        arm_bodies |= subtree_bodies(model, model.joint(f"{side}SP").bodyid[0])
    arms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in arm_bodies]
    best = 0.1
    for a in arms:
        for g in ladder:
            best = min(best, mujoco.mj_geomDistance(model, data, a, g, 0.1, None))
    return best


def start_qpos(model: mujoco.MjModel, ladder: LadderSpec) -> np.ndarray:
    """The standing keyframe with the hands ready, moved along x to the start (see
    ``HAND_REACH_M`` and ``READY_ARMS_RAD``)."""
    q = standing_qpos(model)
    sole_x = np.mean([x for x, _, _ in sole_poses(model, q).values()])
    points = rung_points(ladder)
    front_x = points.front_m[0, 0]
    hand_x = points.top_m[layout(ladder).hand_rung, 0]
    target_x = np.clip(hand_x - HAND_REACH_M, front_x - START_GAP_MAX_M, front_x - START_GAP_MIN_M)
    q[0] += target_x - sole_x
    for blend in READY_BLEND_STEPS:
        ready = q.copy()
        for name, value in READY_ARMS_RAD.items():
            ready[model.joint(name).qposadr[0]] = blend * value
        if blend == 0.0 or _ladder_clearance_m(model, ready) >= READY_CLEARANCE_M:
            return ready
    return q


def start_holds(model: mujoco.MjModel, q_stand: np.ndarray) -> dict[Limb, HoldSpec]:
    """Both feet flat on the ground where the standing configuration puts them."""
    poses = sole_poses(model, q_stand)
    feet: tuple[tuple[Side, Limb], ...] = (("L", "left_foot"), ("R", "right_foot"))
    return {
        limb: HoldSpec("ground", x_m=poses[side][0], y_m=poses[side][1], yaw_rad=poses[side][2])
        for side, limb in feet
    }


def stance_sequence(
    ladder: LadderSpec, steps: Sequence[Step], start: dict[Limb, HoldSpec]
) -> tuple[dict[Limb, HoldSpec], ...]:
    """Every step's destination holds (seed holds of the moved limbs, the rest unchanged)."""
    lay = layout(ladder)
    cur = dict(start)
    out = []
    for step in steps:
        cur = cur | dict(step.primitive.target(lay, step.cycle))
        out.append(dict(cur))
    return tuple(out)


LegGeometry = tuple[float, float]


def leg_geometry(variant: HardwareVariant) -> LegGeometry:
    """What of a variant the seeds depend on: its leg pitch ranges and its shins."""
    return (variant.leg_pitch_extra_deg, variant.shin_thickness_delta_m)


class SeedSet(NamedTuple):
    """One ladder's seeds for robots of one leg geometry (a seed cache entry).

    Attributes:
        start: The feet's start holds.
        holds: Every step's destination stance (each limb's hold).
        seeds: (steps, alternatives, nq) mink seeds of the destination stances.
        q_stand: (nq,) the start pose.
        infeasible: One line per seed that is itself infeasible
            (:func:`ladderjax.planner.seeds.infeasible_note`).
    """

    start: Mapping[Limb, HoldSpec]
    holds: tuple[Mapping[Limb, HoldSpec], ...]
    seeds: np.ndarray
    q_stand: np.ndarray
    infeasible: tuple[str, ...]


def legs_label(legs: LegGeometry) -> str:
    """``legs``, as the infeasible-seed notes name it."""
    return f"legs (pitch {legs[0]:+g} deg, shin {legs[1] * 100:+g} cm)"


def seed_job(job: tuple[LadderSpec, LegGeometry, int]) -> SeedSet:
    """The seed set of one ladder for robots of one leg geometry (a process pool's unit of
    work)."""
    ladder, (pitch_deg, shin_m), rungs = job
    spec = scene_spec(ladder).spec
    if (pitch_deg, shin_m) != (0.0, 0.0):
        legs = HardwareVariant(
            name="legs", leg_pitch_extra_deg=pitch_deg, shin_thickness_delta_m=shin_m
        )
        spec = apply_variant(spec, legs)
    model = spec.compile()
    steps = sequence(rungs)
    q_stand = start_qpos(model, ladder)
    start = start_holds(model, q_stand)
    holds = stance_sequence(ladder, steps, start)
    notes: list[str] = []
    seeds = primitive_seeds(model, ladder, steps, holds, q_stand, notes=notes)
    label = legs_label((pitch_deg, shin_m))
    return SeedSet(start, holds, seeds, q_stand, tuple(f"{label}: {n}" for n in notes))
