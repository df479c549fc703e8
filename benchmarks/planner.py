"""Planner throughput, batched against sequential, on the same machine in the same run.

A stratified sample of the paper's grid (``--ladders`` ladders spread over inclines and
spacings) x the paper's hardware variants (``--variants`` of configs/hardware.yaml) is planned
in ``batched`` mode (every problem in lockstep, every sample of an inner step in one call) and
in ``sequential`` mode (one sample at a time, problems one after another, as the paper ran it),
with the same settings and seeds (the sequential engine is compiled for one sample per call;
compilation happens before the clocks start). Prints, per mode: problems, wall time (setup
apart), plans/s, median time per plan, and the success counts (mounted, fully solved, mean
primitives planned); then the batched/sequential throughput ratio. ``--out FILE`` writes the
table too.

    python benchmarks/planner.py --ladders 8 --variants 4 --samples 16 --time-limit 20
"""

from __future__ import annotations

import argparse
import time

import jax
import numpy as np

from ladderjax.config.grid import load_grid
from ladderjax.config.hardware import load_hardware
from ladderjax.planner.run import build_setup, plan_all, warm_up
from ladderjax.planner.settings import PlannerSettings


def stratified(ladders: list, n: int) -> list:
    """``n`` ladders evenly spread over the (incline-major) grid."""
    idx = np.unique(np.linspace(0, len(ladders) - 1, n).round().astype(int))
    return [ladders[i] for i in idx]


def main() -> None:
    jax.config.update("jax_enable_x64", True)  # the check runs in float64
    ap = argparse.ArgumentParser(description="Planner throughput, batched against sequential.")
    ap.add_argument("--ladders", type=int, default=8)
    ap.add_argument("--variants", type=int, default=4)
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--time-limit", type=float, default=20.0)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--modes", default="batched,sequential")
    ap.add_argument("--out", default=None)
    ap.add_argument("--details", action="store_true", help="one line per problem")
    args = ap.parse_args()

    grid = load_grid("sweeps/paper.yaml")
    ladders = stratified(list(grid.ladders()), args.ladders)
    variants = list(load_hardware("configs/hardware.yaml").variants)[: args.variants]
    settings = PlannerSettings(n_samples=args.samples, time_limit_s=args.time_limit)
    t0 = time.perf_counter()
    setup = build_setup(ladders, variants, settings, batch=args.batch)
    setup_s = time.perf_counter() - t0
    n = len(setup.problems)
    lines = [
        f"device: {jax.devices()[0].device_kind}; {len(ladders)} ladders x {len(variants)} "
        f"variants = {n} problems; samples {args.samples}, cutoff {args.time_limit:.0f} s; "
        f"setup {setup_s:.1f} s (seeds {setup.seeds_s:.1f} s)",
        "mode        wall_s  plans_per_s  median_plan_s  mounted  solved  mean_planned",
    ]
    print(lines[0], flush=True)
    rates = {}
    for mode in args.modes.split(","):
        # Sequential mode evaluates one sample per call: its engine is compiled for batch 1,
        # so that it does not pay for padding to the batched engine's width.
        run_setup = setup if mode == "batched" else build_setup(ladders, variants, settings, 1)
        compile_s = warm_up(run_setup, settings)
        print(f"{mode}: compiled in {compile_s:.1f} s", flush=True)
        t0 = time.perf_counter()
        plans = plan_all(run_setup, settings, mode)  # type: ignore[arg-type]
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
    if "batched" in rates and "sequential" in rates:
        lines.append(
            f"batched / sequential throughput: {rates['batched'] / rates['sequential']:.1f}x"
        )
    print("\n".join(lines))
    if args.out:
        with open(args.out, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
