"""Settings of physics validation: the execution model, the engine and the outcome thresholds.

Defaults follow method.md ("Physics validation"): static friction 2.0 on every robot contact (soft
rubber pads), 4 cm capsule rungs (the ladder's own geometry), the plan retimed so that one
primitive takes what the paper's climb took per primitive (mount + one rung, 7 primitives, in
about 31 s). Everything else is our choice and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from ladderjax.errors import LadderjaxError, SpecError, field_error

ContactSet = Literal["all", "pairs"]
Backend = Literal["mujoco", "mjx"]

# The paper's mount + one rung (7 primitives) took about 31 s (method.md).
PAPER_CLIMB_S = 31.0
PAPER_CLIMB_PRIMITIVES = 7


def check_number(
    name: str, value: object, lo: float, hi: float, error: type[LadderjaxError] = SpecError
) -> None:
    """``value`` is a finite number (not a bool) in ``[lo, hi]``, else ``error`` naming
    ``name``, the value and the range (one line)."""
    ok = (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(value)
        and lo <= value <= hi
    )
    if not ok:
        raise field_error(error, name, value, f"a number in [{lo:g}, {hi:g}]")


@dataclass(frozen=True)
class Thresholds:
    """When an outcome counts as reached, slipped, fallen or diverged (our choices).

    Attributes:
        reach_m: A moving limb reached its hold if every contact point of the hold ends within
            this distance of its planned world point.
        slip_m: A supporting contact slipped if a contact point moved more than this (world)
            during the primitive.
        fall_drop_m: Fell: the torso is this far below its planned height.
        fall_tilt_deg: Fell: the torso's up axis is this far from its planned direction.
        contact_force_n: Contacts carrying less normal force are ignored (grazing touches).
        unplanned_force_n: An unplanned contact above this force fails the primitive (inf:
            unplanned contacts are reported, never failing).
        max_qvel: Any speed above this (rad/s or m/s) is a diverged simulation.
    """

    reach_m: float = 0.03
    slip_m: float = 0.03
    fall_drop_m: float = 0.25
    fall_tilt_deg: float = 45.0
    contact_force_n: float = 1.0
    unplanned_force_n: float = math.inf
    max_qvel: float = 200.0

    def __post_init__(self) -> None:
        check_number("thresholds.reach_m", self.reach_m, 1e-4, 1.0)
        check_number("thresholds.slip_m", self.slip_m, 1e-4, 1.0)
        check_number("thresholds.fall_drop_m", self.fall_drop_m, 0.01, 2.0)
        check_number("thresholds.fall_tilt_deg", self.fall_tilt_deg, 1.0, 180.0)
        check_number("thresholds.contact_force_n", self.contact_force_n, 0.0, 1e4)
        if not (isinstance(self.unplanned_force_n, (int, float)) and self.unplanned_force_n >= 0):
            raise field_error(
                SpecError, "thresholds.unplanned_force_n", self.unplanned_force_n, ">= 0 or inf"
            )
        check_number("thresholds.max_qvel", self.max_qvel, 1.0, 1e6)


@dataclass(frozen=True)
class HandContact:
    """How hard the hands' contacts are in rollouts (palm plate, wrist housing, phalanges).

    MuJoCo's default contact (time constant 0.02 s, impedance 0.9-0.95) lets a 4 cm rung sink
    10-16 mm into a 12 g phalanx squeezed with 10 N m (benchmarks/grasp_drift.py): the closed
    hand then sits 1.5-5 cm from where the plan put it. The fingers' rubber pads give about a
    millimetre, so the hand's geoms take contact priority (their parameters decide every
    contact they make, :mod:`.hand_contact`) with the stiffest time constant MuJoCo integrates
    stably (two time steps) and a near-hard impedance.

    Attributes:
        timeconst_steps: ``solref`` time constant, in physics time steps (MuJoCo: >= 2).
        dampratio: ``solref`` damping ratio (1: critical).
        solimp: ``solimp`` (d0, dwidth, width_m): impedance from d0 at contact to dwidth at
            ``width_m`` of penetration (MuJoCo's default: 0.9, 0.95, 0.001).
    """

    timeconst_steps: float = 2.0
    dampratio: float = 1.0
    solimp: tuple[float, float, float] = (0.99, 0.999, 0.001)

    def __post_init__(self) -> None:
        check_number("hand_contact.timeconst_steps", self.timeconst_steps, 2.0, 1e4)
        check_number("hand_contact.dampratio", self.dampratio, 0.1, 10.0)
        imp = self.solimp
        ok = isinstance(imp, tuple) and len(imp) == 3
        ok = ok and all(isinstance(v, (int, float)) and math.isfinite(v) for v in imp)
        if not ok or not (0.0 < imp[0] <= imp[1] < 1.0 and 0.0 < imp[2] <= 0.1):
            raise field_error(
                SpecError,
                "hand_contact.solimp",
                imp,
                "(d0, dwidth, width_m) with 0 < d0 <= dwidth < 1 and 0 < width_m <= 0.1",
            )


@dataclass(frozen=True)
class PhysicsSettings:
    """How a plan is executed in physics and judged.

    Attributes:
        friction: Sliding friction of every robot contact (method.md: 2.0). MuJoCo takes the
            larger coefficient of two touching geoms, so robot-ladder and robot-floor contacts
            all get it (explicit pairs get it directly).
        primitive_duration_s: Motion time of one primitive (dwells apart); the plan's own
            timing inside a primitive is kept, stretched to this and eased in and out. ``None``
            keeps the plan's times (``Plan.t_s``, a joint speed limit) unchanged.
        settle_s: The first configuration is held this long before the motion starts.
        grip_dwell_s: Pause at a configuration where the fingers close or open.
        grip_ramp_s: Time over which the finger targets move during that pause.
        end_hold_s: The last configuration is held this long at the end.
        horizon_s: Stop the rollout after this much simulated time (``None``: the whole plan).
        servo_saturation_rad: Position error at which a body joint's servo reaches its torque
            limit (stiffness = limit / this, critical damping), replacing the robot build's
            0.05 rad (:class:`ladderjax.robot.hubo.RobotBuild`) in the validation model; ``None``
            keeps the build's. The sources give no gains for the Hubo-II+'s joint servos, so
            the default is measured: benchmarks/servo_gains.py on the 36 plans of three or more
            primitives of the H100 subset sweep (benchmarks/RESULTS.md, "Servo stiffness"),
            10 N m fingers: at 0.05 rad 95 of 204 planned primitives completed, 19 of 36
            mounts, 1 of 20 full climbs; at 0.02 rad 151, 25, 12; at 0.01 rad 168, 28, 13 (the
            plans' torques fed forward add 2 primitives and 1 mount at 0.01 rad). A geared
            joint holding its position within 0.01 rad at full torque.
        finger_saturation_rad: Finger position error at which a finger motor reaches its torque
            limit: the real hand is current-controlled (``hands.actuation_real``), so the closed
            fingers squeeze with their limit torque; the servo gain is limit / this.
        torque_feedforward: Feed each configuration's planned joint torques (the equilibrium
            LP's, ``Plan.torques_nm``) forward through the servo targets (offset by torque /
            stiffness), so loaded joints hold the plan instead of sagging until their error
            makes the torque (``servo_saturation_rad`` at the limit). Off by default: at
            0.01 rad it adds 2 of 204 primitives ("Servo stiffness"); the LP's torques go with
            one of many contact force distributions, and an arm whose hand cannot give the
            planned force (a hand on top of a rung pulled) then moves instead of a leg sagging;
            measured in benchmarks/RESULTS.md ("Servo sag").
        hand_contact: Contact stiffness of the hands (:class:`HandContact`); ``None`` leaves
            MuJoCo's defaults (the grasp before session 15, which moves the closed hand 1.5-5 cm
            on the rung at 10 N m).
        timestep_s: Physics time step (``None``: the robot build's, 2 ms).
        solver_iterations: Constraint solver iterations (MuJoCo's default is 100).
        ls_iterations: Line-search iterations.
        contacts: ``"all"`` (every robot-world geom pair MuJoCo's filter allows) or ``"pairs"``
            (explicit pairs only: hands vs rungs, legs and feet vs rungs and stringers, feet vs
            floor; what MJX can afford, see :mod:`.pairs`).
        record_every: Record the state every this many steps (metrics are read at the records).
        chunk_steps: Steps per rollout call (bounds memory; the MJX program is compiled for it).
        thresholds: Outcome thresholds.
    """

    friction: float = 2.0
    primitive_duration_s: float | None = PAPER_CLIMB_S / PAPER_CLIMB_PRIMITIVES
    settle_s: float = 0.5
    grip_dwell_s: float = 0.6
    grip_ramp_s: float = 0.3
    end_hold_s: float = 1.0
    horizon_s: float | None = None
    servo_saturation_rad: float | None = 0.01
    finger_saturation_rad: float = 0.05
    torque_feedforward: bool = False
    hand_contact: HandContact | None = field(default_factory=HandContact)
    timestep_s: float | None = None
    solver_iterations: int = 100
    ls_iterations: int = 50
    contacts: ContactSet = "all"
    record_every: int = 10
    chunk_steps: int = 500
    thresholds: Thresholds = field(default_factory=Thresholds)

    def __post_init__(self) -> None:
        check_number("friction", self.friction, 0.0, 10.0)
        if self.primitive_duration_s is not None:
            check_number("primitive_duration_s", self.primitive_duration_s, 0.05, 600.0)
        check_number("settle_s", self.settle_s, 0.0, 60.0)
        check_number("grip_dwell_s", self.grip_dwell_s, 0.0, 60.0)
        check_number("grip_ramp_s", self.grip_ramp_s, 0.0, 60.0)
        if self.grip_ramp_s > self.grip_dwell_s:
            raise field_error(
                SpecError, "grip_ramp_s", self.grip_ramp_s, f"<= grip_dwell_s ({self.grip_dwell_s})"
            )
        check_number("end_hold_s", self.end_hold_s, 0.0, 600.0)
        if self.horizon_s is not None:
            check_number("horizon_s", self.horizon_s, 1e-3, 1e5)
        if self.servo_saturation_rad is not None:
            check_number("servo_saturation_rad", self.servo_saturation_rad, 1e-3, 1.0)
        check_number("finger_saturation_rad", self.finger_saturation_rad, 1e-3, 1.0)
        if self.timestep_s is not None:
            check_number("timestep_s", self.timestep_s, 1e-6, 1.0)
        for name in ("solver_iterations", "ls_iterations", "record_every", "chunk_steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 100_000:
                raise field_error(SpecError, name, value, "an integer in 1..100000")
        if self.chunk_steps % self.record_every:
            raise field_error(
                SpecError,
                "chunk_steps",
                self.chunk_steps,
                f"a multiple of record_every ({self.record_every})",
            )
        if self.contacts not in ("all", "pairs"):
            raise field_error(SpecError, "contacts", self.contacts, "'all' or 'pairs'")
        if self.hand_contact is not None and not isinstance(self.hand_contact, HandContact):
            raise field_error(SpecError, "hand_contact", self.hand_contact, "a HandContact or None")
        if not isinstance(self.thresholds, Thresholds):
            raise field_error(SpecError, "thresholds", self.thresholds, "a Thresholds")
