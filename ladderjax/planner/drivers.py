"""Drivers of planner coroutines (:data:`~ladderjax.planner.protocol.Planner`): who evaluates
their requests, and when.

:func:`run_batched` merges the requests of every live problem into one engine evaluation per
round; :func:`run_sequential` evaluates one sample at a time and stops a request early as soon
as its outcome is decided (the first feasible sample of an ``"any"`` request, the first
infeasible one of an ``"all"`` request), as the paper's planner ran.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ladderjax.planner.engine import Engine
from ladderjax.planner.protocol import (
    Planner,
    Request,
    Response,
    also_tuple,
    concat,
    empty_response,
    take,
)


def evaluate_sequential(engine: Engine, req: Request) -> Response:
    """One sample at a time, stopping once the request's outcome is decided."""
    out = empty_response(req.q_init, engine.ctx.act_dof.size)
    for i in range(req.lane.shape[0]):
        r = engine.evaluate(take(req, slice(i, i + 1)))
        for field, value in zip(out, r, strict=True):
            field[i] = value[0]
        if (req.mode == "any" and r.feasible[0]) or (req.mode == "all" and not r.feasible[0]):
            break
    return out


def run_batched(engine: Engine, planners: Sequence[Planner]) -> list[object]:
    """Drive planners in lockstep: each round, one evaluation of every live planner's request.

    Returns:
        Each planner's return value (its ``StopIteration`` value).
    """
    results: list[object] = [None] * len(planners)
    pending: dict[int, Request] = {}
    for i, p in enumerate(planners):
        try:
            pending[i] = next(p)
        except StopIteration as stop:
            results[i] = stop.value
    while pending:
        ids = list(pending)
        reqs = [pending[i] for i in ids]
        # Requests of different iteration counts, flags or posture scales are evaluated apart.
        groups: dict[tuple, list[int]] = {}
        for j, r in enumerate(reqs):
            groups.setdefault(
                (
                    r.iters,
                    r.retract,
                    r.clearance,
                    len(also_tuple(r.also)),
                    r.posture_scale,
                    r.com_scale,
                ),
                [],
            ).append(j)
        responses: list[Response | None] = [None] * len(reqs)
        for members in groups.values():
            merged = concat([reqs[j] for j in members])
            resp = engine.evaluate(merged)
            s = 0
            for j in members:
                k = reqs[j].lane.shape[0]
                responses[j] = Response(*(np.asarray(f)[s : s + k] for f in resp))
                s += k
        for i, resp in zip(ids, responses, strict=True):
            assert resp is not None
            try:
                pending[i] = planners[i].send(resp)
            except StopIteration as stop:
                results[i] = stop.value
                del pending[i]
    return results


def run_sequential(engine: Engine, planners: Sequence[Planner]) -> list[object]:
    """Drive planners one after another, one sample at a time."""
    results: list[object] = []
    for p in planners:
        try:
            req = next(p)
            while True:
                req = p.send(evaluate_sequential(engine, req))
        except StopIteration as stop:
            results.append(stop.value)
    return results
