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

from ladderjax.errors import SpecError
from ladderjax.feasibility.check import CheckSettings, make_context
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.grid import compile_grid
from ladderjax.planner import seed_cache
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.drivers import run_batched, run_sequential
from ladderjax.planner.engine import Engine
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.ik import make_ik_context
from ladderjax.planner.plan import Plan
from ladderjax.planner.primitives import Step, layout, sequence
from ladderjax.planner.seed_setup import SeedSet, leg_geometry, seed_job
from ladderjax.planner.settings import PlannerSettings, Problem
from ladderjax.planner.stages import request, start_stance
from ladderjax.variants.hardware import HardwareVariant

log = logging.getLogger(__name__)
Mode = Literal["batched", "sequential"]


def check_reachable(ladder: LadderSpec, steps: Sequence[Step]) -> None:
    """Raise :class:`SpecError` if a step's seed hold is beyond the ladder's top rung."""
    lay = layout(ladder)
    for step in steps:
        for limb, spec in step.primitive.target(lay, step.cycle).items():
            if spec.kind == "rung" and spec.rung >= ladder.n_rungs:
                raise SpecError(
                    f"rungs: {step.primitive.name} (cycle {step.cycle}) needs rung {spec.rung} "
                    f"for {limb}, the ladder has {ladder.n_rungs}; climb fewer rungs"
                )


# Below this many seed sets, spawning worker processes costs more than it saves.
PARALLEL_SEEDS_MIN = 4


@dataclass(frozen=True, eq=False)
class Setup:
    """Everything the planner needs for a set of problems (built by :func:`build_setup`)."""

    problems: tuple[Problem, ...]
    engine: Engine
    build_s: float
    seeds_s: float


def _keep(folder: Path | None, key: str, entry: SeedSet) -> None:
    """Cache a computed seed set and log its infeasible seeds in the cache's log."""
    seed_cache.store(folder, key, entry)
    seed_cache.append_log(folder, entry.infeasible)


def _report_infeasible(
    results: Sequence[SeedSet | None], computed: Sequence[int], folder: Path | None, seconds: float
) -> None:
    """One log line on the setup's seed sets and their seeds that are themselves infeasible
    (the planner's IK starts from them and repairs or rejects them)."""
    sets = [r for r in results if r is not None]
    n_seeds = sum(len(r.seeds) for r in sets)
    notes = [n for r in sets for n in r.infeasible]
    where = None if folder is None else folder / seed_cache.LOG_NAME
    listed = f"; each listed in {where}" if where is not None and notes else ""
    log.info(
        "seeds: %d seed set(s), %d computed in %.0f s; %d of %d seeds are themselves "
        "infeasible (the planner's IK repairs or rejects them)%s",
        len(sets),
        len(computed),
        seconds,
        len(notes),
        n_seeds,
        listed,
    )
    for note in notes[:3] if where is None else []:
        log.info("  %s", note)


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
    results: list[SeedSet | None] = [seed_cache.load(folder, e) for e in entries]
    todo = [i for i, r in enumerate(results) if r is None]
    if folder is not None:
        log.info("seeds: %d of %d from the cache in %s", len(jobs) - len(todo), len(jobs), folder)
    workers = min(len(todo), os.cpu_count() or 1) if seed_workers is None else seed_workers
    if workers > 1 and len(todo) >= PARALLEL_SEEDS_MIN:
        # Separate processes (spawned: the parent may hold JAX's threads), one seed set each;
        # each is cached as it finishes, so a killed setup keeps what it finished.
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = {pool.submit(seed_job, jobs[i]): i for i in todo}
            for future in as_completed(futures):
                i = futures[future]
                results[i] = entry = future.result()
                _keep(folder, entries[i], entry)
    else:
        for i in todo:
            results[i] = entry = seed_job(jobs[i])
            _keep(folder, entries[i], entry)
    _report_infeasible(results, todo, folder, time.perf_counter() - t1)
    cache = dict(zip(keys, results, strict=True))
    problems = []
    for v, variant in enumerate(variants):
        for li, ladder in enumerate(ladders):
            lane = v * len(ladders) + li
            entry = cache[(li, leg_geometry(variant))]
            assert entry is not None  # every job was loaded or computed above
            problems.append(
                Problem(
                    ladder,
                    variant,
                    lane,
                    grid.models[lane],
                    steps,
                    entry.holds,
                    entry.start,
                    entry.seeds,
                    entry.q_stand,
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
    # Destinations and waypoints keep clearance inside the IK; path projections and repairs do
    # not (ladderjax.planner.interp).
    pairs = (
        (settings.dest_iters, True),
        (settings.project_iters, False),
        (settings.dest_iters, False),
    )
    for iters, clearance in pairs:
        req = request(p, start, (), free_stance(), q, q, iters, "all")
        seconds += setup.engine.warm_up(req._replace(clearance=clearance))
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
