"""Primitive signed distances against MuJoCo C (``mj_geomDistance``) and an exact oracle.

Poses per type pair: 240 (80 spread over separated and overlapping, 80 within 1 mm of touching
on either side, 80 penetrating up to 60 % of the thinner geom). Tolerances:

* separated: ``|d_jax - d_mj| <= 1e-6`` m for every pair (MuJoCo's box-box goes through its
  GJK with ``ccd_tolerance`` 1e-6; the analytic pairs agree to ~1e-15);
* penetrating, where MuJoCo's value is exact too (plane-*, sphere-*, capsule-capsule): 1e-6 m;
* penetrating box-box: MuJoCo's EPA stops with a lower bound of the depth; within 1e-6 m on at
  least 95 % of the poses (one of 153 is off by 4.2e-5 m here, the oracle confirming ours), and
  ``0 <= d_mj - d_jax <= 1e-4`` m (up to 1e-6) on all;
* penetrating capsule-box: MuJoCo's ``mjc_CapsuleBox`` is exact while the capsule's axis stays
  outside the box (depth < radius), checked to 1e-6 m; deeper, it is a heuristic that reports at
  most the true depth (and a positive distance when the axis passes through the box), so there
  only ``d_mj >= d_jax - 1e-6`` is checked, and the exact value against the oracle;
* the oracle (independent of both): the geoms' cores (point, segment, box) and radii; the core
  distance by bounded least squares (scipy ``lsq_linear``), the core penetration depth from the
  facets of the convex hull of the Minkowski difference (scipy ``ConvexHull``); agreement to
  1e-8 m on every pose.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from scipy.optimize import lsq_linear
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from ladderjax.errors import ModelError
from ladderjax.feasibility.distance import (
    BOX,
    CAPSULE,
    PLANE,
    SPHERE,
    geom_distance,
    pair_function,
)

jax.config.update("jax_enable_x64", True)

N_PER_KIND = 80
MJ_TOL_M = 1e-6
EPA_BAND_M = 1e-4
ORACLE_TOL_M = 1e-8
DISTMAX_M = 10.0

# Sizes like the scene's: rung capsule, fingertip sphere, shin box, thin sole box, neck capsule.
SIZES = {
    (PLANE, SPHERE): ([5, 5, 0.05], [0.011, 0, 0]),
    (PLANE, CAPSULE): ([5, 5, 0.05], [0.05, 0.01, 0]),
    (PLANE, BOX): ([5, 5, 0.05], [0.111, 0.076, 0.0036]),
    (SPHERE, SPHERE): ([0.011, 0, 0], [0.03, 0, 0]),
    (SPHERE, CAPSULE): ([0.011, 0, 0], [0.02, 0.265, 0]),
    (SPHERE, BOX): ([0.011, 0, 0], [0.0673, 0.0711, 0.0657]),
    (CAPSULE, CAPSULE): ([0.05, 0.01, 0], [0.02, 0.265, 0]),
    (CAPSULE, BOX): ([0.02, 0.265, 0], [0.0673, 0.0711, 0.0657]),
    (BOX, BOX): ([0.0673, 0.0711, 0.0657], [0.111, 0.076, 0.0036]),
}
PAIRS = tuple(SIZES)


def _pair_id(pair: tuple[int, int]) -> str:
    names = {PLANE: "plane", SPHERE: "sphere", CAPSULE: "capsule", BOX: "box"}
    return f"{names[pair[0]]}-{names[pair[1]]}"


class Poses(NamedTuple):
    pos1: np.ndarray  # (n, 3)
    mat1: np.ndarray  # (n, 3, 3)
    pos2: np.ndarray
    mat2: np.ndarray


class Case(NamedTuple):
    pair: tuple[int, int]
    size1: np.ndarray
    size2: np.ndarray
    poses: Poses  # as MuJoCo computed them from qpos
    d_jax: np.ndarray
    d_mj: np.ndarray


def _extent(geom_type: int, size: np.ndarray) -> tuple[float, float]:
    """(inner radius, bounding radius) of a geom (plane: 0, 0)."""
    if geom_type == SPHERE:
        return size[0], size[0]
    if geom_type == CAPSULE:
        return size[0], size[0] + size[1]
    if geom_type == BOX:
        return float(np.min(size)), float(np.linalg.norm(size))
    return 0.0, 0.0


def _two_geom_model(pair: tuple[int, int], size1: np.ndarray, size2: np.ndarray):
    """Geom 0 (a plane on the world body, else on a free body) and geom 1 on a free body."""
    spec = mujoco.MjSpec()
    for i, (geom_type, size) in enumerate(((pair[0], size1), (pair[1], size2))):
        if geom_type == PLANE:
            spec.worldbody.add_geom(name=f"g{i}", type=mujoco.mjtGeom(geom_type), size=size)
            continue
        body = spec.worldbody.add_body(name=f"b{i}")
        body.add_freejoint()
        body.add_geom(name=f"g{i}", type=mujoco.mjtGeom(geom_type), size=size)
    return spec.compile()


def _mujoco_poses_and_distances(model, poses: Poses) -> tuple[Poses, np.ndarray]:
    data = mujoco.MjData(model)
    n = poses.pos1.shape[0]
    out = Poses(np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3, 3)))
    dist = np.empty(n)
    bodies = model.nbody - 1
    for k in range(n):
        qpos = []
        for pos, mat in ((poses.pos1[k], poses.mat1[k]), (poses.pos2[k], poses.mat2[k]))[-bodies:]:
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, mat.reshape(9))
            qpos += [*pos, *quat]
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        out.pos1[k], out.pos2[k] = data.geom_xpos[0], data.geom_xpos[1]
        out.mat1[k], out.mat2[k] = data.geom_xmat[0].reshape(3, 3), data.geom_xmat[1].reshape(3, 3)
        dist[k] = mujoco.mj_geomDistance(model, data, 0, 1, DISTMAX_M, None)
    return out, dist


def _batched(pair: tuple[int, int], size1: np.ndarray, size2: np.ndarray):
    def one(p1, m1, p2, m2):
        return geom_distance(
            pair[0], jnp.asarray(size1), p1, m1, pair[1], jnp.asarray(size2), p2, m2
        )

    return jax.jit(jax.vmap(one))


def _make_case(pair: tuple[int, int], seed: int) -> Case:
    rng = np.random.default_rng(seed)
    size1, size2 = (np.array(s, dtype=float) for s in SIZES[pair])
    n = 3 * N_PER_KIND
    inner1, reach1 = _extent(pair[0], size1)
    inner2, reach2 = _extent(pair[1], size2)
    inner = min(inner2, inner1) if pair[0] != PLANE else inner2
    mat1 = (
        np.tile(np.eye(3), (n, 1, 1))
        if pair[0] == PLANE
        else Rotation.random(n, rng=rng).as_matrix()
    )
    mat2 = Rotation.random(n, rng=rng).as_matrix()
    u = rng.normal(size=(n, 3))
    if pair[0] == PLANE:
        u[:, 2] = np.abs(u[:, 2]) + 0.5  # move away from the plane along its normal
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    fn = _batched(pair, size1, size2)

    def dist_at(lam: np.ndarray) -> np.ndarray:
        return np.asarray(fn(np.zeros((n, 3)), mat1, lam[:, None] * u, mat2))

    # Translation along u by lambda: the signed distance is convex in the translation, below
    # the targets at lambda = 0 (coincident centres) and above them far away: bisect.
    hi_lam = np.full(n, reach1 + reach2 + 0.2)
    spread = rng.uniform(0.0, reach1 + reach2 + 0.05, N_PER_KIND)
    targets = np.concatenate(
        [rng.uniform(-1e-3, 1e-3, N_PER_KIND), rng.uniform(-0.6 * inner, -1e-3, N_PER_KIND)]
    )
    lo, hi = np.zeros(n), hi_lam
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = dist_at(mid)[N_PER_KIND:] < targets
        lo[N_PER_KIND:] = np.where(below, mid[N_PER_KIND:], lo[N_PER_KIND:])
        hi[N_PER_KIND:] = np.where(below, hi[N_PER_KIND:], mid[N_PER_KIND:])
    lam = np.concatenate([spread, 0.5 * (lo + hi)[N_PER_KIND:]])
    model = _two_geom_model(pair, size1, size2)
    poses, d_mj = _mujoco_poses_and_distances(
        model, Poses(np.zeros((n, 3)), mat1, lam[:, None] * u, mat2)
    )
    d_jax = np.asarray(fn(*poses))
    return Case(pair, size1, size2, poses, d_jax, d_mj)


@pytest.fixture(scope="module")
def cases() -> dict[tuple[int, int], Case]:
    return {pair: _make_case(pair, seed) for seed, pair in enumerate(PAIRS)}


# ----------------------------------------------------------------------------------------------
# Oracle: cores (point / segment / box corners) plus radii.


def _core(geom_type: int, size: np.ndarray, pos: np.ndarray, mat: np.ndarray):
    """(vertices (k, 3), generator matrix (3, m), centre, radius): core = centre + G u, |u|<=1."""
    if geom_type == SPHERE:
        return pos[None], np.zeros((3, 0)), pos, size[0]
    if geom_type == CAPSULE:
        axis = mat[:, 2] * size[1]
        return np.stack([pos - axis, pos + axis]), axis[:, None], pos, size[0]
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    gen = mat * size
    return pos + signs @ gen.T, gen, pos, 0.0


def _oracle(case: Case, k: int) -> float:
    (t1, t2), p = case.pair, case.poses
    if t1 == PLANE:
        verts, _, _, radius = _core(t2, case.size2, p.pos2[k], p.mat2[k])
        return float(np.min((verts - p.pos1[k]) @ p.mat1[k][:, 2]) - radius)
    v1, g1, c1, r1 = _core(t1, case.size1, p.pos1[k], p.mat1[k])
    v2, g2, c2, r2 = _core(t2, case.size2, p.pos2[k], p.mat2[k])
    a = np.concatenate([-g1, g2], axis=1)
    if a.shape[1]:
        fit = lsq_linear(a, c1 - c2, bounds=(-1.0, 1.0), method="bvls", tol=1e-14)
        core_dist = float(np.linalg.norm(a @ fit.x - (c1 - c2)))
    else:
        core_dist = float(np.linalg.norm(c2 - c1))
    if core_dist < 1e-9 and (t1 == BOX or t2 == BOX):
        hull = ConvexHull((v2[None, :, :] - v1[:, None, :]).reshape(-1, 3))
        core_dist = float(np.max(hull.equations[:, 3]))  # minus the depth of the origin
    return core_dist - r1 - r2


# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("pair", PAIRS, ids=_pair_id)
def test_cases_cover_both_sides(cases: dict, pair: tuple[int, int]) -> None:
    case = cases[pair]
    assert case.d_jax.shape == (3 * N_PER_KIND,)
    assert np.sum(case.d_mj > 0) >= 40 and np.sum(case.d_mj < 0) >= 80
    near = np.abs(case.d_jax) < 1e-3
    assert np.sum(near & (case.d_jax > 0)) >= 20 and np.sum(near & (case.d_jax < 0)) >= 20


@pytest.mark.parametrize("pair", PAIRS, ids=_pair_id)
def test_against_mujoco(cases: dict, pair: tuple[int, int]) -> None:
    case = cases[pair]
    err = case.d_jax - case.d_mj
    sep = case.d_mj > 0
    assert np.max(np.abs(err[sep & (case.d_jax > 0)])) <= MJ_TOL_M
    if pair == (CAPSULE, BOX):
        # MuJoCo exact while the capsule axis is outside the box; beyond, a shallower heuristic.
        exact = case.d_jax > -case.size1[0] + MJ_TOL_M
        assert np.sum(~exact) >= 10
    elif pair == (BOX, BOX):
        # EPA stops with a lower bound of the depth: mostly exact, never deeper than exact.
        exact = sep | (np.abs(err) <= MJ_TOL_M)
        assert np.mean(exact[~sep]) >= 0.95
        assert np.all(case.d_mj - case.d_jax <= EPA_BAND_M)
    else:
        exact = np.ones_like(sep)
    assert np.max(np.abs(err[exact])) <= MJ_TOL_M
    assert np.all(case.d_mj[~exact] >= case.d_jax[~exact] - MJ_TOL_M)


@pytest.mark.parametrize("pair", PAIRS, ids=_pair_id)
def test_against_exact_oracle(cases: dict, pair: tuple[int, int]) -> None:
    case = cases[pair]
    oracle = np.array([_oracle(case, k) for k in range(case.d_jax.shape[0])])
    np.testing.assert_allclose(case.d_jax, oracle, rtol=0, atol=ORACLE_TOL_M)


@pytest.mark.parametrize("pair", PAIRS, ids=_pair_id)
def test_gradients_finite_and_unit_in_translation(cases: dict, pair: tuple[int, int]) -> None:
    case = cases[pair]

    def one(s1, p1, m1, s2, p2, m2):
        return geom_distance(pair[0], s1, p1, m1, pair[1], s2, p2, m2)

    n = case.d_jax.shape[0]
    args = (
        jnp.broadcast_to(jnp.asarray(case.size1), (n, 3)),
        case.poses.pos1,
        case.poses.mat1,
        jnp.broadcast_to(jnp.asarray(case.size2), (n, 3)),
        case.poses.pos2,
        case.poses.mat2,
    )
    grads = jax.jit(jax.vmap(jax.grad(one, argnums=(0, 1, 2, 3, 4, 5))))(*args)
    for g in grads:
        assert np.all(np.isfinite(np.asarray(g)))
    # Moving geom 2 changes a signed distance at unit rate (along the separating direction).
    norm = np.linalg.norm(np.asarray(grads[4]), axis=1)
    assert np.mean(np.abs(norm - 1.0) < 1e-6) >= 0.95
    # The translation gradient equals central differences where the distance is smooth.
    eps = 1e-7
    fn = jax.jit(jax.vmap(one))
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = eps
        plus = fn(*args[:4], case.poses.pos2 + step, args[5])
        minus = fn(*args[:4], case.poses.pos2 - step, args[5])
        fd = (np.asarray(plus) - np.asarray(minus)) / (2 * eps)
        close = np.abs(fd - np.asarray(grads[4])[:, axis]) < 1e-5
        assert np.mean(close) >= 0.95


def test_argument_order_and_unsupported_pairs() -> None:
    s_box, s_cap = jnp.array([0.1, 0.05, 0.07]), jnp.array([0.03, 0.1, 0.0])
    p1, p2 = jnp.zeros(3), jnp.array([0.05, 0.2, 0.1])
    m1 = jnp.asarray(Rotation.from_euler("xyz", [0.3, -0.2, 1.0]).as_matrix())
    m2 = jnp.asarray(Rotation.from_euler("xyz", [-1.0, 0.5, 0.2]).as_matrix())
    a = geom_distance(CAPSULE, s_cap, p1, m1, BOX, s_box, p2, m2)
    b = geom_distance(BOX, s_box, p2, m2, CAPSULE, s_cap, p1, m1)
    assert float(a) == pytest.approx(float(b), abs=1e-15)
    with pytest.raises(ModelError, match="geom type pair"):
        pair_function(PLANE, PLANE)
    with pytest.raises(ModelError, match="mjGEOM_CYLINDER"):
        pair_function(int(mujoco.mjtGeom.mjGEOM_CYLINDER), BOX)


def test_float32_agrees_with_float64() -> None:
    case_pair = (BOX, BOX)
    size1, size2 = (np.array(s) for s in SIZES[case_pair])
    rng = np.random.default_rng(7)
    n = 64
    m1 = Rotation.random(n, rng=np.random.default_rng(1)).as_matrix()
    m2 = Rotation.random(n, rng=np.random.default_rng(2)).as_matrix()
    p2 = rng.uniform(-0.15, 0.15, (n, 3))
    fn = jax.jit(jax.vmap(pair_function(*case_pair)))
    args = (np.broadcast_to(size1, (n, 3)), np.zeros((n, 3)), m1, np.broadcast_to(size2, (n, 3)))
    d64 = np.asarray(fn(*args, p2, m2))
    d32 = np.asarray(fn(*(jnp.asarray(a, jnp.float32) for a in (*args, p2, m2))))
    assert d32.dtype == np.float32
    np.testing.assert_allclose(d32, d64, atol=1e-5)
