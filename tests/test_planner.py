"""The planner's parts and its honest failure behaviour.

What is tested here: the JAX IK meets a four-limb ladder stance from the expert nominal posture
(oracle: the contact check) within the variant's joint limits; its contact Jacobians equal
finite differences; the polish iterations restore the contacts under an unreachable soft goal;
the engine requires feasibility at every ``also`` stance; the start pose's hands are clear of
the ladder; the planner on a ladder the stock robot cannot mount ends, within its work budget,
with an honest partial count and the constraint that blocked it, and the same seed gives the
same outcome; the wall-clock cutoff (an option) stops a primitive mid-way; plans round-trip
through .npz + .json. Output plans are re-checked in tests/test_plan_checks.py.
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from mujoco import mjx

from ladderjax.feasibility.check import make_context
from ladderjax.feasibility.contact import check_contacts
from ladderjax.feasibility.holds import Limb, foot_on_rung, hand_on_rung, make_stance
from ladderjax.feasibility.kinematics import kinematics
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner.descent import plan_problem
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.ik import IKWeights, integrate, make_ik_context, solve_ik, stance_residual
from ladderjax.planner.plan_file import load_plan, save_plan
from ladderjax.planner.protocol import empty_response
from ladderjax.planner.run import build_setup, plan_all
from ladderjax.planner.settings import PlannerSettings
from ladderjax.variants.hardware import HardwareVariant

LADDER = LadderSpec(incline_deg=75.0, rung_spacing_m=0.25)


@jax.jit
def _contacts(m: mjx.Model, q: jax.Array, stance):
    """The oracle: the contact check at MJX's forward kinematics, compiled once for every
    configuration and stance (run eagerly, its ops compile one by one: over a minute)."""
    return check_contacts(kinematics(m, q), stance, 0.005, 0.05)


class IKSetup:
    def __init__(self) -> None:
        self.model = scene_spec(LADDER).spec.compile()
        m = self.model
        self.mj = mjx.put_model(m)
        self.ctx = make_context(m)
        self.ictx = make_ik_context(m, self.ctx)
        self.stance = make_stance(
            hand_on_rung(m, LADDER, "L", 3, 0.15),
            hand_on_rung(m, LADDER, "R", 3, -0.15),
            foot_on_rung(m, LADDER, "L", 0, 0.1),
            foot_on_rung(m, LADDER, "R", 0, -0.1),
        )
        q = np.array(m.key_qpos[0])
        nominal = {"RHP": -1.0, "LHP": -1.0, "RKP": 1.6, "LKP": 1.6, "RAP": -0.6, "LAP": -0.6,
                   "RSP": -1.2, "LSP": -1.2, "REP": -0.5, "LEP": -0.5}  # fmt: skip
        for name, value in nominal.items():
            q[m.joint(name).qposadr[0]] = value
        q[0], q[2] = 0.2, 0.75
        self.q_nominal = q


@pytest.fixture(scope="module")
def ik() -> IKSetup:
    return IKSetup()


def test_ik_meets_a_ladder_stance_within_limits(ik: IKSetup) -> None:
    fn = jax.jit(
        lambda q0: solve_ik(ik.ictx, ik.mj, ik.stance, free_stance(), q0, q0, IKWeights(), 60)
    )
    q = np.asarray(fn(jnp.asarray(ik.q_nominal)))
    c = _contacts(ik.mj, jnp.asarray(q), ik.stance)
    start = _contacts(ik.mj, jnp.asarray(ik.q_nominal), ik.stance)
    assert float(np.max(start.position_error_m)) > 0.05  # the nominal posture is far off
    assert float(np.max(c.position_error_m)) < 1e-3
    assert float(np.max(c.axis_error_rad)) < 1e-2
    lo, hi = ik.model.jnt_range[ik.ictx.body_jnt].T
    qb = q[ik.ictx.body_qpos_adr]
    assert np.all(qb >= lo - 1e-9) and np.all(qb <= hi + 1e-9)


def test_stance_jacobian_equals_finite_differences(ik: IKSetup) -> None:
    def residual(dx: jax.Array) -> tuple[jax.Array, jax.Array]:
        q = integrate(ik.ictx, jnp.asarray(ik.q_nominal), dx)
        d = mjx.com_pos(ik.mj, mjx.kinematics(ik.mj, mjx.make_data(ik.mj).replace(qpos=q)))
        return stance_residual(ik.mj, d, ik.stance, ik.ictx.dof, 1.0)

    n_x = ik.ictx.dof.size
    r0, jac = jax.jit(residual)(jnp.zeros(n_x))
    f = jax.jit(lambda dx: residual(dx)[0])
    h = 1e-6
    fd = np.stack(
        [(np.asarray(f(h * e)) - np.asarray(f(-h * e))) / (2 * h) for e in np.eye(n_x)], axis=1
    )
    assert np.abs(np.asarray(r0)).max() > 0.01
    np.testing.assert_allclose(np.asarray(jac), fd, atol=1e-5)


@pytest.fixture(scope="module")
def unmountable(one_lane_engine):
    """Rung spacing far beyond the robot's reach: a 0.5 m spacing at 90 deg puts the mounting
    rung ~1 m up and rung 0 at 0.5 m, higher than a foot can step. The ladder has the default
    8 rungs, as tests/test_plan_checks.py's: one lane of one model structure at 16 samples per
    call, so the two share the engine's programs (``one_lane_engine``, tests/conftest.py)."""
    ladder = LadderSpec(incline_deg=90.0, rung_spacing_m=0.5)
    # A work budget (1 attempt of 8 samples), no wall-clock cutoff: the outcome does not depend
    # on the machine's load (the cutoff itself is tested below with a scripted engine).
    settings = PlannerSettings(n_samples=8, time_limit_s=None, rungs=1, seed=3, max_attempts=1)
    setup = build_setup([ladder], [HardwareVariant()], settings, batch=16, share=one_lane_engine)
    assert setup.engine.compiled is one_lane_engine.compiled
    return setup, settings


def test_unmountable_ladder_ends_with_an_honest_partial_count(unmountable, tmp_path) -> None:
    setup, settings = unmountable
    (plan,) = plan_all(setup, settings)
    assert plan.n_planned < 3 and not plan.mounted
    fail = plan.first_failure()
    assert fail is not None and fail.blocking and fail.stage != "cutoff"
    assert sum(fail.reasons.values()) > 0
    # The whole work budget was spent, no more.
    assert 1 <= plan.attempts <= settings.max_attempts
    # Same seed, same outcome.
    (again,) = plan_all(setup, settings)
    assert again.n_planned == plan.n_planned
    assert again.first_failure() == fail
    np.testing.assert_array_equal(again.qpos, plan.qpos)
    # Round trip through .npz + .json.
    save_plan(plan, tmp_path / "plan")
    back = load_plan(tmp_path / "plan.json")
    assert back.primitives == plan.primitives
    np.testing.assert_array_equal(back.qpos, plan.qpos)
    np.testing.assert_array_equal(back.stances.point_world_m, plan.stances.point_world_m)
    assert back.summary() == plan.summary()


def test_a_plan_saved_with_failure_text_loads_structured(tmp_path) -> None:
    """Plans saved before the failure fields were structured hold one ``blocking`` text and a
    stage ``"path (<segment>)"``; they load into the structured fields, and saving them again
    writes the fields (no text)."""
    import shutil

    data = Path(__file__).parent / "data"
    shutil.copy(data / "plan_place_hands.npz", tmp_path / "p.npz")
    raw = json.loads((data / "plan_place_hands.json").read_text())
    failed = next(p for p in raw["primitives"] if p["state"] == "failed")

    def load_failed(stage: str, blocking: str):
        # The stored plan's failed primitive, its legacy fields edited into a copy of the file.
        failed.update(stage=stage, blocking=blocking)
        (tmp_path / "p.json").write_text(json.dumps(raw))
        plan = load_plan(tmp_path / "p.json")
        fail = plan.first_failure()
        assert fail is not None
        return plan, (fail.stage, fail.segment, fail.constraint, fail.element)

    cases = {  # legacy (stage, blocking) -> (stage, segment, constraint, element)
        ("destination", "env_collision: Body_RWY_hull0 / ladder_stringer_right"): (
            "destination",
            "",
            "env_collision",
            "Body_RWY_hull0 / ladder_stringer_right",
        ),
        ("path (land)", "self_collision: a / b"): ("path", "land", "self_collision", "a / b"),
        ("cutoff", "time limit"): ("cutoff", "", "", "time limit"),
    }
    for legacy, structured in cases.items():
        assert load_failed(*legacy)[1] == structured
    again, _ = load_failed("cutoff", "time limit")
    save_plan(again, tmp_path / "q")
    saved = json.loads((tmp_path / "q.json").read_text())
    assert all("blocking" not in p for p in saved["primitives"])
    assert load_plan(tmp_path / "q.json").primitives == again.primitives


def test_plan_command_rejects_an_unknown_variant(capsys) -> None:
    from ladderjax.cli import main

    assert main(["plan", "--variant", "nope", "--out", "unused"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--variant" in err[0] and "'nope'" in err[0] and "stock" in err[0]


def test_ik_polish_keeps_the_contacts_under_an_unreachable_goal(ik: IKSetup) -> None:
    """A soft goal the arms cannot reach (hands on rung 5, ~1.4 m up) pulls the feet off
    their rung in the weighted least squares; the polish iterations (goal and CoM off) put
    them back (oracle: the contact check), as a waypoint's IK does from a prior on the feet."""
    m = ik.model
    feet = make_stance(
        None, None, foot_on_rung(m, LADDER, "L", 0, 0.1), foot_on_rung(m, LADDER, "R", 0, -0.1)
    )
    far = make_stance(
        hand_on_rung(m, LADDER, "L", 5, 0.15), hand_on_rung(m, LADDER, "R", 5, -0.15), None, None
    )

    @jax.jit
    def solve(stance, goal, q0, polish):  # one compile for every call (traced count)
        w = IKWeights(polish_iters=polish)
        return solve_ik(ik.ictx, ik.mj, stance, goal, q0, q0, w, 40)

    def errors(q: jax.Array) -> tuple[float, float]:
        c_feet = _contacts(ik.mj, q, feet)
        c_far = _contacts(ik.mj, q, far)
        return float(np.max(c_feet.position_error_m)), float(np.max(c_far.position_error_m))

    q_feet = jnp.asarray(ik.q_nominal)
    for _ in range(2):
        q_feet = solve(feet, free_stance(), q_feet, jnp.asarray(0))
    assert errors(q_feet)[0] < 1e-6
    loose, loose_goal = errors(solve(feet, far, q_feet, jnp.asarray(0)))
    tight, tight_goal = errors(solve(feet, far, q_feet, jnp.asarray(4)))
    assert loose > 0.005  # the premise: the goal drags the feet beyond the tolerance
    assert tight < 1e-4
    assert tight_goal > 0.05 and abs(tight_goal - loose_goal) < 0.03  # still reaching for it


def test_engine_checks_every_also_stance(unmountable) -> None:
    """A request is feasible only at its stance and every ``also`` stance; the reason is the
    first failing one's (here: feet 0.3 m off their ground holds, a contact failure)."""
    from ladderjax.feasibility.check import Reason
    from ladderjax.planner.holdspec import offset, stance_of
    from ladderjax.planner.stages import request, start_stance

    setup, _ = unmountable
    p = setup.problems[0]
    start = start_stance(p)
    holds = {
        "left_foot": offset(start_holds_of(p, "left_foot"), (0.3, 0.0, 0.0)),
        "right_foot": start_holds_of(p, "right_foot"),
    }
    away = stance_of(holds)
    q = p.q_start[None]
    ok = setup.engine.evaluate(request(p, start, (start,), free_stance(), q, q, 0, "all"))
    bad = setup.engine.evaluate(request(p, start, (start, away), free_stance(), q, q, 0, "all"))
    alone = setup.engine.evaluate(request(p, away, (), free_stance(), q, q, 0, "all"))
    assert ok.feasible[0] and not bad.feasible[0] and not alone.feasible[0]
    assert bad.reason[0] == alone.reason[0] == Reason.CONTACT


def test_requests_evaluated_together_equal_each_alone(unmountable) -> None:
    """``Engine.evaluate_many`` (a round's requests stage by stage, sharing padded batches)
    answers each request as ``evaluate`` does alone, bit for bit: two IK requests of the
    placeHands destination (8 samples each around the seed, retraction on; posture scales 1 and
    0.5, so two IK evaluations) beside checks of the start pose at one and two stances."""
    from ladderjax.planner.holdspec import offset, stance_of, to_hold, touching
    from ladderjax.planner.settings import problem_rng
    from ladderjax.planner.stages import perturb, request, start_stance

    setup, settings = unmountable
    p = setup.problems[0]
    holds = {k: to_hold(p.model, p.ladder, k, h, 0.4) for k, h in p.holds[0].items()}
    land = {k: (touching(h) if k.endswith("hand") else h) for k, h in holds.items()}
    seed = p.seeds[0][0]
    prior = np.repeat(seed[None], 8, 0)
    rng = problem_rng(p, 0)
    ik_reqs = [
        request(p, stance_of(holds), (stance_of(land),), free_stance(),
                perturb(p, rng, seed, 8, settings), prior, 40, "any", posture_scale=scale)
        for scale in (1.0, 0.5)
    ]  # fmt: skip
    start = start_stance(p)
    away = stance_of(
        {
            "left_foot": offset(start_holds_of(p, "left_foot"), (0.3, 0.0, 0.0)),
            "right_foot": start_holds_of(p, "right_foot"),
        }
    )
    q = p.q_start[None]
    checks = [
        request(p, start, (start,), free_stance(), q, q, 0, "all"),
        request(p, start, (start, away), free_stance(), q, q, 0, "all"),
    ]
    reqs = [ik_reqs[0], *checks, ik_reqs[1]]
    alone = [setup.engine.evaluate(r) for r in reqs]
    together = setup.engine.evaluate_many(reqs)
    for a, t in zip(alone, together, strict=True):
        for name, x, y in zip(a._fields, a, t, strict=True):
            assert np.array_equal(x, y), name
    # The IK did move the samples, and the two scales answer differently.
    assert np.max(np.abs(together[0].q - ik_reqs[0].q_init)) > 1e-3
    assert not np.array_equal(together[0].q, together[3].q)


def start_holds_of(problem, limb: Limb):
    from ladderjax.planner.stages import holds_of

    return holds_of(problem, {limb: problem.start_holds[limb]}, problem.ladder.friction)[limb]


@pytest.mark.parametrize(
    ("incline_deg", "spacing_m", "ready"), [(71.0, 0.22, True), (90.0, 0.30, False)]
)
def test_start_pose_has_ready_hands_clear_of_the_ladder(incline_deg, spacing_m, ready) -> None:
    """The start pose raises the hands in front of the chest where that keeps them clear of
    the ladder, and lowers them toward hanging where not (a vertical ladder's rungs stand
    close ahead); oracle: MuJoCo's geom distances."""
    import mujoco

    from ladderjax.planner import seed_setup as run

    ladder = LadderSpec(incline_deg=incline_deg, rung_spacing_m=spacing_m)
    m = scene_spec(ladder).spec.compile()
    q = run.start_qpos(m, ladder)
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    rungs = [g for g in range(m.ngeom) if (m.geom(g).name or "").startswith("ladder_")]
    names = [m.geom(g).name or "" for g in range(m.ngeom)]
    hands = [g for g, n in enumerate(names) if n.startswith(("LF", "RF")) or "Palm" in n]
    assert hands
    gap = min(mujoco.mj_geomDistance(m, d, a, b, 0.2, None) for a in hands for b in rungs)
    assert gap >= run.READY_CLEARANCE_M - 1e-9
    elbow = q[m.joint("LEP").qposadr[0]]
    assert (elbow == run.READY_ARMS_RAD["LEP"]) == ready


def test_cutoff_stops_a_primitive_mid_way(unmountable) -> None:
    """The cutoff is checked before every request, not only between primitives: with every
    sample feasible and each evaluation taking 50 ms, a 0.15 s limit passes inside the first
    primitive, and no request is made after it."""
    setup, settings = unmountable
    problem, ctx = setup.problems[0], setup.engine.ctx
    limit_s = 0.15
    planner = plan_problem(problem, ctx, replace(settings, time_limit_s=limit_s), "sequential")
    t0 = time.perf_counter()
    late = []
    n_requests = 0
    try:
        req = next(planner)
        while True:
            n_requests += 1
            late.append(time.perf_counter() - t0 > limit_s + 0.01)
            time.sleep(0.05)
            k = req.q_init.shape[0]
            resp = empty_response(req.q_init, problem.model.nu)._replace(
                feasible=np.ones(k, dtype=bool),
                reason=np.zeros(k, dtype=int),
                margin=np.ones(k),
                evaluated=np.ones(k, dtype=bool),
            )
            req = planner.send(resp)
    except StopIteration as stop:
        plan = stop.value
    assert n_requests >= 2 and not any(late)
    assert plan.n_planned == 0  # stopped inside placeHands
    fail = plan.first_failure()
    assert fail is not None and fail.stage == "cutoff"
