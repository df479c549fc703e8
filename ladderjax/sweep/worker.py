"""One chunk planned in a worker process: what a Ray task and a local worker process run.

:func:`run_chunk` plans the chunk's problems that are not committed yet on the worker's
:class:`~ladderjax.sweep.grid_planner.GridPlanner` (kept by the process for the next chunk of the
same sweep: a worker builds the grid's setup and compiles once) and commits them under the
chunk's key (:func:`ladderjax.sweep.chunk.plan_and_commit` with ``keyed``), so that a chunk
rerun after its worker died plans only what is missing, and two workers never write the same
file. The driver's JAX settings travel with the job (:func:`jax_settings`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import jax

from ladderjax.sweep.chunk import ChunkOutcome, plan_and_commit
from ladderjax.sweep.devices import DeviceChoice, select_devices
from ladderjax.sweep.execution import Execution
from ladderjax.sweep.grid_planner import GridPlanner, PlanChunk
from ladderjax.sweep.spec import SweepProblem, SweepSpec, sweep_inputs

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

# JAX settings copied from the driver into every task (they decide precision, platform, cache).
JAX_SETTINGS = (
    "jax_enable_x64",
    "jax_platforms",
    "jax_compilation_cache_dir",
    "jax_persistent_cache_min_compile_time_secs",
)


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


def chunk_job(
    execution: Execution,
    out: Path,
    chunk: tuple[SweepProblem, ...],
    settings: Mapping[str, Any],
    planner: PlanChunk | None = None,
) -> ChunkJob:
    """The job of ``chunk`` under ``execution`` (results folder ``out`` made absolute for the
    workers; the physics threads 1 unless set), with the driver's JAX ``settings``."""
    threads = 1 if execution.physics_threads is None else execution.physics_threads
    return ChunkJob(
        str(out.resolve()), chunk, execution.batch, threads, execution.devices, settings, planner
    )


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


def run_chunk(spec: SweepSpec, job: ChunkJob) -> ChunkOutcome:
    """One task (on a worker): plan the chunk's problems not committed yet, commit them keyed.

    Args:
        spec: The sweep.
        job: The chunk and how to run it.

    Returns:
        What was committed, or that planning ran out of device memory (nothing committed).
    """
    _apply_jax_settings(job.jax_settings)
    devices = select_devices(job.devices)
    planner = job.planner or _grid_planner(spec, job.batch, devices)
    out = Path(job.out)
    return plan_and_commit(spec, out, job.chunk, planner, job.physics_threads, devices, keyed=True)


def warm_worker(spec: SweepSpec, job: ChunkJob, part: int = 0, n_parts: int = 1) -> int:
    """Build this worker's grid planner and compile share ``part`` of ``n_parts`` of its
    programs (JAX's persistent cache keeps them for the other workers), planning nothing;
    returns the process id."""
    _apply_jax_settings(job.jax_settings)
    _grid_planner(spec, job.batch, select_devices(job.devices)).warm_share(part, n_parts)
    return os.getpid()


def jax_settings() -> dict[str, Any]:
    """This process's values of :data:`JAX_SETTINGS` (for a :class:`ChunkJob`)."""
    return {name: getattr(jax.config, name) for name in JAX_SETTINGS}
