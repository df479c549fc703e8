"""Launch a sweep from its execution choices: JAX's settings, devices, executor, record.

:func:`launch_sweep` is what ``ladderjax sweep`` calls, once, with the sweep's inputs
(:class:`~ladderjax.sweep.spec.SweepSpec`) and its :class:`~ladderjax.sweep.execution.Execution`:

- JAX: float64 (the equilibrium LP), JAX's persistent compilation cache (under
  :data:`JAX_CACHE_DIR` unless one is set), and the platform (``--device``), checked usable;
- the devices: the local backend takes :func:`ladderjax.sweep.devices.select_devices` of the
  choice and records how many; the Ray backend records the choice (each worker picks its own);
- the physics threads of ``--validate`` default to the CPU cores;
- the resolved config's record: the input files and :func:`execution_record`;
- ``--workers auto`` resolved (:func:`ladderjax.sweep.execution.auto_workers`);
- then the driver on the backend's executor (:func:`ladderjax.sweep.local.run_sweep`'s
  :class:`~ladderjax.sweep.local.LocalExecutor`, with several workers the
  :class:`~ladderjax.sweep.processes.ProcessExecutor`, or
  :class:`~ladderjax.sweep.ray_backend.RayExecutor`), whose chunks the backend's own
  :class:`~ladderjax.sweep.grid_planner.GridPlanner` plans unless the caller hands it a
  planner (``planner``: one kept across sweeps of the same grid, or a stub that tests the
  sweep's mechanics without planning).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from ladderjax.config import load_hardware
from ladderjax.errors import ConfigError, LadderjaxError, field_error
from ladderjax.sweep.continuous import ContinuousExecutor
from ladderjax.sweep.devices import cpu_cores, select_devices
from ladderjax.sweep.driver import Executor, SweepResult, drive
from ladderjax.sweep.execution import AUTO, Execution, Platform, auto_workers, execution_record
from ladderjax.sweep.grid_planner import GridPlanner, PlanChunk
from ladderjax.sweep.local import LocalExecutor
from ladderjax.sweep.processes import ProcessExecutor
from ladderjax.sweep.progress import SweepProgress
from ladderjax.sweep.ray_backend import RayExecutor
from ladderjax.sweep.spec import SweepSpec

JAX_CACHE_DIR = Path.home() / ".cache" / "ladderjax" / "jax"
# --device's JAX platform names.
JAX_PLATFORMS: dict[Platform, str] = {"cpu": "cpu", "gpu": "cuda"}


class SweepFiles(NamedTuple):
    """The files a sweep's inputs were loaded from (recorded in the resolved config).

    Attributes:
        variants: The hardware variants YAML; ``ladders`` the ladder grid YAML.
    """

    variants: str | os.PathLike[str]
    ladders: str | os.PathLike[str]


class SweepStart(NamedTuple):
    """What a launched sweep is about to run (for a header line).

    Attributes:
        spec: The sweep; ``out`` its results folder.
        where: Where it runs, e.g. ``"2 cpu device(s)"`` or ``"Ray (local instance)"``.
    """

    spec: SweepSpec
    out: Path
    where: str


def run_record(
    files: SweepFiles | None, execution: Execution, spec: SweepSpec
) -> dict[str, object]:
    """What a sweep's resolved config records beside its inputs (not compared on resume): the
    input files, the design axes the hardware file expands into variants (``design_axes``:
    each axis' field and values, what the design maps are drawn over; absent where every
    variant is listed) and :func:`execution_record`."""
    record: dict[str, object] = {}
    if files is not None:
        record = {"variants_file": files.variants, "ladders_file": files.ladders}
        axes = load_hardware(files.variants).axes
        if axes:
            record["design_axes"] = [{"field": a.field, "values": list(a.values)} for a in axes]
    record["execution"] = execution_record(execution, spec)
    return record


def configure_jax(platform: Platform | None) -> None:
    """float64 (the equilibrium LP), JAX's persistent compilation cache, the platform.

    Raises:
        ConfigError: JAX cannot use ``platform`` here (one line naming ``--device``).
    """
    import jax

    jax.config.update("jax_enable_x64", True)
    if jax.config.jax_compilation_cache_dir is None:  # JAX_COMPILATION_CACHE_DIR wins
        jax.config.update("jax_compilation_cache_dir", str(JAX_CACHE_DIR))
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    if platform is not None:
        jax.config.update("jax_platforms", JAX_PLATFORMS[platform])
        try:
            jax.devices()
        except Exception as e:  # RuntimeError, or an AssertionError when no backend is left
            reason = " ".join(str(e).split())[:120] or f"no {platform} backend"
            raise field_error(
                ConfigError, "--device", platform, f"a device JAX can use here ({reason})"
            ) from None


def launch_sweep(
    spec: SweepSpec,
    out: str | Path,
    execution: Execution,
    resume: bool = False,
    files: SweepFiles | None = None,
    progress: Callable[[SweepProgress], None] | None = None,
    started: Callable[[SweepStart], None] | None = None,
    planner: PlanChunk | None = None,
) -> SweepResult:
    """Configure JAX, choose the devices and the executor, record them, run the sweep.

    Args:
        spec: The sweep (:func:`ladderjax.sweep.spec.load_sweep`).
        out: Results folder: new or empty, or (``resume``) one holding this sweep.
        execution: How it runs.
        resume: Continue the sweep in ``out``.
        files: The input files, recorded as ``variants_file`` and ``ladders_file``.
        progress: Called at the start and after each chunk.
        started: Called once the devices are chosen, before the results folder is touched.
        planner: Plans a chunk, in place of the backend's own
            :class:`~ladderjax.sweep.grid_planner.GridPlanner` of ``spec`` (this process's on
            the chosen devices; each worker's with ``--workers`` or Ray, pickled to them): a
            planner kept across sweeps of one grid, or a stub. ``--window`` needs a
            :class:`GridPlanner` (it drives the planner's coroutines on its engine).

    Returns:
        Where the table went and what was done.

    Raises:
        ConfigError: An unusable ``--device``, too many ``--devices``, Ray missing or
            unreachable, or a bad results folder.
        OutOfMemoryError: Out of device memory with a chunk of one problem.
        WorkerError: A Ray worker kept dying.
    """
    configure_jax(execution.platform)
    if execution.workers == AUTO:
        import jax

        n = auto_workers(execution, spec, jax.default_backend(), cpu_cores())
        execution = dataclasses.replace(execution, workers=n)
    if spec.physics is not None and execution.physics_threads is None:
        execution = dataclasses.replace(execution, physics_threads=cpu_cores())
    threads = 1 if execution.physics_threads is None else execution.physics_threads
    executor: Executor
    if execution.backend == "local" and execution.n_workers > 1:
        executor = ProcessExecutor(spec, out, execution, planner)
        where = f"{execution.n_workers} worker processes"
    elif execution.backend == "local":
        devices = select_devices(execution.devices)
        execution = dataclasses.replace(execution, devices=len(devices))
        plan_chunk = GridPlanner(spec, execution.batch, devices) if planner is None else planner
        if execution.window > 1 or execution.overlap:
            flag, value, allowed = (
                ("--window", execution.window, "1")
                if execution.window > 1
                else ("--overlap", True, "off")
            )
            if spec.mode != "batched":
                raise field_error(ConfigError, flag, value, f"{allowed} with --mode sequential")
            if not isinstance(plan_chunk, GridPlanner):
                raise LadderjaxError(f"{flag} drives a GridPlanner's engine, not a stub")
            executor = ContinuousExecutor(
                spec, out, plan_chunk, execution.window, threads, devices, execution.overlap
            )
        else:
            executor = LocalExecutor(spec, out, plan_chunk, threads, devices)
        where = f"{len(devices)} {devices[0].platform} device(s)"
    else:
        executor = RayExecutor(spec, out, execution, planner)  # a missing Ray: one line, here
        where = f"Ray ({execution.address or 'local instance'})"
    record = run_record(files, execution, spec)
    if started is not None:
        started(SweepStart(spec, Path(out), where))
    return drive(spec, out, executor, execution.chunk, resume, record, progress)
