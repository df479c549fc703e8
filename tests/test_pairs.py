"""Scene pair lists and batched pair distances against MuJoCo C on the real scene.

The scene: ``scene_spec(LadderSpec(incline_deg=75))``, stock and with 1.5 cm thinner shins,
stacked into one batched model. Geom poses come from MuJoCo C (``mj_kinematics``) so that this
file checks the distances, not kinematics; one jitted ``vmap(vmap(...))`` over the two models and
all configurations computes every distance once.

Tolerances against ``mj_geomDistance`` (see ``tests/test_distance.py``): 1e-6 m, except where
MuJoCo's own answer is shallower than the exact one: capsule-box pairs whose capsule axis lies
inside the box (``mjc_CapsuleBox``'s heuristic: only ``d_mj >= d_jax - 1e-6`` is checked) and
penetrating box-box pairs (EPA's depth, a lower bound: at least 95 % within 1e-6 m, all within
``[-1e-6, 1e-4]`` m).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ladderjax.feasibility.distance import BOX, CAPSULE
from ladderjax.feasibility.pairs import (
    EXPLICIT_EXCLUSIONS,
    GeomPairs,
    environment_pairs,
    pair_distances,
    robot_geoms,
    self_pairs,
    world_geoms,
)
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import FLOOR_GEOM, scene_spec
from ladderjax.robot.names import SHIN_GEOMS, WRIST_BODY
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.variants.stack import stack_models

jax.config.update("jax_enable_x64", True)

N_RANDOM = 24
TOL_M = 1e-6
EPA_BAND_M = 1e-4
FLOOR_TOL_M = 1e-3
SHIN_DELTA_M = -0.015
DISTMAX_M = 10.0


class Scenes(NamedTuple):
    stock: mujoco.MjModel
    thin: mujoco.MjModel


class Results(NamedTuple):
    qpos: np.ndarray  # (n_cfg, nq): stand, shins touching rung 0, random near the ladder
    env: np.ndarray  # (2, n_cfg, n_env) JAX distances, stock then thin shins
    self_: np.ndarray  # (2, n_cfg, n_self)


@pytest.fixture(scope="module")
def scenes() -> Scenes:
    ladder = LadderSpec(incline_deg=75)
    thin = HardwareVariant(name="knees", shin_thickness_delta_m=SHIN_DELTA_M)
    return Scenes(scene_spec(ladder).spec.compile(), scene_spec(ladder, thin).spec.compile())


@pytest.fixture(scope="module")
def pairs(scenes: Scenes) -> tuple[GeomPairs, GeomPairs]:
    return environment_pairs(scenes.stock), self_pairs(scenes.stock)


def _geom(model: mujoco.MjModel, name: str) -> int:
    return int(model.geom(name).id)


def _ladder_distance(model: mujoco.MjModel, data: mujoco.MjData, geoms: list[int]) -> float:
    """Smallest distance between the robot and the ladder's geoms (MuJoCo C)."""
    mujoco.mj_kinematics(model, data)
    robot = robot_geoms(model)
    return min(
        mujoco.mj_geomDistance(model, data, int(r), g, 1.0, None) for r in robot for g in geoms
    )


def _shift_to(model, data, qpos, geoms, target_m) -> np.ndarray:
    """``qpos`` with the root moved along world x (towards the ladder) until the robot first
    comes within ``target_m`` of ``geoms``: 1 cm steps from far away, then bisection."""

    def gap(shift: float) -> float:
        data.qpos[:] = qpos
        data.qpos[0] += shift
        return _ladder_distance(model, data, geoms)

    lo = -0.5
    while gap(lo + 0.01) > target_m:
        lo += 0.01
        assert lo < 1.5, "never reached the ladder"
    hi = lo + 0.01
    for _ in range(16):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(mid) > target_m else (lo, mid)
    out = qpos.copy()
    out[0] += hi
    return out


def _configurations(model: mujoco.MjModel) -> np.ndarray:
    rng = np.random.default_rng(0)
    data = mujoco.MjData(model)
    stand = model.key("stand").qpos.copy()
    ladder = [g for g in world_geoms(model).tolist() if g != _geom(model, FLOOR_GEOM)]
    rung0 = [_geom(model, "ladder_rung0")]
    configs = [stand, _shift_to(model, data, stand, rung0, 0.003)]
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    for _ in range(N_RANDOM):
        q = stand.copy()
        for j in hinges:
            lo, hi = model.jnt_range[j]
            q[model.jnt_qposadr[j]] = rng.uniform(lo, hi)
        q[1] += rng.uniform(-0.1, 0.1)
        q[2] += rng.uniform(-0.05, 0.1)
        tilt = Rotation.from_rotvec(rng.uniform(-0.2, 0.2, 3)).as_quat(scalar_first=True)
        q[3:7] = tilt
        configs.append(_shift_to(model, data, q, ladder, rng.uniform(-0.03, 0.005)))
    return np.array(configs)


def _poses(model: mujoco.MjModel, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    data = mujoco.MjData(model)
    xpos, xmat = [], []
    for q in qpos:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        xpos.append(data.geom_xpos.copy())
        xmat.append(data.geom_xmat.reshape(-1, 3, 3).copy())
    return np.array(xpos), np.array(xmat)


@pytest.fixture(scope="module")
def results(scenes: Scenes, pairs: tuple[GeomPairs, GeomPairs]) -> Results:
    env, self_ = pairs
    qpos = _configurations(scenes.stock)
    stacked = stack_models([scenes.stock, scenes.thin], ["stock", "knees"])
    poses = [_poses(m, qpos) for m in scenes]
    xpos = np.stack([p[0] for p in poses])
    xmat = np.stack([p[1] for p in poses])

    def one(m, geom_xpos, geom_xmat):
        return pair_distances(m, geom_xpos, geom_xmat, env), pair_distances(
            m, geom_xpos, geom_xmat, self_
        )

    over_configs = jax.vmap(one, in_axes=(None, 0, 0))
    over_models = jax.vmap(over_configs, in_axes=(stacked.in_axes, 0, 0))
    d_env, d_self = jax.jit(over_models)(stacked.model, xpos, xmat)
    return Results(qpos, np.asarray(d_env), np.asarray(d_self))


def _mujoco_distances(
    model: mujoco.MjModel, qpos: np.ndarray, geom1: np.ndarray, geom2: np.ndarray
) -> np.ndarray:
    data = mujoco.MjData(model)
    out = np.empty((qpos.shape[0], geom1.size))
    for c, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for i, (g1, g2) in enumerate(zip(geom1.tolist(), geom2.tolist(), strict=True)):
            out[c, i] = mujoco.mj_geomDistance(model, data, g1, g2, DISTMAX_M, None)
    return out


def _assert_matches_mujoco(
    model: mujoco.MjModel,
    geom1: np.ndarray,
    geom2: np.ndarray,
    d_jax: np.ndarray,
    d_mj: np.ndarray,
) -> None:
    types = model.geom_type
    capsule_box = (types[geom1] == CAPSULE) & (types[geom2] == BOX)
    radius = np.where(capsule_box, model.geom_size[geom1, 0], np.inf)
    box_box = (types[geom1] == BOX) & (types[geom2] == BOX)
    # MuJoCo's shallower answers: capsule axis inside the box; box-box depth from EPA.
    capsule_deep = d_jax < -radius[None, :] + TOL_M
    epa = box_box[None, :] & (d_jax < 0)
    close = np.abs(d_jax - d_mj) <= TOL_M
    assert np.all(close | capsule_deep | epa)
    assert np.all(d_mj[capsule_deep | epa] >= d_jax[capsule_deep | epa] - TOL_M)
    assert np.all(d_mj[epa] - d_jax[epa] <= EPA_BAND_M)
    assert not epa.any() or np.mean(close[epa]) >= 0.95


def _pair_index(model: mujoco.MjModel, p: GeomPairs, name1: str, name2: str) -> int:
    g1, g2 = _geom(model, name1), _geom(model, name2)
    hit = np.flatnonzero(((p.geom1 == g1) & (p.geom2 == g2)) | ((p.geom1 == g2) & (p.geom2 == g1)))
    assert hit.size <= 1
    return int(hit[0]) if hit.size else -1


def _touches(p: GeomPairs, geom: int) -> np.ndarray:
    """Which pairs (n_pairs,) involve ``geom``."""
    return (p.geom1 == geom) | (p.geom2 == geom)


# ----------------------------------------------------------------------------------------------


def test_pair_lists_are_grouped_by_type(scenes: Scenes, pairs) -> None:
    model = scenes.stock
    env, self_ = pairs
    n_robot, n_world = robot_geoms(model).size, world_geoms(model).size
    # 6 boxes per thigh and per shin; floor + 8 rungs + 2 stringers
    assert (n_robot, n_world) == (101, 11)
    assert env.size == n_robot * n_world
    for p in (env, self_):
        keys = [tuple(k) for k in p.group_types.tolist()]
        assert keys == sorted(set(keys))
        assert p.group_starts[0] == 0 and p.group_starts[-1] == p.size
        for k, (t1, t2) in enumerate(keys):
            lo, hi = p.group_starts[k], p.group_starts[k + 1]
            assert hi > lo
            assert np.all(model.geom_type[p.geom1[lo:hi]] == t1)
            assert np.all(model.geom_type[p.geom2[lo:hi]] == t2)
    # The variant has the same structure, so the same lists.
    for a, b in zip(pairs, (environment_pairs(scenes.thin), self_pairs(scenes.thin)), strict=True):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)


def test_self_pair_exclusions(scenes: Scenes, pairs) -> None:
    model = scenes.stock
    self_ = pairs[1]
    b1, b2 = model.geom_bodyid[self_.geom1], model.geom_bodyid[self_.geom2]
    parent = model.body_parentid
    assert np.all(b1 != b2)
    assert not np.any((parent[b1] == b2) | (parent[b2] == b1))
    for name1, name2 in (
        ("Body_LKP_shin1", "Body_RKP_shin1"),
        ("Body_LKP_shin0", "Body_RKP_shin2"),
        ("rightPalm_plate", "Body_Torso_hull0"),
        ("leftPalm_plate", "Body_Torso_hull1"),
        ("RF1_distal_tip", "Body_RHP_thigh0"),
        ("Body_NK2_hull", "Body_RWP_hull"),
    ):
        assert _pair_index(model, self_, name1, name2) >= 0, (name1, name2)
    for name1, name2 in (
        ("Body_Torso_hull0", "Body_RSR_hull"),  # shoulder, two links apart, overlap in stand
        ("Body_Hip_hull", "Body_RHR_hull"),  # hip yaw-roll
        ("Body_Torso_neck", "Body_NK2_hull"),  # through the geom-less Body_NK1
        ("Body_RKP_shin5", "Body_RAR_hull1"),  # ankle pitch-roll
        ("RF1_distal_tip", "RF2_distal_tip"),  # fingers of one hand
        ("rightPalm_plate", "RF5_proximal_box"),
        ("Body_RWY_hull1", "RF5_medial_box"),  # explicit: thumb in the forearm hull
    ):
        assert _pair_index(model, self_, name1, name2) == -1, (name1, name2)
    # Fingers still meet the other hand and the rest of the body.
    assert _pair_index(model, self_, "RF1_distal_tip", "LF1_distal_tip") >= 0
    hand = {int(model.body(WRIST_BODY["R"]).id)}
    for b in range(model.nbody):
        if model.body_parentid[b] in hand:
            hand.add(b)
    in_hand = np.isin(b1, list(hand)) & np.isin(b2, list(hand))
    assert not np.any(in_hand)
    explicit = {frozenset(p) for p in EXPLICIT_EXCLUSIONS}
    names = {
        frozenset((model.body(i).name, model.body(j).name)) for i, j in zip(b1, b2, strict=True)
    }
    assert not names & explicit


def test_distances_match_mujoco_near_ladder(scenes: Scenes, pairs, results: Results) -> None:
    model = scenes.stock
    env, self_ = pairs
    assert results.qpos.shape[0] >= 20
    for p, d_jax in ((env, results.env[0]), (self_, results.self_[0])):
        d_mj = _mujoco_distances(model, results.qpos, p.geom1, p.geom2)
        _assert_matches_mujoco(model, p.geom1, p.geom2, d_jax, d_mj)
    # The random configurations touch the ladder (some penetrate it) and collide with themselves.
    ladder = ~_touches(env, _geom(model, FLOOR_GEOM))
    ladder_min = results.env[0, 2:][:, ladder].min(axis=1)
    assert np.all(ladder_min < 0.006) and np.sum(ladder_min < 0) >= 10
    assert np.sum(results.self_[0, 2:].min(axis=1) < 0) >= 5


def test_standing_keyframe_is_collision_free(scenes: Scenes, pairs, results: Results) -> None:
    model = scenes.stock
    env, _ = pairs
    assert np.all(results.self_[0, 0] > 0)
    floor = _touches(env, _geom(model, FLOOR_GEOM))
    assert np.all(results.env[0, 0, floor] >= -FLOOR_TOL_M)
    assert np.min(np.abs(results.env[0, 0, floor])) < 1e-9  # the soles rest on the floor
    assert np.all(results.env[0, 0, ~floor] > 0)  # clear of the ladder


def test_stacked_model_thinner_shins(scenes: Scenes, pairs, results: Results) -> None:
    model = scenes.stock
    env, self_ = pairs
    shins = [_geom(model, n) for n in SHIN_GEOMS]
    for p, d in ((env, results.env), (self_, results.self_)):
        n_shins = np.isin(p.geom1, shins).astype(int) + np.isin(p.geom2, shins)
        shin = n_shins > 0
        np.testing.assert_array_equal(d[0][:, ~shin], d[1][:, ~shin])
        # The thin shin boxes lie inside the stock ones, at most |delta| from their surface, so
        # a distance grows by at most |delta| per shin box in the pair (shin-shin self pairs).
        delta = d[1][:, shin] - d[0][:, shin]
        assert np.all(delta >= -1e-12)
        assert np.all(delta <= -SHIN_DELTA_M * n_shins[shin] + 1e-9)
    # Configuration 1: shins 3 mm in front of rung 0, which faces their front surface.
    touching = [_pair_index(model, env, n, "ladder_rung0") for n in SHIN_GEOMS]
    gaps = results.env[:, 1, touching]
    assert np.min(gaps[0]) == pytest.approx(0.003, abs=1e-6)
    closest = int(np.argmin(gaps[0]))
    # The rung meets the box's front face near an edge of its band: the gap shrinks by the face's
    # move to within a few micrometres (the capsule's curvature at the edge).
    assert gaps[1, closest] - gaps[0, closest] == pytest.approx(-SHIN_DELTA_M, abs=1e-5)
    # The thin model's shin distances are MuJoCo's on the thin model (sizes come from the stack).
    shin_env = np.isin(env.geom1, shins) | np.isin(env.geom2, shins)
    geom1, geom2 = env.geom1[shin_env], env.geom2[shin_env]
    d_mj = _mujoco_distances(scenes.thin, results.qpos, geom1, geom2)
    _assert_matches_mujoco(scenes.thin, geom1, geom2, results.env[1][:, shin_env], d_mj)
