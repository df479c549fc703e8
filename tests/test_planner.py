"""The planner's parts and its honest failure behaviour.

What is tested here: the JAX IK meets a four-limb ladder stance from the expert nominal posture
(oracle: the contact check) within the variant's joint limits; its contact Jacobians equal
finite differences; the planner on a ladder the stock robot cannot mount within the cutoff ends
with an honest partial count and the constraint that blocked it, within the cutoff, and the same
seed gives the same outcome; plans round-trip through .npz + .json.

Not yet shown (issue 4 stays open): full plans of all 7 primitives; the seeds and waypoints
still fail on the stock robot (see the issue note). Output plans are re-checked in
tests/test_plan_checks.py.
"""

from __future__ import annotations

import time

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from mujoco import mjx

from ladderjax.feasibility.check import make_context
from ladderjax.feasibility.contact import check_contacts
from ladderjax.feasibility.holds import foot_on_rung, hand_on_rung, make_stance
from ladderjax.feasibility.kinematics import kinematics
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.descent import PlannerSettings
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.ik import IKWeights, _stance_residual, integrate, make_ik_context, solve_ik
from ladderjax.planner.plan import load_plan, save_plan
from ladderjax.planner.run import build_setup, plan_all
from ladderjax.scene import scene_spec
from ladderjax.variants.hardware import HardwareVariant

LADDER = LadderSpec(incline_deg=75.0, rung_spacing_m=0.25)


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
    c = check_contacts(kinematics(ik.mj, jnp.asarray(q)), ik.stance, 0.005, 0.05)
    start = check_contacts(kinematics(ik.mj, jnp.asarray(ik.q_nominal)), ik.stance, 0.005, 0.05)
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
        return _stance_residual(ik.mj, d, ik.stance, ik.ictx.dof, 1.0)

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
def unmountable():
    """Rung spacing far beyond the robot's reach: a 0.5 m spacing at 90 deg puts the mounting
    rung ~1 m up and rung 0 at 0.5 m, higher than a foot can step."""
    ladder = LadderSpec(incline_deg=90.0, rung_spacing_m=0.5, n_rungs=6)
    settings = PlannerSettings(n_samples=8, time_limit_s=20.0, rungs=1, seed=3, max_attempts=2)
    setup = build_setup([ladder], [HardwareVariant()], settings, batch=16)
    return setup, settings


def test_unmountable_ladder_ends_with_an_honest_partial_count(unmountable, tmp_path) -> None:
    setup, settings = unmountable
    t0 = time.perf_counter()
    (plan,) = plan_all(setup, settings)
    wall = time.perf_counter() - t0
    assert plan.n_planned < 3 and not plan.mounted
    fail = plan.first_failure()
    assert fail is not None and fail.blocking and fail.stage
    assert sum(fail.reasons.values()) > 0 or fail.stage == "cutoff"
    # The cutoff holds (one evaluation may run past it; compile time included).
    assert wall < settings.time_limit_s + 120.0
    assert plan.attempts >= 1
    # Same seed, same outcome.
    (again,) = plan_all(setup, settings)
    assert again.n_planned == plan.n_planned
    assert again.first_failure() == fail or fail.stage == "cutoff"
    if fail.stage != "cutoff":
        np.testing.assert_array_equal(again.qpos, plan.qpos)
    # Round trip through .npz + .json.
    save_plan(plan, tmp_path / "plan")
    back = load_plan(tmp_path / "plan.json")
    assert back.primitives == plan.primitives
    np.testing.assert_array_equal(back.qpos, plan.qpos)
    np.testing.assert_array_equal(back.stances.point_world_m, plan.stances.point_world_m)
    assert back.summary() == plan.summary()


def test_plan_command_rejects_an_unknown_variant(capsys) -> None:
    from ladderjax.cli import main

    assert main(["plan", "--variant", "nope", "--out", "unused"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--variant" in err[0] and "'nope'" in err[0] and "stock" in err[0]
