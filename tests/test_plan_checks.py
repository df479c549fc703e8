"""Output plans checked independently of the planner that made them.

Oracles: the feasibility check re-run from a fresh context on every configuration of a plan at
the stance the plan says it is feasible at; MuJoCo's C engine for the contacts (robot points
where the holds put them, pinned axes aligned) and for collisions (``mj_geomDistance`` of every
environment pair the stance does not intend and every checked self pair); the plan's own
arrays for continuity (no body joint moves more than the planner's resolution between
consecutive configurations). Both execution modes (batched, sequential) are checked (same seed
-> same plan is tested in tests/test_planner.py).

On 71 deg / 0.22 m the stock robot, with a fixed seed, mounts the ladder (the first 3
primitives) in both modes, and every configuration of both plans is re-checked below. (The
planner of session 8 went on through the climbing cycle and one more rung at 16 samples x 4
attempts; today's does not on this ladder, a regression noted in issue 17, while it gained the
destinations the old one missed elsewhere: benchmarks/RESULTS.md, "Destinations".) The
sequential plan is the paper's one-problem-at-a-time mode. Both plans come from one setup (one
seed set, one compiled engine); no wall-clock cutoff binds: both are deterministic.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from ladderjax.feasibility.check import batched_check, intended_pairs, make_context
from ladderjax.feasibility.holds import Stance
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.engine import Engine
from ladderjax.planner.plan import Plan
from ladderjax.planner.run import build_setup, plan_all
from ladderjax.planner.settings import PlannerSettings
from ladderjax.report.table import PRIMITIVE_NAMES
from ladderjax.robot.names import BODY_JOINTS
from ladderjax.variants.hardware import HardwareVariant

LADDER = LadderSpec(incline_deg=71.0, rung_spacing_m=0.22)
# The mount only (rungs=0): placeHands, placeLFoot, placeRFoot.
SETTINGS = PlannerSettings(n_samples=16, time_limit_s=None, rungs=0, seed=0, max_attempts=4)
MOUNT = list(PRIMITIVE_NAMES[:3])


@pytest.fixture(scope="module")
def setup(one_lane_engine):
    return build_setup([LADDER], [HardwareVariant()], SETTINGS, batch=16, share=one_lane_engine)


@pytest.fixture(scope="module")
def planned(setup):
    (batched,) = plan_all(setup, SETTINGS, "batched")
    (sequential,) = plan_all(setup, SETTINGS, "sequential")
    return setup.problems[0].model, {"batched": batched, "sequential": sequential}


def test_stock_robot_mounts(planned) -> None:
    """The mount (placeHands, placeLFoot, placeRFoot) planned in sequence, in both modes."""
    _, plans = planned
    for plan in plans.values():
        assert [p.name for p in plan.primitives] == MOUNT
        assert [p.state for p in plan.primitives] == ["planned"] * 3, plan.summary()
        assert plan.mounted and plan.n_planned == 3


def _stance(plan: Plan, i: int) -> Stance:
    return Stance(*(np.asarray(f)[plan.stance_id[i]] for f in plan.stances))


# Configurations re-checked per call: one fixed batch, so both plans share one compiled check.
RECHECK_CHUNK = 64


@pytest.fixture(scope="module")
def recheck(planned):
    """A fresh feasibility context of the plans' model and its batched check (compiled once)."""
    model, _ = planned
    ctx = make_context(model)
    return ctx, batched_check(ctx), mjx.put_model(model)


@pytest.mark.parametrize("mode", ["batched", "sequential"])
def test_plan_recheck_feasible(planned, recheck, mode) -> None:
    _, plans = planned
    _, check, mjx_model = recheck
    plan = plans[mode]
    assert plan.n_planned >= 3, plan.summary()
    n = plan.qpos.shape[0]
    assert n > 2
    feasible = np.zeros(n, dtype=bool)
    for s in range(0, n, RECHECK_CHUNK):
        idx = np.arange(s, min(s + RECHECK_CHUNK, n))
        pad = np.concatenate([idx, np.full(RECHECK_CHUNK - idx.size, idx[0])])
        stances = Stance(*(np.asarray(f)[plan.stance_id[pad]] for f in plan.stances))
        res = check(mjx_model, stances, jnp.asarray(plan.qpos[pad]))
        feasible[idx] = np.asarray(res.feasible)[: idx.size]
    assert feasible.all(), np.flatnonzero(~feasible)
    assert np.isfinite(plan.forces_n).all() and np.isfinite(plan.torques_nm).all()


@pytest.mark.parametrize("mode", ["batched", "sequential"])
def test_plan_in_mujoco_c(planned, recheck, mode) -> None:
    """Contacts within the check's tolerance and no unintended penetration, in MuJoCo C."""
    model, plans = planned
    plan = plans[mode]
    ctx = recheck[0]
    tol_m, tol_rad = ctx.settings.contact_tol_m, ctx.settings.contact_tol_rad
    data = mujoco.MjData(model)
    env = ctx.env_pairs
    worst_contact, worst_axis, worst_env, worst_self = 0.0, 0.0, np.inf, np.inf
    fromto = np.zeros(6)
    for i in range(plan.qpos.shape[0]):
        st = _stance(plan, i)
        data.qpos[:] = plan.qpos[i]
        mujoco.mj_kinematics(model, data)
        for limb in range(4):
            if not st.active[limb]:
                continue
            b = int(st.body_id[limb])
            rot = data.xmat[b].reshape(3, 3)
            for k in np.flatnonzero(st.contact_mask[limb]):
                p = data.xpos[b] + rot @ st.point_local_m[limb, k]
                worst_contact = max(
                    worst_contact, float(np.linalg.norm(p - st.point_world_m[limb, k]))
                )
            for a in np.flatnonzero(st.axis_mask[limb]):
                c = float(
                    np.clip(np.dot(rot @ st.axis_local[limb, a], st.axis_world[limb, a]), -1, 1)
                )
                worst_axis = max(worst_axis, float(np.arccos(c)))
        intended = np.asarray(intended_pairs(ctx, st))
        for j in np.flatnonzero(~intended):
            d = mujoco.mj_geomDistance(
                model, data, int(env.geom1[j]), int(env.geom2[j]), 0.01, fromto
            )
            worst_env = min(worst_env, d)
        if i % 4 == 0:  # self pairs on every 4th configuration (3k pairs each)
            for g1, g2 in zip(ctx.self_pairs.geom1, ctx.self_pairs.geom2, strict=True):
                d = mujoco.mj_geomDistance(model, data, int(g1), int(g2), 0.01, fromto)
                worst_self = min(worst_self, d)
    assert worst_contact <= tol_m + 1e-9
    assert worst_axis <= tol_rad + 1e-9
    # MuJoCo's distances are exact when apart; a negative one is a penetration it sees.
    assert worst_env > -1e-4
    assert worst_self > -1e-4


@pytest.mark.parametrize("mode", ["batched", "sequential"])
def test_plan_paths_are_continuous(planned, mode) -> None:
    model, plans = planned
    plan = plans[mode]
    adr = np.array([model.joint(j).qposadr[0] for j in BODY_JOINTS])
    step = np.abs(np.diff(plan.qpos[:, adr], axis=0)).max(axis=1)
    assert step.max() <= SETTINGS.eps_rad + 1e-9
    assert np.all(np.diff(plan.t_s) >= 0.0)
    # The root moves little between neighbours too (no teleport of the floating base).
    assert np.linalg.norm(np.diff(plan.qpos[:, :3], axis=0), axis=1).max() < 0.05


def test_an_engine_sharing_programs_checks_its_own_model(setup, planned, recheck) -> None:
    """A setup of another ladder of the same structure (90 deg / 0.5 m: 8 rungs, as 71 deg /
    0.22 m) shares the first setup's compiled programs (``share``; no new trace), and its
    check reads its own ladder: its verdicts on the batched plan's configurations equal a fresh
    batched check of the other ladder's model, and differ from the first ladder's verdicts
    (all feasible there) somewhere. An engine of other weights builds its own programs."""
    from ladderjax.planner.protocol import Request

    _, plans = planned
    plan = plans["batched"]
    # rungs=1: the seed set tests/test_planner.py's unmountable ladder stores (the engine's
    # programs do not depend on the rungs).
    settings = dataclasses.replace(SETTINGS, rungs=1)
    other = build_setup(
        [LadderSpec(90.0, 0.5)], [HardwareVariant()], settings, 16, share=setup.engine
    )
    assert other.engine.compiled is setup.engine.compiled
    own = Engine(
        other.engine.stacked,
        other.engine.ctx,
        other.engine.ictx,
        16,
        retract_iters=11,
        share=setup.engine,
    )
    assert own.compiled is not setup.engine.compiled

    idx = np.arange(min(RECHECK_CHUNK, plan.qpos.shape[0]))
    stances = Stance(*(np.asarray(f)[plan.stance_id[idx]] for f in plan.stances))
    q = plan.qpos[idx]
    req = Request(np.zeros(idx.size, np.int32), stances, None, stances, q, q, 0, "all")
    got = other.engine.evaluate(req)
    first = setup.engine.evaluate(req)
    assert first.feasible.all()
    model_b = other.problems[0].model
    ctx_b = make_context(model_b)
    pad = np.concatenate([idx, np.full(RECHECK_CHUNK - idx.size, idx[0])])
    stances_p = Stance(*(np.asarray(f)[plan.stance_id[pad]] for f in plan.stances))
    ref = recheck[1](mjx.put_model(model_b), stances_p, jnp.asarray(plan.qpos[pad]))
    np.testing.assert_array_equal(got.feasible, np.asarray(ref.feasible)[: idx.size])
    assert not got.feasible.all()
    assert ctx_b.env_pairs.geom1.shape == recheck[0].env_pairs.geom1.shape
