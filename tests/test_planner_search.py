"""The planner finds what exists: destinations that the old planner gave up on, re-checked by
independent oracles, and a work budget that gives the same plan however it is run.

What is tested here (issue 17's must-show):

* placeLFoot's destination on 80 deg / 0.25 m for the stock robot, where the planner's 50
  samples used to be 0/50 feasible, is found within the default work budget (at most
  ``DEFAULT_ATTEMPTS`` rounds of the planner's samples, seed 0, from its mink seed) and re-checks
  feasible at all three stances the planner requires (new, landing, placeRFoot's lift) with
  MuJoCo's C engine (contacts; ``mj_geomDistance`` of every unintended environment pair and
  every checked self pair) and scipy's HiGHS (the max-margin equilibrium + torque + grip LP);
* attribution by constraint: the blocking constraint is the type that rejected most samples;
* with the default work budget (no wall-clock cutoff) a plan does not depend on the batch or
  the chunk of problems it is planned with, nor on the machine's load (tests/test_plan_checks.py
  and tests/test_sweep.py re-check plans and sweeps).
"""

from __future__ import annotations

import multiprocessing
from collections import Counter
from dataclasses import replace

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from highs_oracle import highs_margin
from mujoco import mjx

from ladderjax.feasibility.check import Reason, intended_pairs, stance_equilibrium
from ladderjax.feasibility.contact import check_contacts
from ladderjax.feasibility.holds import Stance
from ladderjax.feasibility.kinematics import kinematics
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner import stages
from ladderjax.planner.budget import DEFAULT_ATTEMPTS
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.drivers import run_batched, run_sequential
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.interp import Path
from ladderjax.planner.protocol import Response, empty_response
from ladderjax.planner.run import build_setup, warm_up, warm_up_shares
from ladderjax.planner.settings import PlannerSettings, problem_rng
from ladderjax.planner.stages import destination_samples, failure_of, sample_request
from ladderjax.variants.hardware import HardwareVariant

LADDER = LadderSpec(incline_deg=80.0, rung_spacing_m=0.25)
SETTINGS = PlannerSettings(seed=0)  # the paper's 50 samples, the default work budget
PLACE_LFOOT = 1
# One engine batch for every test here: the 50 samples run in 4 calls of 16; a sequential
# evaluation pads its one sample to 16. One lane of the default 8-rung structure at 16 samples,
# as tests/test_plan_checks.py's and tests/test_planner.py's: the three share the engine's
# programs (``one_lane_engine``, tests/conftest.py), traced once.
BATCH = 16


@pytest.fixture(scope="module")
def setup(one_lane_engine):
    s = build_setup([LADDER], [HardwareVariant()], SETTINGS, batch=BATCH, share=one_lane_engine)
    assert s.engine.compiled is one_lane_engine.compiled
    warm_up(s, SETTINGS)
    return s


def _row(stance: Stance, j: int) -> Stance:
    return Stance(*(np.asarray(f)[j] for f in stance))


@pytest.fixture(scope="module")
def found(setup):
    """Rounds of the planner's placeLFoot destination samples (its own draws, seed 0) until
    one is feasible, at most the default budget's attempts; the planner's pick (the feasible
    sample closest to the seed) and its three stances."""
    p = setup.problems[0]
    rng = problem_rng(p, SETTINGS.seed)
    for attempt in range(DEFAULT_ATTEMPTS):
        dest = destination_samples(p, PLACE_LFOOT, p.holds[PLACE_LFOOT - 1], rng, SETTINGS)
        req = sample_request(
            p, rng, SETTINGS, dest.stances, dest.also, free_stance(), dest.seed_q, 1.0,
            dest.com_shift_m,
        )  # fmt: skip
        resp = setup.engine.evaluate(req)
        ok = np.flatnonzero(resp.feasible)
        if ok.size:
            adr = p.body_qpos_adr
            dist = np.linalg.norm(resp.q[ok][:, adr] - dest.seed_q[ok][:, adr], axis=1)
            j = int(ok[np.argmin(dist)])
            stances = [dest.stances[j], *(a[j] for a in dest.also)]
            return p, resp.q[j], stances, attempt, int(ok.size)
    pytest.fail(f"no feasible placeLFoot destination in {DEFAULT_ATTEMPTS} x 50 samples")


def test_place_lfoot_destination_found_within_the_default_budget(found) -> None:
    _, q, stances, attempt, n_ok = found
    assert attempt < DEFAULT_ATTEMPTS and n_ok >= 1
    assert len(stances) == 3  # new, landing, placeRFoot's lift
    assert np.all(np.isfinite(q))


def test_place_lfoot_destination_in_mujoco_c(setup, found) -> None:
    """Contacts within the check's tolerance and no unintended penetration, in MuJoCo C."""
    p, q, stances, _, _ = found
    model = p.model
    ctx = setup.engine.ctx
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    fromto = np.zeros(6)
    for st in stances:
        for limb in np.flatnonzero(st.active):
            b = int(st.body_id[limb])
            rot = data.xmat[b].reshape(3, 3)
            for k in np.flatnonzero(st.contact_mask[limb]):
                p_w = data.xpos[b] + rot @ st.point_local_m[limb, k]
                err = np.linalg.norm(p_w - st.point_world_m[limb, k])
                assert err <= ctx.settings.contact_tol_m + 1e-9, (limb, k, err)
            for a in np.flatnonzero(st.axis_mask[limb]):
                c = np.dot(rot @ st.axis_local[limb, a], st.axis_world[limb, a])
                assert np.arccos(np.clip(c, -1, 1)) <= ctx.settings.contact_tol_rad + 1e-9
        intended = np.asarray(intended_pairs(ctx, st))
        env = ctx.env_pairs
        for j in np.flatnonzero(~intended):
            d = mujoco.mj_geomDistance(
                model, data, int(env.geom1[j]), int(env.geom2[j]), 0.01, fromto
            )
            assert d > 0.0, (
                model.geom(int(env.geom1[j])).name,
                model.geom(int(env.geom2[j])).name,
                d,
            )
    for g1, g2 in zip(ctx.self_pairs.geom1, ctx.self_pairs.geom2, strict=True):
        d = mujoco.mj_geomDistance(model, data, int(g1), int(g2), 0.01, fromto)
        assert d > 0.0, (model.geom(int(g1)).name, model.geom(int(g2)).name, d)


def test_place_lfoot_destination_balances_in_highs(setup, found) -> None:
    """The equilibrium + torque + grip LP at each of the three stances, solved by HiGHS: the
    same positive margin the check's own solver found (``t* > 0``: strictly balanced)."""
    p, q, stances, _, _ = found
    ctx = setup.engine.ctx
    m = mjx.put_model(p.model)

    @jax.jit
    def problem_at(q, st):
        kin = kinematics(m, q)
        contact = check_contacts(kin, st, ctx.settings.contact_tol_m, ctx.settings.contact_tol_rad)
        return stance_equilibrium(ctx, m, kin, st, contact.point_world_m)

    for st in stances:
        lp = problem_at(jnp.asarray(q), st)
        lp = type(lp)(*(np.asarray(f) for f in lp))
        assert highs_margin(lp) > 0.0


def test_blocking_constraint_is_the_type_that_rejected_most(setup) -> None:
    """Collisions spread over many pairs must not lose to a rarer single failure: 3 samples
    failing 'contact' and 4 failing env collisions with 4 different pairs give env_collision,
    with its most frequent pair (a tie: the first seen) as detail."""
    p = setup.problems[0]
    ctx = setup.engine.ctx
    reasons = [Reason.CONTACT] * 3 + [Reason.ENV_COLLISION] * 4 + [Reason.OK]
    worst = [-1, -1, -1, 0, 1, 2, 1, -1]
    k = len(reasons)
    resp = Response(
        q=np.zeros((k, p.model.nq)),
        feasible=np.array([r == Reason.OK for r in reasons]),
        reason=np.array(reasons),
        worst=np.array(worst),
        margin=np.zeros(k),
        forces_n=np.zeros((k, 16, 3)),
        torques_nm=np.zeros((k, 27)),
        evaluated=np.ones(k, dtype=bool),
        failed_stance=np.array([-1 if r == Reason.OK else 0 for r in reasons]),
    )
    f = failure_of(ctx, p.model, "destination", resp)
    assert f.reasons == Counter({"env_collision": 4, "contact": 3})
    pair = ctx.env_pairs
    g1, g2 = int(pair.geom1[1]), int(pair.geom2[1])
    assert (f.constraint, f.element) == (
        "env_collision",
        f"{p.model.geom(g1).name} / {p.model.geom(g2).name}",
    )
    assert f.blocking == f"env_collision: {p.model.geom(g1).name} / {p.model.geom(g2).name}"


def _busy(seconds: float) -> None:
    import time

    t_end = time.perf_counter() + seconds
    x = 0
    while time.perf_counter() < t_end:
        x += 1


def test_same_plan_idle_and_loaded_and_alone_or_in_a_chunk(setup) -> None:
    """The work budget alone bounds the planner (no wall-clock cutoff): placeHands and
    placeLFoot of this ladder (1 attempt, 8 samples) in sequential mode give the same plan with
    the CPU idle and with two busy processes beside it; in batched mode the same plan planned
    alone and in a chunk with another problem (another seed: its requests share the calls)."""
    settings = replace(SETTINGS, n_samples=8, max_attempts=1, rungs=0)
    p = setup.problems[0]
    p = replace(p, steps=p.steps[:2], holds=p.holds[:2], seeds=p.seeds[:2])
    ctx = setup.engine.ctx
    eng = setup.engine

    def sequential():
        (plan,) = run_sequential(eng, [plan_problem(p, ctx, settings, "sequential")])
        return plan

    idle = sequential()
    ctx_mp = multiprocessing.get_context("spawn")
    load = [ctx_mp.Process(target=_busy, args=(600.0,)) for _ in range(2)]
    for proc in load:
        proc.start()
    try:
        loaded = sequential()
    finally:
        for proc in load:
            proc.terminate()
    assert idle.n_planned >= 1, idle.summary()
    assert [s.state for s in idle.primitives] == [s.state for s in loaded.primitives]
    np.testing.assert_array_equal(idle.qpos, loaded.qpos)
    (alone,) = run_batched(eng, [plan_problem(p, ctx, settings, "batched")])
    other = replace(settings, seed=1)
    together = run_batched(
        eng, [plan_problem(p, ctx, other, "batched"), plan_problem(p, ctx, settings, "batched")]
    )[1]
    assert alone.n_planned >= 1, alone.summary()
    assert [s.state for s in alone.primitives] == [s.state for s in together.primitives]
    np.testing.assert_array_equal(alone.qpos, together.qpos)


def _drive(engine, gen):
    """Run a planner coroutine to its end on ``engine``; its return value."""
    try:
        req = next(gen)
        while True:
            req = gen.send(engine.evaluate(req))
    except StopIteration as stop:
        return stop.value


def test_a_failed_path_tries_the_next_destination_before_restarting(setup, monkeypatch) -> None:
    """placeHands (8 samples, seed 0) with the path to its first destination made to fail: with
    ``dest_alternatives=1`` the step fails there (the paper's rule: the descent restarts); with 2
    the next feasible destination sample is tried and the step is planned to it, a different
    configuration, checked feasible at its new stance by the engine."""
    p = setup.problems[0]
    ctx = setup.engine.ctx
    real = stages.interpolate
    ends: list[np.ndarray] = []

    def first_fails(lane, knots, *args, **kwargs):
        ends.append(np.array(knots[-1]))
        if len(ends) == 1:
            yield from ()
            return Path(list(knots), [0] * len(knots), [], [], empty_response(np.stack(knots), 27))
        return (yield from real(lane, knots, *args, **kwargs))

    monkeypatch.setattr(stages, "interpolate", first_fails)

    def place_hands(alternatives: int):
        ends.clear()
        s = replace(SETTINGS, n_samples=8, dest_alternatives=alternatives)
        gen = stages.plan_primitive(
            p, ctx, 0, p.q_start, dict(p.start_holds), problem_rng(p, 0), s, [], []
        )
        return _drive(setup.engine, gen)

    with pytest.raises(stages.Failure) as failed:
        place_hands(1)
    assert failed.value.stage.startswith("path") and len(ends) == 1

    q_dest, holds, piece = place_hands(2)
    assert len(ends) == 2
    assert np.abs(ends[0] - ends[1]).max() > 1e-6  # another destination sample
    np.testing.assert_array_equal(q_dest, ends[1])
    np.testing.assert_array_equal(piece.q[-1], q_dest)
    assert {"left_hand", "right_hand"} <= set(holds)


def test_destinations_are_tried_round_robin_over_seed_alternatives() -> None:
    # Samples 0..5 ranked 4, 1, 0, 3, 5 (2 infeasible); alternatives j % 3.
    group = np.arange(6) % 3
    assert stages._round_robin([4, 1, 0, 3, 5], group) == [4, 0, 5, 1, 3]
    assert stages._round_robin([], group) == []


def test_the_step_start_is_a_seed_alternative_of_its_destinations(setup) -> None:
    """With ``start_seed`` the configuration placeLFoot starts from seeds every third sample
    (after the step's two mink seeds), with its hold draws unchanged; without it, none."""
    p = setup.problems[0]
    q_from = p.seeds[0].reshape(-1, p.model.nq)[0]  # a placeHands seed: any configuration
    cur = p.holds[PLACE_LFOOT - 1]
    on_settings = replace(SETTINGS, start_seed=True)
    on = destination_samples(p, PLACE_LFOOT, cur, problem_rng(p, 0), on_settings, q_from)
    off = destination_samples(p, PLACE_LFOOT, cur, problem_rng(p, 0), SETTINGS, q_from)
    n_mink = p.seeds[PLACE_LFOOT].reshape(-1, p.model.nq).shape[0]
    from_start = on.alternative == n_mink
    assert from_start.sum() == len(range(n_mink, SETTINGS.n_samples, n_mink + 1))
    np.testing.assert_array_equal(
        on.seed_q[from_start], np.broadcast_to(q_from, (from_start.sum(), p.model.nq))
    )
    assert not np.any(np.all(off.seed_q == q_from, axis=1))
    assert on.specs == off.specs


def test_warm_up_shares_deal_out_every_program_once(setup, monkeypatch) -> None:
    """Worker processes warm up in shares (ladderjax.sweep.processes): together the shares
    compile each of the engine's programs once, and the whole warm-up all of them."""
    ran: list[str] = []
    real = setup.engine.programs

    def recording(req):
        return {name: (lambda name=name: ran.append(name)) for name in real(req)}

    monkeypatch.setattr(setup.engine, "programs", recording)
    shares = []
    for part in range(2):
        ran.clear()
        warm_up(setup, SETTINGS, part, 2)
        shares.append(list(ran))
    ran.clear()
    warm_up(setup, SETTINGS)
    # One solver: the retraction is the IK's program (ladderjax.planner.engine.Engine).
    assert sorted(ran) == ["check", "ik", "ik_plain"]
    assert shares == [["ik"], ["check", "ik_plain"]]


def test_warm_up_shares_balance_compile_time() -> None:
    """Longest first, each to the lightest share: with a separate retraction program too."""
    names = ["check", "ik", "ik_plain", "retract"]
    assert warm_up_shares(names, 2) == [["ik", "ik_plain"], ["retract", "check"]]
    assert warm_up_shares(names, 1) == [["ik", "retract", "check", "ik_plain"]]
    assert warm_up_shares(names, 5)[4] == []
