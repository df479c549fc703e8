"""The sweep driver (``ladderjax.sweep.driver``) on fake executors: no planning, no JAX compile.

On 2 variants x 2 ladders x 2 seeds (8 problems; ``tests/sweep_inputs.py``) with a canned plan
(``tests/data/hold_lean_back``) committed for every problem by the real commit
(:func:`ladderjax.sweep.chunk.commit_chunk`), what is tested here:

- a fresh sweep hands out the todo list in sweep order (seed-major), in chunks of one seed, and
  with a one-at-a-time executor hands out a chunk only after the one before it is committed;
  progress counts each committed chunk; the table comes out in table order (variant, ladder,
  seed) whatever order the chunks finished in;
- a resume after a sweep killed midway hands out only the problems with no committed row;
  across the two runs every problem is planned exactly once;
- the one out-of-memory policy: an out-of-memory chunk halves the chunk size for the rest of the
  sweep and is cut, with every chunk not handed out yet, at the new size; nothing is lost or
  planned twice, with a one-at-a-time executor and with one that takes every chunk at once (the
  chunks already running keep their size); a single problem out of memory is an
  ``OutOfMemoryError`` that keeps the committed chunks, and ``--resume`` continues;
- the local executor turns XLA's ``RESOURCE_EXHAUSTED`` from its planner into that policy and
  lets any other error through.
"""

from __future__ import annotations

import json
from collections import deque
from collections.abc import Callable, Sequence
from pathlib import Path
from types import TracebackType
from typing import cast

import numpy as np
import pandas as pd
import pytest
from sweep_inputs import tiny_spec

from ladderjax.feasibility.holds import stack_stances
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import load_plan
from ladderjax.planner.protocol import Request, empty_response
from ladderjax.report.results_file import read_results
from ladderjax.sweep import (
    ChunkDone,
    LocalExecutor,
    OutOfMemory,
    OutOfMemoryError,
    SweepProblem,
    SweepProgress,
    SweepSpec,
    drive,
    sweep_problems,
)
from ladderjax.sweep.chunk import ChunkOutcome, commit_chunk
from ladderjax.sweep.continuous import ContinuousExecutor
from ladderjax.sweep.driver import after_out_of_memory, table_order, todo_problems
from ladderjax.sweep.grid_planner import GridPlanner, TimeSpent
from ladderjax.sweep.store import committed_rows, done_keys, problem_key

DATA = Path(__file__).parent / "data"
N_ROWS = 8  # 2 variants x 2 ladders x 2 seeds
Chunk = tuple[SweepProblem, ...]


@pytest.fixture(scope="module")
def spec(tiny_inputs: Path) -> SweepSpec:
    return tiny_spec(tiny_inputs)


@pytest.fixture(scope="module")
def plan() -> Plan:
    return load_plan(DATA / "hold_lean_back")


def indexes(chunks: Sequence[Chunk]) -> list[list[int]]:
    return [[p.index for p in c] for c in chunks]


def chunk_files(out: Path) -> list[str]:
    folder = out / "chunks"
    return sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []


class Killed(Exception):
    """The fake's stand-in for a sweep killed in the middle."""


class FakeExecutor:
    """Commits a canned plan for every problem of a chunk; records what it was handed.

    Args:
        spec, out, plan: The sweep, its folder and the canned plan.
        max_in_flight: Chunks it takes at once (``None``: every one).
        out_of_memory: Which chunks (by their problems' indexes) run out of memory, each once.
        kill_after: Raise :class:`Killed` instead of running the chunk after this many commits.
        last_first: Finish the newest chunk taken first (an executor whose chunks finish out of
            order), else the oldest.
    """

    remote = False

    def __init__(
        self,
        spec: SweepSpec,
        out: Path,
        plan: Plan,
        max_in_flight: int | None = 1,
        out_of_memory: Callable[[Chunk], bool] = lambda chunk: False,
        kill_after: int | None = None,
        last_first: bool = False,
    ) -> None:
        self.spec, self.out, self.plan = spec, out, plan
        self.max_in_flight = max_in_flight
        self.out_of_memory, self.kill_after, self.last_first = out_of_memory, kill_after, last_first
        self.taken: deque[Chunk] = deque()
        self.submitted: list[Chunk] = []
        self.files_at_submit: list[int] = []
        self.committed: list[Chunk] = []
        self.failed: list[Chunk] = []
        self.entered = self.exited = 0

    def __enter__(self) -> FakeExecutor:
        self.entered += 1
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.exited += 1

    def start_note(self, n_chunks: int) -> str:
        return f"{n_chunks} fake chunks"

    def submit(self, chunk: Chunk) -> None:
        self.submitted.append(chunk)
        self.files_at_submit.append(len(chunk_files(self.out)))
        self.taken.append(chunk)

    def wait(self) -> ChunkOutcome:
        chunk = self.taken.pop() if self.last_first else self.taken.popleft()
        if chunk not in self.failed and self.out_of_memory(chunk):
            self.failed.append(chunk)
            return OutOfMemory(chunk)
        if self.kill_after is not None and len(self.committed) == self.kill_after:
            raise Killed
        path, note = commit_chunk(self.spec, self.out, chunk, [self.plan] * len(chunk))
        assert path is not None
        self.committed.append(chunk)
        n_full = sum(self.plan.fully_solved for _ in chunk)
        return ChunkDone(chunk, (path.name,), len(chunk), n_full, note, "fake", 0)


def keys_of(rows: pd.DataFrame) -> list[tuple[str, float, float, int]]:
    columns = ["variant", "incline_deg", "rung_spacing_m", "seed"]
    return [
        (str(v), float(i), float(s), int(k))
        for v, i, s, k in rows[columns].itertuples(index=False, name=None)
    ]


def assert_table_in_table_order(spec: SweepSpec, out: Path) -> pd.DataFrame:
    table = read_results(out / "results.parquet")
    keys = keys_of(table)
    assert keys == table_order(spec)
    assert keys[:2] == [("stock", 90.0, 0.30, 0), ("stock", 90.0, 0.30, 1)]  # seeds innermost
    return table


def test_fresh_sweep_hands_out_chunks_in_sweep_order_one_committed_after_another(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    fake = FakeExecutor(spec, out, plan)
    seen: list[SweepProgress] = []
    result = drive(spec, out, fake, chunk_size=3, progress=seen.append)
    # Seed-major todo list, chunks of at most 3 of one seed: seed 0 is problems 0..3.
    assert indexes(fake.submitted) == [[0, 1, 2], [3], [4, 5, 6], [7]]
    assert fake.files_at_submit == [0, 1, 2, 3]  # each chunk handed out after the last commit
    assert chunk_files(out) == [f"chunk-{i:05d}.parquet" for i in range(4)]
    # The chunk files hold their chunks' rows, in commit order.
    rows = committed_rows(out)
    assert rows is not None
    assert keys_of(rows) == [problem_key(spec, p) for p in sweep_problems(spec)]
    assert [p.done for p in seen] == [0, 3, 4, 7, 8]
    assert seen[0].last == "4 fake chunks" and seen[1].last.startswith("chunk-00000.parquet: 3 ")
    assert (result.n_rows, result.n_planned, result.n_resumed, result.chunk_size) == (8, 8, 0, 3)
    assert (fake.entered, fake.exited) == (1, 1)
    table = assert_table_in_table_order(spec, out)
    assert (out / table["plan_path"][0]).is_file()


def test_table_is_in_table_order_whatever_order_chunks_finish(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    fake = FakeExecutor(spec, out, plan, max_in_flight=None, last_first=True)
    drive(spec, out, fake, chunk_size=2)
    assert fake.files_at_submit == [0, 0, 0, 0]  # every chunk taken at once
    assert indexes(fake.committed) == [[6, 7], [4, 5], [2, 3], [0, 1]]  # last one first
    assert_table_in_table_order(spec, out)


def test_resume_hands_out_only_problems_without_a_committed_row(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    first = FakeExecutor(spec, out, plan, kill_after=2)
    with pytest.raises(Killed):
        drive(spec, out, first, chunk_size=3)
    assert first.exited == 1  # the executor is closed on the way out
    assert indexes(first.committed) == [[0, 1, 2], [3]]
    assert not (out / "results.parquet").exists()
    assert todo_problems(spec, done_keys(out)) == list(sweep_problems(spec)[4:])

    second = FakeExecutor(spec, out, plan)
    seen: list[SweepProgress] = []
    result = drive(spec, out, second, chunk_size=3, resume=True, progress=seen.append)
    assert indexes(second.submitted) == [[4, 5, 6], [7]]
    assert (result.n_planned, result.n_resumed) == (4, 4)
    assert seen[0].done == seen[0].resumed == 4 and seen[0].last.startswith("4 done before")
    planned = [p.index for c in first.committed + second.committed for p in c]
    assert sorted(planned) == list(range(N_ROWS))  # every problem once over both runs
    rows = committed_rows(out)
    assert rows is not None and len(rows) == N_ROWS
    assert_table_in_table_order(spec, out)

    # A resume of the finished sweep hands out nothing.
    third = FakeExecutor(spec, out, plan)
    result = drive(spec, out, third, chunk_size=3, resume=True)
    assert third.submitted == [] and (result.n_planned, result.n_resumed) == (0, N_ROWS)


def test_out_of_memory_halves_the_chunk_size_and_loses_no_problem(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    fake = FakeExecutor(spec, out, plan, out_of_memory=lambda chunk: len(chunk) == 4)
    seen: list[SweepProgress] = []
    result = drive(spec, out, fake, chunk_size=4, progress=seen.append)
    # [0..3] fails: it and the chunk not handed out yet are cut to 2, which fits.
    assert indexes(fake.submitted) == [[0, 1, 2, 3], [0, 1], [2, 3], [4, 5], [6, 7]]
    assert indexes(fake.committed) == [[0, 1], [2, 3], [4, 5], [6, 7]]
    assert result.chunk_size == 2 and result.n_planned == N_ROWS
    assert "out of memory: chunk size now 2" in [p.last for p in seen]
    assert [p.chunk_size for p in seen][-1] == 2
    rows = committed_rows(out)
    assert rows is not None and len(rows) == N_ROWS  # none lost, none twice
    assert_table_in_table_order(spec, out)


def test_out_of_memory_with_every_chunk_in_flight_cuts_only_the_failed_one(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    """An executor that takes every chunk at once (as Ray's): the failed chunk is cut to the
    new size and handed out again; the chunks already running keep theirs, and the size never
    grows back when a larger running chunk fails later."""
    out = tmp_path / "out"
    failing = {0, 4}  # the first chunk of each seed, once each

    def oom(chunk: Chunk) -> bool:
        return chunk[0].index in failing and len(chunk) > 1

    fake = FakeExecutor(spec, out, plan, max_in_flight=None, out_of_memory=oom)
    result = drive(spec, out, fake, chunk_size=4)
    # [0..3] fails: size 2, cut [0, 1], [2, 3]; [4..7] (running, size 4) fails: cut to 2 too.
    # [0, 1] and [4, 5] fail too (their first problems are 0 and 4): size 1, each cut in two.
    assert indexes(fake.submitted) == [
        [0, 1, 2, 3],
        [4, 5, 6, 7],
        [0, 1],
        [2, 3],
        [4, 5],
        [6, 7],
        [0],
        [1],
        [4],
        [5],
    ]
    assert result.chunk_size == 1
    planned = sorted(p.index for c in fake.committed for p in c)
    assert planned == list(range(N_ROWS))
    assert_table_in_table_order(spec, out)


def test_out_of_memory_with_one_problem_stops_and_resume_continues(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    fake = FakeExecutor(spec, out, plan, out_of_memory=lambda chunk: 5 in [p.index for p in chunk])
    with pytest.raises(OutOfMemoryError, match="--batch"):
        drive(spec, out, fake, chunk_size=2)
    assert indexes(fake.submitted) == [[0, 1], [2, 3], [4, 5], [4], [5]]
    assert fake.exited == 1
    assert len(done_keys(out)) == 5  # 0..4 committed and kept
    again = FakeExecutor(spec, out, plan)
    result = drive(spec, out, again, chunk_size=2, resume=True)
    assert indexes(again.submitted) == [[5, 6], [7]] and result.n_resumed == 5
    assert_table_in_table_order(spec, out)


def test_after_out_of_memory_is_the_one_policy() -> None:
    p = [SweepProblem(i, 0 if i < 4 else 1, 0, i % 4) for i in range(8)]
    size, queue = after_out_of_memory(tuple(p[:4]), [tuple(p[4:])], 4)
    assert size == 2 and indexes(queue) == [[0, 1], [2, 3], [4, 5], [6, 7]]
    size, queue = after_out_of_memory(tuple(p[:3]), [], 4)  # a short chunk: half of it
    assert size == 1 and indexes(queue) == [[0], [1], [2]]
    size, queue = after_out_of_memory(tuple(p[4:]), [], 1)  # never grows back
    assert size == 1 and indexes(queue) == [[4], [5], [6], [7]]
    with pytest.raises(OutOfMemoryError, match="one problem"):
        after_out_of_memory((p[0],), [], 4)


def test_local_executor_turns_resource_exhausted_into_the_policy(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    calls: list[int] = []

    def planner(chunk: Sequence[SweepProblem]) -> list[Plan]:
        calls.append(len(chunk))
        if len(chunk) > 2:
            raise RuntimeError("RESOURCE_EXHAUSTED: Out of memory allocating 123 bytes")
        return [plan] * len(chunk)

    out = tmp_path / "out"
    result = drive(spec, out, LocalExecutor(spec, out, planner), chunk_size=4)
    assert calls == [4, 2, 2, 2, 2] and result.chunk_size == 2
    assert chunk_files(out) == [f"chunk-{i:05d}.parquet" for i in range(4)]
    assert_table_in_table_order(spec, out)

    def broken(chunk: Sequence[SweepProblem]) -> list[Plan]:
        raise RuntimeError("INTERNAL: something else")

    with pytest.raises(RuntimeError, match="INTERNAL"):
        drive(spec, tmp_path / "broken", LocalExecutor(spec, tmp_path / "broken", broken), 4)
    assert chunk_files(tmp_path / "broken") == []


class _RoundEngine:
    """Answers every sample as feasible; out of memory while more than ``limit`` are asked."""

    def __init__(self, limit: int) -> None:
        self.limit, self.sizes = limit, []

    def evaluate_many(self, reqs):
        k = sum(r.q_init.shape[0] for r in reqs)  # a round's samples, evaluated together
        self.sizes.append(k)
        if k > self.limit:
            raise RuntimeError("RESOURCE_EXHAUSTED: Out of memory allocating 456 bytes")
        return [
            empty_response(r.q_init, 3)._replace(
                feasible=np.ones(r.q_init.shape[0], dtype=bool),
                evaluated=np.ones(r.q_init.shape[0], dtype=bool),
            )
            for r in reqs
        ]


class _FakeGrid:
    """A grid planner whose problems ask one 1-sample request each, then return the plan."""

    def __init__(self, plan: Plan, engine: _RoundEngine) -> None:
        self.plan, self.engine, self.started = plan, engine, []

    def time_spent(self) -> TimeSpent:
        return TimeSpent()  # nothing built, no engine programs

    def planners(self, problems: Sequence[SweepProblem]):
        def one(p: SweepProblem):
            stance = stack_stances([free_stance()])
            yield Request(np.zeros(1, np.int32), stance, None, stance, np.ones((1, 5)),
                          np.ones((1, 5)), 1, "any")  # fmt: skip
            return self.plan

        self.started += [p.index for p in problems]
        return [one(p) for p in problems]


def test_continuous_executor_commits_every_problem_once_under_out_of_memory(
    spec: SweepSpec, plan: Plan, tmp_path: Path
) -> None:
    # Window 2 x chunks of 2: 4 problems share a round, more than the engine takes (2), so the
    # oldest chunk goes back to the policy (chunk size 2 -> 1) until rounds fit.
    engine = _RoundEngine(limit=2)
    grid = _FakeGrid(plan, engine)
    out = tmp_path / "out"
    executor = ContinuousExecutor(spec, out, cast(GridPlanner, grid), window=2)
    result = drive(spec, out, executor, chunk_size=2)
    assert result.chunk_size == 1 and max(engine.sizes) > 2 and engine.sizes[-1] <= 2
    rows = committed_rows(out)
    assert rows is not None and len(rows) == N_ROWS  # none lost, none twice
    assert len(set(keys_of(rows))) == N_ROWS
    # timing.json counts the chunks committed (not the ones handed back out of memory).
    timing = json.loads((out / "timing.json").read_text())
    assert timing["chunks_committed"] == len(list((out / "chunks").glob("chunk-*.parquet")))
    assert timing["programs"] == {} and timing["engine_s"] == 0.0 <= timing["elapsed_s"]
    assert sorted(set(grid.started)) == list(range(N_ROWS))
    assert_table_in_table_order(spec, out)
