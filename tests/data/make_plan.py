"""Regenerate the plans ``tests/test_physics.py`` loads (run from the repository root).

* ``plan_place_hands``: the planner's plan on the 75 deg / 0.25 m ladder (``PlannerSettings(
  n_samples=16, max_attempts=2, time_limit_s=1e4)``): currently a partial plan whose first
  primitive (placeHands: both hands from standing onto a rung) is planned. About 1-4 min on a
  2-core CPU.
* ``hold_lean_back``: a constructed holding case (not the planner's). At the end of placeHands
  the feet carry the robot and the hands barely load the rung, so a 0.05 N m grip completes
  that prefix too (a 10 N m squeeze, for its part, pulls the hands ~5 cm off their holds).
  Here the package's IK (:func:`ladderjax.planner.ik.ik_step`,
  contacts hard, the centre of mass drawn to a point 4 cm behind the heels) finds a
  configuration with both hands on rung 2 and both feet flat on the floor under the ladder,
  leaning back: in equilibrium the hands must pull the robot toward the ladder, which only the
  closed fingers can do (the palm lies on the rung's top). The "plan" holds that configuration
  (two identical configurations, one primitive ``hold``). A few seconds.

Usage: ``python tests/data/make_plan.py [place_hands] [hold]`` (both by default).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.check import make_context
from ladderjax.feasibility.holds import Limb, stack_stances
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner.holdspec import HoldSpec, free_stance, stance_of, to_hold
from ladderjax.planner.ik import IKWeights, ik_step, make_ik_context
from ladderjax.planner.plan import Plan, PrimitiveStatus, stance_refs_of
from ladderjax.planner.plan_file import load_plan, save_plan
from ladderjax.planner.run import build_setup, plan_all
from ladderjax.planner.settings import PlannerSettings
from ladderjax.robot.names import foot_site
from ladderjax.variants.hardware import HardwareVariant

HERE = Path(__file__).parent
LADDER = LadderSpec(incline_deg=75, rung_spacing_m=0.25)
# The lean-back hold: soles centred 0.33 m ahead of the start (under rung 0, which is 0.24 m
# up), hands on rung 2 at +-0.17 m, the centre of mass drawn to x = 0.18 m (heels at ~0.23 m).
HOLD_SOLE_X_M = 0.33
HOLD_COM_X_M = 0.18
HOLD_HAND_RUNG = 2
HOLD_IK_ITERS = 150


def make_place_hands() -> Plan:
    """The planner's plan (module docstring)."""
    settings = PlannerSettings(n_samples=16, max_attempts=2, time_limit_s=1e4)
    setup = build_setup([LADDER], [HardwareVariant()], settings)
    (plan,) = plan_all(setup, settings)
    return plan


def make_hold(start: Plan) -> Plan:
    """The lean-back holding case (module docstring), starting IK from ``start``'s last pose."""
    model = scene_spec(LADDER).spec.compile()
    specs: dict[Limb, HoldSpec] = {
        "left_foot": HoldSpec("ground", x_m=HOLD_SOLE_X_M, y_m=0.1),
        "right_foot": HoldSpec("ground", x_m=HOLD_SOLE_X_M, y_m=-0.1),
        "left_hand": HoldSpec("rung", HOLD_HAND_RUNG, 0.17),
        "right_hand": HoldSpec("rung", HOLD_HAND_RUNG, -0.17),
    }
    stance = stance_of(
        {limb: to_hold(model, LADDER, limb, s, LADDER.friction) for limb, s in specs.items()}
    )
    ictx = make_ik_context(model, make_context(model))
    m = mjx.put_model(model)
    q_prior = np.asarray(start.qpos[-1], dtype=float)
    data = mujoco.MjData(model)
    data.qpos[:] = q_prior
    mujoco.mj_kinematics(model, data)
    q0 = q_prior.copy()
    q0[0] += HOLD_SOLE_X_M - data.site(foot_site("L", "sole")).xpos[0]
    js = jax.tree_util.tree_map(jnp.asarray, stance)
    goal = jax.tree_util.tree_map(jnp.asarray, free_stance())
    com = jnp.array([HOLD_COM_X_M, 0.0, 0.0])
    weights = IKWeights(com=2.0)
    step = jax.jit(lambda q: ik_step(ictx, m, js, goal, q, jnp.asarray(q_prior), com, weights))
    q = jnp.asarray(q0)
    for _ in range(HOLD_IK_ITERS):
        q = step(q)
    q = np.asarray(q)
    stacked = stack_stances([stance])
    return Plan(
        ladder=dataclasses.asdict(LADDER),
        variant=dataclasses.asdict(HardwareVariant()),
        seed=0,
        mode="constructed",
        primitives=[PrimitiveStatus("hold", 0, "planned", n_configs=1)],
        qpos=np.stack([q, q]),
        t_s=np.array([0.0, 1.0]),
        stance_id=np.zeros(2, dtype=np.int32),
        primitive_id=np.array([-1, 0], dtype=np.int32),
        forces_n=np.zeros((2, 16, 3)),
        torques_nm=np.zeros((2, 27)),
        stances=stacked,
        stance_names=["leaning back: hands on rung 2, feet on the floor"],
        timings={},
        attempts=0,
        stance_refs=stance_refs_of(model, stacked),
    )


def main(argv: list[str]) -> None:
    jax.config.update("jax_enable_x64", True)
    which = set(argv) or {"place_hands", "hold"}
    if "place_hands" in which:
        save_plan(make_place_hands(), HERE / "plan_place_hands")
    if "hold" in which:
        save_plan(make_hold(load_plan(HERE / "plan_place_hands")), HERE / "hold_lean_back")


if __name__ == "__main__":
    main(sys.argv[1:])
