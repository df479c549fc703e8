"""The IK's clearance residuals (``ladderjax.planner.clearance``).

What is tested here, on a crouched configuration at a 75 deg / 0.25 m ladder with the arms
perturbed (hands, shins and feet among the rungs; margins widened to 5 cm / 2 cm so that many
pairs of every type count):

- the broad phase keeps every pair of a group that MuJoCo's C engine (``mj_geomDistance``)
  puts inside the margin, where a group has at most ``k`` of them, and the ``k`` closest
  otherwise;
- each live residual is ``margin - d`` with ``d`` the C engine's distance of that pair where
  the pair is apart, and above the margin where the C engine says it overlaps (for deep
  overlaps the check's depth and MuJoCo's contact depth may differ: 3.8 vs 2.0 cm for a
  thigh box 2 cm into a rung here); box-box pairs use the separating-axis value (the exact
  penetration when they overlap, a lower bound of the distance when apart); intended pairs
  never count;
- the residuals' Jacobian over the IK's unknowns equals central finite differences of the
  residuals (the unknowns moved by ``ik.integrate``, the candidate set held fixed);
- the retraction's penetration over the candidate pairs (``ik.penetration_and_gradient``)
  equals ``ik.penetration`` over every pair (all 5390 distances), and its gradient central
  differences of that (the unknowns moved by ``ik.integrate``), where every penetrating pair
  is a candidate;
- the IK with clearance and the retraction as one program (``Engine.one_solver``: every term
  compiled, the weights arguments) take the same step as each compiled on its own.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from ladderjax.feasibility.check import make_context
from ladderjax.feasibility.distance import BOX
from ladderjax.feasibility.pairs import GeomPairs, pair_distances
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner import clearance as clr
from ladderjax.planner.engine import DEFAULT_WEIGHTS, RETRACT_WEIGHTS
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.ik import (
    IKTerms,
    ik_step,
    integrate,
    make_ik_context,
    penetration,
    penetration_and_gradient,
    robot_com,
    weight_arguments,
    with_static,
)

LADDER = LadderSpec(incline_deg=75.0, rung_spacing_m=0.25)
ENV_MARGIN_M, SELF_MARGIN_M = 0.05, 0.02
K = 16


class Scene:
    def __init__(self) -> None:
        m = scene_spec(LADDER).spec.compile()
        self.model = m
        self.mj = mjx.put_model(m)
        self.ctx = make_context(m)
        self.ictx = make_ik_context(m, self.ctx)
        self.cctx = self.ictx.clearance
        q = np.array(m.key_qpos[0])
        nominal = {"RHP": -1.0, "LHP": -1.0, "RKP": 1.6, "LKP": 1.6, "RAP": -0.6, "LAP": -0.6,
                   "RSP": -1.9, "LSP": -1.9, "REP": -0.4, "LEP": -0.4}  # fmt: skip
        for name, value in nominal.items():
            q[m.joint(name).qposadr[0]] = value
        q[0], q[2] = 0.25, 0.72
        rng = np.random.default_rng(3)
        adr = self.ictx.body_qpos_adr
        q[adr] += rng.uniform(-0.15, 0.15, adr.size)
        self.q = q
        # No pair is intended: every environment pair counts.
        self.intended = np.zeros(self.cctx.env_pairs.geom1.size, dtype=bool)

    def data(self, q: jax.Array) -> mjx.Data:
        d = mjx.kinematics(self.mj, mjx.make_data(self.mj).replace(qpos=q))
        return mjx.com_pos(self.mj, d)

    def c_distances(self, pairs: GeomPairs, margin_m: float) -> np.ndarray:
        """MuJoCo C's distance of every pair (``margin_m``: beyond it, the margin)."""
        data = mujoco.MjData(self.model)
        data.qpos[:] = self.q
        mujoco.mj_kinematics(self.model, data)
        fromto = np.zeros(6)
        return np.array(
            [
                mujoco.mj_geomDistance(self.model, data, int(a), int(b), margin_m, fromto)
                for a, b in zip(pairs.geom1, pairs.geom2, strict=True)
            ]
        )


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene()


@pytest.fixture(scope="module")
def candidates(scene: Scene) -> clr.Candidates:
    fn = jax.jit(lambda q: clr.select(scene.cctx, scene.mj, scene.data(q), scene.intended, K))
    return jax.tree_util.tree_map(np.asarray, fn(jnp.asarray(scene.q)))


def _groups(pairs: GeomPairs):
    for g, (t1, t2) in enumerate(pairs.group_types.tolist()):
        lo, hi = int(pairs.group_starts[g]), int(pairs.group_starts[g + 1])
        if hi > lo:
            yield (t1, t2), lo, hi


@pytest.mark.parametrize("kind", ["env", "self"])
def test_broad_phase_keeps_every_pair_inside_the_margin(scene, candidates, kind) -> None:
    pairs = scene.cctx.env_pairs if kind == "env" else scene.cctx.self_pairs
    margin = ENV_MARGIN_M if kind == "env" else SELF_MARGIN_M
    chosen = set(np.asarray(getattr(candidates, kind)).tolist())
    dist = scene.c_distances(pairs, margin)
    n_inside = 0
    for types, lo, hi in _groups(pairs):
        inside = [i for i in range(lo, hi) if dist[i] < margin]
        n_inside += len(inside)
        kept = {i for i in chosen if lo <= i < hi}
        assert len(kept) == min(K, hi - lo), types
        if types == (BOX, BOX):
            continue  # ranked by the separating-axis value (next test), not C's distance
        if len(inside) <= K:
            assert set(inside) <= kept, (types, sorted(set(inside) - kept))
        else:  # the K closest: none left out is closer than one kept
            assert max(dist[i] for i in kept) <= min(dist[i] for i in inside if i not in kept)
    assert n_inside >= 3  # the configuration does bring pairs inside the margins


def clearance_residual(scene: Scene, d: mjx.Data, cand: clr.Candidates, intended):
    """The IK's clearance residuals (weight 1) and Jacobian at the test's margins."""
    terms = clr.pair_terms(scene.cctx, scene.mj, d, cand, intended, K)
    return clr.relu_residual(terms, ENV_MARGIN_M, SELF_MARGIN_M, 1.0)


def _residual(scene: Scene, cand: clr.Candidates):
    cand = clr.Candidates(jnp.asarray(cand.env), jnp.asarray(cand.self))

    def fn(dx: jax.Array):
        q = integrate(scene.ictx, jnp.asarray(scene.q), dx)
        return clearance_residual(scene, scene.data(q), cand, scene.intended)

    return jax.jit(fn)


def test_residuals_are_the_margin_minus_mujocos_distance(scene, candidates) -> None:
    res, _ = _residual(scene, candidates)(jnp.zeros(scene.cctx.dof.size))
    res = np.asarray(res)
    n_env = candidates.env.size
    live = 0
    for kind, idx, part in (
        ("env", candidates.env, res[:n_env]),
        ("self", candidates.self, res[n_env:]),
    ):
        pairs = scene.cctx.env_pairs if kind == "env" else scene.cctx.self_pairs
        margin = ENV_MARGIN_M if kind == "env" else SELF_MARGIN_M
        dist = scene.c_distances(pairs, margin)
        box = scene.model.geom_type[pairs.geom1] == BOX
        box &= scene.model.geom_type[pairs.geom2] == BOX
        for i, r in zip(idx.tolist(), part.tolist(), strict=True):
            if box[i]:
                # The separating-axis value: never above the distance; exact when overlapping.
                if r > 0.0:
                    assert margin - r <= dist[i] + 1e-9, (kind, i)
                    if dist[i] < 0.0:
                        assert margin - r == pytest.approx(dist[i], abs=1e-6)
                continue
            if dist[i] >= 0.0:
                expected = max(margin - dist[i], 0.0)
                assert r == pytest.approx(expected, abs=1e-6), (kind, i)
            else:
                # Overlapping: the check's penetration depth (exact separating-axis depth of
                # the core segment, plus the radius) and MuJoCo's contact depth may differ for
                # deep overlaps; both say the pair penetrates.
                assert r > margin, (kind, i)
            live += r > 0.0
    assert live >= 3


def test_intended_pairs_never_count(scene, candidates) -> None:
    fn = jax.jit(
        lambda q, intended: clearance_residual(
            scene,
            scene.data(q),
            clr.Candidates(jnp.asarray(candidates.env), jnp.asarray(candidates.self)),
            intended,
        )[0]
    )
    q = jnp.asarray(scene.q)
    all_intended = np.ones_like(scene.intended)
    res = np.asarray(fn(q, all_intended))
    assert np.all(res[: candidates.env.size] == 0.0)
    assert np.array_equal(
        res[candidates.env.size :], np.asarray(fn(q, scene.intended))[candidates.env.size :]
    )


def test_jacobian_equals_finite_differences(scene, candidates) -> None:
    fn = _residual(scene, candidates)
    n_x = scene.cctx.dof.size
    r0, jac = fn(jnp.zeros(n_x))
    h = 1e-6
    fd = np.stack(
        [(np.asarray(fn(h * e)[0]) - np.asarray(fn(-h * e)[0])) / (2 * h) for e in np.eye(n_x)],
        axis=1,
    )
    live = np.asarray(r0) > 1e-4  # clear of the margin's kink
    assert live.sum() >= 3
    np.testing.assert_allclose(np.asarray(jac)[live], fd[live], atol=1e-5)


def test_retraction_penetration_equals_every_pairs(scene, candidates) -> None:
    clearance_m = RETRACT_WEIGHTS.clearance_m
    stance = free_stance()  # nothing intended, as ``scene.intended``
    # Every pair inside the clearance must be a candidate for the two to agree.
    for pairs, cand in (
        (scene.cctx.env_pairs, candidates.env),
        (scene.cctx.self_pairs, candidates.self),
    ):
        inside = scene.c_distances(pairs, 0.1) < clearance_m
        assert set(np.flatnonzero(inside)) <= set(cand.tolist())
    cand = clr.Candidates(jnp.asarray(candidates.env), jnp.asarray(candidates.self))
    q = jnp.asarray(scene.q)
    pen, grad = jax.jit(
        lambda q: penetration_and_gradient(
            scene.ictx, scene.mj, scene.data(q), stance, cand, K, clearance_m, True
        )
    )(q)
    # The oracle: P over every pair, its gradient by central differences through
    # ``ik.integrate`` (P is continuously differentiable: a sum of squared ramps).
    every = jax.jit(
        jax.vmap(
            lambda dx: penetration(
                scene.ictx, scene.mj, stance, integrate(scene.ictx, q, dx), clearance_m, True
            )
        )
    )
    n_x, h = scene.cctx.dof.size, 1e-6
    steps = np.concatenate([np.zeros((1, n_x)), h * np.eye(n_x), -h * np.eye(n_x)])
    values = np.asarray(every(jnp.asarray(steps)))
    fd = (values[1 : 1 + n_x] - values[1 + n_x :]) / (2 * h)
    assert values[0] > 1e-6  # some pairs penetrate the clearance
    np.testing.assert_allclose(float(pen), values[0], rtol=1e-10)
    np.testing.assert_allclose(np.asarray(grad), fd, rtol=1e-4, atol=1e-7)


def test_one_solver_step_equals_the_ik_and_the_retraction_apart(scene, candidates) -> None:
    stance = free_stance()
    cand = clr.Candidates(jnp.asarray(candidates.env), jnp.asarray(candidates.self))
    q = jnp.asarray(scene.q)
    com = jax.jit(lambda q: robot_com(scene.mj, scene.data(q)))(q)  # one program, not op by op

    def step(w, terms=None):
        return ik_step(scene.ictx, scene.mj, stance, stance, q, q, com, w, cand, terms)

    one = jax.jit(lambda w: step(with_static(w, DEFAULT_WEIGHTS), IKTerms(True, True)))
    for weights in (DEFAULT_WEIGHTS, RETRACT_WEIGHTS):
        apart = np.asarray(jax.jit(lambda w=weights: step(w))())
        together = np.asarray(one(weight_arguments(weights)))
        assert np.max(np.abs(apart - scene.q)) > 1e-4  # the step moves the robot
        np.testing.assert_allclose(together, apart, rtol=0, atol=1e-12)
    # The two weights' steps differ (the retraction's is on the penetration only).
    ik_q, retract_q = (
        np.asarray(one(weight_arguments(w))) for w in (DEFAULT_WEIGHTS, RETRACT_WEIGHTS)
    )
    assert np.max(np.abs(ik_q - retract_q)) > 1e-4


@pytest.fixture(scope="module")
def refreshes(scene: Scene):
    """The scene's configuration and 7 more (body joints +- 0.15 rad): per configuration, the
    exact refresh, the two-stage one (64 exact distances a group), and every pair's value (the
    refresh's ranking: separating-axis for box-box) and exact distance."""
    rng = np.random.default_rng(11)
    qs = np.repeat(scene.q[None], 8, axis=0)
    adr = scene.ictx.body_qpos_adr
    qs[1:, adr] += rng.uniform(-0.15, 0.15, (7, adr.size))
    cctx, mj, intended = scene.cctx, scene.mj, scene.intended

    def one(q):
        d = scene.data(q)
        out: dict[str, Any] = {
            "exact": clr.select(cctx, mj, d, intended, K),
            "two_stage": clr.select(cctx, mj, d, intended, K, 64),
        }
        for kind, pairs in (("env", cctx.env_pairs), ("self", cctx.self_pairs)):
            out[f"value_{kind}"] = pair_distances(
                mj, d.geom_xpos, d.geom_xmat, pairs, clr.SAT_FUNCTIONS
            )
            out[f"dist_{kind}"] = pair_distances(mj, d.geom_xpos, d.geom_xmat, pairs)
        return out

    return jax.tree_util.tree_map(np.asarray, jax.jit(jax.vmap(one))(jnp.asarray(qs)))


def test_two_stage_refresh_keeps_the_pairs_inside_the_margin(scene, refreshes) -> None:
    """Each group has its ``min(k, size)`` candidates, none repeated; a pair whose exact
    distance is inside the test's margins is a candidate or the group's candidates are all as
    close by the refresh's ranking (the ``k`` closest, ties either way), as the exact refresh's
    are (the configurations bring many pairs inside)."""
    n_inside = 0
    for kind, margin in (("env", ENV_MARGIN_M), ("self", SELF_MARGIN_M)):
        pairs = getattr(scene.cctx, f"{kind}_pairs")
        dist, value = refreshes[f"dist_{kind}"], refreshes[f"value_{kind}"]
        if kind == "env":
            dist = np.where(scene.intended, np.inf, dist)
            value = np.where(scene.intended, np.inf, value)
        for i in range(dist.shape[0]):
            for refresh in ("exact", "two_stage"):
                kept_i = getattr(refreshes[refresh], kind)[i].tolist()
                assert len(set(kept_i)) == len(kept_i)
                for types, lo, hi in _groups(pairs):
                    kept = [j for j in kept_i if lo <= j < hi]
                    assert len(kept) == min(K, hi - lo)
                    inside = [j for j in range(lo, hi) if dist[i, j] < margin]
                    n_inside += len(inside)
                    worst_kept = max(value[i, kept])
                    for j in set(inside) - set(kept):
                        assert value[i, j] >= worst_kept - 1e-12, (refresh, kind, i, types, j)
    assert n_inside >= 40


def test_active_axis_gradient_equals_autodiff_through_every_axis() -> None:
    """``box_box_sat_active`` (the IK's box-box terms): on 500 random box pairs (about 40 %
    overlapping) its value equals ``box_box_sat``'s and its gradient equals reverse-mode
    autodiff through all 15 axes: in position exactly, in orientation as the torque
    ``sum_k c_k x dd/dc_k`` the IK takes (the two formulas differ off the rotations, where a
    3 x 3 matrix gradient has components no rotation can follow)."""
    from scipy.spatial.transform import Rotation

    from ladderjax.feasibility.distance import box_box_sat

    rng = np.random.default_rng(5)
    n = 500
    s1, s2 = rng.uniform(0.01, 0.2, (n, 3)), rng.uniform(0.01, 0.2, (n, 3))
    p1 = rng.normal(0.0, 0.05, (n, 3))
    p2 = p1 + rng.normal(0.0, 0.2, (n, 3))
    m1 = Rotation.from_quat(rng.normal(size=(n, 4))).as_matrix()
    m2 = Rotation.from_quat(rng.normal(size=(n, 4))).as_matrix()
    args = tuple(jnp.asarray(x) for x in (s1, p1, m1, s2, p2, m2))

    def value_grad(fn):
        return jax.jit(jax.vmap(jax.value_and_grad(fn, argnums=(1, 2, 4, 5))))(*args)

    v_all, (gp1, gm1, gp2, gm2) = value_grad(box_box_sat)
    v_act, (ap1, am1, ap2, am2) = value_grad(clr.box_box_sat_active)
    assert 0.2 < float(np.mean(np.asarray(v_all) < 0.0)) < 0.8
    np.testing.assert_allclose(v_act, v_all, rtol=0, atol=1e-14)
    np.testing.assert_allclose(ap1, gp1, rtol=0, atol=1e-13)
    np.testing.assert_allclose(ap2, gp2, rtol=0, atol=1e-13)

    def torque(mat, gm):
        return jnp.sum(jnp.cross(jnp.swapaxes(mat, -1, -2), jnp.swapaxes(gm, -1, -2)), -2)

    np.testing.assert_allclose(torque(args[2], am1), torque(args[2], gm1), rtol=0, atol=1e-13)
    np.testing.assert_allclose(torque(args[5], am2), torque(args[5], gm2), rtol=0, atol=1e-13)
    assert float(jnp.max(jnp.abs(torque(args[2], gm1)))) > 0.1  # the torques are not all 0
