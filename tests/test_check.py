"""The feasibility check end to end on the Hubo scene: each constraint can fail, and does
when it should; batched calls over stacked variants equal separate calls.

All scenes share one structure and are stacked into one model, so the check compiles once.
"""

from __future__ import annotations

import jax
import mujoco
import numpy as np
import pytest

from ladderjax.feasibility.check import Reason, check, make_context
from ladderjax.feasibility.holds import (
    Stance,
    foot_on_rung,
    hand_on_rung,
    make_stance,
    stack_stances,
    standing_stance,
)
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import stack_models

FAR = LadderSpec(incline_deg=75.0, foot_distance_m=0.35)
INSIDE = LadderSpec(incline_deg=75.0, foot_distance_m=0.0)  # rung 0 cuts through the shins
VERTICAL = LadderSpec(incline_deg=90.0, foot_distance_m=0.35)
SCENES = {
    "stock": (FAR, HardwareVariant(name="stock")),
    "weak": (FAR, HardwareVariant(name="weak", joint_torque_scale=0.05)),
    "legpitch": (FAR, HardwareVariant(name="legpitch", leg_pitch_extra_deg=10.0)),
    "knees": (FAR, HardwareVariant(name="knees", shin_thickness_delta_m=-0.015)),
    "inside": (INSIDE, HardwareVariant(name="stock")),
    "vertical_weak_fingers": (
        VERTICAL,
        HardwareVariant(name="f005", finger_torque_nm=0.05, thumb_torque_nm=0.05),
    ),
    "vertical_strong_fingers": (
        VERTICAL,
        HardwareVariant(name="f10", finger_torque_nm=10.0, thumb_torque_nm=10.0),
    ),
}
LANE = {name: i for i, name in enumerate(SCENES)}
# Cases per compiled call: every call is padded to it (copies of its first case, results
# dropped), so the module's calls of 2, 4 and 8 cases share one compile.
BATCH = 8


class Setup:
    def __init__(self) -> None:
        self.models = [scene_spec(lad, v).spec.compile() for lad, v in SCENES.values()]
        self.stacked = stack_models(self.models)
        self.ctx = make_context(self.models[0])
        ctx = self.ctx
        self.fn = jax.jit(
            jax.vmap(lambda m, s, q: check(ctx, m, s, q), in_axes=(self.stacked.in_axes, 0, 0))
        )
        self.q0 = np.array(self.models[0].key_qpos[0])

    def run(self, lanes: list[str], stances: list[Stance], qs: list[np.ndarray]):
        """Check case k on scene lanes[k]: gather those lanes of the stack, one call (padded
        to ``BATCH`` cases)."""
        n = len(lanes)
        assert n == len(stances) == len(qs) and 1 <= n <= BATCH
        pad = [0] * (BATCH - n)
        idx = np.array([LANE[name] for name in lanes] + [LANE[lanes[0]]] * len(pad))
        model = jax.tree_util.tree_map(
            lambda x, a: x if a is None else x[idx], self.stacked.model, self.stacked.in_axes
        )
        stance = stack_stances([*stances, *(stances[0] for _ in pad)])
        out = self.fn(model, stance, np.stack([*qs, *(qs[0] for _ in pad)]))
        return jax.tree_util.tree_map(lambda x: x[:n], out)


@pytest.fixture(scope="module")
def setup() -> Setup:
    return Setup()


def _set(model: mujoco.MjModel, qpos: np.ndarray, **joints: float) -> np.ndarray:
    out = np.array(qpos)
    for name, value in joints.items():
        out[model.joint(name).qposadr[0]] = value
    return out


def test_each_constraint_fails_when_it_should(setup: Setup) -> None:
    model, q0 = setup.models[0], setup.q0
    stand = standing_stance(model, q0)
    raised = np.array(q0)
    raised[2] += 0.05
    one_foot = stand._replace(active=np.array([False, False, False, True]))
    cases = {
        "standing": ("stock", stand, q0, Reason.OK),
        "raised 5 cm": ("stock", stand, raised, Reason.CONTACT),
        "shoulder beyond limit": ("stock", stand, _set(model, q0, RSP=3.5), Reason.JOINT_LIMIT),
        "rung through the shins": ("inside", stand, q0, Reason.ENV_COLLISION),
        "forearm in the hip": (
            "stock",
            stand,
            _set(model, q0, RSR=0.59, RSP=-0.3),
            Reason.SELF_COLLISION,
        ),
        "one foot under a centred CoM": ("stock", one_foot, q0, Reason.EQUILIBRIUM),
        "weak actuators, bent knees": ("weak", stand, q0, Reason.EQUILIBRIUM),
        "NaN": ("stock", stand, _set(model, q0, RKP=np.nan), Reason.NON_FINITE),
    }
    result = setup.run(
        [c[0] for c in cases.values()],
        [c[1] for c in cases.values()],
        [c[2] for c in cases.values()],
    )
    for i, (name, case) in enumerate(cases.items()):
        assert int(result.reason[i]) == case[3], name
        assert bool(result.feasible[i]) == (case[3] == Reason.OK), name
    # Standing on both feet: the LP's optimum is the symmetric one, t* = 1/32 for 8 corners.
    assert float(result.stability_margin[0]) == pytest.approx(1 / 32, abs=2e-3)
    # The equilibrium forces carry the robot's weight.
    forces = np.asarray(result.equilibrium.forces_n[0])
    weight = model.body_subtreemass[1] * 9.81
    assert forces[:, 2].sum() == pytest.approx(weight, rel=1e-4)

    # The rung-through-the-shins case: the worst pair is the rung and a shin box, in collision
    # for MuJoCo C too (its negative distances are not penetration depths: compare signs).
    inside = setup.models[LANE["inside"]]
    ctx = setup.ctx
    worst = int(result.env_collision.worst[3])
    g1, g2 = int(ctx.env_pairs.geom1[worst]), int(ctx.env_pairs.geom2[worst])
    assert "ladder_rung0" in {inside.geom(g1).name, inside.geom(g2).name}
    data = mujoco.MjData(inside)
    data.qpos[:] = q0
    mujoco.mj_kinematics(inside, data)
    assert mujoco.mj_geomDistance(inside, data, g1, g2, 1.0, None) < 0
    # The soles stand on the floor (distance ~0): intended pairs, reported as +inf.
    floor, sole = inside.geom("floor").id, inside.geom("rightFoot_sole").id
    idx = np.flatnonzero(
        ((ctx.env_pairs.geom1 == floor) & (ctx.env_pairs.geom2 == sole))
        | ((ctx.env_pairs.geom2 == floor) & (ctx.env_pairs.geom1 == sole))
    )
    assert idx.size == 1 and np.isinf(np.asarray(result.env_collision.distance_m)[0, idx[0]])


def test_grip_strength_decides_a_hanging_stance(setup: Setup) -> None:
    """Both hands pulling on a vertical ladder's rung 4 with both feet on rung 0 and the CoM
    0.35 m behind the ladder: the statics need the fingers' pull; 0.05 N m fingers cannot."""
    model = setup.models[LANE["vertical_weak_fingers"]]
    stance = make_stance(
        hand_on_rung(model, VERTICAL, "L", 4, 0.15),
        hand_on_rung(model, VERTICAL, "R", 4, -0.15),
        foot_on_rung(model, VERTICAL, "L", 0, 0.1),
        foot_on_rung(model, VERTICAL, "R", 0, -0.1),
    )
    result = setup.run(
        ["vertical_weak_fingers", "vertical_strong_fingers"], [stance, stance], [setup.q0] * 2
    )
    weak, strong = (bool(x) for x in result.equilibrium.feasible)
    assert not weak and strong
    # The pull contacts (slot 1 of each hand) push the fingers away from the robot (+x).
    pull = np.asarray(result.equilibrium.forces_n)[1].reshape(4, 4, 3)[:2, 1]
    assert np.all(pull[:, 0] > 1.0)


def test_batched_variants_equal_separate_calls(setup: Setup) -> None:
    names = ["stock", "weak", "legpitch", "knees"]
    stance = standing_stance(setup.models[0], setup.q0)
    batched = setup.run(names, [stance] * 4, [setup.q0] * 4)
    for i, name in enumerate(names):
        # A separate call for this variant alone (same batch shape: no new compile).
        single = setup.run([name] * 4, [stance] * 4, [setup.q0] * 4)
        assert bool(single.feasible[0]) == bool(batched.feasible[i])
        assert int(single.reason[0]) == int(batched.reason[i])
        assert float(single.stability_margin[0]) == pytest.approx(
            float(batched.stability_margin[i]), abs=1e-9
        )
    assert [bool(x) for x in batched.feasible] == [True, False, True, True]
