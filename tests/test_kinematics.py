"""MJX kinematics of the feasibility check against MuJoCo C and finite differences."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from ladderjax.feasibility.kinematics import kinematics, point_jacobian
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.robot.names import foot_site, hand_site
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import stack_models

VARIANTS = (
    HardwareVariant(name="stock"),
    HardwareVariant(name="legpitch", leg_pitch_extra_deg=10.0),
    HardwareVariant(name="knees", shin_thickness_delta_m=-0.015),
    HardwareVariant(name="payload", torso_payload_kg=5.0, finger_torque_nm=10.0),
)
SITES = (hand_site("L", "push"), hand_site("R", "pull"), foot_site("L", "mid"), foot_site("R", 2))


def random_qpos(model: mujoco.MjModel, rng: np.random.Generator) -> np.ndarray:
    q = np.array(model.key_qpos[0])
    q[0:3] += rng.uniform(-0.2, 0.2, 3)
    quat = q[3:7] + rng.normal(0, 0.2, 4)
    q[3:7] = quat / np.linalg.norm(quat)
    for j in range(model.njnt):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            lo, hi = model.jnt_range[j]
            q[model.jnt_qposadr[j]] = rng.uniform(lo, hi)
    return q


@pytest.fixture(scope="module")
def setup():
    ladder = LadderSpec(incline_deg=75.0)
    models = [scene_spec(ladder, v).spec.compile() for v in VARIANTS]
    stacked = stack_models(models)
    site_ids = np.array([models[0].site(s).id for s in SITES])
    body_ids = models[0].site_bodyid[site_ids]

    def one(m, q):
        kin = kinematics(m, q)
        points = kin.data.site_xpos[site_ids]
        jacs = jax.vmap(lambda b, p: point_jacobian(m, kin, b, p))(jnp.asarray(body_ids), points)
        return kin.xpos, kin.com_m, kin.qfrc_gravity, points, jacs

    batched = jax.jit(jax.vmap(jax.vmap(one, in_axes=(None, 0)), in_axes=(stacked.in_axes, 0)))
    return models, stacked, site_ids, body_ids, batched


def test_fk_com_gravity_and_jacobians_match_mujoco_c(setup) -> None:
    models, stacked, site_ids, body_ids, batched = setup
    rng = np.random.default_rng(7)
    qs = np.stack([[random_qpos(m, rng) for _ in range(5)] for m in models])
    xpos, com, grav, points, jacs = (np.asarray(x) for x in batched(stacked.model, qs))
    for v, model in enumerate(models):
        data = mujoco.MjData(model)
        for k in range(qs.shape[1]):
            data.qpos[:] = qs[v, k]
            data.qvel[:] = 0
            mujoco.mj_forward(model, data)
            np.testing.assert_allclose(xpos[v, k], data.xpos, atol=1e-10)
            np.testing.assert_allclose(com[v, k], data.subtree_com[1], atol=1e-10)
            np.testing.assert_allclose(grav[v, k], data.qfrc_bias, atol=1e-8)
            for s, (site, body) in enumerate(zip(site_ids, body_ids, strict=True)):
                np.testing.assert_allclose(points[v, k, s], data.site_xpos[site], atol=1e-10)
                jacp = np.zeros((3, model.nv))
                mujoco.mj_jac(model, data, jacp, None, data.site_xpos[site], int(body))
                np.testing.assert_allclose(jacs[v, k, s], jacp, atol=1e-10)
    # The payload variant is heavier: its gravity force on the root's z dof is larger.
    assert abs(grav[3, 0, 2]) > abs(grav[0, 0, 2])


def test_jacobians_match_finite_differences(setup) -> None:
    models, stacked, site_ids, _, batched = setup
    model = models[0]
    rng = np.random.default_rng(3)
    q = random_qpos(model, rng)
    qs = np.broadcast_to(q, (len(models), 1, model.nq))
    jac = np.asarray(batched(stacked.model, qs)[4])[0, 0]
    data = mujoco.MjData(model)
    eps = 1e-6
    fd = np.zeros((len(site_ids), 3, model.nv))
    for i in range(model.nv):
        dq = np.zeros(model.nv)
        dq[i] = eps
        plus, minus = q.copy(), q.copy()
        mujoco.mj_integratePos(model, plus, dq, 1.0)
        mujoco.mj_integratePos(model, minus, -dq, 1.0)
        for sign, qq in ((1, plus), (-1, minus)):
            data.qpos[:] = qq
            mujoco.mj_kinematics(model, data)
            fd[:, :, i] += sign * data.site_xpos[site_ids] / (2 * eps)
    np.testing.assert_allclose(jac, fd, atol=1e-6)
