"""The IK's candidate refresh (``planner.clearance.select``) with every pair's exact distance
against its two-stage form (bounding-capsule bounds, exact distances for the ``prefilter``
smallest bounds of each group), with the kinematics it needs, per batch.

    python benchmarks/clearance_select.py [OUT_FILE] [BATCHES] [PREFILTERS]

BATCHES (default 64) and PREFILTERS (default 0,64,128; 0 is every pair exactly, always run
first as the reference) are comma-separated. The configurations are the stock robot's
placeHands seed on 75 deg / 0.25 m with N(0, 0.15 rad) on every body joint (many pairs
penetrate: the hard case for a broad phase). Prints a table: batch, prefilter, compile s, ms
per batch, the share of samples whose candidates equal the exact refresh's, and the pairs
within the IK's clearance margins (environment 6 mm, self 4 mm) that the candidates miss (the
exact refresh misses some too: a group with more than 16 such pairs). One IK solve of 40
iterations refreshes 5 times.
"""

from __future__ import annotations

import sys
import time

import jax
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.check import intended_pairs
from ladderjax.feasibility.pairs import pair_distances
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner import clearance as clr
from ladderjax.planner.holdspec import stance_of, to_hold
from ladderjax.planner.run import build_setup
from ladderjax.planner.settings import PlannerSettings, problem_rng
from ladderjax.planner.stages import perturb
from ladderjax.variants.hardware import HardwareVariant

K = 16  # the IK's candidates per group (IKWeights.clearance_pairs)
ENV_MARGIN_M, SELF_MARGIN_M = 0.006, 0.004


def main() -> None:
    jax.config.update("jax_enable_x64", True)
    out_file = sys.argv[1] if len(sys.argv) > 1 else None
    batches = [int(b) for b in (sys.argv[2] if len(sys.argv) > 2 else "64").split(",")]
    prefilters = [int(p) for p in (sys.argv[3] if len(sys.argv) > 3 else "0,64,128").split(",")]
    prefilters = [0, *(p for p in prefilters if p != 0)]  # the exact refresh first: the reference
    settings = PlannerSettings()
    setup = build_setup([LadderSpec()], [HardwareVariant()], settings, batch=8)
    p = setup.problems[0]
    cctx = setup.engine.ictx.clearance
    holds = {k: to_hold(p.model, p.ladder, k, h, 0.4) for k, h in p.holds[0].items()}
    intended = intended_pairs(setup.engine.ictx.check, stance_of(holds))
    m = mjx.put_model(p.model)

    def kin(q: jax.Array) -> mjx.Data:
        return mjx.kinematics(m, mjx.make_data(m).replace(qpos=q))

    def distances(q: jax.Array) -> tuple[jax.Array, jax.Array]:
        d = kin(q)
        env = pair_distances(m, d.geom_xpos, d.geom_xmat, cctx.env_pairs, clr.SAT_FUNCTIONS)
        slf = pair_distances(m, d.geom_xpos, d.geom_xmat, cctx.self_pairs, clr.SAT_FUNCTIONS)
        return env, slf

    lines = [
        f"device: {jax.devices()[0].device_kind}",
        "batch  prefilter  compile_s  ms_per_batch  same_as_exact  near_pairs  missed",
    ]
    print("\n".join(lines), flush=True)
    for batch in batches:
        rng = np.random.default_rng(0)
        q = np.array(perturb(p, problem_rng(p, 0), p.seeds[0][0], batch, settings))
        q[:, 7:] += rng.normal(0.0, 0.15, q[:, 7:].shape)
        env_d, self_d = (np.asarray(x) for x in jax.jit(jax.vmap(distances))(q))
        env_d = np.where(np.asarray(intended), np.inf, env_d)
        near = [
            (set(np.flatnonzero(e < ENV_MARGIN_M)), set(np.flatnonzero(s < SELF_MARGIN_M)))
            for e, s in zip(env_d, self_d, strict=True)
        ]
        exact_sets = None
        for pf in prefilters:
            fn = jax.jit(jax.vmap(lambda q, pf=pf: clr.select(cctx, m, kin(q), intended, K, pf)))
            t0 = time.perf_counter()
            cand = jax.block_until_ready(fn(q))
            compile_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            for _ in range(3):
                cand = jax.block_until_ready(fn(q))
            ms = (time.perf_counter() - t0) / 3 * 1e3
            env_c, self_c = np.asarray(cand.env), np.asarray(cand.self)
            sets = [(set(env_c[i]), set(self_c[i])) for i in range(batch)]
            exact_sets = sets if exact_sets is None else exact_sets
            same = np.mean([s == e for s, e in zip(sets, exact_sets, strict=True)])
            n_near = sum(len(a) + len(b) for a, b in near)
            missed = sum(
                len(a - s[0]) + len(b - s[1]) for (a, b), s in zip(near, sets, strict=True)
            )
            lines.append(
                f"{batch:>5}  {pf:>9}  {compile_s:9.1f}  {ms:12.1f}  {same:13.2f}"
                f"  {n_near:>10}  {missed:>6}"
            )
            print(lines[-1], flush=True)
            if out_file:
                with open(out_file, "w") as f:
                    f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
