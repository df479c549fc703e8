"""Scaling of a sweep over local devices: planning problems/s and MJX physics steps/s against
the number of devices, and the scaling efficiency against one device in the same run.

Planning: one setup of ``--inclines`` x ``--spacings`` ladders x the stock robot (and
``legpitch+10`` with ``--two-variants``), planned by ``plan_all`` on an engine sharded over the
first n local devices (``Engine.on_devices``), ``--per-device-batch`` samples per device and call;
the compilation (``warm_up``) is timed apart. Physics: MJX rollouts of the placeHands plan
(``tests/data/plan_place_hands``), ``--lanes-per-device`` lanes per device, ``--steps`` steps,
compiled and run once before the timed run. Both are weak scaling per call (the work per device
per call is fixed; planning's problem count is fixed, so its rounds shrink per device when the
batch outgrows them). Efficiency = rate(n) / (n * rate(1)).

    python benchmarks/scaleout.py --host-devices 4          # CPU smoke check (forced devices)
    python benchmarks/scaleout.py --inclines 8 --spacings 4 --per-device-batch 256 \\
        --lanes-per-device 256 --steps 1000                 # a multi-GPU host

Device counts: 1, 2, 4, 8 where there are that many (on the CPU backend at most the intra-op
threads less one, ``ladderjax.sweep.devices``). Prints a table; results go to
``benchmarks/RESULTS.md`` by hand.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

PLAN = Path(__file__).parent.parent / "tests" / "data" / "plan_place_hands"


def _ints(text: str) -> list[int]:
    return [int(x) for x in text.split(",") if x]


def _args() -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument(
        "--host-devices", type=int, default=0, help="force this many CPU devices (0: as is)"
    )
    ap.add_argument("--devices", type=_ints, default=[1, 2, 4, 8], help="device counts to try")
    ap.add_argument("--inclines", type=int, default=1, help="ladder inclines in 70..90 deg")
    ap.add_argument("--spacings", type=int, default=2, help="rung spacings in 0.25..0.35 m")
    ap.add_argument("--two-variants", action="store_true", help="also legpitch+10")
    ap.add_argument("--samples", type=int, default=4, help="planner samples per step")
    ap.add_argument("--per-device-batch", type=int, default=8, help="samples per device and call")
    ap.add_argument("--lanes-per-device", type=int, default=2, help="MJX lanes per device")
    ap.add_argument("--steps", type=int, default=100, help="MJX steps per rollout")
    ap.add_argument("--skip-planning", action="store_true")
    ap.add_argument("--skip-physics", action="store_true")
    return ap.parse_args()


def main() -> None:
    args = _args()
    if args.host_devices > 0:  # before JAX starts its backends
        flag = f"--xla_force_host_platform_device_count={args.host_devices}"
        os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {flag}".strip()
    import jax

    jax.config.update("jax_enable_x64", True)
    from ladderjax.sweep.devices import select_devices

    devices = select_devices("all")
    counts = [n for n in args.devices if n <= len(devices)]
    print(
        f"jax {jax.__version__}, {len(jax.local_devices())} local "
        f"{devices[0].platform} devices ({devices[0].device_kind}), shardable: {len(devices)}; "
        f"counts {counts}",
        flush=True,
    )
    rows: list[tuple[str, int, float, float, float]] = []
    if not args.skip_planning:
        rows += _planning(args, devices, counts)
    if not args.skip_physics:
        rows += _physics(args, devices, counts)
    print()
    print("| what | devices | compile s | rate | efficiency |")
    print("|---|---:|---:|---:|---:|")
    base: dict[str, float] = {}
    for what, n, compile_s, rate, _ in rows:
        base.setdefault(what, rate / n if n == 1 else float("nan"))
        eff = rate / (n * base[what]) if base[what] == base[what] else float("nan")
        print(f"| {what} | {n} | {compile_s:.1f} | {rate:.3g} | {eff:.2f} |")
    sys.stdout.flush()


def _planning(args: argparse.Namespace, devices, counts) -> list[tuple]:
    import numpy as np

    from ladderjax.ladder.spec import LadderSpec
    from ladderjax.planner.run import build_setup, plan_all, warm_up
    from ladderjax.planner.settings import PlannerSettings
    from ladderjax.variants.hardware import HardwareVariant

    settings = PlannerSettings(n_samples=args.samples, rungs=0, max_attempts=1, time_limit_s=1e4)
    ladders = [
        LadderSpec(incline_deg=float(i), rung_spacing_m=float(s), n_rungs=6)
        for i in np.linspace(90.0, 70.0, args.inclines)
        for s in np.linspace(0.30, 0.35, args.spacings)
    ]
    variants = [HardwareVariant()]
    if args.two_variants:
        variants.append(HardwareVariant(name="legpitch+10", leg_pitch_extra_deg=10.0))
    t0 = time.perf_counter()
    setup = build_setup(ladders, variants, settings, batch=args.per_device_batch)
    n_problems = len(setup.problems)
    print(f"planning: {n_problems} problems, setup {time.perf_counter() - t0:.1f} s", flush=True)
    out = []
    for n in counts:
        engine = setup.engine.on_devices(devices[:n])  # the batch is per device
        run = dataclasses.replace(setup, engine=engine)
        compile_s = warm_up(run, settings)
        t0 = time.perf_counter()
        plans = plan_all(run, settings)
        wall = time.perf_counter() - t0
        rate = n_problems / wall
        planned = sum(p.n_planned for p in plans)
        print(
            f"planning devices={n}: {rate:.3g} problems/s ({wall:.1f} s, compile "
            f"{compile_s:.1f} s, {engine.calls} calls, {planned} primitives planned)",
            flush=True,
        )
        out.append(("planning problems/s", n, compile_s, rate, wall))
    return out


def _physics(args: argparse.Namespace, devices, counts) -> list[tuple]:
    from ladderjax.physics.backend_mjx import rollout_mjx
    from ladderjax.physics.model import ladder_from_dict, physics_model, variant_from_dict
    from ladderjax.physics.schedule import build_schedule
    from ladderjax.physics.settings import PhysicsSettings
    from ladderjax.planner.plan_file import load_plan

    plan = load_plan(PLAN)
    settings = PhysicsSettings(
        contacts="pairs", solver_iterations=4, ls_iterations=8, chunk_steps=50, record_every=10
    )
    model = physics_model(ladder_from_dict(plan.ladder), variant_from_dict(plan.variant), settings)
    settings = dataclasses.replace(settings, horizon_s=args.steps * model.opt.timestep)
    schedule = build_schedule(model, plan, settings)
    q0 = plan.qpos[0]
    out = []
    for n in counts:
        b = args.lanes_per_device * n
        lanes = ([model] * b, [schedule] * b, [q0] * b, settings)
        first = rollout_mjx(*lanes, devices=devices[:n])
        again = rollout_mjx(*lanes, devices=devices[:n])
        rate = b * again[0].n_steps / again[0].wall_s
        print(
            f"physics devices={n}: {rate:.3g} steps/s ({b} lanes, {again[0].n_steps} steps, "
            f"compile {first[0].compile_s:.1f} s)",
            flush=True,
        )
        out.append(("physics steps/s", n, first[0].compile_s, rate, again[0].wall_s))
    return out


if __name__ == "__main__":
    main()
