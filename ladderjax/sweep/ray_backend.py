"""``ladderjax sweep --backend ray``: a sweep's chunks as Ray tasks, on one machine or many.

The driver (the ``ladderjax sweep`` process) checks the results folder and lists the problems
with no committed row, as the local runner does (:func:`ladderjax.sweep.runner.run_sweep`), and
cuts them into the same chunks. Each chunk is one Ray task. The task plans the chunk on a
:class:`~ladderjax.sweep.runner.GridPlanner` kept by its worker process (a worker builds the
grid's setup and compiles once, then plans chunk after chunk), shards it over the worker's
devices (``--devices``), rolls it out in physics with ``--validate``, and commits its rows
itself into the results folder under the chunk's key (its first problem's index), the same
store that ``--resume`` reads. The driver reports each finished task through the same progress
callback as a local sweep and assembles the table at the end: the same table as the local
backend's.

Faults. A task whose worker process (or node) dies is run again by Ray, up to ``max_retries``
times. The rerun first looks for the keyed chunk files of its own problems and plans only the
problems none of them holds, and a keyed chunk file is created only if it does not exist yet
(:func:`ladderjax.sweep.store.write_chunk`): a worker killed before, during or after its commit
loses nothing and duplicates nothing. A task that raises (bad input, out of memory with one
problem) is not retried: the driver cancels the other tasks and raises the task's error;
committed chunks stay and ``--resume`` continues. Out of memory halves the chunk inside the
task, as the local runner does.

Requirements: the results folder is the same path on every node (one machine, or a shared file
system); every node has ladderjax installed (``pip install 'ladderjax[ray]'``). JAX's settings
that matter to the rows (``jax_enable_x64``, the platform, the persistent compilation cache) are
copied from the driver into each task. Ray is imported only here, lazily: the local backend does
not need it.
"""

from __future__ import annotations

import json
import logging
import os
import socket
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import jax

from ladderjax.errors import ConfigError, LadderjaxError, field_error
from ladderjax.sweep.devices import ALL, DeviceChoice, select_devices
from ladderjax.sweep.progress import SweepProgress
from ladderjax.sweep.runner import (
    GridPlanner,
    PlanChunk,
    SweepResult,
    commit_chunk,
    plan_or_none,
    table_order,
)
from ladderjax.sweep.spec import (
    SweepProblem,
    SweepSpec,
    split_chunks,
    sweep_inputs,
    sweep_problems,
)
from ladderjax.sweep.store import (
    assemble_results,
    chunk_path,
    done_keys,
    prepare_dir,
    read_keys,
    row_key,
)

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

log = logging.getLogger(__name__)

# JAX settings copied from the driver into every task (they decide precision, platform, cache).
JAX_SETTINGS = (
    "jax_enable_x64",
    "jax_platforms",
    "jax_compilation_cache_dir",
    "jax_persistent_cache_min_compile_time_secs",
)
MAX_RETRIES = 3


class WorkerError(LadderjaxError, RuntimeError):
    """A chunk's Ray worker died more often than the task may be retried."""


def import_ray() -> Any:
    """The ``ray`` module.

    Raises:
        ConfigError: Ray is not installed (one line saying how to install it).
    """
    try:
        import ray
    except ImportError:
        raise field_error(
            ConfigError,
            "--backend",
            "ray",
            "'local', or Ray installed: pip install 'ladderjax[ray]'",
        ) from None
    return ray


class ChunkJob(NamedTuple):
    """What one task needs besides the spec.

    Attributes:
        out: The results folder (a path every node reaches).
        chunk: The chunk's problems (one seed).
        batch: Samples per compiled call of the planner's engine.
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: The worker's local devices to shard over.
        jax_settings: The driver's JAX settings (:data:`JAX_SETTINGS`).
        planner: Plans a chunk (``None``: the worker's :class:`GridPlanner`).
    """

    out: str
    chunk: tuple[SweepProblem, ...]
    batch: int
    physics_threads: int
    devices: DeviceChoice
    jax_settings: Mapping[str, Any]
    planner: PlanChunk | None = None


class ChunkDone(NamedTuple):
    """What a task reports back.

    Attributes:
        files: The chunk files it committed (names); empty when every row was there before.
        n_planned: Problems it planned (its chunk less the rows a dead attempt committed).
        n_full: Of those, fully solved.
        chunk_size: Its smallest piece (halved after out-of-memory errors).
        host: The node it ran on; ``pid`` its worker process.
        note: The physics outcomes (``--validate``), else empty.
    """

    files: tuple[str, ...]
    n_planned: int
    n_full: int
    chunk_size: int
    host: str
    pid: int
    note: str


# One grid planner per worker process (the last sweep it served): a worker compiles once.
_PLANNER: dict[str, GridPlanner] = {}


def _apply_jax_settings(values: Mapping[str, Any]) -> None:
    for name, value in values.items():
        if getattr(jax.config, name) != value:
            jax.config.update(name, value)


def _grid_planner(spec: SweepSpec, batch: int, devices: Sequence[Device]) -> GridPlanner:
    key = json.dumps(
        [sweep_inputs(spec), batch, [d.id for d in devices]], sort_keys=True, default=str
    )
    if key not in _PLANNER:
        _PLANNER.clear()
        _PLANNER[key] = GridPlanner(spec, batch, devices)
    return _PLANNER[key]


def _not_committed(spec: SweepSpec, out: Path, chunk: Sequence[SweepProblem]) -> list[SweepProblem]:
    """The chunk's problems that no keyed chunk file of one of its problems holds (a keyed
    chunk, and every piece an out-of-memory error cut it into, is named by a problem of it)."""
    done = set()
    for p in chunk:
        path = chunk_path(out, p.index)
        if path.is_file():
            done |= read_keys(path)
    return [p for p in chunk if _row_key(spec, p) not in done]


def _row_key(spec: SweepSpec, p: SweepProblem):
    return row_key(spec.variants[p.variant_index].name, spec.ladders[p.ladder_index], p.seed)


def _fitting(
    plan_chunk: PlanChunk, problems: Sequence[SweepProblem]
) -> Iterator[tuple[tuple[SweepProblem, ...], list[Any]]]:
    """Plan ``problems`` in pieces, halving a piece on out-of-memory; yields (piece, plans)."""
    queue = split_chunks(problems, max(1, len(problems)))
    while queue:
        piece = queue.pop(0)
        plans = plan_or_none(plan_chunk, piece)
        if plans is None:
            half = len(piece) // 2
            queue[:0] = [piece[:half], piece[half:]]
            continue
        yield piece, plans


def run_chunk(spec: SweepSpec, job: ChunkJob) -> ChunkDone:
    """One task: plan the chunk's problems not committed yet, commit them keyed (on a worker).

    Args:
        spec: The sweep.
        job: The chunk and how to run it.

    Returns:
        What was committed.
    """
    _apply_jax_settings(job.jax_settings)
    out = Path(job.out)
    todo = _not_committed(spec, out, job.chunk)
    files: list[str] = []
    notes: list[str] = []
    n_full, smallest = 0, len(job.chunk)
    if todo:
        devices = select_devices(job.devices)
        planner = job.planner or _grid_planner(spec, job.batch, devices)
        for piece, plans in _fitting(planner, todo):
            path, note = commit_chunk(
                spec, out, piece, plans, job.physics_threads, devices, keyed=True
            )
            if path is not None:
                files.append(path.name)
            notes.append(note)
            n_full += sum(plan.fully_solved for plan in plans)
            smallest = min(smallest, len(piece))
    return ChunkDone(
        tuple(files), len(todo), n_full, smallest, socket.gethostname(), os.getpid(), "".join(notes)
    )


def _cause(error: BaseException) -> BaseException:
    """The task's own error inside Ray's wrapper (``RayTaskError.cause``), if it has one."""
    cause = getattr(error, "cause", None)
    return cause if isinstance(cause, BaseException) else error


def run_sweep_ray(
    spec: SweepSpec,
    out: str | Path,
    chunk_size: int = 8,
    batch: int = 64,
    resume: bool = False,
    record: Mapping[str, Any] | None = None,
    progress: Callable[[SweepProgress], None] | None = None,
    planner: PlanChunk | None = None,
    physics_threads: int = 1,
    devices: DeviceChoice = ALL,
    address: str | None = None,
    task_cpus: float = 1.0,
    task_gpus: float | None = None,
    max_retries: int = MAX_RETRIES,
) -> SweepResult:
    """Plan every problem of ``spec`` into ``out`` as Ray tasks, one per chunk.

    Args:
        spec, out, chunk_size, batch, resume, record, progress, physics_threads: As
            :func:`ladderjax.sweep.runner.run_sweep`.
        planner: Plans a chunk on the worker (default: the worker's :class:`GridPlanner`);
            it is pickled to the workers.
        devices: Each worker's local devices to shard over (``"all"`` or how many).
        address: The Ray cluster (``HOST:PORT`` of its head, or ``"auto"``); ``None``: the
            ``RAY_ADDRESS`` environment variable, else a Ray instance on this machine. Used only
            when Ray is not initialised yet (a caller's ``ray.init`` wins).
        task_cpus: CPUs a task reserves.
        task_gpus: GPUs a task reserves (``None``: 1 if the cluster has GPUs, else 0).
        max_retries: Reruns of a task whose worker died.

    Returns:
        Where the table went and what was done.

    Raises:
        ConfigError: Ray missing, bad settings, or (as the local runner) a bad results folder.
        WorkerError: A chunk's worker died more than ``max_retries`` times.
        OutOfMemoryError: Out of device memory with a chunk of one problem.
    """
    ray = import_ray()
    t0 = time.perf_counter()
    out = Path(out).resolve()
    for name, value in (
        ("chunk", chunk_size),
        ("physics_threads", physics_threads),
        ("max_retries", max_retries + 1),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise field_error(ConfigError, name, value, "an integer >= 1 (max_retries >= 0)")
    if record is None:
        record = {"execution": {"chunk": chunk_size, "batch": batch, "backend": "ray"}}
    prepare_dir(out, sweep_inputs(spec), record, resume)
    order = table_order(spec)
    done = done_keys(out)
    total = len(order)
    todo = [p for p in sweep_problems(spec) if _row_key(spec, p) not in done]
    n_resumed = total - len(todo)
    chunks = split_chunks(todo, chunk_size)

    started = not ray.is_initialized()
    if started:
        try:
            ray.init(address=address, log_to_driver=False, include_dashboard=False)
        except (ConnectionError, RuntimeError, ValueError) as e:
            reason = " ".join(str(e).split())[:160]
            raise field_error(
                ConfigError,
                "--address",
                address,
                f"the HOST:PORT of a running Ray head, from `ray start --head` ({reason})",
            ) from None
    try:
        gpus = task_gpus
        if gpus is None:
            gpus = 1.0 if ray.cluster_resources().get("GPU", 0) > 0 else 0.0
        task = ray.remote(run_chunk).options(
            num_cpus=task_cpus, num_gpus=gpus, max_retries=max_retries, retry_exceptions=False
        )
        settings = {name: getattr(jax.config, name) for name in JAX_SETTINGS}
        spec_ref = ray.put(spec)
        pending = {
            task.remote(
                spec_ref,
                ChunkJob(str(out), c, batch, physics_threads, devices, settings, planner),
            ): c
            for c in chunks
        }
        n_done, size = n_resumed, chunk_size

        def report(last: str) -> None:
            if progress is not None:
                elapsed = time.perf_counter() - t0
                progress(SweepProgress(n_done, total, n_resumed, elapsed, size, last))

        notes = [f"{n_resumed} done before"] if n_resumed else []
        if chunks:
            notes.append(f"{len(chunks)} Ray tasks; each worker builds the models and compiles")
        report("; ".join(notes))
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            chunk = pending.pop(ready[0])
            try:
                result: ChunkDone = ray.get(ready[0])
            except Exception as e:
                for ref in pending:
                    ray.cancel(ref)
                raise _task_error(e, chunk, max_retries) from None
            n_done += len(chunk)
            size = min(size, result.chunk_size)
            names = ", ".join(result.files) or "committed before"
            last = (
                f"{names}: {result.n_planned} planned, {result.n_full} fully solved"
                f"{result.note} ({result.host} pid {result.pid})"
            )
            log.info(last)
            report(last)
    finally:
        if started:
            ray.shutdown()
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


def _task_error(error: BaseException, chunk: Sequence[SweepProblem], retries: int) -> Exception:
    """The error the driver raises for a failed task: the task's own ladderjax error, or a
    :class:`WorkerError` when its worker kept dying."""
    cause = _cause(error)
    if isinstance(cause, LadderjaxError):
        return cause
    first = chunk[0].index
    kind = type(error).__name__
    if "WorkerCrashed" in kind or "NodeDied" in kind or "ActorDied" in kind:
        return WorkerError(
            f"chunk of problem {first}: its Ray worker died {retries + 1} time(s) ({kind}); "
            "committed chunks are kept, --resume continues"
        )
    text = " ".join(str(cause).split())[:300]
    return WorkerError(f"chunk of problem {first}: task failed: {type(cause).__name__}: {text}")
