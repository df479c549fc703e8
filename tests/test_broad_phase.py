"""The check's broad phase (ladderjax.feasibility.broad_phase): bounds never exceed MuJoCo C's
distances, no pair under the clearance is skipped without the check knowing it, and the pruned
check gives the exact check's verdicts (with the whole batch checked exactly where it cannot).

Configurations (joint angles random within their limits, no holds, so that collisions decide
the verdicts): "near", the keyframe with the root moved up to 0.4 m toward the ladder, on a
75 deg ladder 0.35 m ahead and on one whose first rung cuts through the shins (many pairs near,
touching or penetrating); "far", the keyframe with small joint noise before the far ladder
(every pair clear); "sunk", the far configurations 0.9 m into the floor (every robot box
through the floor: more pairs of that type group penetrating than the broad phase computes
exactly).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from ladderjax.feasibility.broad_phase import (
    pair_bounds,
    pruned_distances,
    segment_distance,
    verdict_is_exact,
)
from ladderjax.feasibility.check import Reason, check, check_batch, make_context
from ladderjax.feasibility.holds import make_stance, stack_stances
from ladderjax.feasibility.kinematics import kinematics
from ladderjax.feasibility.pairs import pair_distances
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.variants.stack import stack_models

N = 32  # configurations per scene
LADDERS = (
    LadderSpec(incline_deg=75.0, foot_distance_m=0.35),
    LadderSpec(incline_deg=75.0, foot_distance_m=0.0),  # rung 0 through the shins
)


def _configurations(
    model: mujoco.MjModel, seed: int, forward_m: tuple[float, float], noise_rad: float
) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q0 = np.array(model.key_qpos[0])
    qs = np.repeat(q0[None], N, axis=0)
    qs[:, 0] += rng.uniform(*forward_m, N)  # toward the ladder
    qs[:, 2] += rng.uniform(0.0, 0.3, N) if forward_m[1] > 0 else 0.0
    qs[:, 7:] += rng.normal(0.0, noise_rad, (N, model.nq - 7))
    for j in range(model.njnt):
        if model.jnt_limited[j] and model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            adr = model.jnt_qposadr[j]
            qs[:, adr] = np.clip(qs[:, adr], *model.jnt_range[j])
    return qs


class Scenes:
    def __init__(self) -> None:
        self.models = [scene_spec(ladder).spec.compile() for ladder in LADDERS]
        self.ctx = make_context(self.models[0])
        self.stacked = stack_models(self.models)
        far = self.models[0]
        self.batches = {
            "near": np.concatenate(
                [_configurations(m, i, (0.0, 0.4), 0.5) for i, m in enumerate(self.models)]
            ),
            "far": np.concatenate([_configurations(far, 2 + i, (0.0, 0.0), 0.02) for i in (0, 1)]),
            "sunk": np.concatenate([_configurations(far, 2 + i, (0.0, 0.0), 0.02) for i in (0, 1)]),
        }
        self.lanes = {
            "near": np.repeat([0, 1], N),
            "far": np.zeros(2 * N, dtype=int),
            "sunk": np.zeros(2 * N, dtype=int),
        }
        self.batches["sunk"][:, 2] -= 0.9
        self.qs, self.lane = self.batches["near"], self.lanes["near"]
        self.stance = stack_stances([make_stance()] * (2 * N))  # no holds

    def model_of(self, batch: str):
        """The stacked model's lanes of ``batch``'s configurations."""
        lanes = self.lanes[batch]
        return jax.tree_util.tree_map(
            lambda x, a: x if a is None else x[lanes], self.stacked.model, self.stacked.in_axes
        )

    def geometry(self):
        """Per configuration: exact and pruned distances of both pair sets, bounds."""
        ctx, axes = self.ctx, self.stacked.in_axes

        def one(m, q):
            k = kinematics(m, q)
            xpos, xmat = k.geom_xpos, k.geom_xmat
            out = {}
            for name, pairs in (("env", ctx.env_pairs), ("self", ctx.self_pairs)):
                out[f"{name}_exact"] = pair_distances(m, xpos, xmat, pairs)
                out[f"{name}_bound"] = pair_bounds(m, xpos, xmat, pairs)
                d, sel = pruned_distances(m, xpos, xmat, pairs)
                out[f"{name}_pruned"], out[f"{name}_selected"] = d, sel
            return out

        fn = jax.jit(jax.vmap(one, in_axes=(axes, 0)))
        return jax.tree_util.tree_map(np.asarray, fn(self.model_of("near"), jnp.asarray(self.qs)))


@pytest.fixture(scope="module")
def scenes() -> Scenes:
    return Scenes()


@pytest.fixture(scope="module")
def geometry(scenes: Scenes):
    return scenes.geometry()


def test_segment_distance_matches_a_dense_search() -> None:
    rng = np.random.default_rng(3)
    n = 200
    c1, c2 = rng.normal(0, 0.3, (n, 3)), rng.normal(0, 0.3, (n, 3))
    u1 = rng.normal(size=(n, 3))
    u2 = rng.normal(size=(n, 3))
    u2[:40] = u1[:40] * np.where(rng.random((40, 1)) < 0.5, -1.0, 1.0)  # parallel
    u1 /= np.linalg.norm(u1, axis=1, keepdims=True)
    u2 /= np.linalg.norm(u2, axis=1, keepdims=True)
    h1, h2 = rng.uniform(0, 0.5, n), rng.uniform(0, 0.5, n)
    h1[40:60] = 0.0  # points
    got = np.asarray(segment_distance(*map(jnp.asarray, (c1, u1, h1, c2, u2, h2))))
    # Oracle: a fine grid along segment 1, the exact point-segment distance to segment 2.
    s = np.linspace(-1.0, 1.0, 4001)[None, :, None] * h1[:, None, None]
    p = c1[:, None, :] + s * u1[:, None, :]
    t = np.clip(np.einsum("nkj,nj->nk", p - c2[:, None, :], u2), -h2[:, None], h2[:, None])
    gap = p - (c2[:, None, :] + t[..., None] * u2[:, None, :])
    dense = np.linalg.norm(gap, axis=2).min(axis=1)
    step = 2.0 * h1 / 4000
    assert np.all(got <= dense + 1e-12)
    assert np.all(got >= dense - step - 1e-12)


def test_bounds_never_exceed_mujoco_c_distances(scenes: Scenes, geometry) -> None:
    """Every pair's bound is below MuJoCo C's distance where the pair is apart, and negative
    where MuJoCo C has it penetrating."""
    ctx = scenes.ctx
    checked = near = 0
    for i, q in enumerate(scenes.qs):
        model = scenes.models[scenes.lane[i]]
        data = mujoco.MjData(model)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for name, pairs in (("env", ctx.env_pairs), ("self", ctx.self_pairs)):
            bound = geometry[f"{name}_bound"][i]
            for j in range(pairs.size):
                d = mujoco.mj_geomDistance(
                    model, data, int(pairs.geom1[j]), int(pairs.geom2[j]), 10.0, None
                )
                if d >= 0.0:
                    assert bound[j] <= d + 1e-9, (name, i, j, bound[j], d)
                else:
                    assert bound[j] < 0.0, (name, i, j, bound[j], d)
                checked += 1
                near += d < 0.02
    assert near > 100  # the configurations do bring pairs within 2 cm


def test_no_pair_under_the_clearance_is_skipped_unflagged(scenes: Scenes, geometry) -> None:
    """Pruned values equal the exact distances where computed and are lower bounds elsewhere;
    where verdict_is_exact holds, the verdict at a clearance, and a failing margin and worst
    pair, are those of every exact distance."""
    settled = 0
    skipped = 0
    for name in ("env", "self"):
        exact, pruned = geometry[f"{name}_exact"], geometry[f"{name}_pruned"]
        selected = geometry[f"{name}_selected"]
        # The same functions on gathered pairs: equal up to rounding (XLA fuses them apart).
        np.testing.assert_allclose(pruned[selected], exact[selected], rtol=0, atol=1e-12)
        assert np.all(pruned[~selected] <= exact[~selected] + 1e-12)
        skipped += int((~selected).sum())
        for clearance in (0.0, 0.01):
            for i in range(exact.shape[0]):
                ok = bool(verdict_is_exact(pruned[i], selected[i], clearance))
                settled += ok
                if not ok:
                    continue
                assert (pruned[i].min() >= clearance) == (exact[i].min() >= clearance)
                if exact[i].min() < clearance:
                    assert pruned[i].min() == pytest.approx(exact[i].min(), abs=1e-12)
                    assert np.argmin(pruned[i]) == np.argmin(exact[i])
    assert skipped > 0.8 * (geometry["env_exact"].size + geometry["self_exact"].size)
    assert settled > 0.8 * 2 * 2 * 2 * N  # the broad phase settles most samples


def _verdicts(f) -> dict[str, np.ndarray]:
    reason = np.asarray(f.reason)
    worst_env = np.where(reason == Reason.ENV_COLLISION, np.asarray(f.env_collision.worst), -1)
    worst_self = np.where(reason == Reason.SELF_COLLISION, np.asarray(f.self_collision.worst), -1)
    return {
        "feasible": np.asarray(f.feasible),
        "reason": reason,
        "worst_env": worst_env,
        "worst_self": worst_self,
        "margin": np.asarray(f.stability_margin),
    }


def test_check_batch_gives_the_exact_checks_verdicts(scenes: Scenes) -> None:
    """The broad-phase batch check equals the exact check on a batch it settles ("far"), on one
    it cannot settle and checks exactly ("sunk"), and on the near configurations."""
    ctx, axes = scenes.ctx, scenes.stacked.in_axes
    exact_fn = jax.jit(jax.vmap(lambda m, s, q: check(ctx, m, s, q), in_axes=(axes, 0, 0)))
    batch_fn = jax.jit(lambda m, s, q: check_batch(ctx, m, s, q, axes))
    settled, reasons = {}, set()
    for name, qs in scenes.batches.items():
        args = (scenes.model_of(name), scenes.stance, jnp.asarray(qs))
        want = _verdicts(exact_fn(*args))
        fast, settled[name] = batch_fn(*args)
        got = _verdicts(fast)
        for key in want:
            np.testing.assert_allclose(got[key], want[key], rtol=0, atol=1e-12, err_msg=key)
        reasons |= set(want["reason"].tolist())
    assert {Reason.ENV_COLLISION, Reason.SELF_COLLISION} <= reasons
    assert bool(settled["far"]) and not bool(settled["sunk"])
