"""The continuous executor: a sweep's problems planned in one stream of engine rounds.

In lockstep (:class:`~ladderjax.sweep.local.LocalExecutor`) a chunk's problems advance together
and the chunk lasts as long as its slowest problem's work budget: the engine's batches empty as
problems finish while the rest of the sweep waits. :class:`ContinuousExecutor` takes up to
``window`` chunks at once and drives all their problems' planner coroutines on one
:class:`~ladderjax.planner.drivers.Lockstep`: each round evaluates every live problem's request,
and when a chunk's last problem finishes, its rows are committed (the same files and rows as
the local executor's) and the driver hands over the next chunk, whose problems join the next
round. A problem's plan does not depend on who shares its rounds (every sample is evaluated on
its own), so the table equals the lockstep one, chunk size and window aside.

After each commit it writes ``timing.json`` in the results folder (:func:`timing_record`): where
this process's wall time went (the models and seed sets, the warm-up compile, each engine
program's calls, seconds and how full its padded batches were, the host's share), which the
results do not depend on.

Out of memory in a round: the oldest chunk in flight is handed back as
:class:`~ladderjax.sweep.chunk.OutOfMemory` (its planners dropped, nothing of it committed),
so the driver's one policy applies (:mod:`ladderjax.sweep.driver`); the other chunks go on.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Hashable, Sequence
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

from ladderjax.errors import LadderjaxError
from ladderjax.planner.drivers import Lockstep, Overlapped
from ladderjax.planner.plan import Plan
from ladderjax.sweep.chunk import ChunkOutcome, OutOfMemory, commit_planned, is_out_of_memory
from ladderjax.sweep.driver import Chunk
from ladderjax.sweep.grid_planner import GridPlanner, TimeSpent
from ladderjax.sweep.spec import SweepSpec
from ladderjax.sweep.store import write_text_atomic

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type


class ContinuousExecutor:
    """Plans up to ``window`` chunks at once in one stream of engine rounds; commits each
    chunk when its last problem finishes.

    Args:
        spec: The sweep (batched mode); ``out`` its results folder.
        planner: The grid's planner (its setup, engine and planner coroutines).
        window: Chunks in flight (>= 1; 1 is lockstep per chunk, as the local executor).
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: Local devices the MJX rollouts shard over (the planner has its own).
        overlap: Drive the planners on :class:`~ladderjax.planner.drivers.Overlapped` (the
            host's work beside the engine's) instead of :class:`Lockstep`; the same rows.
    """

    remote = False

    def __init__(
        self,
        spec: SweepSpec,
        out: str | Path,
        planner: GridPlanner,
        window: int = 2,
        physics_threads: int = 1,
        devices: Sequence[Device] | None = None,
        overlap: bool = False,
    ) -> None:
        if spec.mode != "batched":
            raise LadderjaxError(f"continuous batching drives batched planners, not {spec.mode}")
        self.spec, self.out, self.planner = spec, Path(out), planner
        self.max_in_flight: int | None = window
        self.physics_threads = physics_threads
        self.devices = None if devices is None else tuple(devices)
        self.overlap = overlap
        self._driver: Lockstep | Overlapped | None = None
        self._chunks: dict[int, Chunk] = {}  # in flight, by submission number
        self._plans: dict[int, dict[int, Plan]] = {}
        self._next = 0
        self._t0: float | None = None
        self._committed = 0
        self._spent_before = TimeSpent()

    def __enter__(self) -> ContinuousExecutor:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        for n in list(self._chunks):
            self._drop(n)
        if isinstance(self._driver, Overlapped):
            self._driver.close()

    def start_note(self, n_chunks: int) -> str:
        return "the first round builds the models and compiles the planner"

    def submit(self, chunk: Chunk) -> None:
        if self._t0 is None:  # this executor's clock starts (planner and engine may be shared)
            self._t0 = time.perf_counter()
            self._spent_before = self.planner.time_spent()
        if self._driver is None:
            engine = self.planner.engine
            self._driver = Overlapped(engine) if self.overlap else Lockstep(engine)
        n, self._next = self._next, self._next + 1
        self._chunks[n], self._plans[n] = tuple(chunk), {}
        for i, planner in enumerate(self.planner.planners(chunk)):
            self._driver.add((n, i), planner)

    def _drop(self, n: int) -> None:
        assert self._driver is not None
        for i in range(len(self._chunks[n])):
            self._driver.drop((n, i))
        del self._chunks[n], self._plans[n]

    def _finished(self) -> int | None:
        return next((n for n, c in self._chunks.items() if len(self._plans[n]) == len(c)), None)

    def wait(self) -> ChunkOutcome:
        assert self._driver is not None and self._chunks, "wait() without a chunk in flight"
        while (n := self._finished()) is None:
            try:
                done: list[tuple[Hashable, object]] = self._driver.step()
            except Exception as e:
                if not is_out_of_memory(e):
                    raise
                oldest = min(self._chunks)
                chunk = self._chunks[oldest]
                self._drop(oldest)
                return OutOfMemory(chunk)
            for key, plan in done:
                c, i = key  # pyright: ignore[reportGeneralTypeIssues]
                assert isinstance(plan, Plan)
                self._plans[c][i] = plan
        chunk, by_index = self._chunks.pop(n), self._plans.pop(n)
        plans = [by_index[i] for i in range(len(chunk))]
        outcome = commit_planned(
            self.spec, self.out, chunk, plans, self.physics_threads, self.devices
        )
        self._committed += 1
        assert self._t0 is not None
        record = timing_record(
            self._spent_before,
            self.planner.time_spent(),
            self._driver,
            time.perf_counter() - self._t0,
            self._committed,
        )
        write_text_atomic(self.out / "timing.json", json.dumps(record, indent=1) + "\n")
        return outcome


def timing_record(
    before: TimeSpent, now: TimeSpent, driver: Lockstep | Overlapped, elapsed_s: float, chunks: int
) -> dict:
    """Where a continuous sweep's wall time went so far: ``elapsed_s`` since its first chunk
    was submitted, of it what its planner spent between ``before`` (its first submission) and
    ``now``: the models and seed sets and the warm-up compile (0 where the planner had them
    before the sweep), each engine program's calls (``fill``: real rows over padded rows);
    ``host_s`` is the rest (the planners' Python between rounds, merging and splitting
    requests, committing rows); with ``--overlap`` the planners' Python runs while the engine
    works, so ``host_s`` is then the part of it the engine's work did not hide."""
    used = {k: u.since(before.programs.get(k)) for k, u in sorted(now.programs.items())}
    programs = {
        name: dataclasses.asdict(u) | {"fill": u.rows / max(u.padded_rows, 1)}
        for name, u in used.items()
        if u.calls > 0
    }
    engine_s = sum(u.seconds for u in used.values())
    models_s = now.models_s - before.models_s
    seeds_s = now.seeds_s - before.seeds_s
    warm_up_s = now.warm_up_s - before.warm_up_s
    return {
        "elapsed_s": elapsed_s,
        "chunks_committed": chunks,
        "models_s": models_s,
        "seeds_s": seeds_s,
        "warm_up_s": warm_up_s,
        "rounds": driver.rounds,
        "requests": driver.requests,
        "engine_s": engine_s,
        "host_s": elapsed_s - models_s - seeds_s - warm_up_s - engine_s,
        "programs": programs,
        "padded_batch": now.padded_batch,
    }


def timing_line(record: dict) -> str:
    """One line of a :func:`timing_record`: the setup, the warm-up, the engine's programs
    (seconds and batch fill) and the host's share."""
    programs = ", ".join(
        f"{name} {use['seconds']:.1f} s at {100 * use['fill']:.0f} % fill"
        for name, use in sorted(record["programs"].items(), key=lambda kv: -kv[1]["seconds"])
    )
    return (
        f"time: {record['elapsed_s']:.1f} s = models {record['models_s']:.1f} s + seed sets "
        f"{record['seeds_s']:.1f} s + warm-up {record['warm_up_s']:.1f} s + engine "
        f"{record['engine_s']:.1f} s ({programs or 'no calls'}) + host {record['host_s']:.1f} s "
        f"({record['rounds']} rounds)"
    )
