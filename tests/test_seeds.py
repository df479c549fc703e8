"""Collision-aware mink seeds: the placeLFoot seed of the stock robot at 80 deg / 0.25 m keeps
its hands on their holds and its arms out of the stringers and the torso (measured here with
MuJoCo C directly, not with :func:`seed_quality`), ``seed_quality`` flags a broken pose and
passes a clean one, and every infeasible seed is logged."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner.primitives import sequence
from ladderjax.planner.seed_setup import stance_sequence, start_holds, start_qpos
from ladderjax.planner.seeds import primitive_seeds, seed_quality

LADDER = LadderSpec(incline_deg=80.0, rung_spacing_m=0.25)
PLACE_L_FOOT = 1  # index of placeLFoot in sequence(1)
HAND_TOL_M = 0.010
PENETRATION_TOL_M = 0.001
DISTMAX_M = 0.01


@pytest.fixture(scope="module")
def setup():
    model = scene_spec(LADDER).spec.compile()
    steps = sequence(1)
    q_stand = start_qpos(model, LADDER)
    start = start_holds(model, q_stand)
    holds = stance_sequence(LADDER, steps, start)
    notes: list[str] = []
    seeds = primitive_seeds(model, LADDER, steps, holds, q_stand, notes=notes)
    return model, steps, holds, seeds, q_stand, start, notes


def _geoms_of(model: mujoco.MjModel, root_body: str) -> list[int]:
    bodies = subtree_bodies(model, model.body(root_body).id)
    return [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in bodies]


def _posed(model: mujoco.MjModel, q: np.ndarray) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    return data


def _deepest_m(model: mujoco.MjModel, data: mujoco.MjData, a: list[int], b: list[int]) -> float:
    """Smallest signed distance over the pairs of ``a`` x ``b`` (MuJoCo C)."""
    return min(mujoco.mj_geomDistance(model, data, g1, g2, DISTMAX_M, None) for g1 in a for g2 in b)


def _hand_errors_m(model, data, stance) -> list[float]:
    tops = rung_points(LADDER).top_m
    out = []
    for limb, site in (("left_hand", "lhand_push"), ("right_hand", "rhand_push")):
        spec = stance[limb]
        target = tops[spec.rung] + np.array([0.0, spec.y_m, 0.0])
        out.append(float(np.linalg.norm(data.site(site).xpos - target)))
    return out


def test_place_l_foot_seed_hands_on_holds_arms_clear(setup) -> None:
    model, steps, holds, seeds, *_ = setup
    assert steps[PLACE_L_FOOT].primitive.name == "placeLFoot"
    data = _posed(model, seeds[PLACE_L_FOOT, 0])
    errors = _hand_errors_m(model, data, holds[PLACE_L_FOOT])
    assert max(errors) <= HAND_TOL_M, errors
    stringers = [model.geom(f"ladder_stringer_{s}").id for s in ("left", "right")]
    torso = [
        g
        for g in range(model.ngeom)
        if model.body(int(model.geom_bodyid[g])).name in ("Body_Torso", "Body_Hip")
    ]
    for side in "LR":
        arm = _geoms_of(model, f"Body_{side}SP")
        assert _deepest_m(model, data, arm, stringers) >= -PENETRATION_TOL_M, side
        forearm = _geoms_of(model, f"Body_{side}EP")  # elbow, forearm, wrist, hand
        assert _deepest_m(model, data, forearm, torso) >= -PENETRATION_TOL_M, side


def test_seed_quality_flags_an_arm_in_the_stringer(setup) -> None:
    model, _, holds, seeds, *_ = setup
    stance = holds[PLACE_L_FOOT]
    q = np.array(seeds[PLACE_L_FOOT, 0])
    # Swing the right arm out (shoulder roll) until MuJoCo puts it inside the right stringer.
    adr = model.joint("RSR").qposadr[0]
    arm = _geoms_of(model, "Body_RSP")
    stringer = [model.geom("ladder_stringer_right").id]
    lo = model.jnt_range[model.joint("RSR").id][0]
    for value in np.linspace(q[adr], lo, 40):
        q[adr] = value
        if _deepest_m(model, _posed(model, q), arm, stringer) < -0.01:
            break
    depth = -_deepest_m(model, _posed(model, q), arm, stringer)
    assert depth > 0.01, "the test's broken pose does not reach into the stringer"
    quality = seed_quality(model, LADDER, stance, q)
    assert not quality.feasible()
    assert quality.env_penetration_m >= depth - 1e-6
    assert quality.hold_error_m > 0.005  # the right hand left its hold
    assert "ladder_stringer_right" in quality.worst_pair or quality.self_penetration_m > depth


def test_seed_quality_passes_the_standing_pose(setup) -> None:
    model, _, _, _, q_stand, start, _ = setup
    quality = seed_quality(model, LADDER, start, q_stand)
    assert quality.hold_error_m < 1e-6
    assert quality.penetration_m == 0.0 and quality.worst_pair == ("", "")
    assert quality.feasible()


def test_infeasible_seeds_are_noted(setup) -> None:
    model, steps, holds, seeds, *_, notes = setup
    bad = {
        step.primitive.name
        for step, stance, q in zip(steps, holds, seeds[:, 0], strict=True)
        if not seed_quality(model, LADDER, stance, q).feasible()
    }
    logged = {
        step.primitive.name
        for step in steps
        if any(n.startswith(f"seed of {step.primitive.name} ") for n in notes)
    }
    assert logged == bad
    for note in notes:
        assert f" on {LADDER.label} is infeasible: hold error " in note
