"""Hands of the Hubo-II+: palm plate, five fingers of three phalanges, hand contact sites.

Facts used: ``hands.palm_plate`` (plate pose and size in the wrist-pitch body), ``fingers.*``
(per finger: proximal frame origin and orientation in the wrist-pitch body), ``finger_segments``
(segment frames, boxes, masses, joint positions, axis and range), ``collision.Body_RWP``
(hand housing).

Coupling: the real hand drives each finger with one motor (``hands.actuation_real``); the
model gives each finger three hinges and couples knuckles 2 and 3 to knuckle 1 with joint
equalities of ratio 1:1 (``hands.mjcf_hint_derived``), so one actuator per finger closes it.

Contact sites (in the palm body, whose frame is the wrist-pitch frame shifted to the plate
centre): ``push`` on the palm surface, ``grasp`` at the axis of a rung of the design diameter
lying on the palm, ``pull`` on the far side of that rung along the finger direction, where the
closed fingers hold it. All three share one frame: x = finger direction, z = out of the back of
the hand (the palm faces -z), so at a hand hold z is world up and x points over the rung.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import mujoco
import numpy as np

from ladderjax.robot.facts import facts
from ladderjax.robot.names import (
    FINGER_KEYS,
    FINGER_SEGMENTS,
    Side,
    finger_body,
    finger_joint,
    hand_site,
)


def _quat_to_mat(quat_wxyz: np.ndarray) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat_wxyz, dtype=float))
    return mat.reshape(3, 3)


def _mat_to_quat(mat: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(mat, dtype=float).reshape(9))
    return quat


def box_inertia(mass_kg: float, half_m: np.ndarray) -> np.ndarray:
    """Diagonal inertia (ixx, iyy, izz) of a solid box of half sizes ``half_m``."""
    x, y, z = (2 * np.asarray(half_m, dtype=float)) ** 2
    return mass_kg / 12 * np.array([y + z, x + z, x + y])


class PalmFrame(NamedTuple):
    """The palm plate in the wrist-pitch frame."""

    centre_m: np.ndarray  # (3,) plate centre
    finger_dir: np.ndarray  # (3,) unit, along the fingers (plate local x)
    normal: np.ndarray  # (3,) unit, out of the palm's grasping face (plate local +-y)
    width_dir: np.ndarray  # (3,) unit, across the fingers (plate local +-z)
    quat_wxyz: np.ndarray  # (4,) plate orientation
    half_m: np.ndarray  # (3,) plate half sizes in its local axes


def palm_frame(side: Side) -> PalmFrame:
    """Palm plate pose and axes, from ``hands.palm_plate.right|left``."""
    plate = facts()["hands"]["palm_plate"]["right" if side == "R" else "left"]
    quat = np.array(plate["quat_wxyz"], dtype=float)
    rot = _quat_to_mat(quat)
    # The left plate's orientation is the mirror of the right's made proper (a rotation), which
    # flips its local y and z: its grasping face is local -y there (the fingers close toward it).
    flip = 1.0 if side == "R" else -1.0
    return PalmFrame(
        centre_m=np.array(plate["pos"], dtype=float),
        finger_dir=rot[:, 0],
        normal=flip * rot[:, 1],
        width_dir=flip * rot[:, 2],
        quat_wxyz=quat,
        half_m=np.array(plate["half"], dtype=float),
    )


class HandSites(NamedTuple):
    """Hand contact sites in the palm body frame, one shared orientation."""

    push_m: np.ndarray
    grasp_m: np.ndarray
    pull_m: np.ndarray
    quat_wxyz: np.ndarray


def hand_sites(side: Side, rung_diameter_m: float) -> HandSites:
    """Positions of the push / grasp / pull sites for a rung of ``rung_diameter_m``."""
    palm = palm_frame(side)
    r = rung_diameter_m / 2
    push = palm.normal * palm.half_m[1]
    grasp = push + r * palm.normal
    pull = grasp + r * palm.finger_dir
    # Site axes: x = finger direction, z = -normal, y = z cross x (right-handed).
    z = -palm.normal
    y = np.cross(z, palm.finger_dir)
    rot = np.stack([palm.finger_dir, y, z], axis=1)
    return HandSites(push, grasp, pull, _mat_to_quat(rot))


def add_palm(
    wrist: mujoco.MjsBody, side: Side, mass_scale: float, rung_diameter_m: float
) -> mujoco.MjsBody:
    """Add the palm body (plate geom, housing box, hand sites) under the wrist-pitch body."""
    f = facts()
    palm = palm_frame(side)
    name = "rightPalm" if side == "R" else "leftPalm"
    body = wrist.add_body(name=name, pos=palm.centre_m)
    mass = float(f["bodies"][name]["mass"]) * mass_scale
    body.mass = mass
    body.ipos = [0, 0, 0]
    body.iquat = palm.quat_wxyz
    body.inertia = box_inertia(mass, palm.half_m)
    body.explicitinertial = True
    body.add_geom(
        name=f"{name}_plate",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=palm.half_m,
        quat=palm.quat_wxyz,
        rgba=[0.25, 0.25, 0.25, 1],
    )
    sites = hand_sites(side, rung_diameter_m)
    placed: tuple[tuple[Literal["push", "grasp", "pull"], np.ndarray], ...] = (
        ("push", sites.push_m),
        ("grasp", sites.grasp_m),
        ("pull", sites.pull_m),
    )
    for which, pos in placed:
        body.add_site(
            name=hand_site(side, which),
            pos=pos,
            quat=sites.quat_wxyz,
            size=[0.006, 0, 0],
            rgba=[1, 0.2, 0.2, 1] if which != "grasp" else [0.2, 0.2, 1, 1],
        )
    return body


def housing_box(side: Side, covers: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hand housing as a box in the palm plate's axes, its grasping face behind the plate.

    The housing hull (``collision.Body_RWP``) is axis-aligned with the wrist; the palm plate is
    tilted 45 deg inside it. A box in the wrist's axes would cover the palm and collide with any
    rung the hand holds, so the hull's corners are expressed in the plate's axes and the box is
    cut at the plate's back face.

    Returns:
        (centre in the wrist-pitch frame, half sizes, quat_wxyz) of the box.
    """
    entry = facts()["collision"]["Body_RWP"]
    aabb = entry["shell_aabb" if covers or "noshell_aabb" not in entry else "noshell_aabb"]
    lo, hi = np.array(aabb["min"], dtype=float), np.array(aabb["max"], dtype=float)
    if side == "L":
        lo[1], hi[1] = -hi[1], -lo[1]
    palm = palm_frame(side)
    rot = np.stack([palm.finger_dir, palm.normal, palm.width_dir], axis=1)  # plate -> wrist
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    local = (corners - palm.centre_m) @ rot
    lo_l, hi_l = local.min(axis=0), local.max(axis=0)
    hi_l[1] = min(hi_l[1], -palm.half_m[1])
    centre_local = (lo_l + hi_l) / 2
    return palm.centre_m + rot @ centre_local, (hi_l - lo_l) / 2, palm.quat_wxyz


def add_fingers(
    wrist: mujoco.MjsBody, side: Side, mass_scale: float, rgba: list[float]
) -> list[tuple[str, str]]:
    """Add the five fingers under the wrist-pitch body.

    Returns:
        (follower joint, actuated joint) pairs to couple with joint equalities.
    """
    f = facts()
    seg = f["finger_segments"]
    axis = seg["joint_axis_local"]
    joint_range = seg["joint_range"]
    couplings: list[tuple[str, str]] = []
    prefix = "right" if side == "R" else "left"
    for fid, key in FINGER_KEYS.items():
        finger = f["fingers"][f"{prefix}{key}"]
        parent = wrist
        pos = np.array(finger["proximal_origin"], dtype=float)
        quat = np.array(finger["quat_wxyz"], dtype=float)
        joint_pos = np.array(seg["proximal"]["joint1_pos"], dtype=float)
        for k, name in enumerate(FINGER_SEGMENTS):
            data = seg[name]
            body = parent.add_body(name=finger_body(side, fid, name), pos=pos)
            if k == 0:
                body.quat = quat
            mass = float(data["mass"]) * mass_scale
            half = np.array(data["box_half"], dtype=float)
            box_pos = np.array(data["box_pos"], dtype=float)
            body.mass = mass
            body.ipos = box_pos
            body.inertia = box_inertia(mass, half)
            body.explicitinertial = True
            body.add_joint(
                name=finger_joint(side, fid, k + 1),
                type=mujoco.mjtJoint.mjJNT_HINGE,
                pos=joint_pos,
                axis=axis,
                range=joint_range,
            )
            body.add_geom(
                name=f"{finger_body(side, fid, name)}_box",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=half,
                pos=box_pos,
                rgba=rgba,
            )
            if name == "distal":
                tip = data["tip_cyl"]
                body.add_geom(
                    name=f"{finger_body(side, fid, name)}_tip",
                    type=mujoco.mjtGeom.mjGEOM_SPHERE,
                    size=[float(tip["radius"]), 0, 0],
                    pos=tip["pos"],
                    rgba=rgba,
                )
            if k > 0:
                couplings.append((finger_joint(side, fid, k + 1), finger_joint(side, fid, 1)))
            # Next segment: its origin in this frame, and the next joint in the next frame.
            if name == "proximal":
                pos = np.array(seg["medial"]["pos_in_proximal"], dtype=float)
                joint_pos = np.array(data["joint2_pos"], dtype=float) - pos
            elif name == "medial":
                pos = np.array(seg["distal"]["pos_in_medial"], dtype=float)
                joint_pos = np.array(data["joint3_pos"], dtype=float) - pos
            parent = body
    return couplings
