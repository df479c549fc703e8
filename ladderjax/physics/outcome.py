"""Results of physics validation: per primitive and per plan (frozen dataclasses)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ladderjax.physics.failure import FailureMode


@dataclass(frozen=True)
class UnplannedContact:
    """A robot geom touching a world geom that no stance of that moment intends.

    Attributes:
        robot_geom: Robot geom name; ``world_geom`` the floor or ladder geom it touched.
        first_s: Simulated time it was first seen (at the record rate).
        peak_force_n: Largest normal force seen.
    """

    robot_geom: str
    world_geom: str
    first_s: float
    peak_force_n: float


@dataclass(frozen=True)
class PrimitiveOutcome:
    """How one planned primitive went in physics.

    Attributes:
        name: Primitive name; ``cycle`` its climbing cycle.
        completed: The moving limbs reached their holds, no support slipped, the robot did not
            fall, the state stayed finite (and no unplanned contact exceeded its limit).
        reason: Why not (empty when completed).
        start_s: Window start; ``end_s`` window end (simulated time).
        reach_error_m: Per moving limb, the largest distance of a hold contact point from its
            planned world point at the window's end.
        slip_m: Per supporting limb, the largest displacement of a hold contact point during
            the window.
        torso_drop_m: Largest drop of the torso below its planned height in the window.
        torso_tilt_deg: Largest angle of the torso's up axis from its planned direction.
        unplanned: Unplanned contacts of the window.
    """

    name: str
    cycle: int
    completed: bool
    reason: str
    start_s: float
    end_s: float
    reach_error_m: dict[str, float] = field(default_factory=dict)
    slip_m: dict[str, float] = field(default_factory=dict)
    torso_drop_m: float = 0.0
    torso_tilt_deg: float = 0.0
    unplanned: tuple[UnplannedContact, ...] = ()


@dataclass(frozen=True)
class Outcome:
    """How a plan went in physics.

    Attributes:
        success: Every simulated primitive completed, the whole plan was simulated and the
            state stayed finite.
        reason: Why not (empty on success): the first failure.
        primitives_completed: Primitives completed in sequence from the start (0-7 for a climb
            of one rung).
        n_primitives: Planned primitives that were executed.
        primitives: Per primitive outcome.
        diverged: The state became non-finite or faster than ``thresholds.max_qvel``;
            ``diverged_at_s`` the first record where it was seen (None if never).
        fell: The torso dropped or tilted past the thresholds at some record.
        torso_drop_m: Largest drop of the torso below its planned height.
        torso_tilt_deg: Largest tilt of the torso from its planned orientation.
        unplanned: Every unplanned contact (merged over the primitives).
        peak_contact_force_n: Largest net contact force (norm of the vector sum over the limb's
            contacts: the load it carries, not the fingers' internal squeeze) per limb
            (``left_hand`` ...) and on the rest of the robot (``other``), over the records.
        peak_joint_torque_nm: Largest actuator force per actuator name, over the records.
        peak_torque_fraction: Largest |torque| / limit over the body joints (1.0 = saturated).
        simulated_s: Simulated time; ``n_steps`` physics steps; ``wall_s`` wall time of the
            rollout (the batch's when batched).
        backend: ``mujoco`` or ``mjx``.
        variant: Name of the hardware variant.
        failure: The first failure in time, named like the method's failure modes
            (:mod:`.failure`: ``mode`` one of ``FAILURE_MODES``, ``completed`` exactly on
            success; the primitive and time where it was first seen; what was measured).
            ``reason`` stays the free-text account of the first failing primitive.
    """

    success: bool
    reason: str
    primitives_completed: int
    n_primitives: int
    primitives: tuple[PrimitiveOutcome, ...]
    diverged: bool
    diverged_at_s: float | None
    fell: bool
    torso_drop_m: float
    torso_tilt_deg: float
    unplanned: tuple[UnplannedContact, ...]
    peak_contact_force_n: dict[str, float]
    peak_joint_torque_nm: dict[str, float]
    peak_torque_fraction: float
    simulated_s: float
    n_steps: int
    wall_s: float
    backend: str
    variant: str
    failure: FailureMode
