"""The execution model of physics validation: the scene a plan runs in, compiled for the engine.

What the robot is (from :mod:`ladderjax.robot.hubo`): one position servo (PD) per body joint,
critical damping, force-limited to ``joints.*.maxtorque`` (times the variant's
``joint_torque_scale``); joint armature from the gear ratios.

What validation changes:

* body servos: stiffness limit / ``PhysicsSettings.servo_saturation_rad`` (the robot build's
  0.05 rad of error at the limit sags the loaded joints; the default is measured, see there);

* friction: every robot geom gets ``PhysicsSettings.friction`` (method.md: 2.0); the variant's
  own friction (0.4, the planner's) is replaced;
* fingers: the real hand drives each finger with a current-controlled motor
  (``hands.actuation_real``), so a closed finger squeezes with its torque limit (the variant's
  ``finger_torque_nm`` / ``thumb_torque_nm``). Each finger servo's stiffness is set to
  limit / ``finger_saturation_rad`` (the robot build's nominal is 0.8 N m / 0.05 rad whatever
  the limit), so that a finger stopped by the rung pushes with the limit, and a strong or weak
  hand differs only in that limit;
* hand contacts: every geom of a hand (housing, palm, phalanges) decides its contacts'
  parameters, hard ones (``PhysicsSettings.hand_contact``, :mod:`.hand_contact`): with MuJoCo's
  soft defaults a squeezed rung sinks a centimetre into the light phalanges and the closed hand
  settles 1.5-5 cm off its planned pose (benchmarks/grasp_drift.py);
* MuJoCo's auto-reset on a bad acceleration is disabled, so a diverging rollout shows up as
  non-finite states (reported as failed) instead of being silently restarted;
* solver iterations, time step and optional explicit contact pairs (:mod:`.pairs`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import mujoco

from ladderjax.ladder.spec import LadderSpec, RungSection, StringerSection
from ladderjax.models.scene import scene_spec
from ladderjax.physics.contact_pairs import use_pairs
from ladderjax.physics.hand_contact import harden_hand_contacts
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.robot.hubo import RobotBuild
from ladderjax.robot.names import BODY_JOINTS, FINGER_ACTUATORS, SIDES
from ladderjax.variants.hardware import HardwareVariant


def ladder_from_dict(d: dict[str, Any]) -> LadderSpec:
    """The :class:`LadderSpec` a plan's ``ladder`` dict (``dataclasses.asdict``) came from."""
    fields = dict(d)
    fields["rung"] = RungSection(**fields["rung"])
    fields["stringer"] = StringerSection(**fields["stringer"])
    return LadderSpec(**fields)


def variant_from_dict(d: dict[str, Any]) -> HardwareVariant:
    """The :class:`HardwareVariant` a plan's ``variant`` dict came from."""
    return HardwareVariant(**d)


def _saturate_at(spec: mujoco.MjSpec, actuators: Sequence[str], error_rad: float) -> None:
    """Position servos (critically damped) reaching their force limit at ``error_rad``."""
    for name in actuators:
        act = spec.actuator(name)
        act.set_to_position(kp=float(act.forcerange[1]) / error_rad, dampratio=1.0)


def physics_spec(
    ladder: LadderSpec,
    variant: HardwareVariant,
    settings: PhysicsSettings,
    build: RobotBuild | None = None,
) -> mujoco.MjSpec:
    """The validation scene of (ladder, variant) as an MjSpec (module docstring).

    Args:
        ladder: The ladder.
        variant: The hardware variant (its friction is replaced by ``settings.friction``).
        settings: Physics settings.
        build: Robot build options (its ``servo_saturation_rad`` counts only where
            ``settings.servo_saturation_rad`` is None: the settings' replaces the body servos'
            stiffness).

    Returns:
        The edited spec, not compiled.
    """
    scene = scene_spec(ladder, dataclasses.replace(variant, friction=settings.friction), build)
    spec = scene.spec
    if settings.servo_saturation_rad is not None:
        _saturate_at(spec, BODY_JOINTS, settings.servo_saturation_rad)
    for side in SIDES:
        _saturate_at(spec, FINGER_ACTUATORS[side], settings.finger_saturation_rad)
    if settings.timestep_s is not None:
        spec.option.timestep = settings.timestep_s
    spec.option.iterations = settings.solver_iterations
    spec.option.ls_iterations = settings.ls_iterations
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    if settings.contacts == "pairs":
        assert scene.ladder is not None
        use_pairs(spec, scene.ladder, settings.friction)
    if settings.hand_contact is not None:
        harden_hand_contacts(spec, settings.hand_contact)
    return spec


def physics_model(
    ladder: LadderSpec,
    variant: HardwareVariant,
    settings: PhysicsSettings,
    build: RobotBuild | None = None,
) -> mujoco.MjModel:
    """:func:`physics_spec` compiled."""
    return physics_spec(ladder, variant, settings, build).compile()
