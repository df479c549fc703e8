"""Can the legs clear the ladder at all? The sagittal search's best pose per foot step, with and
without a leg around a rung, and over hold freedoms the planner's seeds do not use.

For every ladder and leg geometry (leg pitch range, shin thickness), the stances of the steps
that put a foot on a rung (placeLFoot, moveLFoot; ``--steps`` adds others) are searched in the
sagittal plane (``ladderjax.planner.sagittal``: torso pitch, pelvis roll and hip position on a
grid, each leg a two-link chain to its foot hold, the joint limits, the hands' reach, MuJoCo's
distances of the legs and trunk to the ladder):

- ``seed``: the pose the seeds start from today (the clearest; it may have a leg around a rung,
  ``ladderjax.planner.wrap``, which no path reaches);
- ``unwrapped``: the clearest pose with no leg around a rung, same holds;
- ``free``: the clearest unwrapped pose over the start position (the standing feet ``--dx``
  metres along x), the hands' mounting rung (``--dh`` rungs up) and the foot's hold on the rung
  from the ball to the mid-foot (``--mid``).

A clearance below the check's environment margin in ``free`` says that, in the plane, no pose
of these holds keeps the legs off the ladder: the planner's 3D IK has more freedom (hip roll
and yaw), so it is strong evidence, not proof. Prints one row per (legs, ladder, step).

    python benchmarks/leg_clearance.py --ladders sweeps/paper_subset9.yaml
"""

from __future__ import annotations

import argparse
import itertools
import time
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np

from ladderjax.config.grid import load_grid
from ladderjax.feasibility.holds import Limb
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.primitives import layout, sequence
from ladderjax.planner.sagittal import SagittalPose, Search
from ladderjax.planner.seed_setup import stance_sequence, start_holds, start_qpos
from ladderjax.planner.wrap import wraps_at
from ladderjax.robot.names import foot_site
from ladderjax.variants.apply import apply_variant
from ladderjax.variants.hardware import HardwareVariant

PAPER_LEGS = ((0.0, 0.0), (10.0, 0.0), (0.0, -0.015), (10.0, -0.015))


class FreeSearch(Search):
    """The sagittal search without poses that have a leg around a rung, and with a foot's rung
    hold anywhere from the ball to the mid-foot (``HoldSpec.toward_mid``)."""

    def __init__(self, model: mujoco.MjModel, ladder: LadderSpec, q_stand: np.ndarray):
        super().__init__(model, ladder, q_stand)
        d = self.data
        d.qpos[:] = q_stand
        mujoco.mj_kinematics(model, d)
        ankle = d.xanchor[model.joint("LAP").id]
        self.mid_from_site = ankle - d.site(foot_site("L", "mid")).xpos
        self.ladder = ladder

    def ankle_xz(self, spec: HoldSpec) -> np.ndarray:
        if spec.kind != "rung":
            return super().ankle_xz(spec)
        ball = self.ankle_from_site["ball"]
        p = self.points.top_m[spec.rung] + ball + spec.toward_mid * (self.mid_from_site - ball)
        return np.array([p[0], p[2]])

    def _pose(self, stance, ankles, hands, pitch, roll, hips) -> SagittalPose | None:
        pose = super()._pose(stance, ankles, hands, pitch, roll, hips)
        if pose is None:
            return None
        return None if wraps_at(self.model, self.ladder, pose.qpos, self.data) else pose


def _scene(ladder: LadderSpec, legs: tuple[float, float]) -> mujoco.MjModel:
    spec = scene_spec(ladder).spec
    if legs != (0.0, 0.0):
        variant = HardwareVariant(
            name="legs", leg_pitch_extra_deg=legs[0], shin_thickness_delta_m=legs[1]
        )
        spec = apply_variant(spec, variant)
    return spec.compile()


def _moved(
    stance: Mapping[Limb, HoldSpec], limb: Limb, dx: float, dh: int, mid: float
) -> dict[Limb, HoldSpec]:
    out = dict(stance)
    for name, h in stance.items():
        if h.kind == "ground":
            out[name] = replace(h, x_m=h.x_m + dx)
        elif name.endswith("hand"):
            out[name] = replace(h, rung=h.rung + dh)
    out[limb] = replace(out[limb], toward_mid=mid)
    return out


def _wraps(model: mujoco.MjModel, ladder: LadderSpec, q: np.ndarray) -> bool:
    return bool(wraps_at(model, ladder, q))


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--ladders", type=Path, help="ladder grid YAML (default: --incline/--spacing)")
    ap.add_argument("--incline", type=float, nargs="*", default=[75.0])
    ap.add_argument("--spacing", type=float, nargs="*", default=[0.25])
    ap.add_argument("--steps", nargs="*", default=["placeLFoot", "moveLFoot"])
    ap.add_argument("--dx", type=float, nargs="*", default=[-0.10, 0.0])
    ap.add_argument("--dh", type=int, nargs="*", default=[0, 1])
    ap.add_argument("--mid", type=float, nargs="*", default=[0.0, 1.0])
    a = ap.parse_args()
    if a.ladders is not None:
        ladders = list(load_grid(a.ladders).ladders())
    else:
        ladders = [
            LadderSpec(incline_deg=i, rung_spacing_m=s) for i in a.incline for s in a.spacing
        ]
    steps = sequence(1)
    print(
        f"{'legs':>16} {'ladder':>14} {'step':>10} | {'seed mm':>8} {'wraps':>5} | "
        f"{'unwrapped':>9} | {'free':>6}  (dx, dh, mid)  closest"
    )
    t0 = time.perf_counter()
    for legs in PAPER_LEGS:
        for ladder in ladders:
            model = _scene(ladder, legs)
            q0 = start_qpos(model, ladder)
            holds = stance_sequence(ladder, steps, start_holds(model, q0))
            plain, free = Search(model, ladder, q0), FreeSearch(model, ladder, q0)
            top = layout(ladder).hand_rung + 2
            for step, stance in zip(steps, holds, strict=True):
                if step.primitive.name not in a.steps:
                    continue
                (limb,) = step.primitive.limbs
                seed = plain.search(stance)
                unwrapped = free.search(stance)
                best, where = unwrapped, (0.0, 0, 0.0)
                for dx, dh, mid in itertools.product(a.dx, a.dh, a.mid):
                    if top + dh >= ladder.n_rungs:
                        continue
                    pose = free.search(_moved(stance, limb, dx, dh, mid))
                    if pose.clearance_m > best.clearance_m:
                        best, where = pose, (dx, dh, mid)
                label = f"pitch {legs[0]:+g} shin {legs[1] * 100:+g}"
                wraps = "yes" if _wraps(model, ladder, seed.qpos) else "no"
                print(
                    f"{label:>16} {ladder.label:>14} {step.primitive.name:>10} | "
                    f"{seed.clearance_m * 1000:8.1f} {wraps:>5} | "
                    f"{unwrapped.clearance_m * 1000:9.1f} | {best.clearance_m * 1000:6.1f}  "
                    f"({where[0]:+.2f}, {where[1]:+d}, {where[2]:.1f})  {' / '.join(best.closest)}",
                    flush=True,
                )
    print(f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
