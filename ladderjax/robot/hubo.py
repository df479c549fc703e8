"""The Hubo-II+ model, generated with MjSpec from the facts file.

Structure (facts ``bodies``, ``joints``): a floating base at the torso; a waist yaw (TSY); per
leg hip yaw/roll/pitch, knee pitch, ankle pitch/roll (6); per arm shoulder pitch/roll/yaw, elbow
pitch, wrist yaw/pitch (6); neck NK1/NK2 on the model's diagonal axes; per hand five fingers,
each with three hinges coupled 1:1 to the first and one actuator (see :mod:`.hands`). Left out,
as in the source model: neck yaw (NKY) and wrist roll (RWR/LWR, inactive on the Hubo+).

Mass: the CAD model totals ``summary.total_mass`` = 38.75 kg against the real robot's ~42 kg
(``missing_or_uncertain``: wiring, batteries, fasteners). By default every body's mass and
inertia are scaled by the same factor to ``RobotBuild.total_mass_kg`` (42 kg): the missing mass is
spread like the known mass, so centres of mass stay where the CAD puts them. ``total_mass_kg=None``
keeps the CAD masses.

Actuators: a position servo (PD) per joint, force-limited to ``joints.*.maxtorque`` (OpenHubo's
simulation values) with a stiffness that saturates the torque at ``servo_saturation_rad`` of
error and critical damping. Joint armature is the reflected rotor inertia
``rotor_inertia * total_ratio**2`` with the gear ratios of ``drivetrain_hubo_ach``; the rotor
inertia is not in any source and is an assumption of ``RobotBuild``.

Joint limits: stock (covers on) = ``joints.*.range_stock`` where given, else ``range``; covers
off = ``range_noshell`` where given, else ``range``.

Contacts: robot geoms have contype 2 / conaffinity 1, so they touch the world (floor, ladder:
contype 1 / conaffinity 1) but not each other; self-collision is checked by the planner's
feasibility test on explicit geom pairs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.robot.collision import body_boxes, neck_capsule
from ladderjax.robot.facts import facts
from ladderjax.robot.feet import add_sole
from ladderjax.robot.hands import add_fingers, add_palm, housing_box
from ladderjax.robot.keyframe import add_standing_keyframe
from ladderjax.robot.names import (
    FINGER_ACTUATORS,
    ROOT_BODY,
    ROOT_JOINT,
    SIDES,
    THUMB,
    WRIST_BODY,
    finger_joint,
)

ROBOT_CONTYPE = 2
ROBOT_CONAFFINITY = 1
_SHELL_RGBA = [0.85, 0.85, 0.88, 1.0]
_FINGER_RGBA = [0.3, 0.3, 0.3, 1.0]
# Nominal finger torque (N m) that sets the finger servo stiffness; the variant sets the limit.
_FINGER_NOMINAL_TORQUE_NM = 0.8


@dataclass(frozen=True)
class RobotBuild:
    """Build options of the robot model (what is not a hardware variant).

    Attributes:
        covers: True = the robot as built, plastic covers on ("shell" hulls and limits); False =
            the bare structure ("noshell").
        total_mass_kg: Scale all masses and inertias to this total; ``None`` keeps the CAD masses.
        rotor_inertia_kgm2: Assumed motor rotor inertia of body joints (not in the sources).
        finger_rotor_inertia_kgm2: Assumed rotor inertia of the small finger motors.
        servo_saturation_rad: Position error at which a joint servo reaches its torque limit.
        grasp_rung_diameter_m: Rung diameter the hand sites are laid out for (the paper's 4 cm).
        timestep_s: Physics time step.
    """

    covers: bool = True
    total_mass_kg: float | None = 42.0
    rotor_inertia_kgm2: float = 5e-6
    finger_rotor_inertia_kgm2: float = 1e-7
    servo_saturation_rad: float = 0.05
    grasp_rung_diameter_m: float = 0.04
    timestep_s: float = 0.002

    def __post_init__(self) -> None:
        if self.total_mass_kg is not None and not (20.0 <= self.total_mass_kg <= 100.0):
            raise field_error(SpecError, "total_mass_kg", self.total_mass_kg, "None or 20..100")
        for name in ("rotor_inertia_kgm2", "finger_rotor_inertia_kgm2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 1e-3):
                raise field_error(SpecError, name, value, "a number in [0, 1e-3]")
        if not (1e-3 <= self.servo_saturation_rad <= 1.0):
            raise field_error(
                SpecError, "servo_saturation_rad", self.servo_saturation_rad, "0.001..1"
            )
        if not (0.01 <= self.grasp_rung_diameter_m <= 0.1):
            raise field_error(
                SpecError, "grasp_rung_diameter_m", self.grasp_rung_diameter_m, "0.01..0.1"
            )
        if not (1e-4 <= self.timestep_s <= 0.01):
            raise field_error(SpecError, "timestep_s", self.timestep_s, "1e-4..0.01")

    @property
    def mass_scale(self) -> float:
        """Factor applied to every CAD mass and inertia."""
        if self.total_mass_kg is None:
            return 1.0
        return self.total_mass_kg / float(facts()["summary"]["total_mass"])


def joint_range(name: str, covers: bool) -> tuple[float, float]:
    """Stock (``covers``) or no-shell range of a body joint, from the facts file."""
    j = facts()["joints"][name]
    key = (
        ("range_stock" if "range_stock" in j else "range")
        if covers
        else ("range_noshell" if "range_noshell" in j else "range")
    )
    lo, hi = j[key]
    return float(lo), float(hi)


def _gear_ratio(name: str) -> float:
    """Total reduction of a joint (``drivetrain_hubo_ach``; L* = R* unless listed)."""
    f = facts()
    ach = f["joints"][name]["hubo_ach"]
    table = f["drivetrain_hubo_ach"]
    row = table.get(ach) or table["R" + ach[1:]]
    return float(row[3])


def _add_inertial(body: mujoco.MjsBody, name: str, scale: float) -> None:
    data = facts()["bodies"][name]
    body.mass = float(data["mass"]) * scale
    if data.get("inertia") is not None:
        body.ipos = data["com"]
        body.fullinertia = np.array(data["inertia"], dtype=float) * scale
    else:  # dummy point mass (Body_NK1): a small sphere of 2 cm radius
        body.ipos = [0, 0, 0]
        body.inertia = [0.4 * body.mass * 0.02**2] * 3
    body.explicitinertial = True


def _add_collision(body: mujoco.MjsBody, name: str, covers: bool) -> None:
    for cb in body_boxes(name, covers):
        body.add_geom(
            name=f"{name}_{cb.suffix}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=cb.box.half_m,
            pos=cb.box.centre_m,
            rgba=_SHELL_RGBA,
        )


def build_hubo_spec(build: RobotBuild | None = None) -> mujoco.MjSpec:
    """Generate the Hubo-II+ MjSpec (stock limits; finger torques at the nominal 0.8 N m).

    Hardware variants are applied afterwards by :func:`ladderjax.variants.apply.apply_variant`.

    Args:
        build: Build options; defaults to ``RobotBuild()``.

    Returns:
        A fresh MjSpec holding the robot (with a standing keyframe ``"stand"``) and no world.
    """
    build = build or RobotBuild()
    f = facts()
    scale = build.mass_scale
    spec = mujoco.MjSpec()
    spec.modelname = "hubo2plus" if build.covers else "hubo2plus_noshell"
    spec.compiler.degree = False
    spec.option.timestep = build.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST

    bodies: dict[str, mujoco.MjsBody] = {}
    for name, data in f["bodies"].items():
        if name in ("rightPalm", "leftPalm"):
            continue  # added with the hands
        if data["parent"] is None:
            body = spec.worldbody.add_body(
                name=name, pos=[0, 0, float(f["summary"]["torso_origin_height"])]
            )
            body.add_freejoint(name=ROOT_JOINT)
        else:
            body = bodies[data["parent"]].add_body(name=name, pos=data["pos"])
        bodies[name] = body
        if name in ("rightFoot", "leftFoot"):
            add_sole(body, "R" if name == "rightFoot" else "L", scale)
        else:
            _add_inertial(body, name, scale)
            if name not in WRIST_BODY.values():  # the hand housing is fitted by .hands
                _add_collision(body, name, build.covers)
    assert ROOT_BODY in bodies

    neck = neck_capsule()
    bodies[ROOT_BODY].add_geom(
        name=f"{ROOT_BODY}_neck",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[neck.radius_m, neck.half_length_m, 0],
        pos=neck.centre_m,
        rgba=_SHELL_RGBA,
    )

    for side in SIDES:
        wrist = bodies[f"Body_{side}WP"]
        centre, half, quat = housing_box(side, build.covers)
        wrist.add_geom(
            name=f"Body_{side}WP_hull",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=half,
            pos=centre,
            quat=quat,
            rgba=_SHELL_RGBA,
        )
        add_palm(wrist, side, scale, build.grasp_rung_diameter_m)
        for follower, leader in add_fingers(wrist, side, scale, _FINGER_RGBA):
            eq = spec.add_equality(name=f"couple_{follower}")
            eq.type = mujoco.mjtEq.mjEQ_JOINT
            eq.objtype = mujoco.mjtObj.mjOBJ_JOINT
            eq.name1 = follower
            eq.name2 = leader
            eq.data[:5] = [0.0, 1.0, 0.0, 0.0, 0.0]
            eq.solref = [2 * build.timestep_s, 1.0]  # stiffest stable coupling

    for name, j in f["joints"].items():
        lo, hi = joint_range(name, build.covers)
        ratio = _gear_ratio(name)
        bodies[j["child"]].add_joint(
            name=name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=j["axis"],
            range=[lo, hi],
            ref=float(j["ref"]),
            armature=build.rotor_inertia_kgm2 * ratio**2,
            damping=0.1,
        )
        torque = float(j["maxtorque"])
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=torque / build.servo_saturation_rad, dampratio=1.0)
        act.forcelimited = True
        act.forcerange = [-torque, torque]
        act.ctrlrange = [lo, hi]
        act.ctrllimited = True

    finger_ratio = float(f["drivetrain_hubo_ach"]["RF1"][3])
    finger_range = [float(v) for v in f["finger_segments"]["joint_range"]]
    for side in SIDES:
        for act_name in FINGER_ACTUATORS[side]:
            # The motor drives knuckle 1 and, through the coupling, knuckles 2 and 3; each gets the
            # reflected rotor inertia, without which the light distal phalanges let the soft
            # 1:1 equality give way when the fingers squeeze a rung.
            for knuckle in (1, 2, 3):
                spec.joint(finger_joint(side, act_name[1:], knuckle)).armature = (
                    build.finger_rotor_inertia_kgm2 * finger_ratio**2
                )
            torque = _FINGER_NOMINAL_TORQUE_NM * (2.0 if act_name.endswith(THUMB) else 1.0)
            act = spec.add_actuator(
                name=act_name, target=act_name, trntype=mujoco.mjtTrn.mjTRN_JOINT
            )
            act.set_to_position(kp=torque / build.servo_saturation_rad, dampratio=1.0)
            act.forcelimited = True
            act.forcerange = [-torque, torque]
            act.ctrlrange = finger_range
            act.ctrllimited = True

    for geom in spec.geoms:
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY
    add_standing_keyframe(spec)
    return spec
