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
from concurrent.futures import ThreadPoolExecutor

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
        return self.step_done()

    def step_done(self) -> list[tuple[Hashable, object]]:
        """The planners that finished since the last call, with their return values."""
        done, self._done = self._done, []
        return done

    def _round(self) -> None:
        self.advance(*self.evaluate())

    def evaluate(self) -> tuple[list[Hashable], list[Response]]:
        """Every live planner's pending request evaluated (one round), not yet sent to the
        planners (:meth:`advance` does)."""
        ids = list(self._pending)
        reqs = [self._pending[i] for i in ids]
        self.rounds += 1
        self.requests += len(reqs)
        return ids, self.engine.evaluate_many(reqs)

    def advance(self, ids: Sequence[Hashable], responses: Sequence[Response]) -> None:
        """Send the planners ``ids`` their responses (of :meth:`evaluate`): each yields its
        next request or finishes (a planner dropped since its evaluation is skipped)."""
        for i, resp in zip(ids, responses, strict=True):
            if i not in self._planners:
                continue
            try:
                self._pending[i] = self._planners[i].send(resp)
            except StopIteration as stop:
                self._done.append((i, stop.value))
                del self._pending[i], self._planners[i]

    def __contains__(self, key: object) -> bool:
        return key in self._planners


class Overlapped:
    """:class:`Lockstep`'s interface, the host's work overlapping the engine's: the planners
    are dealt into two groups (a new one joins the smaller) whose rounds alternate, and while
    the engine evaluates one group's requests in a worker thread (the device's work, and
    waiting for it, release the GIL), this thread advances the other group's planners with
    their last responses (the planners' Python, which the engine otherwise waits for between
    rounds: on one H100 the host was 60 % of a sweep's planning, benchmarks/RESULTS.md,
    session 27).

    Each planner sees the same requests and responses as under :class:`Lockstep` (every
    sample is evaluated on its own), so its result is the same; only who shares a round
    changes. The planners run in this thread only, the engine in the worker only (one
    evaluation at a time). ``rounds`` and ``requests`` count the evaluations of either group.
    """

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._groups = (Lockstep(engine), Lockstep(engine))
        # Per group: its last evaluation, not yet sent to its planners.
        self._answered: list[tuple[list[Hashable], list[Response]] | None] = [None, None]
        self._turn = 0  # the group the next step evaluates
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="ladderjax-engine")

    @property
    def live(self) -> int:
        """Planners still running."""
        return sum(g.live for g in self._groups)

    @property
    def rounds(self) -> int:
        return sum(g.rounds for g in self._groups)

    @property
    def requests(self) -> int:
        return sum(g.requests for g in self._groups)

    def add(self, key: Hashable, planner: Planner) -> None:
        """Start ``planner`` under ``key`` (a new key) in the smaller group."""
        if any(key in g for g in self._groups):
            raise KeyError(f"planner {key!r} is already running")
        smaller = min((0, 1), key=lambda j: self._groups[j].live)
        self._groups[smaller].add(key, planner)

    def drop(self, key: Hashable) -> None:
        """Stop the planner of ``key`` (its work, and any answer waiting for it, is lost)."""
        for j, g in enumerate(self._groups):
            g.drop(key)
            answered = self._answered[j]
            if answered is not None and key in answered[0]:
                keep = [n for n, i in enumerate(answered[0]) if i != key]
                self._answered[j] = ([answered[0][n] for n in keep], [answered[1][n] for n in keep])

    def step(self) -> list[tuple[Hashable, object]]:
        """One group's round on the engine (in the worker) while the other group's planners
        take their answers (here); the planners that finished since the last step. An error of
        the engine (out of memory) raises here, after the other group advanced; the failed
        group's requests stay pending."""
        a, b = self._turn, 1 - self._turn
        future = self._pool.submit(self._groups[a].evaluate) if self._groups[a].live else None
        try:
            answered, self._answered[b] = self._answered[b], None
            if answered is not None:
                self._groups[b].advance(*answered)
        finally:
            if future is not None:
                self._answered[a] = future.result()
        self._turn = b
        return [*self._groups[0].step_done(), *self._groups[1].step_done()]

    def close(self) -> None:
        """Stop the worker thread."""
        self._pool.shutdown(wait=True)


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
