"""How a sweep runs (not what it plans): backend, chunks, batch, devices, Ray's resources.

An :class:`Execution` is checked once, in ``__post_init__``; the command line, the library's
:func:`ladderjax.sweep.launch.launch_sweep` and the backends' ``run_sweep`` / ``run_sweep_ray``
construct it and trust it. None of it is an input of the sweep (a resume may change any of it:
:func:`ladderjax.sweep.spec.sweep_inputs`), but :func:`execution_record` writes it into the
resolved config beside the results, so that each run can be reproduced. Errors name the command
line's flags (``--chunk``, ``--devices``, ...), which the fields mirror.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from ladderjax.errors import ConfigError, field_error
from ladderjax.sweep.devices import ALL, DeviceChoice
from ladderjax.sweep.spec import SweepSpec

Backend = Literal["local", "ray"]
Workers = int | Literal["auto"]
AUTO = "auto"
# ``--workers auto``'s ceiling: each worker holds the grid's models and compiled programs (~2 GB).
MAX_AUTO_WORKERS = 4
Platform = Literal["cpu", "gpu"]
BACKENDS: tuple[Backend, ...] = ("local", "ray")
PLATFORMS: tuple[Platform, ...] = ("cpu", "gpu")
MAX_RETRIES = 3


def _check_int(flag: str, value: object, lo: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise field_error(ConfigError, flag, value, f"an integer >= {lo}")


@dataclass(frozen=True)
class Execution:
    """How a sweep runs.

    Attributes:
        backend: ``"local"`` (this process) or ``"ray"`` (one Ray task per chunk).
        chunk: Problems planned together and committed as one file (at the start: out of
            memory halves it, :mod:`ladderjax.sweep.driver`).
        batch: Samples per compiled call of the planner's engine.
        workers: Local worker processes planning chunks at once (local backend; 1: this
            process, :mod:`ladderjax.sweep.processes`), or ``"auto"`` (:func:`auto_workers`,
            resolved by the launcher). Each builds the grid and compiles; rows do not depend
            on it.
        window: Chunks planned at once in one stream of engine rounds (local backend, batched
            mode; :mod:`ladderjax.sweep.continuous`): a finished problem's place in the
            rounds goes to the next chunk's problems. 1: one chunk at a time, in lockstep.
        overlap: The continuous executor's planners in two groups whose rounds alternate, the
            host advancing one group while the engine evaluates the other
            (:class:`~ladderjax.planner.drivers.Overlapped`; local backend, batched mode, one
            worker). Rows do not depend on it.
        platform: JAX's platform, ``"cpu"`` or ``"gpu"`` (``None``: JAX's default).
        devices: Local devices each batched call shards over: ``"all"`` or how many (the
            first ones; with Ray, on each worker).
        physics_threads: Threads of the MuJoCo C rollout pool of ``--validate`` (``None``: the
            CPU cores).
        address: Ray: the cluster's head ``HOST:PORT`` or ``"auto"`` (``None``: ``RAY_ADDRESS``,
            else a Ray instance on this machine).
        task_cpus: Ray: CPUs a task reserves (``None``: 1).
        task_gpus: Ray: GPUs a task reserves (``None``: 1 if the cluster has GPUs, else 0).
        max_retries: Ray: reruns of a task whose worker died.

    Raises:
        ConfigError: A value out of range, or a Ray setting with the local backend (one line
            naming the flag).
    """

    backend: Backend = "local"
    chunk: int = 8
    batch: int = 64
    workers: Workers = 1
    window: int = 1
    overlap: bool = False
    platform: Platform | None = None
    devices: DeviceChoice = ALL
    physics_threads: int | None = None
    address: str | None = None
    task_cpus: float | None = None
    task_gpus: float | None = None
    max_retries: int = MAX_RETRIES

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise field_error(ConfigError, "--backend", self.backend, "'local' or 'ray'")
        if self.platform is not None and self.platform not in PLATFORMS:
            raise field_error(ConfigError, "--device", self.platform, "'cpu', 'gpu' or None")
        _check_int("--chunk", self.chunk, 1)
        _check_int("--batch", self.batch, 1)
        _check_int("--window", self.window, 1)
        if self.workers != AUTO:
            _check_int("--workers", self.workers, 1)
            if self.workers > 1 and self.backend != "local":
                raise field_error(ConfigError, "--workers", self.workers, "1 with --backend ray")
            if self.workers > 1 and self.window > 1:
                raise field_error(ConfigError, "--workers", self.workers, "1 with --window > 1")
        if self.window > 1 and self.backend != "local":
            raise field_error(ConfigError, "--window", self.window, "1 with --backend ray")
        if not isinstance(self.overlap, bool):
            raise field_error(ConfigError, "--overlap", self.overlap, "True or False")
        if self.overlap and self.backend != "local":
            raise field_error(ConfigError, "--overlap", self.overlap, "off with --backend ray")
        if self.overlap and self.workers != AUTO and self.workers > 1:
            raise field_error(ConfigError, "--workers", self.workers, "1 with --overlap")
        if self.devices != ALL:
            _check_int("--devices", self.devices, 1)
        if self.physics_threads is not None:
            _check_int("--physics-threads", self.physics_threads, 1)
        for flag, value in (
            ("--address", self.address),
            ("--task-cpus", self.task_cpus),
            ("--task-gpus", self.task_gpus),
        ):
            if value is not None and self.backend != "ray":
                raise field_error(ConfigError, flag, value, "it only with --backend ray")
        for flag, value in (("--task-cpus", self.task_cpus), ("--task-gpus", self.task_gpus)):
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
                raise field_error(ConfigError, flag, value, "a number >= 0")  # NaN too
        _check_int("max_retries", self.max_retries, 0)

    @property
    def n_workers(self) -> int:
        """``workers`` once resolved (``"auto"`` is resolved by the launcher: 1 until then)."""
        return 1 if self.workers == AUTO else int(self.workers)


def parse_workers(text: str | int) -> Workers:
    """``--workers``: ``"auto"`` or a count (checked by :class:`Execution`).

    Raises:
        ConfigError: Neither (one line naming ``--workers``).
    """
    if text == AUTO or isinstance(text, int):
        return text
    try:
        return int(text)
    except ValueError:
        raise field_error(ConfigError, "--workers", text, "'auto' or an integer >= 1") from None


def auto_workers(execution: Execution, spec: SweepSpec, default_backend: str, cores: int) -> int:
    """``--workers auto``: one worker process per core (at most :data:`MAX_AUTO_WORKERS` and one
    per problem) for the local backend in sequential mode on JAX's CPU backend, where one
    problem keeps about one core busy; 1 otherwise (a batched sweep fills the device from one
    process, and several processes would each claim a GPU's memory)."""
    if execution.backend != "local" or execution.window > 1 or spec.mode != "sequential":
        return 1
    if default_backend != "cpu":
        return 1
    n_problems = len(spec.variants) * len(spec.ladders) * len(spec.seeds)
    return max(1, min(cores, MAX_AUTO_WORKERS, n_problems))


def execution_record(execution: Execution, spec: SweepSpec) -> dict[str, Any]:
    """The ``execution`` entry of the resolved config: chunk, batch, device, backend, devices,
    Ray's address (``backend="ray"``) and the physics threads (a sweep with ``spec.physics``).

    ``devices`` is as given: the launcher resolves ``"all"`` of the local backend to the count
    it shards over before recording it (:func:`ladderjax.sweep.launch.launch_sweep`).
    """
    record: dict[str, Any] = {
        "chunk": execution.chunk,
        "batch": execution.batch,
        "window": execution.window,
        "overlap": execution.overlap,
        "workers": execution.workers,
        "device": execution.platform,
        "backend": execution.backend,
        "devices": execution.devices,
    }
    if execution.backend == "ray":
        record["address"] = execution.address
    if spec.physics is not None:
        record["physics_threads"] = execution.physics_threads
    return record
