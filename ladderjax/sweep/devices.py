"""Which local devices a sweep shards its batched calls over (``ladderjax sweep --devices``).

``--devices all`` (the default) takes every local device of JAX's default backend, ``--devices
N`` the first N. The planner's engine (:class:`ladderjax.planner.engine.Engine`) and the MJX
rollouts (:func:`ladderjax.physics.backend_mjx.rollout_mjx`) shard their sample / lane axis over
a 1-D mesh of them; with one device nothing is sharded.

The CPU backend has one exception. Forced host devices
(``XLA_FLAGS=--xla_force_host_platform_device_count=N``) share one intra-op thread pool of
``max(cores, N)`` threads, and jaxlib 0.10's batched LAPACK kernels (Cholesky, LU solve, ...)
run on a thread of that pool, split their batch into tasks on the same pool and block until
those finish. When every device of a sharded call is inside such a kernel at once and the
devices hold every thread of the pool, no thread is left to run the tasks: the process hangs
(seen here with 4 host devices on 2 cores; a gdb backtrace shows every ``tf_XLAEigen`` thread in
``jax::ParallelBatchMap`` -> ``BlockingCounter::Wait`` under ``lapack_dgetrf_ffi`` /
``lapack_dpotrf_ffi``). The planner and MJX keep at most one LAPACK call in flight per device,
so a mesh of at most ``threads - 1`` host devices always leaves a thread free:
:func:`cpu_device_limit`. ``all`` stops there on CPU; a larger ``N`` is an error. GPUs
(cuSOLVER) are not affected.
"""

from __future__ import annotations

import logging
import os
from typing import TYPE_CHECKING, Literal

import jax

from ladderjax.errors import ConfigError, field_error

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

log = logging.getLogger(__name__)

DeviceChoice = int | Literal["all"]
ALL: Literal["all"] = "all"


def cpu_cores() -> int:
    """CPU cores this process may use (what XLA sizes its intra-op pool by)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def cpu_device_limit(n_host_devices: int, cores: int | None = None) -> int:
    """The most host devices one sharded call may span without the LAPACK pool deadlock.

    Args:
        n_host_devices: CPU devices of the process (forced host devices).
        cores: CPU cores of the process (default: its affinity).

    Returns:
        ``max(cores, n_host_devices) - 1`` (the intra-op pool's threads less one), at least 1.
    """
    threads = max(cpu_cores() if cores is None else cores, n_host_devices)
    return max(1, threads - 1)


def parse_devices(text: str) -> DeviceChoice:
    """``--devices`` from the command line: ``"all"`` or an integer >= 1.

    Raises:
        ConfigError: Anything else (one line naming the flag).
    """
    if text.strip().lower() == ALL:
        return ALL
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise field_error(ConfigError, "--devices", text, "'all' or an integer >= 1")
    return n


def select_devices(choice: DeviceChoice = ALL) -> tuple[Device, ...]:
    """The local devices of JAX's default backend that ``choice`` names.

    Args:
        choice: ``"all"`` or how many (the first ones).

    Returns:
        The devices, at least one.

    Raises:
        ConfigError: More devices than there are, or (CPU) more than :func:`cpu_device_limit`.
    """
    devices = tuple(jax.local_devices())
    n = len(devices)
    platform = devices[0].platform
    limit = cpu_device_limit(n) if platform == "cpu" else n
    if choice == ALL:
        if limit < n:
            log.warning(
                "--devices all: sharding over %d of the %d host CPU devices (jaxlib's batched "
                "LAPACK deadlocks when the devices hold every thread of XLA's intra-op pool)",
                limit,
                n,
            )
        return devices[:limit]
    if isinstance(choice, bool) or not isinstance(choice, int) or choice < 1:
        raise field_error(ConfigError, "--devices", choice, "'all' or an integer >= 1")
    if choice > n:
        raise field_error(
            ConfigError, "--devices", choice, f"'all' or an integer in 1..{n} (local {platform})"
        )
    if choice > limit:
        raise field_error(
            ConfigError,
            "--devices",
            choice,
            f"'all' or an integer in 1..{limit} on the CPU backend ({n} host devices, "
            f"{max(cpu_cores(), n)} intra-op threads: one must stay free, or jaxlib's batched "
            "LAPACK deadlocks)",
        )
    return devices[:choice]
