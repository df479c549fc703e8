"""Leg clearance of the primitives' destination stances, per ladder and hardware variant.

For each ladder of a stratified sample of the paper's grid and each variant, the sagittal
search (``ladderjax.planner.sagittal``) finds the pose of largest clearance of the legs and
trunk to the ladder at every destination stance of the mount and the first climbing cycle;
the table prints that clearance in millimetres (negative: no pose in the search clears the
ladder; -20 is as deep as the distance probe resolves). Not a timing: a map of where the legs
can pass the rung above the foot at all, before any sampling.

    python benchmarks/leg_clearance.py [--ladders 20] [--variants stock,legpitch+10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ladderjax.config.grid import load_grid
from ladderjax.config.hardware import load_hardware
from ladderjax.models.scene import scene_spec
from ladderjax.planner import seed_setup as run
from ladderjax.planner.primitives import sequence
from ladderjax.planner.sagittal import Search
from ladderjax.variants.apply import apply_variant


def main() -> None:
    ap = argparse.ArgumentParser(description="Leg clearance of the destination stances.")
    ap.add_argument("--ladders", type=int, default=20)
    ap.add_argument("--variants", default="stock,legpitch+10")
    args = ap.parse_args()
    grid = list(load_grid("sweeps/paper.yaml").ladders())
    idx = np.unique(np.linspace(0, len(grid) - 1, args.ladders).round().astype(int))
    variants = {v.name: v for v in load_hardware("configs/hardware.yaml").variants}
    chosen = [variants[name] for name in args.variants.split(",")]
    steps = sequence(1)
    names = [s.primitive.name for s in steps]
    print("clearance (mm) of the best sagittal pose per destination stance")
    print(f"{'variant':<26} {'ladder':<16} " + " ".join(f"{n:>10}" for n in names))
    t0 = time.perf_counter()
    both = {v.name: 0 for v in chosen}
    for i in idx:
        ladder = grid[i]
        for variant in chosen:
            model = apply_variant(scene_spec(ladder).spec, variant).compile()
            q0 = run.start_qpos(model, ladder)
            holds = run.stance_sequence(ladder, steps, run.start_holds(model, q0))
            search = Search(model, ladder, q0)
            mm = [round(search.search(h).clearance_m * 1000) for h in holds]
            single = [mm[k] for k, n in enumerate(names) if n in ("placeLFoot", "moveLFoot")]
            both[variant.name] += min(single) > 0
            cells = " ".join(f"{x:>10}" for x in mm)
            print(f"{variant.name:<26} {ladder.label:<16} {cells}", flush=True)
    print(f"ladders: {len(idx)}; seconds: {time.perf_counter() - t0:.0f}")
    for name, n in both.items():
        print(f"{name}: placeLFoot and moveLFoot both clear on {n} of {len(idx)} ladders")


if __name__ == "__main__":
    main()
