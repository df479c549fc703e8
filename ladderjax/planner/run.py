"""Plan many (ladder, variant) problems: build their models and seeds, then run the planner in
``batched`` mode (all problems in lockstep, every sample of a step in one call) or
``sequential`` mode (one sample at a time, problems one after another, as the paper ran it).
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np

from ladderjax.batch_models import compile_grid
from ladderjax.feasibility.check import CheckSettings, make_context
from ladderjax.feasibility.holds import Limb, sole_poses
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner import seed_cache
from ladderjax.planner.descent import (
    PlannerSettings,
    Problem,
    plan_problem,
    request,
    start_stance,
)
from ladderjax.planner.engine import Engine, run_batched, run_sequential
from ladderjax.planner.holdspec import HoldSpec, free_stance
from ladderjax.planner.ik import make_ik_context
from ladderjax.planner.plan import Plan
from ladderjax.planner.primitives import Step, layout, sequence
from ladderjax.planner.seeds import primitive_seeds
from ladderjax.robot.keyframe import standing_qpos
from ladderjax.robot.names import Side
from ladderjax.scene import scene_spec
from ladderjax.variants.apply import apply_variant
from ladderjax.variants.hardware import HardwareVariant

log = logging.getLogger(__name__)
Mode = Literal["batched", "sequential"]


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


def check_reachable(ladder: LadderSpec, steps: Sequence[Step]) -> None:
    """Raise ``ValueError`` if a step's seed hold is beyond the ladder's top rung."""
    lay = layout(ladder)
    for step in steps:
        for limb, spec in step.primitive.target(lay, step.cycle).items():
            if spec.kind == "rung" and spec.rung >= ladder.n_rungs:
                raise ValueError(
                    f"rungs: {step.primitive.name} (cycle {step.cycle}) needs rung {spec.rung} "
                    f"for {limb}, the ladder has {ladder.n_rungs}; climb fewer rungs"
                )


# Below this many seed sets, spawning worker processes costs more than it saves.
PARALLEL_SEEDS_MIN = 4

LegGeometry = tuple[float, float]


def leg_geometry(variant: HardwareVariant) -> LegGeometry:
    """What of a variant the seeds depend on: its leg pitch ranges and its shins."""
    return (variant.leg_pitch_extra_deg, variant.shin_thickness_delta_m)


def _seed_job(job: tuple[LadderSpec, LegGeometry, int]) -> tuple:
    """Start, stance sequence, seeds and standing configuration of one ladder for robots of
    one leg geometry (a process pool's unit of work)."""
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
    seeds = primitive_seeds(model, ladder, steps, holds, q_stand)
    return start, holds, seeds, q_stand


@dataclass(frozen=True, eq=False)
class Setup:
    """Everything the planner needs for a set of problems (built by :func:`build_setup`)."""

    problems: tuple[Problem, ...]
    engine: Engine
    build_s: float
    seeds_s: float


def build_setup(
    ladders: Sequence[LadderSpec],
    variants: Sequence[HardwareVariant],
    settings: PlannerSettings,
    batch: int = 64,
    check_settings: CheckSettings | None = None,
    seed_workers: int | None = None,
    cache_dir: Path | Literal["default"] | None = "default",
) -> Setup:
    """Compile and stack the (variant, ladder) scenes, compute the mink seeds per ladder (and
    per leg geometry of the variants).

    Problems are variant-major (``v * len(ladders) + l``), as :func:`compile_grid` stacks them.
    The seed sets are computed in ``seed_workers`` processes (default: one per CPU core) when
    there are at least ``PARALLEL_SEEDS_MIN`` of them, and kept in the seed cache
    ``cache_dir`` (:mod:`ladderjax.planner.seed_cache`; ``"default"``: its default folder,
    ``None``: no cache), from which later setups of the same code take them.
    """
    t0 = time.perf_counter()
    grid = compile_grid(ladders, variants)
    ctx = make_context(grid.models[0], check_settings)
    engine = Engine(grid.stacked, ctx, make_ik_context(grid.models[0], ctx), batch=batch)
    build_s = time.perf_counter() - t0
    steps = sequence(settings.rungs)
    for ladder in ladders:
        check_reachable(ladder, steps)
    t1 = time.perf_counter()
    # Seeds per ladder and leg geometry: variants that change neither the leg pitch ranges nor
    # the shins share the stock robot's seeds (their own IK and checks adapt them); the others
    # get their own, since the legs' clearance to the rungs decides the foot holds' poses.
    keys = sorted({(li, leg_geometry(v)) for v in variants for li in range(len(ladders))})
    jobs = [(ladders[li], legs, settings.rungs) for li, legs in keys]
    folder = seed_cache.default_dir() if cache_dir == "default" else cache_dir
    entries = [seed_cache.entry_key(*job) for job in jobs]
    results: list[tuple | None] = [seed_cache.load(folder, e) for e in entries]
    todo = [i for i, r in enumerate(results) if r is None]
    if folder is not None:
        log.info("seeds: %d of %d from the cache in %s", len(jobs) - len(todo), len(jobs), folder)
    workers = min(len(todo), os.cpu_count() or 1) if seed_workers is None else seed_workers
    if workers > 1 and len(todo) >= PARALLEL_SEEDS_MIN:
        # Separate processes (spawned: the parent may hold JAX's threads), one seed set each;
        # each is cached as it finishes, so a killed setup keeps what it finished.
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = {pool.submit(_seed_job, jobs[i]): i for i in todo}
            for future in as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                seed_cache.store(folder, entries[i], results[i])
    else:
        for i in todo:
            results[i] = _seed_job(jobs[i])
            seed_cache.store(folder, entries[i], results[i])
    cache = dict(zip(keys, results, strict=True))
    problems = []
    for v, variant in enumerate(variants):
        for li, ladder in enumerate(ladders):
            lane = v * len(ladders) + li
            entry = cache[(li, leg_geometry(variant))]
            assert entry is not None  # every job was loaded or computed above
            start, holds, seeds, q_stand = entry
            problems.append(
                Problem(
                    ladder, variant, lane, grid.models[lane], steps, holds, start, seeds, q_stand
                )
            )
    seeds_s = time.perf_counter() - t1
    return Setup(tuple(problems), engine, build_s, seeds_s)


def warm_up(setup: Setup, settings: PlannerSettings) -> float:
    """Compile the engine's functions for the settings' IK iteration counts before any
    planner's clock starts (a cutoff bounds planning, not compilation); returns seconds."""
    p = setup.problems[0]
    start = start_stance(p)
    q = p.q_start[None]
    seconds = 0.0
    for iters in sorted({settings.dest_iters, settings.project_iters}):
        req = request(p, start, (), free_stance(), q, q, iters, "all")
        seconds += setup.engine.warm_up(req)
    return seconds


def plan_all(
    setup: Setup,
    settings: PlannerSettings,
    mode: Mode = "batched",
    progress: Callable[[str], None] | None = None,
) -> list[Plan]:
    """Plan every problem of ``setup``.

    Args:
        setup: Problems and engine (:func:`build_setup`).
        settings: Planner settings (seed, samples, cutoff, rungs).
        mode: ``"batched"`` or ``"sequential"``.
        progress: Called with a short status line when a problem finishes.

    Returns:
        One plan per problem, in the setup's order.
    """
    ctx = setup.engine.ctx
    warm_up(setup, settings)
    planners = [plan_problem(p, ctx, settings, mode) for p in setup.problems]
    run = run_batched if mode == "batched" else run_sequential
    plans = run(setup.engine, planners)
    out: list[Plan] = []
    for p, plan in zip(setup.problems, plans, strict=True):
        assert isinstance(plan, Plan)
        out.append(plan)
        line = f"{p.variant.name} {p.ladder.label}: {plan.n_planned}/{len(p.steps)} planned"
        log.info(line)
        if progress is not None:
            progress(line)
    return out
