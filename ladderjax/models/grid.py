"""Compile the scenes of a (ladder x hardware variant) grid and stack them for MJX.

Every ladder of a grid has the same rung count and shape, and every variant is parametric, so
all scenes share one structure and stack into one batched ``mjx.Model`` (flattened
variant-major: index ``v * n_ladders + l``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import NamedTuple

import mujoco

from ladderjax.ladder.spec import LadderSpec
from ladderjax.robot.hubo import RobotBuild
from ladderjax.models.scene import scene_spec
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import StackedModel, stack_models


class GridModels(NamedTuple):
    """Compiled scenes of a grid and their stacked MJX model.

    Attributes:
        models: One compiled scene per (variant, ladder), variant-major.
        labels: ``"<variant>/<ladder label>"`` per model.
        stacked: The batched MJX model.
        compile_s: Wall time to build and compile every scene with MjSpec.
        stack_s: Wall time to put every model on the device and stack.
    """

    models: tuple[mujoco.MjModel, ...]
    labels: tuple[str, ...]
    stacked: StackedModel
    compile_s: float
    stack_s: float


def compile_grid(
    ladders: Sequence[LadderSpec],
    variants: Sequence[HardwareVariant],
    build: RobotBuild | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> GridModels:
    """Build, compile and stack one scene per (variant, ladder).

    Args:
        ladders: The ladders (one structure: same rung count and shape).
        variants: The hardware variants.
        build: Robot build options.
        progress: Called as ``progress(done, total)`` after each compiled scene.

    Returns:
        The compiled and stacked models.

    Raises:
        ModelError: If the scenes do not share one structure.
    """
    total = len(ladders) * len(variants)
    models, labels = [], []
    t0 = time.perf_counter()
    for variant in variants:
        for ladder in ladders:
            models.append(scene_spec(ladder, variant, build).spec.compile())
            labels.append(f"{variant.name}/{ladder.label}")
            if progress is not None:
                progress(len(models), total)
    t1 = time.perf_counter()
    stacked = stack_models(models, labels)
    t2 = time.perf_counter()
    return GridModels(tuple(models), tuple(labels), stacked, t1 - t0, t2 - t1)
