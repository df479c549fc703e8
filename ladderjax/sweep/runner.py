"""Run a sweep: plan its problems chunk by chunk, commit each chunk, assemble the table.

:func:`run_sweep` plans the problems that have no committed row yet (all of them on a fresh
run), chunk by chunk: each chunk's plans are saved, then its rows committed in one atomic file
(:mod:`ladderjax.sweep.store`), so a killed sweep resumes where it stopped with no row lost or
duplicated. An out-of-memory error from XLA (``RESOURCE_EXHAUSTED``) halves the chunk and the
chunk is tried again. With ``spec.physics`` (``sweep --validate``) each chunk's plans are also
rolled out in physics (:mod:`ladderjax.sweep.physics`) and their rows get the physics columns
before the chunk is committed.

:class:`GridPlanner` plans the chunks. It builds one planner :class:`~ladderjax.planner.run.Setup`
for the whole (variant x ladder) grid, on first use, and plans each chunk on the subset of its
problems: the planner's engine compiles its programs for the models it is built on (they are
constants of the compiled programs), so one setup per sweep compiles once, and a resumed sweep
builds the same setup and finds its programs in JAX's persistent compilation cache, whereas a
setup per chunk would compile again for every chunk. With several ``devices`` its engine shards
every batched call over them (:mod:`ladderjax.sweep.devices`), and so do the MJX rollouts of
``--validate``: planning rows do not depend on the devices (bit for bit); MJX trajectories agree
to rounding (the per-device programs have other shapes).

``--backend ray`` runs the same chunks as Ray tasks (:mod:`ladderjax.sweep.ray_backend`), each
committed by :func:`commit_chunk` into the same folder.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ladderjax.errors import ConfigError, LadderjaxError
from ladderjax.planner.plan import Plan, save_plan
from ladderjax.planner.run import Setup, build_setup, plan_all
from ladderjax.sweep.physics import validate_chunk
from ladderjax.sweep.progress import SweepProgress
from ladderjax.sweep.rows import physics_columns, result_row
from ladderjax.sweep.spec import (
    SweepProblem,
    SweepSpec,
    split_chunks,
    sweep_inputs,
    sweep_problems,
)
from ladderjax.sweep.store import (
    RowKey,
    assemble_results,
    done_keys,
    plan_relpath,
    prepare_dir,
    row_key,
    write_chunk,
)

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

log = logging.getLogger(__name__)

PlanChunk = Callable[[Sequence[SweepProblem]], list[Plan]]


class OutOfMemoryError(LadderjaxError, RuntimeError):
    """The device ran out of memory planning a single problem."""


def is_out_of_memory(error: BaseException) -> bool:
    """Whether ``error`` is XLA's out-of-memory error (status ``RESOURCE_EXHAUSTED``)."""
    return "RESOURCE_EXHAUSTED" in str(error)


def plan_or_none(plan_chunk: PlanChunk, chunk: Sequence[SweepProblem]) -> list[Plan] | None:
    """Plan ``chunk``; ``None`` on XLA's out-of-memory error (logged; the caller halves the
    chunk), :class:`OutOfMemoryError` if the chunk is a single problem."""
    try:
        return plan_chunk(chunk)
    except Exception as e:
        if not is_out_of_memory(e):
            raise
        if len(chunk) == 1:
            raise OutOfMemoryError(
                "out of device memory planning one problem (RESOURCE_EXHAUSTED); "
                "try a smaller --batch"
            ) from None
        log.warning(
            "out of memory with %d problems per chunk; trying %d", len(chunk), len(chunk) // 2
        )
        return None


class GridPlanner:
    """Plans chunks of a sweep on one setup of its whole (variant x ladder) grid.

    Args:
        spec: The sweep.
        batch: Samples per compiled call of the planner's engine.
        devices: Local devices the engine shards its calls over (``None``: JAX's default
            device, unsharded).
    """

    def __init__(
        self, spec: SweepSpec, batch: int = 64, devices: Sequence[Device] | None = None
    ) -> None:
        self.spec = spec
        self.batch = batch
        self.devices = None if devices is None else tuple(devices)
        self._setup: Setup | None = None

    def setup(self) -> Setup:
        """The grid's setup (built on the first call)."""
        if self._setup is None:
            t0 = time.perf_counter()
            try:
                self._setup = build_setup(
                    self.spec.ladders, self.spec.variants, self.spec.settings, batch=self.batch
                )
            except ValueError as e:
                if isinstance(e, LadderjaxError):
                    raise
                raise ConfigError(str(e)) from e
            if self.devices is not None and len(self.devices) > 1:
                engine = self._setup.engine.on_devices(self.devices)
                self._setup = dataclasses.replace(self._setup, engine=engine)
            log.info("built the grid's setup in %.1f s", time.perf_counter() - t0)
        return self._setup

    def __call__(self, problems: Sequence[SweepProblem]) -> list[Plan]:
        """Plan ``problems`` (one seed) together; one plan each, in order."""
        seeds = {p.seed for p in problems}
        if len(seeds) != 1:
            raise ValueError(f"a chunk plans one seed, got {sorted(seeds)}")
        setup = self.setup()
        n_ladders = len(self.spec.ladders)
        # build_setup is variant-major: lane v * len(ladders) + l.
        chosen = tuple(
            setup.problems[p.variant_index * n_ladders + p.ladder_index] for p in problems
        )
        settings = dataclasses.replace(self.spec.settings, seed=problems[0].seed)
        return plan_all(dataclasses.replace(setup, problems=chosen), settings, mode=self.spec.mode)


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


def _key(spec: SweepSpec, p: SweepProblem) -> RowKey:
    return row_key(spec.variants[p.variant_index].name, spec.ladders[p.ladder_index], p.seed)


def table_order(spec: SweepSpec) -> list[RowKey]:
    """Every row key in table order: variant, then ladder, then seed (config order)."""
    problems = sorted(
        sweep_problems(spec),
        key=lambda p: (p.variant_index, p.ladder_index, spec.seeds.index(p.seed)),
    )
    return [_key(spec, p) for p in problems]


def commit_chunk(
    spec: SweepSpec,
    out: Path,
    chunk: Sequence[SweepProblem],
    plans: Sequence[Plan],
    physics_threads: int = 1,
    devices: Sequence[Device] | None = None,
    keyed: bool = False,
) -> tuple[Path | None, str]:
    """Save the chunk's plans, validate them in physics (``spec.physics``), commit the rows.

    Args:
        spec: The sweep; ``out`` its results folder; ``chunk`` the problems of ``plans``.
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: Local devices the MJX rollouts shard their lanes over.
        keyed: Commit the rows under the chunk's own name (its first problem), once: a second
            commit of the same chunk (a rerun of a task that died after committing) writes
            nothing (:func:`ladderjax.sweep.store.write_chunk`).

    Returns:
        The chunk file (``None``: already committed) and a note of the physics outcomes (empty
        without validation).
    """
    rows = []
    for p, plan in zip(chunk, plans, strict=True):
        variant, ladder = spec.variants[p.variant_index], spec.ladders[p.ladder_index]
        rel = plan_relpath(variant.name, p.ladder_index, ladder, p.seed)
        save_plan(plan, (out / rel).with_suffix(""))  # writes .npz and .json
        rows.append(result_row(plan, variant, ladder, p.seed, rel))
    note = ""
    if spec.physics is not None:
        t0 = time.perf_counter()
        outcomes = validate_chunk(plans, spec.physics, physics_threads, devices)
        rows = [row | physics_columns(o) for row, o in zip(rows, outcomes, strict=True)]
        run = [o for o in outcomes if o is not None]
        n_ok = sum(o.success for o in run)
        note = (
            f"; physics: {n_ok}/{len(run)} plans completed in full "
            f"({spec.physics.backend}, {time.perf_counter() - t0:.1f} s)"
        )
    return write_chunk(out, rows, key=chunk[0].index if keyed else None), note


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
    """Plan every problem of ``spec`` into the results folder ``out``.

    Args:
        spec: The sweep (:func:`ladderjax.sweep.spec.load_sweep`).
        out: Results folder: new or empty, or (``resume``) one holding this sweep.
        chunk_size: Problems planned together and committed as one file.
        batch: Samples per compiled call of the planner's engine.
        resume: Continue the sweep in ``out``: committed chunks are kept, the rest is planned.
        record: More to write into the resolved config (input files, execution choices).
        progress: Called after each chunk (and once at the start).
        planner: Plans a chunk (default: a :class:`GridPlanner` of ``spec``).
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: Local devices the planner's engine and the MJX rollouts shard over (``None``:
            JAX's default device; :func:`ladderjax.sweep.devices.select_devices`).

    Returns:
        Where the table went and what was done.

    Raises:
        ConfigError: ``out`` is not empty without ``resume``, or holds other inputs.
        OutOfMemoryError: Out of device memory with a chunk of one problem.
    """
    t0 = time.perf_counter()
    out = Path(out)
    for name, value in (("chunk", chunk_size), ("physics_threads", physics_threads)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"{name} = {value!r} is not allowed; expected an integer >= 1")
    if record is None:
        execution: dict[str, Any] = {"chunk": chunk_size, "batch": batch}
        if spec.physics is not None:
            execution["physics_threads"] = physics_threads
        record = {"execution": execution}
    prepare_dir(out, sweep_inputs(spec), record, resume)
    problems = sweep_problems(spec)
    done = done_keys(out)
    todo = [p for p in problems if _key(spec, p) not in done]
    n_resumed = len(problems) - len(todo)
    plan_chunk = GridPlanner(spec, batch, devices) if planner is None else planner
    size = chunk_size

    def report(last: str) -> None:
        if progress is not None:
            n_done = len(problems) - len(todo)
            elapsed = time.perf_counter() - t0
            progress(SweepProgress(n_done, len(problems), n_resumed, elapsed, size, last))

    notes = [f"{n_resumed} done before"] if n_resumed else []
    if todo:
        notes.append("the first chunk builds the models and compiles the planner")
    report("; ".join(notes))
    queue = split_chunks(todo, size)
    while queue:
        chunk = queue.pop(0)
        plans = plan_or_none(plan_chunk, chunk)
        if plans is None:
            size = len(chunk) // 2
            queue = split_chunks([*chunk, *(p for c in queue for p in c)], size)
            report(f"out of memory: chunk size now {size}")
            continue
        path, note = commit_chunk(spec, out, chunk, plans, physics_threads, devices)
        assert path is not None  # numbered commits always write
        finished = {p.index for p in chunk}
        todo = [p for p in todo if p.index not in finished]
        n_full = sum(plan.fully_solved for plan in plans)
        last = f"{path.name}: {len(chunk)} planned, {n_full} fully solved{note}"
        log.info(last)
        report(last)
    parquet, csv = assemble_results(out, table_order(spec))
    return SweepResult(
        out=out,
        results_parquet=parquet,
        results_csv=csv,
        n_rows=len(problems),
        n_planned=len(problems) - n_resumed,
        n_resumed=n_resumed,
        chunk_size=size,
        wall_s=time.perf_counter() - t0,
    )
