"""Throughput of physics validation rollouts (``ladderjax.physics``): steps per second.

Rolls out the planner's placeHands plan (``tests/data/plan_place_hands``) on its ladder with
the stock robot, ``--steps`` physics steps per rollout, and prints simulated steps per second
summed over the batch:

* MuJoCo C through ``mujoco.rollout``, 1 and 2 threads, batches ``--c-batches``;
* MJX (``jax.vmap`` over lanes, ``lax.scan`` over time), batches ``--mjx-batches``, with the
  compilation timed apart (the first call per batch size compiles; then it runs again).

Both with the contact set ``--contacts`` (``all``: MuJoCo's filter, every robot-world pair;
``pairs``: the explicit pairs of ``ladderjax.physics.contact_pairs``) and ``--iterations`` solver
iterations. Outcome metrics are not timed.

    python benchmarks/physics.py                                # CPU defaults (short)
    python benchmarks/physics.py --mjx-batches 1,256,4096 --steps 1000 --contacts pairs
    python benchmarks/physics.py --x64                          # MJX in float64
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import jax

from ladderjax.physics.backend_mjx import rollout_mjx
from ladderjax.physics.backend_mujoco import rollout_mujoco
from ladderjax.physics.model import ladder_from_dict, physics_model, variant_from_dict
from ladderjax.physics.schedule import build_schedule
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.planner.plan_file import load_plan

PLAN = Path(__file__).parent.parent / "tests" / "data" / "plan_place_hands"


def _ints(text: str) -> list[int]:
    return [int(x) for x in text.split(",") if x]


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--steps", type=int, default=500, help="steps per rollout")
    ap.add_argument("--chunk", type=int, default=250, help="steps per rollout call")
    ap.add_argument("--c-batches", type=_ints, default=[1, 16])
    ap.add_argument("--c-threads", type=_ints, default=[1, 2])
    ap.add_argument("--mjx-batches", type=_ints, default=[1, 4])
    ap.add_argument("--contacts", choices=["all", "pairs"], default="pairs")
    ap.add_argument("--iterations", type=int, default=4, help="solver iterations")
    ap.add_argument("--ls-iterations", type=int, default=8)
    ap.add_argument("--x64", action="store_true", help="MJX in float64")
    args = ap.parse_args()
    if args.x64:
        jax.config.update("jax_enable_x64", True)

    plan = load_plan(PLAN)
    settings = PhysicsSettings(
        contacts=args.contacts,
        solver_iterations=args.iterations,
        ls_iterations=args.ls_iterations,
        chunk_steps=args.chunk,
        record_every=10,
    )
    model = physics_model(ladder_from_dict(plan.ladder), variant_from_dict(plan.variant), settings)
    settings = dataclasses.replace(settings, horizon_s=args.steps * model.opt.timestep)
    schedule = build_schedule(model, plan, settings)
    q0 = plan.qpos[0]
    print(
        f"plan {PLAN.name}: nq={model.nq} nu={model.nu} ngeom={model.ngeom} "
        f"npair={model.npair} contacts={args.contacts} iterations={args.iterations} "
        f"steps/rollout={args.steps} jax={jax.__version__} device={jax.devices()[0].platform} "
        f"x64={args.x64}"
    )
    for threads in args.c_threads:
        for b in args.c_batches:
            rollout_mujoco([model] * b, [schedule] * b, [q0] * b, settings, threads)  # warm
            t0 = time.perf_counter()
            trajs = rollout_mujoco([model] * b, [schedule] * b, [q0] * b, settings, threads)
            wall = time.perf_counter() - t0
            steps = b * trajs[0].n_steps
            print(f"mujoco  threads={threads} batch={b:5d}: {steps / wall:10.0f} steps/s")
    for b in args.mjx_batches:
        first = rollout_mjx([model] * b, [schedule] * b, [q0] * b, settings)
        again = rollout_mjx([model] * b, [schedule] * b, [q0] * b, settings)
        steps = b * again[0].n_steps
        print(
            f"mjx     batch={b:5d}: {steps / again[0].wall_s:10.0f} steps/s "
            f"(compile {first[0].compile_s:.1f} s, first run {first[0].wall_s:.1f} s)"
        )


if __name__ == "__main__":
    main()
