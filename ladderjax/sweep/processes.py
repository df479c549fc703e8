"""The process executor (``ladderjax sweep --workers N``): a sweep's chunks in N local processes.

On a CPU the planner of one problem uses about one core (sequential mode evaluates one sample
at a time), so a sweep on a many-core host plans ``N`` chunks at once in ``N`` worker processes.
Each worker (spawned: the parent may hold JAX's threads) runs
:func:`ladderjax.sweep.worker.run_chunk`, as a Ray task does: it builds the grid's setup and
compiles once, then plans chunk after chunk and commits each under the chunk's key, so the table
is the one process's (row for row, timing aside) whatever the number of workers, and a resume
after a crash keeps every committed chunk.

The seed sets are computed first, in this process's pool of seed workers, and kept in the seed
cache, so that the planning workers load them instead of each computing the same sets (with the
cache off, each worker computes its own). Then one worker builds the grid and compiles the
planner before the others start, which load the compiled programs from JAX's persistent cache.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from types import TracebackType
from typing import Any

from ladderjax.errors import LadderjaxError
from ladderjax.planner import seed_cache
from ladderjax.planner.seed_sets import seed_sets
from ladderjax.sweep.chunk import ChunkOutcome
from ladderjax.sweep.driver import Chunk
from ladderjax.sweep.execution import Execution
from ladderjax.sweep.grid_planner import PlanChunk
from ladderjax.sweep.spec import SweepSpec
from ladderjax.sweep.worker import ChunkJob, chunk_job, jax_settings, run_chunk, warm_worker


class WorkerDied(LadderjaxError, RuntimeError):
    """A worker process of the sweep died (killed, or out of host memory)."""


class ProcessExecutor:
    """Runs every chunk taken in a pool of ``execution.workers`` local processes.

    Args:
        spec: The sweep; ``out`` its results folder.
        execution: Its execution choices (``workers``, ``batch``, ``devices`` per worker,
            ``physics_threads``).
        planner: Plans a chunk in the worker (default: the worker's
            :class:`~ladderjax.sweep.grid_planner.GridPlanner`); it is pickled to the workers.
    """

    max_in_flight: int | None = None
    remote = True

    def __init__(
        self,
        spec: SweepSpec,
        out: str | Path,
        execution: Execution,
        planner: PlanChunk | None = None,
    ) -> None:
        self.spec, self.out, self.execution, self.planner = spec, Path(out), execution, planner
        self._pool: ProcessPoolExecutor | None = None
        self._pending: dict[Future[ChunkOutcome], Chunk] = {}
        self._jax_settings: Mapping[str, Any] = {}

    def __enter__(self) -> ProcessExecutor:
        if self.planner is None and seed_cache.default_dir() is not None:
            spec = self.spec
            seed_sets(spec.ladders, spec.variants, spec.settings.rungs)
        self._jax_settings = jax_settings()
        ctx = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(max_workers=self.execution.n_workers, mp_context=ctx)
        n = self.execution.n_workers
        if self.planner is None and n > 1:
            # Each worker compiles its share of the engine's programs into JAX's persistent
            # cache, all at once; then every worker loads the others' instead of all
            # compiling every program (on 2 cores, two workers each compiling all 4 took 1.5x
            # as long as one alone: RESULTS.md).
            job = self._job(())
            shares = [self._pool.submit(warm_worker, self.spec, job, i, n) for i in range(n)]
            for share in shares:
                share.result()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        pool, self._pool = self._pool, None
        self._pending.clear()
        if pool is not None:
            # After an error the chunks not started are dropped; those running finish and
            # commit (harmless: --resume keeps them).
            pool.shutdown(wait=exc is None, cancel_futures=True)

    def start_note(self, n_chunks: int) -> str:
        n = self.execution.n_workers
        return f"{n_chunks} chunks on {n} worker processes; each builds the models and compiles"

    def _job(self, chunk: Chunk) -> ChunkJob:
        return chunk_job(self.execution, self.out, chunk, self._jax_settings, self.planner)

    def submit(self, chunk: Chunk) -> None:
        assert self._pool is not None, "submit inside `with executor:`"
        self._pending[self._pool.submit(run_chunk, self.spec, self._job(chunk))] = chunk

    def wait(self) -> ChunkOutcome:
        done, _ = wait(self._pending, return_when=FIRST_COMPLETED)
        future = min(done, key=lambda f: self._pending[f][0].index)
        chunk = self._pending.pop(future)
        try:
            return future.result()
        except BrokenProcessPool:
            raise WorkerDied(
                f"chunk of problem {chunk[0].index}: a worker process died (killed, or out of "
                "host memory: try fewer --workers); committed chunks are kept, --resume continues"
            ) from None
