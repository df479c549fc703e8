"""Stacking compiled models into one batched mjx.Model."""

from __future__ import annotations

import dataclasses

import jax
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from ladderjax.errors import ModelError
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import robot_spec, scene_spec
from ladderjax.robot.hubo import RobotBuild
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import adopt_statics, host_model, stack_models, with_statics_of

VARIANTS = (
    HardwareVariant(name="stock"),
    HardwareVariant(name="legpitch", leg_pitch_extra_deg=10.0),
    HardwareVariant(name="knees", shin_thickness_delta_m=-0.015),
    HardwareVariant(name="fingers", finger_torque_nm=10.0, thumb_torque_nm=10.0),
)
LADDERS = (LadderSpec(incline_deg=70.0), LadderSpec(incline_deg=90.0, rung_spacing_m=0.3))


@pytest.fixture(scope="module")
def scenes() -> list[mujoco.MjModel]:
    return [scene_spec(lad, v).spec.compile() for v in VARIANTS for lad in LADDERS]


def test_host_model_equals_put_model(scenes: list[mujoco.MjModel]) -> None:
    template = host_model(scenes[0])
    for model in scenes[1:]:
        expected = jax.device_get(mjx.put_model(model))
        got = host_model(model, template)
        leaves_e, tree_e = jax.tree_util.tree_flatten(expected)
        leaves_g, tree_g = jax.tree_util.tree_flatten(got)
        assert tree_e == tree_g
        for a, b in zip(leaves_e, leaves_g, strict=True):
            assert np.asarray(a).dtype == np.asarray(b).dtype
            np.testing.assert_array_equal(a, b)


def test_stacked_values_differ_where_variants_do(scenes: list[mujoco.MjModel]) -> None:
    stacked = stack_models(scenes)
    assert stacked.size == len(scenes)
    batched = {
        jax.tree_util.keystr(p)
        for p, a in jax.tree_util.tree_leaves_with_path(stacked.in_axes)
        if a == 0
    }
    assert {".jnt_range", ".geom_size", ".actuator_forcerange", ".geom_pos"} <= batched
    assert ".body_parentid" not in batched

    def probe(m: mjx.Model) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array]:
        knee = scenes[0].joint("RKP").id
        shin = scenes[0].geom("Body_RKP_shin1").id
        finger = scenes[0].actuator("RF1").id
        d = mjx.kinematics(m, mjx.make_data(m))
        rung = scenes[0].site("ladder_rung0_top").id
        return (
            m.jnt_range[knee, 1],
            m.geom_size[shin, 0],
            m.actuator_forcerange[finger, 1],
            d.site_xpos[rung],
        )

    knee_hi, shin_half, finger_max, rung_top = jax.jit(jax.vmap(probe, in_axes=(stacked.in_axes,)))(
        stacked.model
    )
    for i, model in enumerate(scenes):
        assert float(knee_hi[i]) == pytest.approx(model.joint("RKP").range[1], rel=1e-6)
        assert float(shin_half[i]) == pytest.approx(model.geom("Body_RKP_shin1").size[0], rel=1e-6)
        assert float(finger_max[i]) == pytest.approx(model.actuator("RF1").forcerange[1], rel=1e-6)
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(rung_top[i], data.site("ladder_rung0_top").xpos, atol=1e-5)
    # N variants give N-ways different values where they should.
    assert len({round(float(x), 6) for x in knee_hi}) == 2
    assert len({round(float(x), 6) for x in shin_half}) == 2
    assert len({round(float(x), 6) for x in finger_max}) == 2
    assert len({round(float(x[2]), 6) for x in rung_top}) == 2


def test_structural_difference_is_refused() -> None:
    stock = robot_spec().compile()
    bare = robot_spec(build=RobotBuild(covers=False)).compile()
    with pytest.raises(ModelError, match="differs in structure"):
        stack_models([stock, bare], ["covers", "bare"])
    with pytest.raises(ModelError, match="at least one"):
        stack_models([])


def test_unified_statics_keep_mjx_collisions_right(scenes: list[mujoco.MjModel]) -> None:
    """The broad-phase radii and sameframe flags shared by the stack are valid for each model:
    MJX contacts of a batched step equal the unbatched ones (distances within 1e-4)."""
    stacked = stack_models([scenes[0], scenes[1]])
    model0 = scenes[1]
    data = mujoco.MjData(model0)
    mujoco.mj_resetDataKeyframe(model0, data, 0)
    qpos = np.asarray(data.qpos)

    def contact_dist(m: mjx.Model) -> jax.Array:
        d = mjx.make_data(m).replace(qpos=jax.numpy.asarray(qpos))
        d = mjx.forward(m, d)
        return d._impl.contact.dist  # pyright: ignore[reportAttributeAccessIssue]

    single = jax.jit(contact_dist)(mjx.put_model(model0))
    batched = jax.jit(jax.vmap(contact_dist, in_axes=(stacked.in_axes,)))(stacked.model)
    np.testing.assert_allclose(np.asarray(batched[1]), np.asarray(single), atol=1e-4)
    assert dataclasses.is_dataclass(stacked.model)


def test_a_stack_adopts_statics_only_where_they_are_right_for_it(
    scenes: list[mujoco.MjModel],
) -> None:
    """Two ladders' one-lane stacks: where their MJX statics differ (sameframe flags) their
    pytree structures differ, so programs traced for one would retrace for the other. Each
    adopts the statics unified over both (``with_statics_of``: one structure then, each flag
    its own or 0, each radius at least its own); statics wrong for a stack (a flag neither its
    own nor 0, a smaller bounding radius) are refused."""
    a, b = stack_models([scenes[0]]), stack_models([scenes[1]])
    both = stack_models([scenes[0], scenes[1]])
    tree = jax.tree_util.tree_structure
    assert tree(a.model) != tree(b.model)  # these two ladders' statics differ
    direct = adopt_statics(b, a)  # a's own statics: right for b, or refused
    assert direct is None or tree(direct.model) == tree(a.model)
    a2, b2 = with_statics_of(a, both), with_statics_of(b, both)
    assert tree(a2.model) == tree(b2.model) == tree(both.model)
    assert adopt_statics(b, a2) is not None  # b takes a's unified statics
    for name in ("body_sameframe", "geom_sameframe"):
        own, got = np.asarray(getattr(a.model, name)), np.asarray(getattr(a2.model, name))
        assert np.all((got == own) | (got == 0))
    # The geometry itself is untouched: every array leaf equal.
    for x, y in zip(
        jax.tree_util.tree_leaves(a.model), jax.tree_util.tree_leaves(a2.model), strict=True
    ):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))

    own = np.asarray(a.model.geom_sameframe)
    wrong = own.copy()
    wrong[0] = own[0] + 1  # neither its own flag nor 0
    bad = a._replace(model=a.model.replace(geom_sameframe=wrong))
    assert adopt_statics(a, bad) is None
    with pytest.raises(ModelError, match="not among those"):
        with_statics_of(a, bad)
    impl = a.model._impl  # pyright: ignore[reportPrivateUsage]
    if hasattr(impl, "geom_rbound_hfield"):
        small = impl.replace(geom_rbound_hfield=np.asarray(impl.geom_rbound_hfield) - 1.0)
        assert adopt_statics(a, a._replace(model=a.model.replace(_impl=small))) is None
