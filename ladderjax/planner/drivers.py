"""Drivers of planner coroutines (:data:`~ladderjax.planner.protocol.Planner`): who evaluates
their requests, and when.

:func:`run_batched` merges the requests of every live problem into one engine evaluation per
round (:class:`Lockstep`, which a sweep also refills with new problems as others finish);
:func:`run_sequential` evaluates one sample at a time and stops a request early as soon
as its outcome is decided (the first feasible sample of an ``"any"`` request, the first
infeasible one of an ``"all"`` request), as the paper's planner ran.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

from ladderjax.planner.engine import Engine
from ladderjax.planner.protocol import (
    Planner,
    Request,
    Response,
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


class Lockstep:
    """Drives planner coroutines in rounds: each round evaluates every live planner's request
    together (:meth:`Engine.evaluate_many`: stage by stage, requests sharing padded batches
    where their programs and static arguments agree). Planners may join between rounds
    (continuous batching: a sweep refills the rounds with new problems as others finish); a
    planner's results do not depend on who shares its rounds, since every sample is evaluated
    on its own (``jax.vmap``, fixed padded batches).
    """

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._planners: dict[Hashable, Planner] = {}
        self._pending: dict[Hashable, Request] = {}
        self._done: list[tuple[Hashable, object]] = []
        self.rounds = 0  # rounds stepped
        self.requests = 0  # requests evaluated (a round evaluates every live planner's)

    @property
    def live(self) -> int:
        """Planners still running."""
        return len(self._pending)

    def add(self, key: Hashable, planner: Planner) -> None:
        """Start ``planner`` under ``key`` (a new key); it takes part from the next round."""
        if key in self._planners:
            raise KeyError(f"planner {key!r} is already running")
        try:
            self._pending[key] = next(planner)
            self._planners[key] = planner
        except StopIteration as stop:
            self._done.append((key, stop.value))

    def drop(self, key: Hashable) -> None:
        """Stop the planner of ``key`` (its work is lost)."""
        self._pending.pop(key, None)
        planner = self._planners.pop(key, None)
        if planner is not None:
            planner.close()

    def step(self) -> list[tuple[Hashable, object]]:
        """One round (none when no planner is live); the planners that finished since the last
        step, with their return values, in the order they finished."""
        if self._pending:
            self._round()
        done, self._done = self._done, []
        return done

    def _round(self) -> None:
        ids = list(self._pending)
        reqs = [self._pending[i] for i in ids]
        self.rounds += 1
        self.requests += len(reqs)
        responses = self.engine.evaluate_many(reqs)
        for i, resp in zip(ids, responses, strict=True):
            try:
                self._pending[i] = self._planners[i].send(resp)
            except StopIteration as stop:
                self._done.append((i, stop.value))
                del self._pending[i], self._planners[i]


def run_batched(engine: Engine, planners: Sequence[Planner]) -> list[object]:
    """Drive planners in lockstep (:class:`Lockstep`) until every one has finished.

    Returns:
        Each planner's return value (its ``StopIteration`` value).
    """
    driver = Lockstep(engine)
    for i, p in enumerate(planners):
        driver.add(i, p)
    results: dict[Hashable, object] = {}
    while True:
        results.update(driver.step())
        if not driver.live:
            return [results[i] for i in range(len(planners))]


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
