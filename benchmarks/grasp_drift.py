"""Palm drift while the fingers close on a fixed rung, per finger torque, old grasp vs new.

The scene (:mod:`ladderjax.physics.grasp`): the last configuration of
``tests/data/plan_place_hands`` (both hands on rung 2 of the 75 deg / 0.25 m ladder), the
torso pinned at its planned pose ("pinned") or the whole robot free on its feet ("free"). The
fingers close as a rollout closes them (open 0.2 s, 0.3 s ramp to the closed limit) and are held
``--hold-s`` after the ramp. "old": MuJoCo's default contacts (``hand_contact=None``, the grasp
before session 15); "new": hard hand contacts (``PhysicsSettings().hand_contact``). The thumb's
limit is twice the fingers' (the real hand: 0.8 / 1.6 N m).

Columns per hand (left / right the same to 0.1 mm unless shown): the grasp site's displacement
along the rung and normal to it at the end, the largest displacement on the way, the deepest
penetration of the hand into the rung, the fingers' knuckle-1 angle at the end. MuJoCo C, one
thread; not a timing (deterministic).

Usage: ``python benchmarks/grasp_drift.py [--hold-s 2.0]``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ladderjax.physics.grasp import closing_drift, placed_hands
from ladderjax.physics.model import ladder_from_dict
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.planner.plan_file import load_plan
from ladderjax.variants.hardware import HardwareVariant

PLAN = Path(__file__).resolve().parents[1] / "tests" / "data" / "plan_place_hands"
FINGER_TORQUES_NM = (0.8, 2.0, 4.0, 10.0)
GRASPS = {"old": PhysicsSettings(hand_contact=None), "new": PhysicsSettings()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Palm drift while the fingers close on a rung.")
    parser.add_argument("--hold-s", type=float, default=2.0, help="hold after the ramp (s)")
    args = parser.parse_args(argv)
    plan = load_plan(PLAN.with_suffix(".json"))  # its last configuration: hands on rung 2
    qpos, ladder = plan.qpos[-1], ladder_from_dict(plan.ladder)
    print(f"hold {args.hold_s:.1f} s after a 0.3 s ramp; mm; hand: right (left where it differs)")
    print(
        "| torso | finger / thumb (N m) | grasp | along | normal | max | penetration "
        "| fingers (rad) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    t0 = time.perf_counter()
    for pin in (True, False):
        for finger_nm in FINGER_TORQUES_NM:
            variant = HardwareVariant(
                name=f"grip{finger_nm:g}", finger_torque_nm=finger_nm, thumb_torque_nm=2 * finger_nm
            )
            for name, settings in GRASPS.items():
                placed = placed_hands(ladder, variant, settings, qpos, pin_torso=pin)
                drift = closing_drift(placed, settings, hold_s=args.hold_s)
                r, left = drift["R"], drift["L"]

                def cell(a: float, b: float) -> str:
                    text = f"{a * 1e3:.1f}"
                    return text if abs(a - b) < 1e-4 else f"{text} ({b * 1e3:.1f})"

                print(
                    f"| {'pinned' if pin else 'free'} | {finger_nm:g} / {2 * finger_nm:g} | {name} "
                    f"| {cell(r.along_m, -left.along_m)} | {cell(r.normal_m, left.normal_m)} "
                    f"| {cell(r.max_m, left.max_m)} | {cell(r.penetration_m, left.penetration_m)} "
                    f"| {np.array2string(r.finger_rad, precision=2)} |",
                    flush=True,
                )
    print(f"({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
