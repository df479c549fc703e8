"""One driver for a sweep, whatever runs its chunks: todo list, chunks, out of memory, progress.

:func:`drive` runs a sweep on an :class:`Executor`:

1. it checks the results folder and writes the resolved config into it
   (:func:`ladderjax.sweep.store.prepare_dir`: new or empty, or ``resume`` with the same inputs);
2. the todo list: every problem with no committed row (all of them on a fresh run), in sweep
   order (seed-major, :func:`ladderjax.sweep.spec.sweep_problems`; :func:`todo_problems`);
3. it cuts the todo list into chunks of at most ``chunk_size`` problems of one seed
   (:func:`ladderjax.sweep.spec.split_chunks`) and hands them to the executor in that order,
   at most ``executor.max_in_flight`` at once; the executor plans and commits each chunk
   (:func:`ladderjax.sweep.chunk.plan_and_commit`) and hands back its outcome;
4. it reports progress (:class:`ladderjax.sweep.progress.SweepProgress`) at the start and after
   every outcome;
5. when every chunk is committed it assembles ``results.parquet`` / ``.csv`` from the chunk
   files in table order (variant, then ladder, then seed: :func:`table_order`).

Executors: :class:`ladderjax.sweep.local.LocalExecutor` plans one chunk at a time in this
process on the chosen local devices; :class:`ladderjax.sweep.ray_backend.RayExecutor` runs every
chunk as a Ray task.

Out of memory, the one policy (:func:`after_out_of_memory`). An executor reports a chunk whose
planning ran out of device memory (XLA's ``RESOURCE_EXHAUSTED``) as
:class:`~ladderjax.sweep.chunk.OutOfMemory`, with nothing of it committed. The driver then halves
the chunk size for the rest of the sweep (``min(size, len(chunk) // 2)``; it never grows back)
and cuts the failed chunk's problems and every problem not yet handed out into chunks of the new
size, ahead of the rest, in sweep order; chunks already running keep theirs (and are cut the same
way if they fail too). No problem is lost or planned twice. A chunk of one problem that runs out
of memory ends the sweep with :class:`OutOfMemoryError` (committed chunks stay; a smaller
``--batch`` and ``--resume`` continue).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

from ladderjax.errors import LadderjaxError
from ladderjax.sweep.chunk import ChunkDone, ChunkOutcome, OutOfMemory
from ladderjax.sweep.progress import SweepProgress
from ladderjax.sweep.spec import SweepProblem, SweepSpec, split_chunks, sweep_inputs, sweep_problems
from ladderjax.sweep.store import (
    RowKey,
    assemble_results,
    done_keys,
    prepare_dir,
    problem_key,
)

log = logging.getLogger(__name__)

Chunk = tuple[SweepProblem, ...]


class OutOfMemoryError(LadderjaxError, RuntimeError):
    """The device ran out of memory planning a single problem."""


class Executor(Protocol):
    """Runs a sweep's chunks: plans each and commits its rows, hands back the outcomes.

    Used as a context manager around the sweep (start and stop workers). Attributes:
    ``max_in_flight`` is how many chunks it takes at once (``None``: any number), ``remote``
    whether its chunks run in other processes (progress then names host and process).
    """

    max_in_flight: int | None
    remote: bool

    def __enter__(self) -> Executor: ...

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None: ...

    def start_note(self, n_chunks: int) -> str:
        """What the progress line says before the first of ``n_chunks`` chunks finishes."""
        ...

    def submit(self, chunk: Chunk) -> None:
        """Take one chunk (problems of one seed) to plan and commit."""
        ...

    def wait(self) -> ChunkOutcome:
        """The outcome of a chunk taken, the next to finish (blocks until one does).

        Raises:
            LadderjaxError: Planning or committing the chunk failed (other than out of memory).
        """
        ...


@dataclass(frozen=True)
class SweepResult:
    """What a sweep wrote.

    Attributes:
        out: The results folder.
        results_parquet: The table (parquet); ``results_csv`` the same as CSV.
        n_rows: Rows of the table.
        n_planned: Problems planned by this run; ``n_resumed`` those found done.
        chunk_size: Problems per chunk at the end (halved after out-of-memory errors).
        wall_s: Wall time of this run.
    """

    out: Path
    results_parquet: Path
    results_csv: Path
    n_rows: int
    n_planned: int
    n_resumed: int
    chunk_size: int
    wall_s: float


def table_order(spec: SweepSpec) -> list[RowKey]:
    """Every row key in table order: variant, then ladder, then seed (config order)."""
    problems = sorted(
        sweep_problems(spec),
        key=lambda p: (p.variant_index, p.ladder_index, spec.seeds.index(p.seed)),
    )
    return [problem_key(spec, p) for p in problems]


def todo_problems(spec: SweepSpec, done: set[RowKey]) -> list[SweepProblem]:
    """The problems of ``spec`` whose row is not in ``done``, in sweep order (seed-major)."""
    return [p for p in sweep_problems(spec) if problem_key(spec, p) not in done]


def after_out_of_memory(
    failed: Sequence[SweepProblem], queue: Sequence[Chunk], size: int
) -> tuple[int, list[Chunk]]:
    """The out-of-memory policy: the chunk size and the chunks to hand out after ``failed``.

    Args:
        failed: The chunk that ran out of device memory (nothing of it committed).
        queue: The chunks not handed out yet, in order.
        size: The chunk size so far.

    Returns:
        The halved chunk size, ``min(size, len(failed) // 2)``, and ``failed``'s problems then
        ``queue``'s, cut into chunks of that size (one seed each).

    Raises:
        OutOfMemoryError: ``failed`` is a single problem.
    """
    if len(failed) <= 1:
        raise OutOfMemoryError(
            "out of device memory planning one problem (RESOURCE_EXHAUSTED); try a smaller --batch"
        )
    size = min(size, len(failed) // 2)
    return size, split_chunks([*failed, *(p for chunk in queue for p in chunk)], size)


def chunk_line(done: ChunkDone, remote: bool) -> str:
    """One progress line for a committed chunk: files, counts, physics, where it ran."""
    names = ", ".join(done.files) or "committed before"
    where = f" ({done.host} pid {done.pid})" if remote else ""
    return f"{names}: {done.n_planned} planned, {done.n_full} fully solved{done.note}{where}"


def drive(
    spec: SweepSpec,
    out: str | Path,
    executor: Executor,
    chunk_size: int,
    resume: bool = False,
    record: Mapping[str, Any] | None = None,
    progress: Callable[[SweepProgress], None] | None = None,
) -> SweepResult:
    """Run every problem of ``spec`` not committed yet on ``executor``; assemble the table.

    Args:
        spec: The sweep.
        out: Results folder: new or empty, or (``resume``) one holding this sweep.
        executor: Plans and commits the chunks (:class:`Executor`).
        chunk_size: Problems per chunk at the start, >= 1.
        resume: Continue the sweep in ``out``: committed chunks are kept, the rest is planned.
        record: More to write into the resolved config (input files, execution choices).
        progress: Called at the start and after each chunk's outcome.

    Returns:
        Where the table went and what was done.

    Raises:
        ConfigError: ``out`` is not empty without ``resume``, or holds other inputs.
        OutOfMemoryError: Out of device memory with a chunk of one problem.
    """
    t0 = time.perf_counter()
    out = Path(out)
    split_chunks((), chunk_size)  # a bad chunk_size is a ConfigError before anything is written
    prepare_dir(out, sweep_inputs(spec), {} if record is None else record, resume)
    order = table_order(spec)
    todo = todo_problems(spec, done_keys(out))
    total, n_resumed = len(order), len(order) - len(todo)
    n_done, size = n_resumed, chunk_size
    queue = split_chunks(todo, size)

    def report(last: str) -> None:
        if progress is not None:
            elapsed = time.perf_counter() - t0
            progress(SweepProgress(n_done, total, n_resumed, elapsed, size, last))

    notes = [f"{n_resumed} done before"] if n_resumed else []
    if queue:
        notes.append(executor.start_note(len(queue)))
    with executor:
        report("; ".join(notes))
        in_flight = 0
        while queue or in_flight:
            limit = executor.max_in_flight
            while queue and (limit is None or in_flight < limit):
                executor.submit(queue.pop(0))
                in_flight += 1
            outcome = executor.wait()
            in_flight -= 1
            if isinstance(outcome, OutOfMemory):
                was = size
                size, queue = after_out_of_memory(outcome.chunk, queue, size)
                log.warning(
                    "out of memory with %d problems per chunk (size %d); trying %d",
                    len(outcome.chunk),
                    was,
                    size,
                )
                report(f"out of memory: chunk size now {size}")
                continue
            n_done += len(outcome.chunk)
            last = chunk_line(outcome, executor.remote)
            log.info(last)
            report(last)
    parquet, csv = assemble_results(out, order)
    return SweepResult(
        out=out,
        results_parquet=parquet,
        results_csv=csv,
        n_rows=total,
        n_planned=total - n_resumed,
        n_resumed=n_resumed,
        chunk_size=size,
        wall_s=time.perf_counter() - t0,
    )
