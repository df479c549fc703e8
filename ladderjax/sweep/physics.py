"""Physics validation of a sweep's plans (``ladderjax sweep --validate``).

After a chunk's plans are made, each plan is rolled out in physics on its own ladder with its
own hardware variant (:mod:`ladderjax.physics`) and its outcome goes into the physics columns of
its row, before the chunk is committed: a committed row has its physics columns, so resuming and
chunking work as without validation.

The chunk's plans are rolled out as one batch (MuJoCo C: ``threads`` threads over the plans;
MJX: one vmapped batch, its lanes sharded over the sweep's ``devices``). A batch runs every
lane as long as its longest plan; each lane is measured on its own length only (the steps a
rollout of that plan alone runs), so a row's outcome is the one
:func:`ladderjax.physics.validate_plan` gives for its plan alone, whatever chunk it was planned
in. A plan with no primitive planned is not rolled out (nothing to execute); its outcome is
``None``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ladderjax.errors import ConfigError, field_error
from ladderjax.physics.backend_mjx import sharded_lanes
from ladderjax.physics.outcome import Outcome
from ladderjax.physics.settings import Backend, PhysicsSettings
from ladderjax.physics.trajectory import n_steps
from ladderjax.physics.validate import Rollout, rollout_plans
from ladderjax.planner.plan import Plan

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type

BACKENDS: tuple[str, ...] = ("mujoco", "mjx")


@dataclass(frozen=True)
class SweepPhysics:
    """How a sweep validates its plans in physics (part of the sweep's inputs).

    Attributes:
        settings: Physics settings (defaults: ``PhysicsSettings()``, friction 2.0).
        backend: ``"mujoco"`` (the C engine, the CPU default) or ``"mjx"``.

    Raises:
        ConfigError: Not a ``PhysicsSettings``, or an unknown backend.
    """

    settings: PhysicsSettings = field(default_factory=PhysicsSettings)
    backend: Backend = "mujoco"

    def __post_init__(self) -> None:
        if not isinstance(self.settings, PhysicsSettings):
            raise field_error(
                ConfigError, "physics.settings", type(self.settings).__name__, "PhysicsSettings"
            )
        if self.backend not in BACKENDS:
            raise field_error(ConfigError, "--physics-backend", self.backend, "'mujoco' or 'mjx'")


def physics_inputs(physics: SweepPhysics | None) -> dict[str, Any]:
    """``validate`` and ``physics`` (backend and settings, ``None`` without validation): the
    part of a sweep's inputs (:func:`ladderjax.sweep.spec.sweep_inputs`) that physics adds."""
    if physics is None:
        return {"validate": False, "physics": None}
    settings = dataclasses.asdict(physics.settings)
    return {"validate": True, "physics": {"backend": physics.backend, "settings": settings}}


def own_length(rollout: Rollout, settings: PhysicsSettings) -> Rollout:
    """``rollout`` with its trajectory cut to the steps its plan alone is rolled out for.

    A batched rollout runs every lane for the batch's longest plan; the records beyond a lane's
    own steps (its last configuration held) would change its fall, torque and divergence
    measures, and so make a row depend on its chunk-mates.
    """
    traj = rollout.trajectory
    steps = n_steps(rollout.model, rollout.schedule, settings)
    if steps >= traj.n_steps:
        return rollout
    k = 1 + steps // settings.record_every
    cut = traj._replace(
        t_s=traj.t_s[:k], qpos=traj.qpos[:k], qvel=traj.qvel[:k], ctrl=traj.ctrl[:k], n_steps=steps
    )
    return rollout._replace(trajectory=cut)


def validate_chunk(
    plans: Sequence[Plan],
    physics: SweepPhysics,
    threads: int = 1,
    devices: Sequence[Device] | None = None,
) -> list[Outcome | None]:
    """Each plan's outcome in physics, with its own variant (``None``: nothing planned).

    Args:
        plans: A chunk's plans.
        physics: Validation settings and backend.
        threads: Threads of the MuJoCo C rollout pool (unused by MJX).
        devices: Local devices the MJX rollout shards its lanes over (``None``: JAX's
            default device; unused by MuJoCo C).

    Returns:
        One outcome per plan, in order.

    Raises:
        SpecError: A malformed plan. ModelError: MJX with scenes of different structure.
    """
    runnable = [i for i, plan in enumerate(plans) if plan.n_planned > 0]
    out: list[Outcome | None] = [None] * len(plans)
    if not runnable:
        return out
    settings = physics.settings
    # MJX shards its lanes over the devices (validate's API carries none: a scoped default).
    with sharded_lanes(devices if physics.backend == "mjx" else None):
        rolls = rollout_plans(
            [plans[i] for i in runnable],
            None,  # each plan with its own variant (plan.variant)
            settings,
            backend=physics.backend,
            threads=threads,
        )
    for i, (roll,) in zip(runnable, rolls, strict=True):
        out[i] = own_length(roll, settings).measure(settings)
    return out
