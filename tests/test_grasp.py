"""Closing the hand on a fixed rung leaves the palm where the plan put it (issue 21, item 1).

Oracle: MuJoCo C (``mujoco.mj_step``) on the validation scene with the robot in the last
configuration of ``tests/data/plan_place_hands`` (both hands on rung 2 of the 75 deg / 0.25 m
ladder, palm on the rung's top) and the torso pinned at its planned pose, so only the arms'
servos hold the hands. The fingers close as a rollout closes them (0.3 s ramp to the closed
limit, held through the grip dwell), then 2 s more. The configuration is read straight from the
plan's arrays (``qpos``) and its ladder from the plan's JSON, nothing else of the plan is used.

With MuJoCo's default (soft) contacts, the old grasp, a 10 N m squeeze sinks the rung ~2 cm
into the phalanges and moves the palm ~19 mm (pinned torso; ~5 cm with the whole robot free);
hard hand contacts (``PhysicsSettings.hand_contact``) keep it within a millimetre or so.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ladderjax.errors import SpecError
from ladderjax.physics.grasp import HandDrift, closing_drift, placed_hands
from ladderjax.physics.model import ladder_from_dict, physics_spec
from ladderjax.physics.settings import HandContact, PhysicsSettings
from ladderjax.planner.plan_file import load_plan
from ladderjax.robot.names import SIDES, Side
from ladderjax.variants.hardware import HardwareVariant

PLAN = Path(__file__).parent / "data" / "plan_place_hands"
DRIFT_M = 0.01  # the bound: the palm within ~1 cm of its planned pose
HOLD_S = 2.0  # closed fingers held this long after the ramp (the dwell's 0.3 s and more)
REAL_HAND = HardwareVariant(name="real_hand")  # 0.8 N m fingers, 1.6 N m thumbs
GRIP10 = HardwareVariant(name="grip10", finger_torque_nm=10.0, thumb_torque_nm=20.0)
OLD = PhysicsSettings(hand_contact=None)
NEW = PhysicsSettings()


@pytest.fixture(scope="module")
def hands_on_rung() -> tuple:
    plan = load_plan(PLAN.with_suffix(".json"))  # its last configuration: hands on rung 2
    qpos, ladder = plan.qpos[-1], ladder_from_dict(plan.ladder)
    return ladder, qpos


def _drift(hands_on_rung: tuple, variant: HardwareVariant, settings: PhysicsSettings, **kw):
    ladder, qpos = hands_on_rung
    placed = placed_hands(ladder, variant, settings, qpos, **kw)
    assert set(placed.rung_geom.values()) == {"ladder_rung2"}
    return closing_drift(placed, settings, hold_s=HOLD_S)


def _moved(drift: dict[Side, HandDrift]) -> float:
    return max(d.max_m for d in drift.values())


@pytest.mark.parametrize("variant", [REAL_HAND, GRIP10], ids=lambda v: v.name)
def test_closing_the_hand_leaves_the_palm_in_place(hands_on_rung, variant) -> None:
    drift = _drift(hands_on_rung, variant, NEW)
    for side in SIDES:
        d = drift[side]
        assert d.max_m < DRIFT_M, (side, d)
        assert abs(d.along_m) < DRIFT_M and d.normal_m < DRIFT_M, (side, d)
        assert d.penetration_m < 0.002, (side, d)  # a pad's millimetre, not the rung inside
        # The fingers closed on the rung (stopped by it, well short of their 1.59 rad limit).
        assert np.all(d.finger_rad > 0.6) and np.all(d.finger_rad < 1.2), (side, d)


def test_old_grasp_moves_the_palm_over_a_centimetre(hands_on_rung) -> None:
    """The test above discriminates: MuJoCo's default contacts fail it at 10 N m."""
    old = _drift(hands_on_rung, GRIP10, OLD)
    assert _moved(old) > DRIFT_M, old
    assert max(d.penetration_m for d in old.values()) > 0.01, old


def test_whole_robot_free_keeps_the_palm_in_place(hands_on_rung) -> None:
    """Without the pin (feet on the floor, the body's own servos sag too) the palm stays within
    the bound at 10 N m; the old grasp moves it ~5 cm."""
    new = _drift(hands_on_rung, GRIP10, NEW, pin_torso=False)
    assert _moved(new) < DRIFT_M, new
    old = _drift(hands_on_rung, GRIP10, OLD, pin_torso=False)
    assert _moved(old) > 3 * DRIFT_M, old


def test_hand_contacts_are_hard_in_the_compiled_scene(hands_on_rung) -> None:
    """Every hand geom takes priority with the settings' solref / solimp; other robot geoms and
    the ladder keep MuJoCo's defaults; explicit pairs of hand geoms carry the same values."""
    ladder, _ = hands_on_rung
    for contacts in ("all", "pairs"):
        settings = PhysicsSettings(contacts=contacts)
        model = physics_spec(ladder, GRIP10, settings).compile()
        dt = float(model.opt.timestep)
        palm = model.geom("rightPalm_plate").id
        tip = model.geom("LF3_distal_tip").id
        shin = model.geom("Body_RKP_shin2").id
        rung = model.geom("ladder_rung2").id
        for g in (palm, tip):
            assert model.geom_priority[g] == 1
            np.testing.assert_allclose(model.geom_solref[g], [2 * dt, 1.0])
            np.testing.assert_allclose(model.geom_solimp[g, :3], HandContact().solimp)
        for g in (shin, rung):
            assert model.geom_priority[g] == 0
            np.testing.assert_allclose(model.geom_solref[g], [0.02, 1.0])
        if contacts == "pairs":
            hand_pairs = [p for p in range(model.npair) if palm in model.pair_geom1[p : p + 1]]
            assert hand_pairs
            for p in hand_pairs:
                np.testing.assert_allclose(model.pair_solref[p], [2 * dt, 1.0])
            shin_pairs = [p for p in range(model.npair) if model.pair_geom1[p] == shin]
            assert shin_pairs and all(model.pair_solref[p, 0] == 0.02 for p in shin_pairs)


@pytest.mark.parametrize(
    "kwargs",
    [{"timeconst_steps": 1.0}, {"solimp": (0.99, 0.9, 0.001)}, {"solimp": (0.9, 0.95)}],
)
def test_bad_hand_contact_is_a_one_line_error(kwargs) -> None:
    with pytest.raises(SpecError, match="hand_contact"):
        HandContact(**kwargs)
    with pytest.raises(SpecError, match="hand_contact"):
        PhysicsSettings(hand_contact="hard")  # type: ignore[arg-type]
