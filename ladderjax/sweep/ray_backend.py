"""The Ray executor (``ladderjax sweep --backend ray``): a sweep's chunks as Ray tasks.

The driver (:mod:`ladderjax.sweep.driver`, in the ``ladderjax sweep`` process) checks the results
folder, lists the problems with no committed row and cuts them into chunks, as for the local
executor; :class:`RayExecutor` submits each chunk as one Ray task (every chunk at once; Ray's
scheduler places them) and hands the outcomes back as the tasks finish. The task
(:func:`run_chunk`) plans the chunk on a :class:`~ladderjax.sweep.grid_planner.GridPlanner` kept
by its worker process (a worker builds the grid's setup and compiles once, then plans chunk
after chunk), shards it over the worker's devices (``--devices``), rolls it out in physics with
``--validate``, and commits its rows itself into the results folder under the chunk's key (its
first problem's index, ``chunks/chunk-pNNNNN.parquet``), the same store that ``--resume`` reads.
Progress comes through the driver's callback, as a local sweep's, with the worker's host and
process; the table is the local backend's.

Out of memory: a task reports it (:class:`~ladderjax.sweep.chunk.OutOfMemory`, nothing
committed) and the driver's one policy cuts the chunk and resubmits the pieces, as for the local
executor.

Faults. A task whose worker process (or node) dies is run again by Ray, up to ``max_retries``
times. The rerun first looks for the keyed chunk file of its own problems and plans only the
problems it does not hold, and a keyed chunk file is created only if it does not exist yet
(:func:`ladderjax.sweep.store.write_chunk`): a worker killed before, during or after its commit
loses nothing and duplicates nothing. A task that raises (bad input) is not retried: the driver
stops, this executor cancels the other tasks, and the task's error is raised; committed chunks
stay and ``--resume`` continues.

Requirements: the results folder is the same path on every node (one machine, or a shared file
system); every node has ladderjax installed (``pip install 'ladderjax[ray]'``). JAX's settings
that matter to the rows (``jax_enable_x64``, the platform, the persistent compilation cache) are
copied from the driver into each task. Ray is imported only here, lazily: the local backend does
not need it.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

from ladderjax.errors import ConfigError, LadderjaxError, field_error
from ladderjax.sweep.chunk import ChunkOutcome
from ladderjax.sweep.devices import ALL, DeviceChoice
from ladderjax.sweep.driver import Chunk, SweepResult, drive
from ladderjax.sweep.execution import MAX_RETRIES, Execution, execution_record
from ladderjax.sweep.grid_planner import PlanChunk
from ladderjax.sweep.progress import SweepProgress
from ladderjax.sweep.spec import SweepProblem, SweepSpec
from ladderjax.sweep.worker import chunk_job, jax_settings, run_chunk

log = logging.getLogger(__name__)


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


def _cause(error: BaseException) -> BaseException:
    """The task's own error inside Ray's wrapper (``RayTaskError.cause``), if it has one."""
    cause = getattr(error, "cause", None)
    return cause if isinstance(cause, BaseException) else error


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


class RayExecutor:
    """Runs every chunk taken as a Ray task (:func:`run_chunk`); outcomes as they finish.

    Entering it joins the Ray cluster (``execution.address``) unless Ray is initialised already
    (a caller's ``ray.init`` wins); leaving it cancels the tasks still running and shuts down
    the Ray instance it started.

    Args:
        spec: The sweep; ``out`` its results folder (resolved to an absolute path for the
            workers).
        execution: Its execution choices (``batch``, ``devices`` per worker, ``physics_threads``,
            ``address``, ``task_cpus``, ``task_gpus``, ``max_retries``).
        planner: Plans a chunk on the worker (default: the worker's :class:`GridPlanner`); it is
            pickled to the workers.

    Raises:
        ConfigError: Ray is not installed.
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
        self._ray = import_ray()
        self.spec, self.out, self.execution, self.planner = spec, Path(out), execution, planner
        self._started = False
        self._pending: dict[Any, Chunk] = {}
        self._task: Any = None
        self._spec_ref: Any = None
        self._jax_settings: dict[str, Any] = {}

    def __enter__(self) -> RayExecutor:
        ray, ex = self._ray, self.execution
        self._started = not ray.is_initialized()
        if self._started:
            try:
                ray.init(address=ex.address, log_to_driver=False, include_dashboard=False)
            except (ConnectionError, RuntimeError, ValueError) as e:
                self._started = False
                reason = " ".join(str(e).split())[:160]
                raise field_error(
                    ConfigError,
                    "--address",
                    ex.address,
                    f"the HOST:PORT of a running Ray head, from `ray start --head` ({reason})",
                ) from None
        gpus = ex.task_gpus
        if gpus is None:
            gpus = 1.0 if ray.cluster_resources().get("GPU", 0) > 0 else 0.0
        self._task = ray.remote(run_chunk).options(
            num_cpus=1.0 if ex.task_cpus is None else ex.task_cpus,
            num_gpus=gpus,
            max_retries=ex.max_retries,
            retry_exceptions=False,
        )
        self._jax_settings = jax_settings()
        self._spec_ref = ray.put(self.spec)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        for ref in self._pending:
            self._ray.cancel(ref)
        self._pending.clear()
        if self._started:
            self._ray.shutdown()
            self._started = False

    def start_note(self, n_chunks: int) -> str:
        return f"{n_chunks} Ray tasks; each worker builds the models and compiles"

    def submit(self, chunk: Chunk) -> None:
        job = chunk_job(self.execution, self.out, chunk, self._jax_settings, self.planner)
        self._pending[self._task.remote(self._spec_ref, job)] = chunk

    def wait(self) -> ChunkOutcome:
        ready, _ = self._ray.wait(list(self._pending), num_returns=1)
        chunk = self._pending.pop(ready[0])
        try:
            return self._ray.get(ready[0])
        except Exception as e:
            raise _task_error(e, chunk, self.execution.max_retries) from None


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
            :func:`ladderjax.sweep.local.run_sweep`.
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
        ConfigError: Ray missing, bad settings, or (as the local backend) a bad results folder.
        WorkerError: A chunk's worker died more than ``max_retries`` times.
        OutOfMemoryError: Out of device memory with a chunk of one problem.
    """
    import_ray()  # a missing Ray first, before the settings
    execution = Execution(
        backend="ray",
        chunk=chunk_size,
        batch=batch,
        devices=devices,
        physics_threads=physics_threads,
        address=address,
        task_cpus=task_cpus,
        task_gpus=task_gpus,
        max_retries=max_retries,
    )
    if record is None:
        record = {"execution": execution_record(execution, spec)}
    executor = RayExecutor(spec, out, execution, planner)
    return drive(spec, out, executor, chunk_size, resume, record, progress)
