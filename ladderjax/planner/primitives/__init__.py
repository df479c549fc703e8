"""The 7 motion primitives (one module each) and the sequence that climbs a ladder."""

from __future__ import annotations

from typing import NamedTuple

from ladderjax.errors import SpecError, field_error
from ladderjax.planner.primitives.base import Layout, Primitive, layout
from ladderjax.planner.primitives.move_lfoot import MOVE_LFOOT
from ladderjax.planner.primitives.move_lhand import MOVE_LHAND
from ladderjax.planner.primitives.move_rfoot import MOVE_RFOOT
from ladderjax.planner.primitives.move_rhand import MOVE_RHAND
from ladderjax.planner.primitives.place_hands import PLACE_HANDS
from ladderjax.planner.primitives.place_lfoot import PLACE_LFOOT
from ladderjax.planner.primitives.place_rfoot import PLACE_RFOOT

MOUNT = (PLACE_HANDS, PLACE_LFOOT, PLACE_RFOOT)
CLIMB = (MOVE_LHAND, MOVE_RHAND, MOVE_LFOOT, MOVE_RFOOT)
PRIMITIVES = (*MOUNT, *CLIMB)


class Step(NamedTuple):
    """One primitive instance of a plan: the primitive and its climbing cycle."""

    primitive: Primitive
    cycle: int


def sequence(rungs: int) -> tuple[Step, ...]:
    """Mount (primitives 1-3), then ``rungs`` climbing cycles (4-7 each): all 7 primitives
    for ``rungs = 1``, one more rung per extra cycle."""
    if rungs < 0:
        raise field_error(SpecError, "rungs", rungs, ">= 0")
    return (
        *(Step(p, 0) for p in MOUNT),
        *(Step(p, c) for c in range(rungs) for p in CLIMB),
    )


__all__ = ["CLIMB", "MOUNT", "PRIMITIVES", "Layout", "Primitive", "Step", "layout", "sequence"]
