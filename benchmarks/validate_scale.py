"""Physics validation at the paper experiment's scale: how long 1344 plans take, and whether
the fast GPU settings give the verdicts of the CPU default.

Loads the plans of a sweep's results folder (``--results``: ``plans/**/*.json`` with at least
one primitive planned), then:

1. **Throughput.** Replicates them cyclically to ``--lanes`` lanes (the paper experiment has
   1344 problems) and rolls the batch out as ``sweep --validate`` does (every lane with its own
   ladder and variant, MJX lanes vmapped) for the first ``--horizon`` simulated seconds, once to
   compile and once timed, per setting in ``--configs`` (``contacts:iterations``). The full
   batch's time is projected from the measured steps/s: every lane runs as long as the batch's
   longest plan, so ``projected_s = lanes * longest_plan_steps / steps_per_s``, against the
   issue's target of 60 s on one H100. MuJoCo C is measured the same way with
   ``--c-threads`` threads (over the unique plans, for a shorter time, to bound the run).
2. **Agreement** (``--agree``): the unique plans rolled out in full with MuJoCo C at the
   sweep's default settings (every contact, 100 solver iterations: the CPU default), MuJoCo C
   at each fast setting, and MJX at each fast setting; per plan the primitives completed in
   physics, and how many plans get the CPU default's verdict.

    python benchmarks/validate_scale.py --results runs/cpu_subset9b --lanes 64 --horizon 0.5
    python benchmarks/validate_scale.py --results runs/sweep --lanes 1344 --configs pairs:4,all:4

Prints tables (one line per measurement, flushed as it goes) and, with ``--json``, writes
every number to a file.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import jax

from ladderjax.physics.model import ladder_from_dict, physics_model, variant_from_dict
from ladderjax.physics.schedule import build_schedule
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.physics.trajectory import n_steps
from ladderjax.physics.validate import rollout_plans
from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import load_plan
from ladderjax.sweep.physics import SweepPhysics, validate_chunk


def _configs(text: str) -> list[tuple[str, int]]:
    out = []
    for item in text.split(","):
        contacts, _, iters = item.partition(":")
        if contacts not in ("all", "pairs") or not iters.isdigit():
            raise SystemExit(f"--configs: {item!r} is not contacts:iterations (all|pairs:N)")
        out.append((contacts, int(iters)))
    return out


def load_plans(results: Path) -> list[tuple[str, Plan]]:
    """The plans of a results folder with at least one primitive planned, by name."""
    plans = []
    for path in sorted((results / "plans").rglob("*.json")):
        plan = load_plan(path)
        if plan.n_planned > 0:
            plans.append((f"{path.parent.name}/{path.stem}", plan))
    if not plans:
        raise SystemExit(f"--results: no plan with a planned primitive under {results}/plans")
    return plans


def fast_settings(contacts: str, iterations: int, **kw: object) -> PhysicsSettings:
    return PhysicsSettings(
        contacts=contacts,  # type: ignore[arg-type]
        solver_iterations=iterations,
        ls_iterations=min(8, PhysicsSettings().ls_iterations),
        **kw,  # type: ignore[arg-type]
    )


def throughput(
    plans: list[Plan], settings: PhysicsSettings, backend: str, threads: int
) -> dict[str, float]:
    """Steps/s of one batch of ``plans`` for ``settings.horizon_s`` (compile, then timed)."""
    t0 = time.perf_counter()
    rollout_plans(plans, None, settings, backend=backend, threads=threads)  # type: ignore[arg-type]
    first_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    rolls = rollout_plans(plans, None, settings, backend=backend, threads=threads)  # type: ignore[arg-type]
    wall_s = time.perf_counter() - t0
    steps = sum(r.trajectory.n_steps for (r,) in rolls)
    return {"first_s": first_s, "wall_s": wall_s, "steps": steps, "steps_per_s": steps / wall_s}


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--results", type=Path, required=True, help="a sweep's results folder")
    ap.add_argument("--lanes", type=int, default=1344, help="plans in the MJX batch")
    ap.add_argument("--horizon", type=float, default=2.0, help="simulated s timed per lane")
    ap.add_argument("--configs", type=_configs, default=_configs("pairs:4"))
    ap.add_argument("--c-threads", type=int, default=2, help="MuJoCo C rollout threads")
    ap.add_argument("--c-horizon", type=float, default=1.0, help="simulated s per C rollout")
    ap.add_argument("--agree", action="store_true", help="also roll the unique plans out in full")
    ap.add_argument("--x64", action="store_true", help="MJX in float64")
    ap.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = ap.parse_args()
    if args.x64:
        jax.config.update("jax_enable_x64", True)

    named = load_plans(args.results)
    plans = [p for _, p in named]
    lanes = [plans[i % len(plans)] for i in range(args.lanes)]
    model_settings = PhysicsSettings()
    # The physics steps of each plan in full (its own schedule), for the projection.
    full_steps = []
    for plan in plans:
        m = physics_model(
            ladder_from_dict(plan.ladder), variant_from_dict(plan.variant), model_settings
        )
        full_steps.append(n_steps(m, build_schedule(m, plan, model_settings), model_settings))
    longest = max(full_steps)
    dt = m.opt.timestep
    report: dict[str, object] = {
        "device": str(jax.devices()[0]),
        "jax": jax.__version__,
        "x64": args.x64,
        "results": str(args.results),
        "unique_plans": len(plans),
        "lanes": args.lanes,
        "longest_plan_s": longest * dt,
        "mean_plan_s": sum(full_steps) / len(full_steps) * dt,
        "throughput": [],
        "agreement": [],
    }
    print(
        f"{len(plans)} unique plans (longest {longest * dt:.1f} s simulated, mean "
        f"{report['mean_plan_s']:.1f} s) -> {args.lanes} lanes; device {report['device']}, "
        f"jax {jax.__version__}, x64={args.x64}",
        flush=True,
    )
    print(
        "| engine | contacts:iterations | lanes | steps/s | first call s | projected s |",
        flush=True,
    )
    print("|---|---|---:|---:|---:|---:|", flush=True)

    def record(engine: str, cfg: str, n: int, r: dict[str, float]) -> None:
        projected = args.lanes * longest / r["steps_per_s"]
        row = {"engine": engine, "config": cfg, "lanes": n, "projected_s": projected, **r}
        report["throughput"].append(row)  # type: ignore[union-attr]
        print(
            f"| {engine} | {cfg} | {n} | {r['steps_per_s']:,.0f} | {r['first_s']:.1f} | "
            f"{projected:,.0f} |",
            flush=True,
        )
        _write(args.json, report)

    configs = [("all", model_settings.solver_iterations), *args.configs]

    def c_settings(contacts: str, iters: int, horizon_s: float | None) -> PhysicsSettings:
        """MuJoCo C's settings: the CPU default for the first config, else the fast ones."""
        if (contacts, iters) == configs[0]:
            return dataclasses.replace(model_settings, horizon_s=horizon_s)
        return fast_settings(contacts, iters, horizon_s=horizon_s)

    for contacts, iters in configs:
        cfg = f"{contacts}:{iters}"
        settings = c_settings(contacts, iters, args.c_horizon)
        record(
            f"mujoco x{args.c_threads}",
            cfg,
            len(plans),
            throughput(plans, settings, "mujoco", args.c_threads),
        )
    for contacts, iters in args.configs:
        settings = fast_settings(contacts, iters, horizon_s=args.horizon)
        record("mjx", f"{contacts}:{iters}", args.lanes, throughput(lanes, settings, "mjx", 1))

    if not args.agree:
        return
    print(
        "\n| plan | planned | "
        + " | ".join([f"C {c}:{i}" for c, i in configs] + [f"MJX {c}:{i}" for c, i in args.configs])
        + " |",
        flush=True,
    )
    columns: dict[str, list[int]] = {}
    walls: dict[str, float] = {}
    for engine in ("mujoco", "mjx"):
        for contacts, iters in configs if engine == "mujoco" else args.configs:
            if engine == "mujoco":
                settings = c_settings(contacts, iters, None)
            else:
                settings = fast_settings(contacts, iters)
            t0 = time.perf_counter()
            outs = validate_chunk(plans, SweepPhysics(settings, engine), threads=args.c_threads)  # type: ignore[arg-type]
            key = f"{'C' if engine == 'mujoco' else 'MJX'} {contacts}:{iters}"
            walls[key] = time.perf_counter() - t0
            columns[key] = [o.primitives_completed if o else -1 for o in outs]
            print(f"{key}: {walls[key]:.1f} s for {len(plans)} plans in full", flush=True)
    reference = columns[f"C {configs[0][0]}:{configs[0][1]}"]
    for i, (name, plan) in enumerate(named):
        row = [str(columns[k][i]) for k in columns]
        report["agreement"].append(  # type: ignore[union-attr]
            {"plan": name, "planned": plan.n_planned, **{k: columns[k][i] for k in columns}}
        )
        print(f"| {name} | {plan.n_planned} | " + " | ".join(row) + " |", flush=True)
    for k, col in columns.items():
        same = sum(a == b for a, b in zip(col, reference, strict=True))
        print(
            f"{k}: {same}/{len(plans)} plans with the CPU default's primitives completed "
            f"({walls[k]:.1f} s)",
            flush=True,
        )
        report.setdefault("agree_counts", {})[k] = same  # type: ignore[union-attr]
    _write(args.json, report)


def _write(path: Path | None, report: dict[str, object]) -> None:
    if path is not None:
        path.write_text(json.dumps(report, indent=1, default=str))


if __name__ == "__main__":
    main()
