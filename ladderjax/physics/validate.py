"""Validate plans in physics: build the execution models, roll out, measure the outcomes.

``validate_plan(plan)`` runs one plan on its own ladder and variant; ``validate_plans(plans,
variants)`` runs every (plan, variant) combination as one batch (plan-major), on either backend:

* ``"mujoco"``: the C engine through ``mujoco.rollout`` (``threads`` threads), the CPU default;
* ``"mjx"``: MJX, ``jax.vmap`` over the combinations (variants stacked into one batched model),
  ``lax.scan`` over time, chunked (:mod:`.backend_mjx`).

Both backends are driven by the same servo-target schedule (:mod:`.schedule`) and measured by the
same code (:mod:`.metrics`), so their outcomes are comparable.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import NamedTuple

import mujoco
import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.feasibility.holds import NO_GEOM
from ladderjax.ladder.spec import LadderSpec
from ladderjax.physics.backend_mjx import rollout_mjx
from ladderjax.physics.backend_mujoco import rollout_mujoco
from ladderjax.physics.failure import FailureTrace
from ladderjax.physics.metrics import failure_trace, outcome
from ladderjax.physics.model import ladder_from_dict, physics_model, variant_from_dict
from ladderjax.physics.outcome import Outcome
from ladderjax.physics.schedule import Schedule, build_schedule
from ladderjax.physics.settings import Backend, PhysicsSettings
from ladderjax.physics.trajectory import Trajectory, initial_qpos
from ladderjax.planner.plan import Plan, stances_in
from ladderjax.robot.hubo import RobotBuild
from ladderjax.variants.hardware import HardwareVariant

log = logging.getLogger(__name__)

RolloutFn = Callable[
    [Sequence[mujoco.MjModel], Sequence[Schedule], Sequence[np.ndarray], PhysicsSettings, int],
    list[Trajectory],
]
BACKENDS: dict[str, RolloutFn] = {"mujoco": rollout_mujoco, "mjx": rollout_mjx}


def _check_plan(plan: Plan, i: int) -> None:
    if not isinstance(plan, Plan):
        raise field_error(SpecError, f"plans[{i}]", type(plan).__name__, "a Plan")
    if plan.qpos.ndim != 2 or plan.qpos.shape[0] < 1:
        raise field_error(SpecError, f"plans[{i}].qpos", plan.qpos.shape, "shape (T >= 1, nq)")
    # The time axis and the indices are the plan's structure: without them there is nothing to
    # execute. Non-finite values elsewhere are run and fail (metrics.non_finite_field).
    n = plan.qpos.shape[0]
    t = np.asarray(plan.t_s)
    if t.shape != (n,) or not np.isfinite(t).all() or not bool(np.all(np.diff(t) > 0)):
        shown = t.shape if t.shape != (n,) else "non-finite or not increasing"
        raise field_error(
            SpecError, f"plans[{i}].t_s", shown, f"({n},) finite, strictly increasing times"
        )
    n_stances = np.asarray(plan.stances.body_id).shape[0]
    for name, ids, lo, hi in (
        ("stance_id", plan.stance_id, 0, n_stances),
        ("primitive_id", plan.primitive_id, -1, len(plan.primitives)),
    ):
        a = np.asarray(ids)
        if a.shape != (n,) or a.dtype.kind not in "iu" or ((a < lo) | (a >= hi)).any():
            raise field_error(
                SpecError, f"plans[{i}].{name}", a.shape, f"({n},) integers in [{lo}, {hi - 1}]"
            )


def _check_in_model(plan: Plan, model: mujoco.MjModel) -> None:
    """The plan's configurations and (mapped) stance indices fit the validation model."""
    if plan.qpos.shape[1] != model.nq:
        raise field_error(
            SpecError, "plan.qpos", plan.qpos.shape, f"(T, {model.nq}): the robot model's nq"
        )
    for name, ids, lo, hi in (
        ("body_id", plan.stances.body_id, 0, model.nbody),
        ("env_geom", plan.stances.env_geom, NO_GEOM, model.ngeom),
    ):
        a = np.asarray(ids)
        if ((a < lo) | (a >= hi)).any():
            bad = int(a[(a < lo) | (a >= hi)][0])
            raise field_error(
                SpecError, f"plan.stances.{name}", bad, f"an index in [{lo}, {hi - 1}] of the model"
            )


class Rollout(NamedTuple):
    """One (plan, variant) rollout, before it is measured.

    Attributes:
        plan: The plan; ``variant`` the hardware variant it ran with.
        model: The validation model (C engine copy; MJX ran a device copy of it).
        schedule: Its servo-target schedule.
        trajectory: The recorded states.
        backend: ``"mujoco"`` or ``"mjx"``.
    """

    plan: Plan
    variant: HardwareVariant
    model: mujoco.MjModel
    schedule: Schedule
    trajectory: Trajectory
    backend: str

    def measure(self, settings: PhysicsSettings) -> Outcome:
        """The rollout's outcome (:func:`.metrics.outcome`)."""
        return outcome(
            self.model,
            self.plan,
            self.schedule,
            self.trajectory,
            settings,
            self.backend,
            self.variant.name,
        )

    def trace(self, settings: PhysicsSettings) -> FailureTrace:
        """What the rollout measured, record by record, from which its failure mode is named
        (:func:`.metrics.failure_trace`, :func:`.failure.first_failure`)."""
        return failure_trace(self.model, self.plan, self.schedule, self.trajectory, settings)


def _check_backend(backend: str) -> None:
    if backend not in BACKENDS:
        raise field_error(SpecError, "backend", backend, "'mujoco' or 'mjx'")


def rollout_plans(
    plans: Sequence[Plan],
    variants: Sequence[HardwareVariant] | None = None,
    settings: PhysicsSettings | None = None,
    *,
    backend: Backend = "mujoco",
    threads: int = 1,
    build: RobotBuild | None = None,
) -> list[list[Rollout]]:
    """Roll out every (plan, variant) combination in one batch (plan-major), unmeasured.

    Arguments as :func:`validate_plans`. Returns ``out[i][j]`` for plan ``i``, variant ``j``.
    """
    settings = settings or PhysicsSettings()
    _check_backend(backend)
    for i, p in enumerate(plans):
        _check_plan(p, i)
    cache: dict[tuple[LadderSpec, HardwareVariant], mujoco.MjModel] = {}
    lanes: list[tuple[Plan, HardwareVariant, mujoco.MjModel]] = []
    for plan in plans:
        ladder = ladder_from_dict(plan.ladder)
        for variant in variants or [variant_from_dict(plan.variant)]:
            key = (ladder, variant)
            if key not in cache:
                cache[key] = physics_model(ladder, variant, settings, build)
            lanes.append((plan, variant, cache[key]))
    flat = _run(lanes, settings, backend, threads)
    n = len(variants) if variants else 1
    return [flat[i * n : (i + 1) * n] for i in range(len(plans))]


def _run(
    lanes: Sequence[tuple[Plan, HardwareVariant, mujoco.MjModel]],
    settings: PhysicsSettings,
    backend: Backend,
    threads: int,
) -> list[Rollout]:
    # Plans index bodies and geoms of the model they were planned in: use this model's.
    lanes = [(stances_in(plan, m), variant, m) for plan, variant, m in lanes]
    for plan, _, m in lanes:
        _check_in_model(plan, m)
    models = [m for _, _, m in lanes]
    schedules = [build_schedule(m, plan, settings) for plan, _, m in lanes]
    qpos0 = [initial_qpos(plan.qpos[0], m) for plan, _, m in lanes]
    trajs = BACKENDS[backend](models, schedules, qpos0, settings, threads)
    log.info("%s: %d rollouts, %.1f s", backend, len(lanes), trajs[0].wall_s)
    return [
        Rollout(plan, variant, model, schedule, traj, backend)
        for (plan, variant, model), schedule, traj in zip(lanes, schedules, trajs, strict=True)
    ]


def validate_plans(
    plans: Sequence[Plan],
    variants: Sequence[HardwareVariant] | None = None,
    settings: PhysicsSettings | None = None,
    *,
    backend: Backend = "mujoco",
    threads: int = 1,
    build: RobotBuild | None = None,
) -> list[list[Outcome]]:
    """Validate every (plan, variant) combination in one batch.

    Args:
        plans: The plans (each runs on its own ``plan.ladder``).
        variants: Hardware variants to run every plan with; ``None`` runs each plan with its
            own ``plan.variant``.
        settings: Physics settings (defaults: ``PhysicsSettings()``).
        backend: ``"mujoco"`` (C engine) or ``"mjx"``.
        threads: Threads of the MuJoCo C rollout pool.
        build: Robot build options.

    Returns:
        ``out[i][j]``: the outcome of plan ``i`` with variant ``j`` (one column when
        ``variants`` is None).

    Raises:
        SpecError: A plan is malformed or the backend is unknown.
        ModelError: The scenes do not share one structure (MJX batches need one).
    """
    settings = settings or PhysicsSettings()
    rolls = rollout_plans(plans, variants, settings, backend=backend, threads=threads, build=build)
    return [[r.measure(settings) for r in row] for row in rolls]


def validate_plan(
    plan: Plan,
    variant: HardwareVariant | None = None,
    settings: PhysicsSettings | None = None,
    *,
    model: mujoco.MjModel | None = None,
    backend: Backend = "mujoco",
    threads: int = 1,
    build: RobotBuild | None = None,
) -> Outcome:
    """Validate one plan.

    Args:
        plan: The plan.
        variant: Hardware variant (``None``: the plan's own).
        settings: Physics settings (defaults: ``PhysicsSettings()``).
        model: A validation model to run in instead of building one (e.g. from
            :func:`ladderjax.physics.model.physics_model`, then edited); ``variant`` only names
            it then.
        backend: ``"mujoco"`` or ``"mjx"``.
        threads: Threads of the MuJoCo C rollout pool.
        build: Robot build options (when the model is built here).

    Returns:
        The outcome.
    """
    if model is None:
        return validate_plans(
            [plan],
            None if variant is None else [variant],
            settings,
            backend=backend,
            threads=threads,
            build=build,
        )[0][0]
    settings = settings or PhysicsSettings()
    _check_plan(plan, 0)
    _check_backend(backend)
    variant = variant or variant_from_dict(plan.variant)
    return _run([(plan, variant, model)], settings, backend, threads)[0].measure(settings)
