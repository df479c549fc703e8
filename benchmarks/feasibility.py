"""Full feasibility checks per second (contacts, limits, collisions, equilibrium LP).

Prints a table: per batch size and check (``exact``: every pair distance; ``broad``: the
broad phase of :func:`ladderjax.feasibility.check.check_batch`, exact distances only where the
bounds cannot clear a pair, the whole batch exact where it cannot settle it), compile time, run
time per batch (median of repeats), checks/s and whether the broad phase settled the batch;
plus the share of each part (kinematics only, + collisions, + LP) at the largest batch, so the
bound is visible. Configurations are the standing keyframe plus noise at the standing stance,
on the stock scene in front of a 75 deg ladder; the model is shared across the batch.

Run: ``python benchmarks/feasibility.py [--batches 1 1000 16000 65536] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

import ladderjax  # noqa: F401  (quiet MJX import)
from ladderjax.feasibility.broad_phase import pruned_distances
from ladderjax.feasibility.check import check, check_batch, make_context
from ladderjax.feasibility.distance import box_box_sat
from ladderjax.feasibility.holds import standing_stance
from ladderjax.feasibility.kinematics import kinematics
from ladderjax.feasibility.pairs import pair_distances
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec


def _time(fn, args, repeats: int) -> tuple[float, float, Any]:
    """Compile time, median run time and the last output of ``jit(fn)(*args)``."""
    t0 = time.perf_counter()
    compiled = jax.jit(fn).lower(*args).compile()
    compile_s = time.perf_counter() - t0
    out = jax.block_until_ready(compiled(*args))
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = jax.block_until_ready(compiled(*args))
        runs.append(time.perf_counter() - t0)
    return compile_s, statistics.median(runs), out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--batches", type=int, nargs="+", default=[1, 1000, 16000, 65536])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    jax.config.update("jax_enable_x64", True)
    model = scene_spec(LadderSpec(incline_deg=75.0)).spec.compile()
    ctx = make_context(model)
    mx = mjx.put_model(model)
    q0 = np.array(model.key_qpos[0])
    stance = standing_stance(model, q0)
    print(f"device: {jax.devices()[0].device_kind}  ({jax.default_backend()})")
    print(f"env pairs {ctx.env_pairs.size}, self pairs {ctx.self_pairs.size}")
    header = f"{'batch':>8} {'check':>6}{'compile s':>11}{'run ms':>11}{'checks/s':>14}"
    print(f"{header}{'feasible %':>12}{'settled':>9}")
    rng = np.random.default_rng(0)
    last = None
    for n in args.batches:
        qs = np.broadcast_to(q0, (n, model.nq)).copy()
        qs[:, 7:] += rng.normal(0, 0.001, (n, model.nq - 7))
        stances = jax.tree_util.tree_map(lambda x, n=n: np.broadcast_to(x, (n, *x.shape)), stance)
        qs_j, st_j = jnp.asarray(qs), jax.tree_util.tree_map(jnp.asarray, stances)
        full = jax.vmap(lambda q, s: check(ctx, mx, s, q).feasible)
        compile_s, run_s, ok = _time(full, (qs_j, st_j), args.repeats)
        feasible = 100 * float(np.mean(np.asarray(ok)))
        print(
            f"{n:>8d} {'exact':>6}{compile_s:>11.1f}{run_s * 1e3:>11.2f}{n / run_s:>14.0f}"
            f"{feasible:>12.1f}{'-':>9}"
        )
        last = (n, qs_j, st_j, run_s)

        def broad(q, s):
            f, settled = check_batch(ctx, mx, s, q)
            return f.feasible, settled

        compile_s, run_s, (ok_b, settled) = _time(broad, (qs_j, st_j), args.repeats)
        assert np.array_equal(np.asarray(ok_b), np.asarray(ok)), "broad phase changed a verdict"
        print(
            f"{n:>8d} {'broad':>6}{compile_s:>11.1f}{run_s * 1e3:>11.2f}{n / run_s:>14.0f}"
            f"{feasible:>12.1f}{bool(settled)!s:>9}"
        )
    if last is None:
        return
    n, qs_j, st_j, full_s = last
    kin_only = jax.vmap(lambda q: kinematics(mx, q).com_m)

    box = int(mujoco.mjtGeom.mjGEOM_BOX)  # self box-box by SAT, as the check does by default

    def collisions(q: jax.Array) -> tuple[jax.Array, jax.Array]:
        k = kinematics(mx, q)
        env = pair_distances(mx, k.geom_xpos, k.geom_xmat, ctx.env_pairs)
        own = pair_distances(
            mx, k.geom_xpos, k.geom_xmat, ctx.self_pairs, {(box, box): box_box_sat}
        )
        return env.min(), own.min()

    def pruned(q: jax.Array) -> tuple[jax.Array, jax.Array]:
        k = kinematics(mx, q)
        env, _ = pruned_distances(mx, k.geom_xpos, k.geom_xmat, ctx.env_pairs)
        own, _ = pruned_distances(
            mx, k.geom_xpos, k.geom_xmat, ctx.self_pairs, {(box, box): box_box_sat}
        )
        return env.min(), own.min()

    with_coll = jax.vmap(collisions)
    _, kin_s, _ = _time(kin_only, (qs_j,), args.repeats)
    _, coll_s, _ = _time(with_coll, (qs_j,), args.repeats)
    _, pruned_s, _ = _time(jax.vmap(pruned), (qs_j,), args.repeats)
    print(
        f"\nat batch {n}: kinematics {kin_s * 1e3:.1f} ms, + collisions {coll_s * 1e3:.1f} ms "
        f"(broad phase: {pruned_s * 1e3:.1f} ms), "
        f"full check {full_s * 1e3:.1f} ms (LP and the rest: {(full_s - coll_s) * 1e3:.1f} ms)"
    )


if __name__ == "__main__":
    main()
