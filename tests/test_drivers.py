"""The planner drivers (ladderjax.planner.drivers) with a fake engine: lockstep rounds, planners
joining between rounds (continuous batching), dropping one, and the sequential driver's early
stop. The fake engine answers each sample from that sample alone, as the real one does, so a
planner's result must not depend on who shares its rounds."""

from __future__ import annotations

import threading
from types import SimpleNamespace
from typing import cast

import numpy as np
import pytest

from ladderjax.feasibility.holds import stack_stances
from ladderjax.planner.drivers import Lockstep, Overlapped, run_batched, run_sequential
from ladderjax.planner.engine import Engine
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.protocol import N_CONTACT_SLOTS, Request, Response

NQ = 5


class FakeEngine:
    """q -> 2 q; feasible where q[0] > 0; records each evaluation's size and iteration count
    (``evaluate_many``, as the real engine's IK stage: one per iteration count of a round)."""

    def __init__(self) -> None:
        self.calls: list[tuple[int, int]] = []
        self.ctx = SimpleNamespace(act_dof=np.zeros(3))

    def evaluate(self, req: Request) -> Response:
        k = req.q_init.shape[0]
        self.calls.append((k, req.iters))
        feasible = req.q_init[:, 0] > 0
        return Response(
            q=2.0 * req.q_init,
            feasible=feasible,
            reason=np.where(feasible, 0, 3),
            worst=np.full(k, -1),
            margin=req.q_init[:, 1].copy(),
            forces_n=np.zeros((k, N_CONTACT_SLOTS, 3)),
            torques_nm=np.zeros((k, 3)),
            evaluated=np.ones(k, dtype=bool),
            failed_stance=np.where(feasible, -1, 0),
        )

    def evaluate_many(self, reqs: list[Request]) -> list[Response]:
        by_iters: dict[int, int] = {}
        for r in reqs:
            by_iters[r.iters] = by_iters.get(r.iters, 0) + r.q_init.shape[0]
        self.calls += [(k, iters) for iters, k in by_iters.items()]
        n = len(self.calls)
        out = [self.evaluate(r) for r in reqs]
        del self.calls[n:]  # the per-request calls above are not evaluations of their own
        return out


def real(engine: FakeEngine) -> Engine:
    """The fake as the drivers' engine type (it has the one method they call)."""
    return cast(Engine, engine)


def request(q: np.ndarray, iters: int, mode: str = "any") -> Request:
    k = q.shape[0]
    stance = stack_stances([free_stance()] * k)
    return Request(
        lane=np.zeros(k, dtype=np.int32),
        stance=stance,
        also=None,
        goal=stance,
        q_init=q,
        q_prior=q,
        iters=iters,
        mode=mode,  # type: ignore[arg-type]
    )


def planner(seed: int, rounds: int, k: int = 3):
    """Asks ``rounds`` requests of ``k`` samples (its own random stream, alternating iteration
    counts), each depending on the previous answer; returns what it saw."""
    rng = np.random.default_rng(seed)
    seen = []
    shift = 0.0
    for r in range(rounds):
        q = rng.normal(size=(k, NQ)) + shift
        resp = yield request(q, iters=1 + r % 2)
        seen.append((resp.q.copy(), resp.feasible.copy(), resp.margin.copy()))
        shift = float(resp.q[:, 0].mean())
    return seen


def alone(seed: int, rounds: int) -> list:
    (result,) = run_batched(real(FakeEngine()), [planner(seed, rounds)])
    return result  # type: ignore[return-value]


def same(a: list, b: list) -> bool:
    return len(a) == len(b) and all(
        all(np.array_equal(x, y) for x, y in zip(sa, sb, strict=True))
        for sa, sb in zip(a, b, strict=True)
    )


def test_lockstep_results_do_not_depend_on_who_shares_the_rounds() -> None:
    engine = FakeEngine()
    results = run_batched(
        real(engine), [planner(s, r) for s, r in ((0, 3), (1, 5), (2, 1), (3, 0))]
    )
    for (s, r), res in zip(((0, 3), (1, 5), (2, 1), (3, 0)), results, strict=True):
        assert same(res, alone(s, r))  # type: ignore[arg-type]
    assert results[3] == []
    # One evaluation per round and iteration count: round 1 has every live planner at iters=1.
    assert engine.calls[0] == (9, 1)
    assert sum(k for k, _ in engine.calls) == 3 * (3 + 5 + 1)


def test_planners_join_between_rounds_and_leave_when_done() -> None:
    engine = FakeEngine()
    driver = Lockstep(real(engine))
    driver.add("a", planner(10, 2))
    driver.add("empty", planner(99, 0))  # finishes at once: reported by the next step
    finished: dict = {}
    order = []
    for round_ in range(12):
        if round_ == 1:
            driver.add("b", planner(11, 3))
        if round_ == 3:
            driver.add("c", planner(12, 1))
        for key, value in driver.step():
            finished[key] = value
            order.append((round_, key))
        if not driver.live and round_ > 3:
            break
    assert order == [(0, "empty"), (1, "a"), (3, "b"), (3, "c")]
    for key, (s, r) in {"a": (10, 2), "b": (11, 3), "c": (12, 1)}.items():
        assert same(finished[key], alone(s, r))
    driver.add("x", planner(1, 1))
    with pytest.raises(KeyError):
        driver.add("x", planner(1, 1))  # a key runs once


def test_dropped_planner_is_closed_and_the_others_go_on() -> None:
    closed = []

    def tracked(seed: int):
        try:
            yield from planner(seed, 4)
        finally:
            closed.append(seed)

    driver = Lockstep(real(FakeEngine()))
    driver.add(0, tracked(0))
    driver.add(1, planner(1, 2))
    driver.step()
    driver.drop(0)
    assert closed == [0] and driver.live == 1
    done = driver.step()
    assert [k for k, _ in done] == [1] and same(done[0][1], alone(1, 2))  # type: ignore[arg-type]
    assert driver.step() == [] and driver.live == 0


def test_sequential_driver_stops_a_request_once_decided() -> None:
    engine = FakeEngine()

    def one():
        q = np.array([[-1.0] * NQ, [1.0] * NQ, [2.0] * NQ])
        resp = yield request(q, 1, "any")  # decided at the second sample
        resp2 = yield request(q[::-1].copy(), 1, "all")  # decided at the third (infeasible)
        return resp, resp2

    (result,) = run_sequential(real(engine), [one()])
    resp, resp2 = result  # type: ignore[misc]
    assert resp.evaluated.tolist() == [True, True, False]
    assert resp2.evaluated.tolist() == [True, True, True] and not resp2.feasible[2]
    assert engine.calls == [(1, 1)] * 5


def test_overlapped_driver_gives_each_planner_its_lockstep_result() -> None:
    """Planners joining between steps and one dropped: every finished planner's result equals
    its result alone, each is reported once, and the evaluations cover every request once."""
    engine = FakeEngine()
    driver = Overlapped(real(engine))
    specs = {"a": (10, 4), "b": (11, 3), "c": (12, 1), "d": (13, 5), "gone": (14, 6)}
    driver.add("a", planner(*specs["a"]))
    driver.add("b", planner(*specs["b"]))
    driver.add("gone", planner(*specs["gone"]))
    finished: dict = {}
    for step in range(40):
        if step == 2:
            driver.add("c", planner(*specs["c"]))
        if step == 3:
            driver.add("d", planner(*specs["d"]))
            driver.drop("gone")
        for key, value in driver.step():
            assert key not in finished
            finished[key] = value
        if not driver.live and step > 3:
            break
    driver.close()
    assert sorted(finished) == ["a", "b", "c", "d"]
    for key, value in finished.items():
        assert same(value, alone(*specs[key]))
    # Every request of a, b, c and d evaluated once, and "gone"'s two before it was dropped
    # (its group's evaluations at steps 0 and 2; the answer of step 2 dropped with it).
    assert driver.requests == sum(r for s, r in specs.values() if s != 14) + 2
    driver = Overlapped(real(FakeEngine()))
    driver.add("x", planner(1, 1))
    with pytest.raises(KeyError):
        driver.add("x", planner(1, 1))  # a key runs once, in either group
    driver.close()


def test_overlapped_driver_advances_one_group_while_the_engine_evaluates_the_other() -> None:
    """The engine's evaluation of group 1 (its first request) waits until group 0's planner has
    taken its first answer: it can finish only if the two run at once (an Event, no timing).
    The engine runs in the worker thread, the planners in this one."""
    advanced = threading.Event()
    waited: list[bool] = []
    threads: dict[str, set[int]] = {"engine": set(), "planner": set()}

    class Blocking(FakeEngine):
        def evaluate_many(self, reqs: list[Request]) -> list[Response]:
            threads["engine"].add(threading.get_ident())
            if len(self.calls) == 1:  # the second evaluation: group 1's first request
                waited.append(advanced.wait(timeout=30.0))
            return super().evaluate_many(reqs)

    def first(seed: int):
        threads["planner"].add(threading.get_ident())
        result = yield from planner(seed, 1)
        advanced.set()
        return result

    driver = Overlapped(real(Blocking()))
    driver.add(0, first(0))
    driver.add(1, planner(1, 2))
    done: dict = {}
    while driver.live:
        done.update(driver.step())
    driver.close()
    assert waited == [True]
    assert same(done[0], alone(0, 1)) and same(done[1], alone(1, 2))
    assert threads["planner"] == {threading.get_ident()}
    assert threading.get_ident() not in threads["engine"]
