"""MuJoCo geoms as rerun primitives: shapes logged once, poses sent as columns.

A geom is one entity, ``<root>/<geom name>``: its shape (in the geom frame) is logged once as
static data and its world pose as a :class:`rerun.Transform3D`, either once (static geoms:
floor, ladder) or per frame with :func:`send_geom_poses` (robot geoms along a plan or a physics
rollout). Boxes, spheres, ellipsoids, capsules and cylinders map to the rerun primitive of the
same shape; a plane is a thin box of its size (10 m square when MuJoCo's size is 0, i.e.
infinite); meshes, height fields and SDFs are drawn as their bounding box (``geom_aabb``).
:func:`forward_frames` computes the per-frame poses (and the centre of mass) from configurations.

numpy, scipy, mujoco and rerun only; no JAX.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import mujoco
import numpy as np
import rerun as rr
from scipy.spatial.transform import Rotation

from ladderjax.errors import ModelError, SpecError, field_error
from ladderjax.robot.names import ROOT_BODY

_G = mujoco.mjtGeom
# Half size of a plane whose MuJoCo size is 0 (infinite), and half thickness of a drawn plane.
INFINITE_PLANE_HALF_SIZE_M = 5.0
PLANE_HALF_THICKNESS_M = 1e-3
_SOLID = rr.components.FillMode.Solid
GeomIds = Sequence[int] | np.ndarray  # geom ids, e.g. from subtree_geoms


def subtree_geoms(model: mujoco.MjModel, root_body: str) -> np.ndarray:
    """Ids (ascending) of the geoms on ``root_body`` and its descendants.

    Args:
        model: The model.
        root_body: Name of the subtree's root body (the robot: ``Body_Torso``).

    Returns:
        (G,) int geom ids.

    Raises:
        ModelError: ``model`` has no body named ``root_body``.
    """
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root_body)
    if root < 0:
        raise field_error(ModelError, "root_body", root_body, "the name of a body of the model")
    in_tree = np.zeros(model.nbody, dtype=bool)
    in_tree[root] = True
    for b in range(root + 1, model.nbody):  # parents have smaller ids than their children
        in_tree[b] = in_tree[model.body_parentid[b]]
    return np.flatnonzero(in_tree[model.geom_bodyid])


def static_geoms(model: mujoco.MjModel) -> np.ndarray:
    """Ids (ascending) of the geoms that never move: on the world body or welded to it."""
    return np.flatnonzero(model.body_weldid[model.geom_bodyid] == 0)


def geom_entity(model: mujoco.MjModel, geom_id: int, root: str) -> str:
    """Entity path of a geom: ``<root>/<geom name>`` (``geom<id>`` if unnamed), escaped."""
    name = model.geom(geom_id).name or f"geom{geom_id}"
    return f"{root}/{rr.escape_entity_path_part(name)}"


def _rgba_u8(model: mujoco.MjModel, geom_id: int) -> np.ndarray:
    return np.round(np.clip(model.geom_rgba[geom_id], 0.0, 1.0) * 255).astype(np.uint8)[None]


def geom_shape(model: mujoco.MjModel, geom_id: int) -> rr.AsComponents:
    """The rerun archetype drawing geom ``geom_id`` in its own frame, in its ``geom_rgba``.

    Args:
        model: The model.
        geom_id: The geom.

    Returns:
        A ``Boxes3D``, ``Ellipsoids3D``, ``Capsules3D`` or ``Cylinders3D`` of one instance.
    """
    kind = int(model.geom_type[geom_id])
    size = np.asarray(model.geom_size[geom_id], dtype=float)
    color = _rgba_u8(model, geom_id)
    if kind == _G.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=size[None], colors=color, fill_mode=_SOLID)
    if kind == _G.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(radii=size[:1], colors=color, fill_mode=_SOLID)
    if kind == _G.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=size[None], colors=color, fill_mode=_SOLID)
    if kind == _G.mjGEOM_CAPSULE:
        # rerun's capsule runs from its origin along +z; MuJoCo's is centred on the geom frame.
        return rr.Capsules3D(
            lengths=[2 * size[1]],
            radii=size[:1],
            translations=[[0.0, 0.0, -size[1]]],
            colors=color,
            fill_mode=_SOLID,
        )
    if kind == _G.mjGEOM_CYLINDER:
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=size[:1], colors=color, fill_mode=_SOLID)
    if kind == _G.mjGEOM_PLANE:
        half = [s if s > 0 else INFINITE_PLANE_HALF_SIZE_M for s in size[:2]]
        return rr.Boxes3D(
            half_sizes=[[*half, PLANE_HALF_THICKNESS_M]],
            centers=[[0.0, 0.0, -PLANE_HALF_THICKNESS_M]],  # top face on the plane
            colors=color,
            fill_mode=_SOLID,
        )
    # Meshes, height fields, SDFs: the geom-frame bounding box (centre, half sizes).
    aabb = np.asarray(model.geom_aabb[geom_id], dtype=float)
    return rr.Boxes3D(half_sizes=aabb[None, 3:], centers=aabb[None, :3], colors=color)


def quat_xyzw(xmat: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 9) or (..., 3, 3), as MuJoCo stores them, to rerun's xyzw
    quaternions (..., 4)."""
    mats = np.asarray(xmat, dtype=float)
    lead = mats.shape[:-2] if mats.shape[-2:] == (3, 3) else mats.shape[:-1]
    quats = Rotation.from_matrix(mats.reshape(-1, 3, 3)).as_quat()
    return quats.reshape(*lead, 4)


def log_geom_shapes(
    rec: rr.RecordingStream, model: mujoco.MjModel, geom_ids: GeomIds, root: str
) -> list[str]:
    """Log the shape of each geom, static, at ``<root>/<geom name>``.

    Args:
        rec: The recording.
        model: The model.
        geom_ids: Geoms to log.
        root: Parent entity path.

    Returns:
        The entity path of each geom, in the order of ``geom_ids``.
    """
    paths = []
    for g in geom_ids:
        path = geom_entity(model, int(g), root)
        rec.log(path, geom_shape(model, int(g)), static=True)
        paths.append(path)
    return paths


def log_static_geoms(
    rec: rr.RecordingStream,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    geom_ids: GeomIds,
    root: str,
) -> list[str]:
    """Log geoms that never move (floor, ladder): shape and pose, both static.

    Args:
        rec: The recording.
        model: The model.
        data: Data after ``mj_kinematics`` (any configuration: these geoms do not move).
        geom_ids: Geoms to log.
        root: Parent entity path.

    Returns:
        The entity path of each geom.
    """
    paths = log_geom_shapes(rec, model, geom_ids, root)
    for path, g in zip(paths, geom_ids, strict=True):
        transform = rr.Transform3D(
            translation=data.geom_xpos[g],
            quaternion=rr.Quaternion(xyzw=quat_xyzw(data.geom_xmat[g])),
        )
        rec.log(path, transform, static=True)
    return paths


def send_geom_poses(
    rec: rr.RecordingStream,
    paths: Sequence[str],
    geom_ids: GeomIds,
    geom_xpos_m: np.ndarray,
    geom_xmat: np.ndarray,
    indexes: Sequence[rr.TimeColumn],
) -> None:
    """Send the world pose of each geom at every frame, one column chunk per geom.

    Args:
        rec: The recording.
        paths: Entity path of each geom (from :func:`log_geom_shapes`).
        geom_ids: The geoms, aligned with ``paths``.
        geom_xpos_m: (F, ngeom, 3) ``data.geom_xpos`` per frame, all geoms of the model.
        geom_xmat: (F, ngeom, 9) ``data.geom_xmat`` per frame.
        indexes: Time columns of F values each (e.g. ``plan_time`` and ``config``).
    """
    ids = np.asarray(geom_ids, dtype=int)
    pos = np.asarray(geom_xpos_m, dtype=float)[:, ids]
    quat = quat_xyzw(np.asarray(geom_xmat)[:, ids])
    for k, path in enumerate(paths):
        rec.send_columns(
            path,
            indexes=indexes,
            columns=rr.Transform3D.columns(translation=pos[:, k], quaternion=quat[:, k]),
        )


class Frames(NamedTuple):
    """Forward kinematics of the configurations to record.

    Attributes:
        index: (F,) index of each frame's configuration in its sequence.
        t_s: (F,) time of each frame.
        geom_xpos_m: (F, ngeom, 3) geom positions, world.
        geom_xmat: (F, ngeom, 9) geom rotation matrices, world.
        com_m: (F, 3) the robot's centre of mass, world.
    """

    index: np.ndarray
    t_s: np.ndarray
    geom_xpos_m: np.ndarray
    geom_xmat: np.ndarray
    com_m: np.ndarray


def forward_frames(
    model: mujoco.MjModel,
    qpos: np.ndarray,
    t_s: np.ndarray,
    index: np.ndarray | None = None,
    root_body: str = ROOT_BODY,
) -> Frames:
    """Run ``mj_kinematics`` and ``mj_comPos`` on each configuration.

    Args:
        model: The model.
        qpos: (F, nq) configurations.
        t_s: (F,) their times.
        index: (F,) their indices in the full sequence (default ``0..F-1``).
        root_body: The robot's root body, whose subtree's centre of mass is ``com_m``.

    Returns:
        The frames.

    Raises:
        SpecError: ``qpos`` is not (F, nq) or ``t_s`` is not (F,).
    """
    qpos, t_s = np.asarray(qpos, dtype=float), np.asarray(t_s, dtype=float)
    if qpos.ndim != 2 or qpos.shape[1] != model.nq:
        raise field_error(SpecError, "qpos.shape", qpos.shape, f"(F, {model.nq})")
    if t_s.shape != qpos.shape[:1]:
        raise field_error(SpecError, "t_s.shape", t_s.shape, f"({qpos.shape[0]},)")
    root = model.body(root_body).id
    data = mujoco.MjData(model)
    n = qpos.shape[0]
    xpos, xmat, com = np.zeros((n, model.ngeom, 3)), np.zeros((n, model.ngeom, 9)), np.zeros((n, 3))
    for f in range(n):
        data.qpos[:] = qpos[f]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        xpos[f], xmat[f], com[f] = data.geom_xpos, data.geom_xmat, data.subtree_com[root]
    index = np.arange(n) if index is None else np.asarray(index, dtype=int)
    return Frames(index=index, t_s=t_s, geom_xpos_m=xpos, geom_xmat=xmat, com_m=com)
