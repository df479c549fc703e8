"""Hardware variants: each edit changes exactly the intended fields, derived constants follow."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from ladderjax.errors import LadderjaxError, SpecError
from ladderjax.models.scene import robot_spec
from ladderjax.robot.facts import facts
from ladderjax.robot.names import (
    BODY_JOINTS,
    FINGER_ACTUATORS,
    LEG_PITCH_JOINTS,
    ROOT_BODY,
    SHIN_GEOMS,
)
from ladderjax.variants.hardware import HardwareVariant

STOCK = HardwareVariant()


@pytest.fixture(scope="module")
def stock() -> mujoco.MjModel:
    return robot_spec(STOCK).compile()


def _compile(**fields) -> mujoco.MjModel:
    return robot_spec(HardwareVariant(name="v", **fields)).compile()


# Model arrays a variant may touch; everything else must stay identical to stock.
_ARRAYS = (
    "jnt_range",
    "actuator_ctrlrange",
    "actuator_forcerange",
    "geom_size",
    "geom_pos",
    "geom_friction",
    "geom_rbound",
    "geom_aabb",
    "body_mass",
    "body_subtreemass",
    "body_inertia",
    "actuator_gainprm",
    "actuator_biasprm",
    "dof_armature",
    "qpos0",
)


def _changed(a: mujoco.MjModel, b: mujoco.MjModel) -> set[str]:
    return {n for n in _ARRAYS if not np.array_equal(getattr(a, n), getattr(b, n))}


def test_leg_pitch_widens_exactly_the_six_pitch_joints(stock: mujoco.MjModel) -> None:
    model = _compile(leg_pitch_extra_deg=10.0)
    assert _changed(stock, model) == {"jnt_range", "actuator_ctrlrange"}
    comparison = facts()["leg_pitch_limits_comparison"]
    for joint in BODY_JOINTS:
        if joint in LEG_PITCH_JOINTS:
            # The data's expanded_10deg limits (openHubo iuvalidate.py) are stock +- 10 deg.
            expected = comparison[LEG_PITCH_JOINTS[joint]]["expanded_10deg"]
            np.testing.assert_allclose(model.joint(joint).range, expected, atol=1e-6)
            np.testing.assert_allclose(model.actuator(joint).ctrlrange, expected, atol=1e-6)
        else:
            np.testing.assert_array_equal(model.joint(joint).range, stock.joint(joint).range)


def test_thinner_shins_move_only_the_shin_front_faces(stock: mujoco.MjModel) -> None:
    model = _compile(shin_thickness_delta_m=-0.015)
    changed = _changed(stock, model)
    assert {"geom_size", "geom_pos"} <= changed
    assert changed <= {"geom_size", "geom_pos", "geom_rbound", "geom_aabb"}
    shin_ids = {stock.geom(g).id for g in SHIN_GEOMS}
    for g in range(stock.ngeom):
        if g in shin_ids:
            s0, s1 = stock.geom_size[g], model.geom_size[g]
            p0, p1 = stock.geom_pos[g], model.geom_pos[g]
            assert (p1[0] + s1[0]) - (p0[0] + s0[0]) == pytest.approx(-0.015, abs=1e-9)  # front
            assert (p1[0] - s1[0]) == pytest.approx(p0[0] - s0[0], abs=1e-9)  # back stays
            np.testing.assert_array_equal(s0[1:], s1[1:])
        else:
            np.testing.assert_array_equal(stock.geom_size[g], model.geom_size[g])
            np.testing.assert_array_equal(stock.geom_pos[g], model.geom_pos[g])
    # Derived constant recomputed by the compiler, not stale: bounding radii of the shins.
    for g in shin_ids:
        assert model.geom_rbound[g] < stock.geom_rbound[g]


def test_finger_torque_sets_finger_force_ranges_only(stock: mujoco.MjModel) -> None:
    model = _compile(finger_torque_nm=4.0, thumb_torque_nm=None)
    assert _changed(stock, model) == {"actuator_forcerange"}
    for side in ("R", "L"):
        for name in FINGER_ACTUATORS[side]:
            np.testing.assert_allclose(model.actuator(name).forcerange, [-4.0, 4.0])
    model = _compile(finger_torque_nm=0.8, thumb_torque_nm=1.6)
    np.testing.assert_allclose(model.actuator("RF5").forcerange, [-1.6, 1.6])
    np.testing.assert_allclose(model.actuator("LF1").forcerange, [-0.8, 0.8])


def test_friction_and_torque_scale_and_payload(stock: mujoco.MjModel) -> None:
    model = _compile(friction=2.0)
    assert _changed(stock, model) == {"geom_friction"}
    assert np.all(model.geom_friction[:, 0] == 2.0)

    model = _compile(joint_torque_scale=1.5)
    assert _changed(stock, model) == {"actuator_forcerange"}
    for joint in BODY_JOINTS:
        torque = float(facts()["joints"][joint]["maxtorque"])
        np.testing.assert_allclose(model.actuator(joint).forcerange, [-1.5 * torque, 1.5 * torque])

    model = _compile(torso_payload_kg=3.0)
    root = stock.body(ROOT_BODY).id
    assert model.body_mass[root] == pytest.approx(stock.body_mass[root] + 3.0)
    # The compiler recomputes subtree masses from the edited spec.
    assert model.body_subtreemass[root] == pytest.approx(stock.body_subtreemass[root] + 3.0)


def test_stock_default_matches_real_hand() -> None:
    assert STOCK.finger_torque_nm == 0.8
    assert STOCK.thumb_torque_resolved_nm == 1.6
    assert (
        HardwareVariant(finger_torque_nm=2.0, thumb_torque_nm=None).thumb_torque_resolved_nm == 2.0
    )


@pytest.mark.parametrize(
    ("fields", "name"),
    [
        ({"leg_pitch_extra_deg": 45.0}, "leg_pitch_extra_deg"),
        ({"shin_thickness_delta_m": -0.2}, "shin_thickness_delta_m"),
        ({"finger_torque_nm": -1.0}, "finger_torque_nm"),
        ({"finger_torque_nm": math.nan}, "finger_torque_nm"),
        ({"friction": "high"}, "friction"),
        ({"name": "bad name!"}, "name"),
        ({"joint_torque_scale": 0.0}, "joint_torque_scale"),
        ({"torso_payload_kg": True}, "torso_payload_kg"),
    ],
)
def test_bad_variant_fields_raise_one_line_errors(fields: dict, name: str) -> None:
    with pytest.raises(SpecError) as err:
        HardwareVariant(**fields)
    message = str(err.value)
    assert isinstance(err.value, LadderjaxError)
    assert name in message and "\n" not in message
