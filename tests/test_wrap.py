"""A leg around a rung (ladderjax.planner.wrap): the triangle test on hand-made legs, and on a
real pose of the sagittal search (75 deg / 0.25 m, placeLFoot: its clearest pose has rung 1
between the left thigh and shin), which the planner's destination filter drops while keeping
the standing pose."""

from __future__ import annotations

from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from ladderjax.feasibility.holds import Limb
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner import seed_setup, stages
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.plan import PrimitiveStatus
from ladderjax.planner.sagittal import Search
from ladderjax.planner.wrap import wrapped, wraps_at
from ladderjax.sweep.rows import blocking_columns, rejected_columns

LADDER = LadderSpec(incline_deg=75.0, rung_spacing_m=0.25)
GRID = (9, 14, 14)  # the coarse grid of tests/test_sagittal.py


def test_a_rung_inside_the_legs_triangle_is_wrapped():
    hip, knee, ankle = np.array([0.0, 0.6]), np.array([0.3, 0.45]), np.array([0.1, 0.3])
    # Inside (near the knee, near the hip-ankle side), beyond the knee, below the ankle.
    rungs = np.array([[0.15, 0.45], [0.1, 0.45], [0.4, 0.45], [0.0, 0.2]])
    assert wrapped(hip, knee, ankle, rungs).tolist() == [True, True, False, False]
    # The same leg mirrored (the triangle's other winding) wraps the mirrored rungs.
    flip = np.array([-1.0, 1.0])
    assert wrapped(hip * flip, knee * flip, ankle * flip, rungs * flip).tolist() == [
        True,
        True,
        False,
        False,
    ]
    # Batched legs: a knee behind the hip wraps none of them.
    legs = wrapped(
        np.stack([hip, hip]), np.stack([knee, [-0.2, 0.45]]), np.stack([ankle, ankle]), rungs
    )
    assert legs.shape == (2, 4)
    assert legs[0].tolist() == [True, True, False, False] and not legs[1].any()


@pytest.fixture(scope="module")
def scene() -> tuple[mujoco.MjModel, np.ndarray, np.ndarray]:
    """The scene, its standing pose and the sagittal search's placeLFoot pose."""
    model = scene_spec(LADDER).spec.compile()
    q0 = seed_setup.start_qpos(model, LADDER)
    start = seed_setup.start_holds(model, q0)
    stance: dict[Limb, HoldSpec] = {
        "left_foot": HoldSpec("rung", rung=0, y_m=0.10),
        "right_foot": start["right_foot"],
        "left_hand": HoldSpec("rung", rung=2, y_m=0.17),
        "right_hand": HoldSpec("rung", rung=2, y_m=-0.17),
    }
    return model, q0, Search(model, LADDER, q0).search(stance, grid=GRID).qpos


def test_the_clearest_place_l_foot_pose_has_the_left_leg_around_rung_1(scene):
    model, q0, around = scene
    data = mujoco.MjData(model)
    assert wraps_at(model, LADDER, around, data) == ["left leg / ladder_rung1"]
    # MuJoCo's own geometry agrees that the knee is past the rung: more than 5 cm in front of
    # rung 1's axis, within 5 cm of its height.
    knee = data.xanchor[model.joint("LKP").id]
    rung = data.geom_xpos[model.geom("ladder_rung1").id]
    assert knee[0] > rung[0] + 0.05 and abs(knee[2] - rung[2]) < 0.05
    assert wraps_at(model, LADDER, q0) == []


def test_the_planner_drops_destinations_with_a_leg_around_a_rung(scene):
    model, q0, around = scene
    problem = SimpleNamespace(model=model, ladder=LADDER)
    q = np.stack([around, q0, around])
    kept, wraps = stages._unwrapped(problem, q, [2, 1, 0])  # pyright: ignore[reportArgumentType]
    assert kept == [1]
    assert wraps == ["left leg / ladder_rung1"] * 2


def test_a_step_blocked_by_a_wrap_keeps_its_constraint_and_counts_in_the_row():
    # The failure as plan_primitive raises it (destination, wraps counted with the check's
    # reasons), through the plan's status, into the table's columns.
    status = PrimitiveStatus(
        name="placeLFoot",
        cycle=0,
        state="failed",
        stage="destination",
        constraint=stages.WRAPS_RUNG,
        element="left leg / ladder_rung1",
        reasons={"contact": 24, stages.WRAPS_RUNG: 15},
    )
    cols = blocking_columns(status)
    assert cols["blocking_constraint"] == stages.WRAPS_RUNG
    assert cols["blocking_detail"] == "left leg / ladder_rung1"
    assert cols["blocking_stage"] == "destination"
    rejected = rejected_columns(status)
    assert rejected[f"rejected_{stages.WRAPS_RUNG}"] == 15
    assert rejected["rejected_contact"] == 24
