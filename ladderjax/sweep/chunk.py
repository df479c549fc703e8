"""One chunk of a sweep: plan it, roll it out in physics, commit its rows.

:func:`plan_and_commit` is what every executor runs for a chunk (:mod:`ladderjax.sweep.local` in
this process, :mod:`ladderjax.sweep.ray_backend` in a Ray task); the driver
(:mod:`ladderjax.sweep.driver`) decides which chunks to run and what to do with the outcome.

A chunk's plans are saved first, then (with ``spec.physics``, ``sweep --validate``) rolled out in
physics (:mod:`ladderjax.sweep.physics`) so that their rows get the physics columns, then its rows
are committed in one atomic file (:mod:`ladderjax.sweep.store`): a committed row has its plan and
its physics columns, and a killed sweep resumes with no row lost or duplicated.

Planning that runs out of device memory (XLA's ``RESOURCE_EXHAUSTED``) commits nothing and is
reported as :class:`OutOfMemory`, never raised: the driver's one out-of-memory policy decides what
happens next, whichever executor ran the chunk. Any other error is raised.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import save_plan
from ladderjax.sweep.grid_planner import PlanChunk
from ladderjax.sweep.physics import validate_chunk
from ladderjax.sweep.rows import physics_columns, result_row
from ladderjax.sweep.spec import SweepProblem, SweepSpec
from ladderjax.sweep.store import chunk_path, plan_relpath, problem_key, read_keys, write_chunk

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type


class ChunkDone(NamedTuple):
    """A chunk whose rows are committed.

    Attributes:
        chunk: The chunk's problems.
        files: The chunk files committed (names); empty when every row was there before (a
            rerun of a keyed chunk that a dead attempt had committed).
        n_planned: Problems planned (the chunk less the rows committed before).
        n_full: Of those, fully solved.
        note: The physics outcomes (``--validate``), else empty.
        host: The machine it ran on; ``pid`` its process.
    """

    chunk: tuple[SweepProblem, ...]
    files: tuple[str, ...]
    n_planned: int
    n_full: int
    note: str
    host: str
    pid: int


class OutOfMemory(NamedTuple):
    """A chunk whose planning ran out of device memory; nothing of it was committed.

    Attributes:
        chunk: The chunk's problems.
    """

    chunk: tuple[SweepProblem, ...]


ChunkOutcome = ChunkDone | OutOfMemory


def is_out_of_memory(error: BaseException) -> bool:
    """Whether ``error`` is XLA's out-of-memory error (status ``RESOURCE_EXHAUSTED``)."""
    return "RESOURCE_EXHAUSTED" in str(error)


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


def commit_planned(
    spec: SweepSpec,
    out: Path,
    chunk: Sequence[SweepProblem],
    plans: Sequence[Plan],
    physics_threads: int = 1,
    devices: Sequence[Device] | None = None,
    keyed: bool = False,
) -> ChunkDone:
    """Commit the plans of ``chunk``'s problems (:func:`commit_chunk`) and say what was done."""
    path, note = commit_chunk(spec, out, chunk, plans, physics_threads, devices, keyed=keyed)
    files = () if path is None else (path.name,)
    n_full = sum(plan.fully_solved for plan in plans)
    return ChunkDone(
        tuple(chunk), files, len(chunk), n_full, note, socket.gethostname(), os.getpid()
    )


def not_committed(spec: SweepSpec, out: Path, chunk: Sequence[SweepProblem]) -> list[SweepProblem]:
    """The chunk's problems that no keyed chunk file of one of its problems holds (a keyed
    chunk is named by its first problem, so a rerun of it finds what an earlier attempt
    committed)."""
    done = set()
    for p in chunk:
        path = chunk_path(out, p.index)
        if path.is_file():
            done |= read_keys(path)
    return [p for p in chunk if problem_key(spec, p) not in done]


def plan_and_commit(
    spec: SweepSpec,
    out: Path,
    chunk: Sequence[SweepProblem],
    planner: PlanChunk,
    physics_threads: int = 1,
    devices: Sequence[Device] | None = None,
    keyed: bool = False,
) -> ChunkOutcome:
    """Plan a chunk in one call of ``planner`` and commit it (:func:`commit_chunk`).

    Args:
        spec: The sweep; ``out`` its results folder; ``chunk`` the problems (one seed).
        planner: Plans the problems (:class:`ladderjax.sweep.grid_planner.GridPlanner`).
        physics_threads: Threads of the MuJoCo C rollout pool (with ``spec.physics``).
        devices: Local devices the MJX rollouts shard their lanes over.
        keyed: Commit under the chunk's own name, once; the problems an earlier attempt at the
            same chunk committed are not planned again (:func:`not_committed`).

    Returns:
        :class:`ChunkDone`, or :class:`OutOfMemory` when planning ran out of device memory
        (then nothing is committed).
    """
    chunk = tuple(chunk)
    todo = not_committed(spec, out, chunk) if keyed else list(chunk)
    if not todo:
        return ChunkDone(chunk, (), 0, 0, "", socket.gethostname(), os.getpid())
    try:
        plans = planner(todo)
    except Exception as e:
        if not is_out_of_memory(e):
            raise
        return OutOfMemory(chunk)
    done = commit_planned(spec, out, todo, plans, physics_threads, devices, keyed=keyed)
    return done._replace(chunk=chunk)
