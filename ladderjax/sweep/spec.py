"""What a sweep plans: every (hardware variant, ladder, planner seed), and how it is chunked.

A :class:`SweepSpec` is the sweep's inputs (ladders, variants, seeds, planner settings), checked
before anything runs. :func:`sweep_problems` lists its problems seed-major (every problem of
seed 0 first, so a partial sweep covers the whole grid once early), then variant, then ladder;
:func:`split_chunks` cuts that list into chunks that the planner runs together (one seed each,
since one ``plan_all`` call takes one seed). :func:`sweep_inputs` is the record of the inputs
that a resumed sweep must match. A spec with ``physics`` also validates every plan in physics
(``ladderjax sweep --validate``, :mod:`ladderjax.sweep.physics`).
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from ladderjax.config import load_grid, load_hardware, variants_by_name
from ladderjax.errors import ConfigError, SpecError, field_error
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.primitives import sequence
from ladderjax.planner.run import Mode, check_reachable
from ladderjax.planner.settings import PlannerSettings
from ladderjax.sweep.physics import SweepPhysics, physics_inputs
from ladderjax.variants.hardware import HardwareVariant

# The paper's hardware variants (configs/hardware.yaml).
PAPER_VARIANTS: tuple[str, ...] = (
    "stock",
    "legpitch+10",
    "knees-1.5cm",
    "legpitch+10_knees-1.5cm",
)
# The default sweep's (``ladderjax sweep`` without --variants): the stock robot and the paper's
# modified one (leg pitch +10 deg and shins 1.5 cm thinner), the paper's comparison.
DEFAULT_SWEEP_VARIANTS: tuple[str, ...] = ("stock", "legpitch+10_knees-1.5cm")


def _bad(field: str, value: object, allowed: str) -> ConfigError:
    err = field_error(ConfigError, field, value, allowed)
    assert isinstance(err, ConfigError)
    return err


def _check_int(field: str, value: object, lo: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise _bad(field, value, f"an integer >= {lo}")


@dataclass(frozen=True)
class SweepSpec:
    """The inputs of a sweep.

    Attributes:
        ladders: The ladders (grid order), distinct.
        variants: The hardware variants, names distinct.
        seeds: Planner seeds (distinct, >= 0); every (variant, ladder) is planned once per seed.
        settings: Planner settings; its ``seed`` is replaced by each of ``seeds``.
        mode: Planner mode, ``"batched"`` or ``"sequential"``.
        physics: Validate every plan in physics with these settings and add the physics
            columns to its row; ``None``: plan only.

    Raises:
        ConfigError: An empty or repeating field, a bad planner setting, or more climbing
            cycles (``settings.rungs``) than a ladder has rungs for.
    """

    ladders: tuple[LadderSpec, ...]
    variants: tuple[HardwareVariant, ...]
    seeds: tuple[int, ...]
    settings: PlannerSettings = field(default_factory=PlannerSettings)
    mode: Mode = "batched"
    physics: SweepPhysics | None = None

    def __post_init__(self) -> None:
        if not self.ladders or len(set(self.ladders)) != len(self.ladders):
            raise _bad("ladders", len(self.ladders), "a non-empty list of distinct ladders")
        names = [v.name for v in self.variants]
        if not names or len(set(names)) != len(names):
            raise _bad("variants", names, "a non-empty list with distinct names")
        if not self.seeds or len(set(self.seeds)) != len(self.seeds):
            raise _bad("seeds", list(self.seeds), "a non-empty list of distinct seeds")
        for seed in self.seeds:
            _check_int("seeds", seed, 0)
        if not isinstance(self.settings, PlannerSettings):
            # PlannerSettings validates its own fields (ladderjax.planner.settings).
            raise _bad("settings", type(self.settings).__name__, "PlannerSettings")
        if self.mode not in ("batched", "sequential"):
            raise _bad("mode", self.mode, "'batched' or 'sequential'")
        if self.physics is not None and not isinstance(self.physics, SweepPhysics):
            raise _bad("physics", type(self.physics).__name__, "a SweepPhysics or None")
        steps = sequence(self.settings.rungs)
        for ladder in self.ladders:
            try:
                check_reachable(ladder, steps)
            except SpecError as e:
                raise ConfigError(f"ladder {ladder.label}: {e}") from None

    @property
    def n_problems(self) -> int:
        """Rows of the results table: variants x ladders x seeds."""
        return len(self.variants) * len(self.ladders) * len(self.seeds)


class SweepProblem(NamedTuple):
    """One (variant, ladder, seed) of a sweep.

    Attributes:
        index: Position in :func:`sweep_problems` (seed-major).
        seed: The planner seed.
        variant_index: Index into ``SweepSpec.variants``.
        ladder_index: Index into ``SweepSpec.ladders``.
    """

    index: int
    seed: int
    variant_index: int
    ladder_index: int


def sweep_problems(spec: SweepSpec) -> tuple[SweepProblem, ...]:
    """Every problem of ``spec``: seed-major, then variant, then ladder."""
    out: list[SweepProblem] = []
    for seed in spec.seeds:
        for v in range(len(spec.variants)):
            for li in range(len(spec.ladders)):
                out.append(SweepProblem(len(out), seed, v, li))
    return tuple(out)


def split_chunks(problems: Sequence[SweepProblem], size: int) -> list[tuple[SweepProblem, ...]]:
    """Consecutive runs of at most ``size`` problems that share a seed.

    Args:
        problems: Problems in order.
        size: Largest chunk, >= 1.

    Returns:
        The chunks, in order; together they hold every problem once.
    """
    _check_int("chunk", size, 1)
    chunks: list[tuple[SweepProblem, ...]] = []
    current: list[SweepProblem] = []
    for p in problems:
        if current and (len(current) == size or current[0].seed != p.seed):
            chunks.append(tuple(current))
            current = []
        current.append(p)
    if current:
        chunks.append(tuple(current))
    return chunks


def load_sweep(
    variants_path: str | os.PathLike[str],
    ladders_path: str | os.PathLike[str],
    variant_names: Sequence[str] | None,
    seeds: Sequence[int],
    settings: PlannerSettings,
    mode: Mode = "batched",
    physics: SweepPhysics | None = None,
) -> SweepSpec:
    """Load the hardware variants and the ladder grid, pick variants, check everything.

    Args:
        variants_path: Hardware variants YAML (:func:`ladderjax.config.load_hardware`).
        ladders_path: Ladder grid YAML (:func:`ladderjax.config.load_grid`).
        variant_names: Variants to run, in order; ``None``: every variant of the file.
        seeds: Planner seeds.
        settings: Planner settings (``seed`` is ignored).
        mode: Planner mode.
        physics: Validate the plans in physics (``None``: plan only).

    Returns:
        The checked spec.

    Raises:
        ConfigError: One line naming the file and field (missing file, unknown key, empty grid,
            an invalid ladder, an unknown variant name, bad settings).
    """
    hardware = load_hardware(variants_path)
    try:
        variants = variants_by_name(hardware, variant_names)
    except ConfigError as e:
        raise ConfigError(f"{os.fspath(variants_path)}: {e}") from None
    grid = load_grid(ladders_path)
    return SweepSpec(grid.ladders(), tuple(variants), tuple(seeds), settings, mode, physics)


def _json(value: Any) -> Any:
    return json.loads(json.dumps(value))


def sweep_inputs(spec: SweepSpec) -> dict[str, Any]:
    """The inputs that define a sweep's rows, as plain JSON values (a resume must match them).

    Execution choices (chunk size, device, samples per compiled call, physics threads) are not
    inputs. ``validate`` and ``physics`` (backend and settings) are: a table's physics columns
    come from them.
    """
    settings = dataclasses.asdict(spec.settings)
    del settings["seed"]  # each chunk runs one of ``seeds``
    return _json(
        {
            "ladders": [dataclasses.asdict(ladder) for ladder in spec.ladders],
            "variants": [dataclasses.asdict(v) for v in spec.variants],
            "seeds": list(spec.seeds),
            "settings": settings,
            "mode": spec.mode,
            **physics_inputs(spec.physics),
        }
    )


def first_difference(old: Any, new: Any, path: str = "inputs") -> tuple[str, Any, Any] | None:
    """The first place where two JSON values differ: ``(dotted path, old, new)``, or ``None``."""
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            if key not in old or key not in new:
                return (f"{path}.{key}", old.get(key, "<absent>"), new.get(key, "<absent>"))
            found = first_difference(old[key], new[key], f"{path}.{key}")
            if found is not None:
                return found
        return None
    if isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            return (f"{path} (length)", len(old), len(new))
        for i, (a, b) in enumerate(zip(old, new, strict=True)):
            found = first_difference(a, b, f"{path}[{i}]")
            if found is not None:
                return found
        return None
    same = old == new and isinstance(old, bool) == isinstance(new, bool)
    return None if same else (path, old, new)
