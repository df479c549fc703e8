"""Which servo model should physics validation use? The plans of a sweep rolled out with each.

Issue 21 asks for position servos whose stiffness has a stated basis, chosen from a measured
comparison over the subset's plans. The sources give no gains for the Hubo-II+'s joint servos
(ladderjax/data/hubo2plus.yaml: torque constants and rated currents not found), so the basis is
this measurement: every plan of ``--results`` with at least ``--min-planned`` primitives, rolled
out in MuJoCo C (the validation defaults: friction 2.0, every contact, 100 iterations) with the
joint servos saturating at each ``--saturations`` error (stiffness = torque limit / saturation,
``PhysicsSettings.servo_saturation_rad``), with and without the plan's torques fed forward
(``PhysicsSettings.torque_feedforward``), with the plans' own hands or ``--finger-nm``.

Prints one row per setting: primitives completed in physics (sum over the plans), mounts and full
climbs completed, the moving limbs' reach error and the supports' slip at the primitives'
ends (median and 90th percentile over the planned primitives), and the first failure modes.
Outcomes, not timings (deterministic: one rollout each). RUN_DIR is a sweep folder with its
plans (the docs' copies leave the plans out).

    python benchmarks/servo_gains.py --results RUN_DIR \
        --saturations 0.05 0.02 0.01 --finger-nm 10 --threads 2
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd

from ladderjax.physics.model import variant_from_dict
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.physics.validate import validate_plans
from ladderjax.planner.plan_file import load_plan


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--results", type=Path, required=True, help="sweep folder (results.csv)")
    ap.add_argument("--min-planned", type=int, default=3, help="plans with at least this many")
    ap.add_argument("--saturations", type=float, nargs="+", default=[0.05, 0.02, 0.01])
    ap.add_argument("--feedforward", choices=["off", "on", "both"], default="both")
    ap.add_argument("--finger-nm", type=float, help="fingers' torque limit (default: the plan's)")
    ap.add_argument("--thumb-ratio", type=float, default=2.0, help="thumb / finger limit")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json", type=Path, help="also write the rows here")
    args = ap.parse_args()

    table = pd.read_csv(args.results / "results.csv")
    rows = table[table.n_planned >= args.min_planned].reset_index(drop=True)
    plans = [load_plan(args.results / p) for p in rows.plan_path]
    if args.finger_nm is not None:  # each plan keeps its own variant, with these hands
        hands = {
            "finger_torque_nm": args.finger_nm,
            "thumb_torque_nm": args.finger_nm * args.thumb_ratio,
        }
        plans = [
            dataclasses.replace(p, variant=dataclasses.asdict(
                dataclasses.replace(variant_from_dict(p.variant), **hands)
            ))
            for p in plans
        ]  # fmt: skip
    hand = "plans' own" if args.finger_nm is None else f"{args.finger_nm:g} N m fingers"
    print(f"{len(plans)} plans of {args.results} with >= {args.min_planned} primitives; {hand}")
    ffs = {"off": [False], "on": [True], "both": [False, True]}[args.feedforward]
    out = []
    print(
        "| saturation rad | feed-forward | primitives completed | mounts | full climbs | "
        "reach error mm (median, p90) | slip mm (median, p90) | first failures | wall s |"
    )
    print("|---:|---|---:|---:|---:|---|---|---|---:|")
    for sat in args.saturations:
        for ff in ffs:
            settings = PhysicsSettings(servo_saturation_rad=sat, torque_feedforward=ff)
            t0 = time.perf_counter()
            outcomes = [
                row[0] for row in validate_plans(plans, None, settings, threads=args.threads)
            ]
            wall = time.perf_counter() - t0
            completed = [o.primitives_completed for o in outcomes]
            planned = rows.n_planned.to_numpy()
            mounts = int(sum(c >= 3 for c in completed))
            full = int(sum(o.success and n == 7 for o, n in zip(outcomes, planned, strict=True)))
            reach = [e for o in outcomes for p in o.primitives for e in p.reach_error_m.values()]
            slip = [e for o in outcomes for p in o.primitives for e in p.slip_m.values()]
            modes = Counter(o.failure.mode for o in outcomes)
            r_mm = np.percentile(np.asarray(reach) * 1e3, [50, 90]) if reach else [np.nan] * 2
            s_mm = np.percentile(np.asarray(slip) * 1e3, [50, 90]) if slip else [np.nan] * 2
            text = ", ".join(f"{k} {n}" for k, n in modes.most_common())
            n_mount, n_full = int((planned >= 3).sum()), int((planned == 7).sum())
            print(
                f"| {sat:g} | {'on' if ff else 'off'} | {sum(completed)} of {int(planned.sum())} "
                f"| {mounts} of {n_mount} | {full} of {n_full} "
                f"| {r_mm[0]:.1f}, {r_mm[1]:.1f} | {s_mm[0]:.1f}, {s_mm[1]:.1f} | {text} "
                f"| {wall:.0f} |",
                flush=True,
            )
            out.append(
                {
                    "saturation_rad": sat,
                    "feedforward": ff,
                    "completed": completed,
                    "modes": [o.failure.mode for o in outcomes],
                    "rows": [
                        f"{r.variant} {r.incline_deg:g}/{r.rung_spacing_m:g} ({r.n_planned})"
                        for r in rows.itertuples()
                    ],
                    "wall_s": wall,
                }
            )
            if args.json:
                args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
