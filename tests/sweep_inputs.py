"""Tiny sweep inputs shared by the sweep and scale-out tests (``test_sweep``, ``test_scaleout``,
``test_sweep_driver``, ``test_sweep_execution``), and a planner stub for the tests of the sweep's
mechanics.

2 ladders (90 deg, 0.30 and 0.35 m, 6 rungs) x 2 variants (stock, leg pitch +10 deg), and tiny
planner settings that keep rows deterministic: 4 samples, mount only, one attempt, a time limit
that never binds (``max_attempts`` bounds the work).

The session's reference sweep of these inputs (``reference_sweep`` in ``tests/conftest.py``)
plans them for real, once; tests of the driver's mechanics (resume, chunks, out of memory,
worker processes, Ray tasks, commit) plan with :class:`StoredPlans`, which hands back the
reference's saved plans, so that they compare against the reference's rows without planning
again.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Sequence
from pathlib import Path

import jax

from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import load_plan
from ladderjax.planner.settings import PlannerSettings
from ladderjax.sweep.physics import SweepPhysics
from ladderjax.sweep.spec import SweepProblem, SweepSpec, load_sweep
from ladderjax.sweep.store import plan_relpath

GRID_YAML = "base: {n_rungs: 6}\nincline_deg: [90]\nrung_spacing_m: [0.30, 0.35]\n"
HARDWARE_YAML = "variants:\n  - name: stock\n  - name: legpitch+10\n    leg_pitch_extra_deg: 10.0\n"
TINY = (
    *("--mode", "batched", "--samples", "4", "--rungs", "0", "--max-attempts", "1"),
    *("--time-limit", "900"),
)
TINY_SETTINGS = PlannerSettings(n_samples=4, time_limit_s=900.0, rungs=0, max_attempts=1)
TIMING_COLUMNS = ["plan_time_s"]
# The reference sweep: 2 seeds, samples per compiled call, problems per chunk.
REFERENCE_SEEDS = (0, 1)
REFERENCE_BATCH = 16
REFERENCE_CHUNK = 4
OUT_OF_MEMORY = "RESOURCE_EXHAUSTED: Out of memory while trying to allocate 123 bytes."


def write_inputs(folder: Path) -> Path:
    """``folder`` with ``grid.yaml`` and ``hw.yaml`` written into it."""
    (folder / "grid.yaml").write_text(GRID_YAML)
    (folder / "hw.yaml").write_text(HARDWARE_YAML)
    return folder


def tiny_spec(
    inputs: Path,
    seeds: Sequence[int] = REFERENCE_SEEDS,
    variants: Sequence[str] | None = None,
    physics: SweepPhysics | None = None,
) -> SweepSpec:
    """The sweep of the inputs in ``inputs`` with the tiny settings (batched mode), as
    ``ladderjax sweep`` with :data:`TINY` and ``--seeds len(seeds)`` loads it."""
    return load_sweep(
        inputs / "hw.yaml", inputs / "grid.yaml", variants, seeds, TINY_SETTINGS, physics=physics
    )


def sweep_args(inputs: Path, out: Path, tiny: tuple[str, ...], *extra: str) -> list[str]:
    """``ladderjax sweep`` arguments on the inputs in ``inputs`` into ``out``."""
    return [
        "sweep",
        "--variants",
        str(inputs / "hw.yaml"),
        "--ladders",
        str(inputs / "grid.yaml"),
        "--out",
        str(out),
        *tiny,
        *extra,
    ]


class StoredPlans:
    """A planner stub (a :data:`~ladderjax.sweep.grid_planner.PlanChunk`): each problem's plan
    saved by a finished sweep of the same grid (``folder``, the reference sweep), read with
    ``load_plan``; cheap, deterministic, and picklable (worker processes, Ray tasks).

    Args:
        folder: The finished sweep's results folder; ``spec`` the sweep being planned.
        log: A folder for ``calls.txt`` (one line per call: its problems' indexes, then the
            process id) and the ``killed`` marker; with ``kill``, required.
        oom_above: Calls of more problems raise XLA's out-of-memory error (``RESOURCE_EXHAUSTED``).
        kill: The process planning this problem (by index) kills itself with SIGKILL once,
            before returning the chunk's plans (the ``killed`` marker in ``log`` holds its pid).

    Attributes:
        calls: The problems' indexes of every call made in this process, in order.
    """

    def __init__(
        self,
        folder: Path,
        spec: SweepSpec,
        log: Path | None = None,
        oom_above: int | None = None,
        kill: int | None = None,
    ) -> None:
        if kill is not None and log is None:
            raise ValueError("kill needs a log folder (for the marker)")
        self.folder, self.spec, self.log = folder, spec, log
        self.oom_above, self.kill = oom_above, kill
        self.calls: list[list[int]] = []

    def logged(self) -> list[tuple[list[int], int]]:
        """The calls logged in ``log/calls.txt`` by every process: (indexes, process id)."""
        assert self.log is not None
        lines = (self.log / "calls.txt").read_text().splitlines()
        return [([int(i) for i in a.split(",")], int(pid)) for a, pid in (s.split() for s in lines)]

    def __call__(self, chunk: Sequence[SweepProblem]) -> list[Plan]:
        indexes = [p.index for p in chunk]
        self.calls.append(indexes)
        if self.log is not None:
            with (self.log / "calls.txt").open("a") as f:
                f.write(f"{','.join(map(str, indexes))} {os.getpid()}\n")
        if self.oom_above is not None and len(chunk) > self.oom_above:
            raise jax.errors.JaxRuntimeError(OUT_OF_MEMORY)
        plans = []
        for p in chunk:
            variant = self.spec.variants[p.variant_index].name
            ladder = self.spec.ladders[p.ladder_index]
            plans.append(
                load_plan(self.folder / plan_relpath(variant, p.ladder_index, ladder, p.seed))
            )
        if self.kill in indexes:
            assert self.log is not None
            marker = self.log / "killed"
            if not marker.exists():
                marker.write_text(str(os.getpid()))
                os.kill(os.getpid(), signal.SIGKILL)
        return plans
