"""The seed sets of a grid: one per (ladder, leg geometry of the variants), from the seed cache
or computed in worker processes (``ladderjax seeds`` computes them ahead of a sweep).

Variants that change neither the leg pitch ranges nor the shins share the stock robot's seeds
(their own IK and checks adapt them); the others get their own, since the legs' clearance to the
rungs decides the foot holds' poses. Each computed set is cached as it finishes, so a killed run
keeps what it finished, and its seeds that are themselves infeasible are appended to the cache's
log (:data:`ladderjax.planner.seed_cache.LOG_NAME`); one log line summarises the grid's sets.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Literal, NamedTuple

from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner import seed_cache
from ladderjax.planner.seed_setup import LegGeometry, SeedSet, leg_geometry, seed_job
from ladderjax.variants.hardware import HardwareVariant

log = logging.getLogger(__name__)

# Below this many seed sets, spawning worker processes costs more than it saves.
PARALLEL_SEEDS_MIN = 4

SetKey = tuple[int, LegGeometry]  # (ladder index, leg geometry)


class SeedSets(NamedTuple):
    """A grid's seed sets and how they were obtained.

    Attributes:
        entries: The seed set of each (ladder index, leg geometry).
        computed: How many were computed (the rest came from the cache).
        seconds: Wall time of loading and computing them.
        folder: The seed cache folder (``None``: no cache).
    """

    entries: Mapping[SetKey, SeedSet]
    computed: int
    seconds: float
    folder: Path | None

    @property
    def n_seeds(self) -> int:
        """Seeds (destination stances) over all sets."""
        return sum(len(e.seeds) for e in self.entries.values())

    @property
    def infeasible(self) -> list[str]:
        """The notes of the seeds that are themselves infeasible, over all sets."""
        return [n for e in self.entries.values() for n in e.infeasible]

    def summary(self) -> str:
        """One line: sets, computed, time, infeasible seeds and where they are listed."""
        notes = self.infeasible
        where = None if self.folder is None else self.folder / seed_cache.LOG_NAME
        listed = f"; each listed in {where}" if where is not None and notes else ""
        return (
            f"seeds: {len(self.entries)} seed set(s), {self.computed} computed in "
            f"{self.seconds:.0f} s; {len(notes)} of {self.n_seeds} seeds are themselves "
            f"infeasible (the planner's IK repairs or rejects them){listed}"
        )


def set_keys(n_ladders: int, variants: Sequence[HardwareVariant]) -> list[SetKey]:
    """The (ladder index, leg geometry) of every seed set a grid needs, sorted."""
    return sorted({(li, leg_geometry(v)) for v in variants for li in range(n_ladders)})


def _keep(folder: Path | None, key: str, entry: SeedSet) -> None:
    """Cache a computed seed set and log its infeasible seeds in the cache's log."""
    seed_cache.store(folder, key, entry)
    seed_cache.append_log(folder, entry.infeasible)


def seed_sets(
    ladders: Sequence[LadderSpec],
    variants: Sequence[HardwareVariant],
    rungs: int,
    workers: int | None = None,
    cache_dir: Path | Literal["default"] | None = "default",
) -> SeedSets:
    """Every seed set of the (ladders x variants) grid climbing ``rungs`` cycles.

    Args:
        ladders: The grid's ladders.
        variants: Its variants (only their leg geometries matter).
        rungs: Climbing cycles after the mount.
        workers: Processes computing the missing sets (default: one per CPU core); spawned
            when at least ``PARALLEL_SEEDS_MIN`` sets are missing, else computed in this process.
        cache_dir: The seed cache (:mod:`ladderjax.planner.seed_cache`; ``"default"``: its
            default folder, ``None``: none: every set is computed).

    Returns:
        The sets, logged in one line (:meth:`SeedSets.summary`).
    """
    t0 = time.perf_counter()
    keys = set_keys(len(ladders), variants)
    jobs = [(ladders[li], legs, rungs) for li, legs in keys]
    folder = seed_cache.default_dir() if cache_dir == "default" else cache_dir
    names = [seed_cache.entry_key(*job) for job in jobs]
    results: list[SeedSet | None] = [seed_cache.load(folder, name) for name in names]
    todo = [i for i, r in enumerate(results) if r is None]
    if folder is not None:
        log.info("seeds: %d of %d from the cache in %s", len(jobs) - len(todo), len(jobs), folder)
    n_workers = min(len(todo), os.cpu_count() or 1) if workers is None else workers
    if n_workers > 1 and len(todo) >= PARALLEL_SEEDS_MIN:
        # Separate processes (spawned: the parent may hold JAX's threads), one seed set each.
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
            futures = {pool.submit(seed_job, jobs[i]): i for i in todo}
            for future in as_completed(futures):
                i = futures[future]
                results[i] = entry = future.result()
                _keep(folder, names[i], entry)
    else:
        for i in todo:
            results[i] = entry = seed_job(jobs[i])
            _keep(folder, names[i], entry)
    entries: dict[SetKey, SeedSet] = {}
    for key, entry in zip(keys, results, strict=True):
        assert entry is not None  # every set was loaded or computed above
        entries[key] = entry
    sets = SeedSets(entries, len(todo), time.perf_counter() - t0, folder)
    log.info("%s", sets.summary())
    for note in sets.infeasible[:3] if folder is None else []:
        log.info("  %s", note)
    return sets
