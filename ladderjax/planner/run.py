"""Plan many (ladder, variant) problems: build their models and seeds, then run the planner in
``batched`` mode (all problems in lockstep, every sample of a step in one call) or
``sequential`` mode (one sample at a time, problems one after another, as the paper ran it).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from ladderjax.errors import SpecError
from ladderjax.feasibility.check import CheckSettings, make_context
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.grid import compile_grid
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.drivers import run_batched, run_sequential
from ladderjax.planner.engine import Engine
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.ik import make_ik_context
from ladderjax.planner.plan import Plan
from ladderjax.planner.primitives import Step, layout, sequence
from ladderjax.planner.seed_sets import seed_sets
from ladderjax.planner.seed_setup import leg_geometry
from ladderjax.planner.settings import PlannerSettings, Problem
from ladderjax.planner.stages import request, start_stance
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import adopt_statics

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
    share: Engine | None = None,
) -> Setup:
    """Compile and stack the (variant, ladder) scenes, compute the mink seeds per ladder (and
    per leg geometry of the variants).

    Problems are variant-major (``v * len(ladders) + l``), as :func:`compile_grid` stacks them.
    The seed sets come from :func:`ladderjax.planner.seed_sets.seed_sets` (``seed_workers``
    processes, the seed cache ``cache_dir``). ``share``: an engine whose compiled programs the
    setup's engine uses if they fit (:class:`~ladderjax.planner.engine.Engine`'s ``share``:
    the same structure, contexts and batch shapes; other ladders of as many rungs fit).
    """
    t0 = time.perf_counter()
    grid = compile_grid(ladders, variants)
    ctx = make_context(grid.models[0], check_settings)
    ictx = make_ik_context(grid.models[0], ctx)
    stacked = grid.stacked
    if share is not None:  # the shared programs' static metadata, where it is right for ours
        stacked = adopt_statics(stacked, share.stacked) or stacked
    engine = Engine(stacked, ctx, ictx, batch=batch, share=share)
    build_s = time.perf_counter() - t0
    steps = sequence(settings.rungs)
    for ladder in ladders:
        check_reachable(ladder, steps)
    t1 = time.perf_counter()
    sets = seed_sets(ladders, variants, settings.rungs, seed_workers, cache_dir)
    problems = []
    for v, variant in enumerate(variants):
        for li, ladder in enumerate(ladders):
            lane = v * len(ladders) + li
            entry = sets.entries[(li, leg_geometry(variant))]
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


# What each of the engine's programs costs to compile (tracing included), in seconds of one core
# of this project's 2-core Xeon at batch 1 (session 19): retract, check and ik_plain measured;
# ik the separate IK's 68.9 s plus the 5.6 s more that the merged program (``Engine.one_solver``,
# the default: then there is no ``retract``) compiled at batch 16. Warm-up shares deal them out
# longest first, each to the share with the least so far.
WARM_UP_COST_S = {"ik": 75.0, "retract": 68.0, "check": 25.0, "ik_plain": 19.0}


def warm_up_shares(names: Sequence[str], n_parts: int) -> list[list[str]]:
    """The programs ``names`` dealt into ``n_parts`` shares of about equal compile time
    (:data:`WARM_UP_COST_S`, longest first to the lightest share; ties by name order)."""
    shares: list[list[str]] = [[] for _ in range(n_parts)]
    load = [0.0] * n_parts
    for name in sorted(names, key=lambda n: (-WARM_UP_COST_S[n], n)):
        i = min(range(n_parts), key=lambda j: (load[j], j))
        shares[i].append(name)
        load[i] += WARM_UP_COST_S[name]
    return shares


def warm_up(setup: Setup, settings: PlannerSettings, part: int = 0, n_parts: int = 1) -> float:
    """Compile the engine's functions for the settings' IK iteration counts before any
    planner's clock starts (a cutoff bounds planning, not compilation); returns seconds.

    With ``n_parts`` > 1, only share ``part`` of them (:func:`warm_up_shares`): processes
    that each compile one share at once, into JAX's persistent cache, then all load the
    others' instead of each compiling every function.
    """
    p = setup.problems[0]
    start = start_stance(p)
    q = p.q_start[None]
    # Destinations and waypoints keep clearance inside the IK; path projections and repairs do
    # not (ladderjax.planner.interp).
    pairs = (
        (settings.dest_iters, True),
        (settings.project_iters, False),
        (settings.dest_iters, False),
    )
    # The iteration count is an argument of the IK's compiled program, not part of it: one
    # program per name.
    programs: dict[str, Callable[[], object]] = {}
    for iters, clearance in pairs:
        req = request(p, start, (), free_stance(), q, q, iters, "all")
        for name, run in setup.engine.programs(req._replace(clearance=clearance)).items():
            programs.setdefault(name, run)
    t0 = time.perf_counter()
    for name in warm_up_shares(list(programs), n_parts)[part]:
        programs[name]()
    return time.perf_counter() - t0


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
