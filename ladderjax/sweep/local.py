"""The local executor: a sweep's chunks planned one at a time in this process.

:class:`LocalExecutor` plans each chunk the driver (:mod:`ladderjax.sweep.driver`) hands it on a
:class:`~ladderjax.sweep.grid_planner.GridPlanner` (one setup of the whole grid, compiled once)
over the chosen local devices, and commits it as the next numbered chunk file
(``chunks/chunk-NNNNN.parquet``). With several devices the planner's engine shards every batched
call over them, and so do the MJX rollouts of ``--validate``: planning rows do not depend on the
devices (bit for bit); MJX trajectories agree to rounding (the per-device programs have other
shapes). :func:`run_sweep` is the driver on this executor.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

from ladderjax.sweep.chunk import ChunkOutcome, plan_and_commit
from ladderjax.sweep.driver import Chunk, SweepResult, drive
from ladderjax.sweep.execution import Execution, execution_record
from ladderjax.sweep.grid_planner import GridPlanner, PlanChunk
from ladderjax.sweep.progress import SweepProgress
from ladderjax.sweep.spec import SweepSpec

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type


class LocalExecutor:
    """Plans and commits chunks in this process, one at a time, in the order taken.

    Args:
        spec: The sweep; ``out`` its results folder.
        planner: Plans a chunk (a :class:`GridPlanner` of ``spec``, or a stub).
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: Local devices the MJX rollouts shard over (the planner has its own).
    """

    max_in_flight: int | None = 1
    remote = False

    def __init__(
        self,
        spec: SweepSpec,
        out: str | Path,
        planner: PlanChunk,
        physics_threads: int = 1,
        devices: Sequence[Device] | None = None,
    ) -> None:
        self.spec, self.out, self.planner = spec, Path(out), planner
        self.physics_threads = physics_threads
        self.devices = None if devices is None else tuple(devices)
        self._taken: deque[Chunk] = deque()

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._taken.clear()

    def start_note(self, n_chunks: int) -> str:
        return "the first chunk builds the models and compiles the planner"

    def submit(self, chunk: Chunk) -> None:
        self._taken.append(chunk)

    def wait(self) -> ChunkOutcome:
        chunk = self._taken.popleft()
        return plan_and_commit(
            self.spec, self.out, chunk, self.planner, self.physics_threads, self.devices
        )


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    chunk_size: int = 8,
    batch: int = 64,
    resume: bool = False,
    record: Mapping[str, Any] | None = None,
    progress: Callable[[SweepProgress], None] | None = None,
    planner: PlanChunk | None = None,
    physics_threads: int = 1,
    devices: Sequence[Device] | None = None,
) -> SweepResult:
    """Plan every problem of ``spec`` into the results folder ``out``, in this process.

    Args:
        spec: The sweep (:func:`ladderjax.sweep.spec.load_sweep`).
        out: Results folder: new or empty, or (``resume``) one holding this sweep.
        chunk_size: Problems planned together and committed as one file.
        batch: Samples per compiled call of the planner's engine.
        resume: Continue the sweep in ``out``: committed chunks are kept, the rest is planned.
        record: What to write into the resolved config besides the inputs (default: the
            ``execution`` entry of these arguments, :func:`execution_record`).
        progress: Called after each chunk (and once at the start).
        planner: Plans a chunk (default: a :class:`GridPlanner` of ``spec``).
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: Local devices the planner's engine and the MJX rollouts shard over (``None``:
            JAX's default device; :func:`ladderjax.sweep.devices.select_devices`).

    Returns:
        Where the table went and what was done.

    Raises:
        ConfigError: A bad setting; ``out`` is not empty without ``resume``, or holds other
            inputs.
        OutOfMemoryError: Out of device memory with a chunk of one problem.
    """
    execution = Execution(
        chunk=chunk_size,
        batch=batch,
        devices=1 if devices is None else len(devices),
        physics_threads=physics_threads,
    )
    if record is None:
        record = {"execution": execution_record(execution, spec)}
    plan_chunk = GridPlanner(spec, batch, devices) if planner is None else planner
    executor = LocalExecutor(spec, out, plan_chunk, physics_threads, devices)
    return drive(spec, out, executor, chunk_size, resume, record, progress)
