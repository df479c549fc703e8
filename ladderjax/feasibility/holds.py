"""Holds and stances: fixed-shape pytrees of point contacts (method.md, "Holds and stances").

A *hold* is one robot link touching the environment through up to ``MAX_CONTACTS`` point
contacts: robot points (in the link's body frame), world points, world normals (the direction of
the force *on the robot*) and friction coefficients. Hand on a rung: 2 contacts, the palm
pushing down on the rung's top (normal +z) and the fingers pulling back on its far side (normal
+x: the rung pushes the fingers away from the robot when the robot pulls); the pull contact's
normal force counts against the hand's grip cap. Foot on a rung: 1 contact at the ball of the foot
(normal +z). Foot on the ground: the four sole corners (normal +z).

A hold also pins the link's orientation: up to two link axes must match world axes (a hand's
site frame is the world frame at a rung hold: palm down, fingers over the rung; a foot's sole
frame is level and faces the ladder). And it names the world geom it touches, so that the
collision check skips the intended pairs.

A *stance* is four holds, one per limb in ``LIMBS`` order, padded and masked: every stance has
the same shape, so stances of different types batch together.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import mujoco
import numpy as np

from ladderjax.errors import SpecError, field_error
from ladderjax.ladder.geometry import RungPoints, rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.robot.feet import sole_geometry
from ladderjax.robot.names import Side, foot_site, hand_site

Limb = Literal["left_hand", "right_hand", "left_foot", "right_foot"]
LIMBS: tuple[Limb, Limb, Limb, Limb] = ("left_hand", "right_hand", "left_foot", "right_foot")
MAX_CONTACTS = 4
MAX_AXES = 2
NO_GEOM = -1
NO_GRIP = -1


def limb_side(limb: Limb) -> Side:
    """``"L"`` or ``"R"``."""
    return "L" if limb.startswith("left") else "R"


class Hold(NamedTuple):
    """One limb's hold (arrays for one limb; a :class:`Stance` stacks four).

    Attributes:
        active: () bool, the limb holds something.
        body_id: () int, robot body whose frame the robot points are in.
        point_local_m: (K, 3) robot contact points in that body's frame.
        point_world_m: (K, 3) where they must be.
        normal: (K, 3) unit contact normals, world, the direction of the force on the robot.
        mu: (K,) friction coefficients.
        contact_mask: (K,) bool, real contacts (the rest is padding).
        grip_group: (K,) int, hand index 0/1 for a hand's pull contact, else ``NO_GRIP``.
        axis_local: (A, 3) unit link axes (body frame) whose world direction is pinned.
        axis_world: (A, 3) their required world directions.
        axis_mask: (A,) bool.
        env_geom: () int, world geom touched (rung, or the floor), ``NO_GEOM`` if none.
        rung_diameter_m: () float, diameter of the held rung (0 for the ground), for the grip.
    """

    active: np.ndarray
    body_id: np.ndarray
    point_local_m: np.ndarray
    point_world_m: np.ndarray
    normal: np.ndarray
    mu: np.ndarray
    contact_mask: np.ndarray
    grip_group: np.ndarray
    axis_local: np.ndarray
    axis_world: np.ndarray
    axis_mask: np.ndarray
    env_geom: np.ndarray
    rung_diameter_m: np.ndarray


class Stance(Hold):
    """Four holds stacked in ``LIMBS`` order: every field of :class:`Hold` with a leading axis
    of 4 (and, once stacked by :func:`stack_stances`, a batch axis before that)."""


def _pad(rows: list[np.ndarray], n: int, width: int) -> np.ndarray:
    out = np.zeros((n, width))
    if rows:
        out[: len(rows)] = np.asarray(rows, dtype=float)
    return out


def _site_local(model: mujoco.MjModel, name: str) -> tuple[int, np.ndarray, np.ndarray]:
    """Body id, position and rotation matrix of a site in its body's frame."""
    site = model.site(name)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, site.quat)
    return int(site.bodyid[0]), np.array(site.pos, dtype=float), mat.reshape(3, 3)


def _hold(
    body_id: int,
    points_local: list[np.ndarray],
    points_world: list[np.ndarray],
    normals: list[np.ndarray],
    mu: float,
    grip: list[int],
    axes_local: list[np.ndarray],
    axes_world: list[np.ndarray],
    env_geom: int,
    rung_diameter_m: float,
) -> Hold:
    k = len(points_local)
    mask = np.zeros(MAX_CONTACTS, dtype=bool)
    mask[:k] = True
    grip_group = np.full(MAX_CONTACTS, NO_GRIP, dtype=np.int32)
    grip_group[:k] = grip
    axis_mask = np.zeros(MAX_AXES, dtype=bool)
    axis_mask[: len(axes_local)] = True
    mus = np.zeros(MAX_CONTACTS)
    mus[:k] = mu
    return Hold(
        active=np.array(True),
        body_id=np.array(body_id, dtype=np.int32),
        point_local_m=_pad(points_local, MAX_CONTACTS, 3),
        point_world_m=_pad(points_world, MAX_CONTACTS, 3),
        normal=_pad(normals, MAX_CONTACTS, 3),
        mu=mus,
        contact_mask=mask,
        grip_group=grip_group,
        axis_local=_pad(axes_local, MAX_AXES, 3),
        axis_world=_pad(axes_world, MAX_AXES, 3),
        axis_mask=axis_mask,
        env_geom=np.array(env_geom, dtype=np.int32),
        rung_diameter_m=np.array(rung_diameter_m),
    )


def no_hold() -> Hold:
    """An inactive hold (padding: the limb is free)."""
    h = _hold(0, [], [], [], 0.0, [], [], [], NO_GEOM, 0.0)
    return h._replace(active=np.array(False))


_X, _Y, _Z = np.eye(3)


def _rung(
    model: mujoco.MjModel, ladder: LadderSpec, rung: int, prefix: str
) -> tuple[RungPoints, int]:
    """The ladder's rung points and the geom id of rung ``rung`` (checked to exist)."""
    if not 0 <= rung < ladder.n_rungs:
        raise field_error(SpecError, "rung", rung, f"a rung of the ladder, 0..{ladder.n_rungs - 1}")
    return rung_points(ladder), int(model.geom(f"{prefix}_rung{rung}").id)


def _rung_hold(
    body: int,
    site_rot: np.ndarray,
    points_local: list[np.ndarray],
    points_world: list[np.ndarray],
    normals: list[np.ndarray],
    grip: list[int],
    ladder: LadderSpec,
    geom: int,
    mu: float | None,
) -> Hold:
    """A hold on a rung: the site frame's z pinned to world up and its x to world +x (rungs are
    level and run along world y), the ladder's friction unless ``mu`` is given."""
    return _hold(
        body,
        points_local,
        points_world,
        normals,
        ladder.friction if mu is None else mu,
        grip,
        [site_rot[:, 2], site_rot[:, 0]],
        [_Z, _X],
        geom,
        2 * ladder.rung.half_height_m,
    )


def hand_on_rung(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    side: Side,
    rung: int,
    y_m: float,
    mu: float | None = None,
    prefix: str = "ladder",
) -> Hold:
    """A hand holding rung ``rung`` at lateral position ``y_m`` (world y of the hand centre).

    Two contacts: the palm's push site on the rung's top (normal +z) and the pull site on the
    rung's far side (normal +x), whose normal force counts against the hand's grip cap. The
    hand's site frame must be the world frame (palm facing down, fingers pointing over the
    rung, the rung along the site y axis).
    """
    pts, geom = _rung(model, ladder, rung, prefix)
    offset = np.array([0.0, y_m, 0.0])
    body, push_local, rot = _site_local(model, hand_site(side, "push"))
    _, pull_local, _ = _site_local(model, hand_site(side, "pull"))
    group = 0 if side == "L" else 1
    return _rung_hold(
        body,
        rot,
        [push_local, pull_local],
        [pts.top_m[rung] + offset, pts.back_m[rung] + offset],
        [_Z, _X],
        [NO_GRIP, group],
        ladder,
        geom,
        mu,
    )


def foot_on_rung(
    model: mujoco.MjModel,
    ladder: LadderSpec,
    side: Side,
    rung: int,
    y_m: float,
    mu: float | None = None,
    prefix: str = "ladder",
    toward_mid: float = 0.0,
) -> Hold:
    """A foot standing on rung ``rung``: a point of the sole on the rung's top (normal +z), the
    sole level and the foot pointing at the ladder (+x). The point is the ball of the foot
    (``toward_mid = 0``), or ``toward_mid`` of the way from the ball to the mid-foot (1: the
    mid-foot), which moves the foot over the rung toward the toes."""
    if not 0.0 <= toward_mid <= 1.0:
        raise field_error(SpecError, "toward_mid", toward_mid, "0..1 (ball .. mid-foot)")
    pts, geom = _rung(model, ladder, rung, prefix)
    body, ball_local, rot = _site_local(model, foot_site(side, "ball"))
    _, mid_local, _ = _site_local(model, foot_site(side, "mid"))
    point_local = ball_local + toward_mid * (mid_local - ball_local)
    return _rung_hold(
        body,
        rot,
        [point_local],
        [pts.top_m[rung] + np.array([0.0, y_m, 0.0])],
        [_Z],
        [NO_GRIP],
        ladder,
        geom,
        mu,
    )


def foot_on_ground(
    model: mujoco.MjModel,
    side: Side,
    x_m: float,
    y_m: float,
    yaw_rad: float = 0.0,
    mu: float = 0.4,
    floor_geom: str = "floor",
) -> Hold:
    """A foot flat on the ground, its sole frame at ``(x_m, y_m, 0)`` with heading ``yaw_rad``:
    the four sole corners (normal +z), the sole level and heading pinned."""
    body, mid_local, rot = _site_local(model, foot_site(side, "sole"))
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    sole = sole_geometry(side)
    corners_local, corners_world = [], []
    for i, corner in enumerate(sole.corners_m):
        _, local, _ = _site_local(model, foot_site(side, i))
        corners_local.append(local)
        corners_world.append(np.array([x_m, y_m, 0.0]) + yaw @ (corner - sole.mid_m))
    del mid_local
    return _hold(
        body,
        corners_local,
        corners_world,
        [_Z] * 4,
        mu,
        [NO_GRIP] * 4,
        [rot[:, 2], rot[:, 0]],
        [_Z, yaw @ _X],
        int(model.geom(floor_geom).id),
        0.0,
    )


def make_stance(
    left_hand: Hold | None = None,
    right_hand: Hold | None = None,
    left_foot: Hold | None = None,
    right_foot: Hold | None = None,
) -> Stance:
    """Stack four holds (``None`` = free limb) into a :class:`Stance`."""
    holds = [
        h if h is not None else no_hold() for h in (left_hand, right_hand, left_foot, right_foot)
    ]
    return Stance(*(np.stack(field) for field in zip(*holds, strict=True)))


def stack_stances(stances: list[Stance]) -> Stance:
    """Stack stances along a new leading batch axis (for ``jax.vmap``)."""
    return Stance(*(np.stack(field) for field in zip(*stances, strict=True)))


def sole_poses(model: mujoco.MjModel, qpos: np.ndarray) -> dict[Side, tuple[float, float, float]]:
    """``(x_m, y_m, yaw_rad)`` of each sole frame where configuration ``qpos`` puts it."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    poses: dict[Side, tuple[float, float, float]] = {}
    for side in ("L", "R"):
        site = data.site(foot_site(side, "sole"))
        heading = site.xmat.reshape(3, 3)[:, 0]
        yaw = float(np.arctan2(heading[1], heading[0]))
        poses[side] = (float(site.xpos[0]), float(site.xpos[1]), yaw)
    return poses


def standing_stance(model: mujoco.MjModel, qpos: np.ndarray, mu: float = 0.4) -> Stance:
    """Both feet flat on the ground where configuration ``qpos`` puts them."""
    poses = sole_poses(model, qpos)
    left, right = (foot_on_ground(model, side, *poses[side], mu) for side in ("L", "R"))
    return make_stance(left_foot=left, right_foot=right)
