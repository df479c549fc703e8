"""Planner throughput: sequential, lockstep chunks and continuous batching, same run and machine.

A stratified sample of the paper's grid (``--ladders`` ladders spread over inclines and
spacings) x the paper's hardware variants (``--variants`` of configs/hardware.yaml) is planned
with the same settings and seeds in these modes (``--modes``):

- ``sequential``: one sample at a time, problems one after another, as the paper ran it (its
  engine compiled for one sample per call);
- ``batched``: ``--chunk`` problems at a time in lockstep (every sample of an inner step in one
  call), a chunk waiting for its slowest problem (default chunk: all problems);
- ``continuous``: at most ``--window`` x ``--chunk`` problems in one stream of engine rounds
  (:class:`ladderjax.planner.drivers.Lockstep`), a finished problem's place going to the next
  problem (``ladderjax sweep --window`` refills a chunk at a time, to commit it whole).

Compilation happens before the clocks start. Prints, per mode: wall time (setup apart),
plans/s, median time per plan and the success counts (mounted, fully solved, mean primitives
planned; equal across modes: the work budget bounds each problem, whoever shares its rounds);
then the throughput ratios to sequential. ``--out FILE`` writes the table too.

    python benchmarks/planner.py --ladders 8 --variants 4 --samples 16 --max-attempts 4
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import jax
import numpy as np

from ladderjax.config.grid import load_grid
from ladderjax.config.hardware import load_hardware
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.drivers import Lockstep
from ladderjax.planner.plan import Plan
from ladderjax.planner.run import Setup, build_setup, plan_all, warm_up
from ladderjax.planner.settings import PlannerSettings


def stratified(ladders: list, n: int) -> list:
    """``n`` ladders evenly spread over the (incline-major) grid."""
    idx = np.unique(np.linspace(0, len(ladders) - 1, n).round().astype(int))
    return [ladders[i] for i in idx]


def plan_chunked(setup: Setup, settings: PlannerSettings, chunk: int) -> list[Plan]:
    """Lockstep, ``chunk`` problems at a time."""
    out: list[Plan] = []
    for i in range(0, len(setup.problems), chunk):
        part = dataclasses.replace(setup, problems=setup.problems[i : i + chunk])
        out += plan_all(part, settings, "batched")
    return out


def plan_continuous(setup: Setup, settings: PlannerSettings, live: int) -> list[Plan]:
    """At most ``live`` problems in one stream of rounds, the next joining as one finishes."""
    driver = Lockstep(setup.engine)
    queue = list(enumerate(setup.problems))
    done: dict[object, object] = {}
    while queue or driver.live:
        while queue and driver.live < live:
            i, p = queue.pop(0)
            driver.add(i, plan_problem(p, setup.engine.ctx, settings, "batched"))
        done.update(driver.step())
    done.update(driver.step())
    plans = [done[i] for i in range(len(setup.problems))]
    assert all(isinstance(p, Plan) for p in plans)
    return plans  # type: ignore[return-value]


def main() -> None:
    jax.config.update("jax_enable_x64", True)  # the check runs in float64
    ap = argparse.ArgumentParser(description="Planner throughput, batched against sequential.")
    ap.add_argument("--ladders", type=int, default=8)
    ap.add_argument("--variants", type=int, default=4)
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--max-attempts", type=int, default=4, help="work budget per problem")
    ap.add_argument("--rungs", type=int, default=1, help="climbing cycles after the mount")
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--chunk", type=int, default=None, help="batched: problems per chunk")
    ap.add_argument("--window", type=int, default=2, help="continuous: chunks in flight")
    ap.add_argument("--modes", default="batched,continuous,sequential")
    ap.add_argument("--out", default=None)
    ap.add_argument("--details", action="store_true", help="one line per problem")
    args = ap.parse_args()

    grid = load_grid("sweeps/paper.yaml")
    ladders = stratified(list(grid.ladders()), args.ladders)
    variants = list(load_hardware("configs/hardware.yaml").variants)[: args.variants]
    settings = PlannerSettings(
        n_samples=args.samples, max_attempts=args.max_attempts, rungs=args.rungs
    )
    t0 = time.perf_counter()
    setup = build_setup(ladders, variants, settings, batch=args.batch)
    setup_s = time.perf_counter() - t0
    n = len(setup.problems)
    lines = [
        f"device: {jax.devices()[0].device_kind}; {len(ladders)} ladders x {len(variants)} "
        f"variants = {n} problems; samples {args.samples}, {args.max_attempts} attempts; "
        f"setup {setup_s:.1f} s (seeds {setup.seeds_s:.1f} s)",
        "mode        wall_s  plans_per_s  median_plan_s  mounted  solved  mean_planned",
    ]
    print(lines[0], flush=True)
    rates = {}
    chunk = n if args.chunk is None else args.chunk
    for mode in args.modes.split(","):
        # Sequential mode evaluates one sample per call: its engine is compiled for batch 1,
        # so that it does not pay for padding to the batched engine's width.
        seq = mode == "sequential"
        run_setup = build_setup(ladders, variants, settings, 1) if seq else setup
        compile_s = warm_up(run_setup, settings)
        print(f"{mode}: compiled in {compile_s:.1f} s", flush=True)
        t0 = time.perf_counter()
        if mode == "continuous":
            plans = plan_continuous(run_setup, settings, chunk * args.window)
        elif mode == "batched":
            plans = plan_chunked(run_setup, settings, chunk)
        else:
            plans = plan_all(run_setup, settings, "sequential")
        wall = time.perf_counter() - t0
        rates[mode] = n / wall
        per_plan = np.median([p.timings.get("wall_s", np.nan) for p in plans])
        lines.append(
            f"{mode:<10} {wall:7.1f}  {n / wall:11.3f}  {per_plan:13.1f}  "
            f"{sum(p.mounted for p in plans):7d}  {sum(p.fully_solved for p in plans):6d}  "
            f"{np.mean([p.n_planned for p in plans]):12.2f}"
        )
        print(lines[-1], flush=True)
        if args.details:
            for p, plan in zip(run_setup.problems, plans, strict=True):
                f = plan.first_failure()
                why = "" if f is None else f"{f.name} {f.stage}: {f.blocking}"
                print(f"  {p.variant.name} {p.ladder.label} {plan.n_planned} "
                      f"att {plan.attempts} {why}", flush=True)  # fmt: skip
    for mode in ("batched", "continuous"):
        if mode in rates and "sequential" in rates:
            lines.append(
                f"{mode} / sequential throughput: {rates[mode] / rates['sequential']:.1f}x"
            )
    print("\n".join(lines))
    if args.out:
        with open(args.out, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
