"""Randomized sequential descent over the primitives (method.md, "Planner"), as a coroutine.

:func:`plan_problem` is a generator: it yields :class:`~ladderjax.planner.protocol.Request`
batches and receives their responses, so a runner decides how they are evaluated (all samples
of a step in one call, many problems in lockstep; or one sample at a time). For each primitive
instance, in order:

1. *lift*: the start configuration must be feasible with the moving limbs touching but unloaded
   (the robot balances on the other holds);
2. *destination*: n samples (hold moved along its rung, configuration perturbed around the mink
   seed; both radii grow with the sample index, so sample 0 is the seed itself) go through IK
   onto the new stance, retraction and the check at the new stance, at the landing stance
   (moving limbs touching, unloaded) and at the next primitive's lift stance (its limbs
   touching, unloaded: it starts from here); the feasible one closest to the seed wins;
3. *waypoints*: the moving limbs' lift-off and approach points (offsets of the old and new holds
   that clear the rungs), n samples each by IK at the support stance with the limb drawn to the
   waypoint; the feasible one closest to its prior wins;
4. *path*: contact-space recursive interpolation between the knots (start, waypoints,
   destination): joint-space midpoints projected back onto the supporting contacts by IK,
   recursively, until neighbours are closer than ``eps_rad``; every configuration is checked at
   its segment's stance.

Where the waypoints or the path to a destination fail, the step first tries its next feasible
destination samples (``PlannerSettings.dest_alternatives``; 1 is the paper's rule); any other
failure restarts the sequence from the top (the paper's rule) with fresh random draws, until
every primitive is planned, the work budget (``max_attempts``) is spent or the optional
wall-clock cutoff passes; the longest sequence found is kept, with what blocked it. The cutoff
is checked before every request a primitive makes (not only between primitives), so a problem
stops within one evaluation of it however long its primitives take: on a slow or shared CPU a
single primitive (50 samples per inner step, interpolation with repairs) can otherwise run for
minutes past it.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Generator
from typing import TypeVar

from ladderjax.feasibility.check import CheckContext
from ladderjax.feasibility.holds import Stance
from ladderjax.planner.assemble import assemble_plan
from ladderjax.planner.plan import Plan
from ladderjax.planner.protocol import (
    Request,
    Response,
)
from ladderjax.planner.settings import PlannerSettings, Problem, problem_rng
from ladderjax.planner.stages import Failure, Piece, plan_primitive, start_stance

_R = TypeVar("_R")


def _cutoff() -> Failure:
    return Failure("cutoff", Counter(), "", "time limit")


def _before(
    deadline_s: float, gen: Generator[Request, Response, _R]
) -> Generator[Request, Response, _R]:
    """Drive ``gen``, raising the cutoff failure instead of making a request after
    ``deadline_s`` (``time.perf_counter`` seconds); returns what ``gen`` returns."""
    try:
        req = next(gen)
        while True:
            if time.perf_counter() > deadline_s:
                gen.close()
                raise _cutoff()
            req = gen.send((yield req))
    except StopIteration as stop:
        return stop.value


def plan_problem(
    problem: Problem, ctx: CheckContext, settings: PlannerSettings, mode: str = "batched"
) -> Generator[Request, Response, Plan]:
    """Plan one problem (module docstring); yields requests, returns the :class:`Plan`."""
    t0 = time.perf_counter()
    limit = settings.time_limit_s
    deadline = float("inf") if limit is None else t0 + limit
    rng = problem_rng(problem, settings.seed)
    n_steps = len(problem.steps)
    best: tuple[int, list[Piece], list[Stance], list[str], Failure | None] | None = None
    attempts = 0
    start = start_stance(problem)
    while attempts < settings.max_attempts:
        attempts += 1
        q_cur, cur = problem.q_start, dict(problem.start_holds)
        stances, names = [start], ["start"]
        pieces: list[Piece] = []
        failure = None
        for i in range(n_steps):
            if time.perf_counter() > deadline:
                failure = _cutoff()
                break
            try:
                q_cur, cur, piece = yield from _before(
                    deadline,
                    plan_primitive(problem, ctx, i, q_cur, cur, rng, settings, stances, names),
                )
            except Failure as f:
                failure = f
                break
            pieces.append(piece)
        if best is None or len(pieces) > best[0]:
            best = (len(pieces), pieces, stances, names, failure)
        if failure is None or time.perf_counter() > deadline:
            break
    assert best is not None
    n_done, pieces, stances, names, failure = best
    return assemble_plan(
        problem,
        settings,
        mode,
        n_done,
        pieces,
        stances,
        names,
        failure,
        attempts,
        time.perf_counter() - t0,
    )
