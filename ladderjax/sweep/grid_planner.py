"""Plans chunks of a sweep on one planner setup of its whole (variant x ladder) grid.

:class:`GridPlanner` builds one planner :class:`~ladderjax.planner.run.Setup` for the whole grid,
on first use, and plans each chunk on the subset of its problems: the planner's engine compiles
its programs for the models it is built on (they are constants of the compiled programs), so one
setup per sweep compiles once, and a resumed sweep builds the same setup and finds its programs
in JAX's persistent compilation cache, whereas a setup per chunk would compile again for every
chunk. With several ``devices`` its engine shards every batched call over them
(:mod:`ladderjax.sweep.devices`): planning rows do not depend on the devices (bit for bit).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, NamedTuple

from ladderjax.errors import LadderjaxError
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.engine import Engine, ProgramUse
from ladderjax.planner.plan import Plan
from ladderjax.planner.protocol import Planner
from ladderjax.planner.run import Setup, build_setup, plan_all, warm_up
from ladderjax.planner.settings import Problem
from ladderjax.sweep.spec import SweepProblem, SweepSpec

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

log = logging.getLogger(__name__)

# Plans a chunk's problems (one seed): one plan each, in order.
PlanChunk = Callable[[Sequence[SweepProblem]], list[Plan]]


class TimeSpent(NamedTuple):
    """What a grid planner has spent so far (:meth:`GridPlanner.time_spent`): seconds building
    the models and the seed sets, warming the engine up, and each engine program's use (copies;
    the warm-up's calls not among them)."""

    models_s: float = 0.0
    seeds_s: float = 0.0
    warm_up_s: float = 0.0
    programs: Mapping[str, ProgramUse] = {}
    padded_batch: int = 0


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
        self._warm = False
        self.warm_up_s = 0.0

    def setup(self) -> Setup:
        """The grid's setup (built on the first call)."""
        if self._setup is None:
            t0 = time.perf_counter()
            self._setup = build_setup(
                self.spec.ladders, self.spec.variants, self.spec.settings, batch=self.batch
            )
            if self.devices is not None and len(self.devices) > 1:
                engine = self._setup.engine.on_devices(self.devices)
                self._setup = dataclasses.replace(self._setup, engine=engine)
            log.info("built the grid's setup in %.1f s", time.perf_counter() - t0)
        return self._setup

    def time_spent(self) -> TimeSpent:
        """What this planner has spent so far (zeros before its setup is built)."""
        if self._setup is None:
            return TimeSpent()
        engine = self._setup.engine
        used = {k: dataclasses.replace(v) for k, v in engine.programs_used.items()}
        setup = self._setup
        return TimeSpent(setup.build_s, setup.seeds_s, self.warm_up_s, used, engine.padded_batch)

    def _problem(self, setup: Setup, p: SweepProblem) -> Problem:
        """The setup's problem of ``p`` (build_setup is variant-major: v * len(ladders) + l)."""
        return setup.problems[p.variant_index * len(self.spec.ladders) + p.ladder_index]

    def planners(self, problems: Sequence[SweepProblem]) -> list[Planner]:
        """One planner coroutine per problem (each with its own seed), the engine warmed up
        first (:func:`ladderjax.planner.run.warm_up`; a cache hit after the first call): what a
        continuous executor drives on :attr:`engine`."""
        setup = self.setup()
        if not self._warm:
            used = setup.engine.programs_used
            before = {k: dataclasses.replace(v) for k, v in used.items()}
            self.warm_up_s = warm_up(setup, self.spec.settings)
            used.clear()  # the warm-up's calls are counted in warm_up_s, not as the programs' use
            used.update(before)
            self._warm = True
        out = []
        for p in problems:
            problem = self._problem(setup, p)
            settings = dataclasses.replace(self.spec.settings, seed=p.seed)
            out.append(plan_problem(problem, setup.engine.ctx, settings, self.spec.mode))
        return out

    def warm_share(self, part: int, n_parts: int) -> float:
        """Compile share ``part`` of ``n_parts`` of the engine's functions into JAX's
        persistent cache (:func:`ladderjax.planner.run.warm_up`), planning nothing; seconds."""
        return warm_up(self.setup(), self.spec.settings, part, n_parts)

    @property
    def engine(self) -> Engine:
        """The setup's engine (the setup is built on the first use)."""
        return self.setup().engine

    def __call__(self, problems: Sequence[SweepProblem]) -> list[Plan]:
        """Plan ``problems`` (one seed) together; one plan each, in order."""
        seeds = {p.seed for p in problems}
        if len(seeds) != 1:
            raise LadderjaxError(f"a chunk plans one seed, got {sorted(seeds)}")
        setup = self.setup()
        chosen = tuple(self._problem(setup, p) for p in problems)
        settings = dataclasses.replace(self.spec.settings, seed=problems[0].seed)
        return plan_all(dataclasses.replace(setup, problems=chosen), settings, mode=self.spec.mode)
