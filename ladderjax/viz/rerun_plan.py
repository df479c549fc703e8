"""Offline rerun recordings (``.rrd``) of configuration sequences and climbing plans.

Entities (world frame, metres, z up):

- ``world/robot/<geom name>``: every robot geom (body ``Body_Torso``'s subtree), its shape
  static and its pose per frame (see :mod:`ladderjax.viz.geoms`);
- ``world/env/<geom name>``: the floor and the ladder (geoms welded to the world), static;
- ``world/contacts``: the active contacts of the frame's stance, at their world points;
- ``world/forces``: the contact forces on the robot, arrows from the contacts, scaled by
  ``force_scale_m_per_n`` (default :data:`FORCE_SCALE_M_PER_N`, 1 mm per N);
- ``world/com``, ``world/com_ground``, ``world/com_drop``: the centre of mass, its ground
  projection and the vertical between them;
- ``world/support_polygon``: the convex hull of the contacts' ground projection;
- ``plan/primitive`` (text document, the current primitive), ``plan/log`` (a line per change of
  primitive or stance), ``plan/torques/<joint>`` (joint torques, N m).

Frames sit on two timelines: ``plan_time`` (a duration, the plan's ``t_s``) and ``config`` (the
index of the configuration in the plan). The recording is written to a file only; no viewer is
spawned (open it with ``rerun plan.rrd``).
"""

from __future__ import annotations

import uuid
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np
import numpy.typing as npt
import rerun as rr
from scipy.spatial import ConvexHull, QhullError

from ladderjax.errors import SpecError, field_error
from ladderjax.feasibility.holds import LIMBS, MAX_CONTACTS
from ladderjax.robot.names import BODY_JOINTS, ROOT_BODY
from ladderjax.viz.geoms import (
    Frames,
    forward_frames,
    log_geom_shapes,
    log_static_geoms,
    send_geom_poses,
    static_geoms,
    subtree_geoms,
)

if TYPE_CHECKING:
    from ladderjax.planner.plan import Plan

APPLICATION_ID = "ladderjax"
PLAN_TIMELINE = "plan_time"
CONFIG_TIMELINE = "config"
ROBOT_ROOT = "world/robot"
ENV_ROOT = "world/env"
FORCE_SCALE_M_PER_N = 1e-3  # arrow length per newton of contact force: 1 mm / N
CONTACT_RADIUS_M = 0.012
POLYGON_HEIGHT_M = 2e-3  # the support polygon is drawn just above the floor, not in it
# One colour per limb, in ``LIMBS`` order (left hand, right hand, left foot, right foot).
LIMB_RGB = np.array([[230, 80, 60], [60, 120, 230], [240, 160, 40], [60, 180, 200]], np.uint8)
COM_RGB = (20, 200, 60)


def frame_indices(n_configs: int, stride: int) -> np.ndarray:
    """Configurations a recording of stride ``stride`` shows: 0, stride, 2 stride, ... and the
    last one (so that the recording ends on the final pose).

    Raises:
        SpecError: ``stride`` is not a positive integer.
    """
    if isinstance(stride, bool) or not isinstance(stride, (int, np.integer)) or stride < 1:
        raise field_error(SpecError, "stride", stride, "an integer >= 1")
    idx = np.arange(0, n_configs, int(stride))
    if n_configs and idx[-1] != n_configs - 1:
        idx = np.append(idx, n_configs - 1)
    return idx


def time_columns(frames: Frames) -> list[rr.TimeColumn]:
    """The ``plan_time`` (duration, s) and ``config`` (sequence) columns of ``frames``."""
    return [
        rr.TimeColumn(PLAN_TIMELINE, duration=frames.t_s),
        rr.TimeColumn(CONFIG_TIMELINE, sequence=frames.index),
    ]


def open_recording(path: Path | str, recording_id: str | None = None) -> rr.RecordingStream:
    """A recording streaming to ``path`` (parents created), world z up, no wall-clock timeline.

    Args:
        path: The ``.rrd`` file.
        recording_id: Rerun's recording id (default: a new random one; the viewer merges
            files of one id, and rerun's own default is one id per process).

    Returns:
        The recording; finish it with :func:`close_recording`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id or str(uuid.uuid4()))
    rec.set_log_time_enabled(False)  # only the plan's timelines, no wall-clock log_time
    rec.save(path)
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    return rec


def close_recording(rec: rr.RecordingStream) -> None:
    """Flush ``rec`` and close its file (the ``.rrd`` is complete afterwards)."""
    rec.flush()
    rec.disconnect()


def log_environment(rec: rr.RecordingStream, model: mujoco.MjModel) -> list[str]:
    """Log the geoms welded to the world (floor, ladder) under ``world/env``, static."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return log_static_geoms(rec, model, data, static_geoms(model), ENV_ROOT)


def log_robot(rec: rr.RecordingStream, model: mujoco.MjModel, frames: Frames) -> list[str]:
    """Log the robot's geoms under ``world/robot``: shapes once, poses at every frame."""
    geoms = subtree_geoms(model, ROOT_BODY)
    paths = log_geom_shapes(rec, model, geoms, ROBOT_ROOT)
    send_geom_poses(rec, paths, geoms, frames.geom_xpos_m, frames.geom_xmat, time_columns(frames))
    return paths


def record_configs(
    model: mujoco.MjModel,
    qpos_seq: np.ndarray,
    t_s: np.ndarray,
    path: Path | str,
    *,
    environment: bool = False,
    recording_id: str | None = None,
) -> Path:
    """Record a configuration sequence (a path, a physics rollout): the robot's geoms only.

    Args:
        model: The model ``qpos_seq`` belongs to.
        qpos_seq: (F, nq) configurations.
        t_s: (F,) their times, on the ``plan_time`` timeline.
        path: The ``.rrd`` file to write.
        environment: Also log the floor and the ladder.
        recording_id: Rerun's recording id (default: a new random one).

    Returns:
        ``path``.
    """
    frames = forward_frames(model, qpos_seq, t_s)
    rec = open_recording(path, recording_id)
    if environment:
        log_environment(rec, model)
    log_robot(rec, model, frames)
    close_recording(rec)
    return Path(path)


def support_polygon(points_xy: npt.ArrayLike) -> np.ndarray:
    """Closed outline of the convex hull of ground points.

    Args:
        points_xy: (N, 2) points.

    Returns:
        (K, 2) the hull's vertices counter-clockwise with the first repeated at the end; for
        collinear points the segment between the two extremes, for one point that point, and
        (0, 2) for none.
    """
    pts = np.unique(np.asarray(points_xy, dtype=float).reshape(-1, 2), axis=0)
    if len(pts) <= 1:
        return pts
    try:
        hull = ConvexHull(pts)
    except QhullError:  # fewer than 3 points, or all on one line
        axis = pts[-1] - pts[0]
        s = (pts - pts[0]) @ axis
        return pts[[int(np.argmin(s)), int(np.argmax(s))]]
    loop = pts[hull.vertices]  # counter-clockwise for 2-d hulls
    return np.vstack([loop, loop[:1]])


def _log_text(rec: rr.RecordingStream, plan: Plan, i: int, previous: tuple[int, int]) -> None:
    prim, stance = int(plan.primitive_id[i]), int(plan.stance_id[i])
    if (prim, stance) == previous:
        return
    if prim < 0:
        name, detail = "start", ""
    else:
        p = plan.primitives[prim]
        name, detail = p.name, f" (cycle {p.cycle}, {p.state})"
    stance_name = plan.stance_names[stance] if 0 <= stance < len(plan.stance_names) else "-"
    if prim != previous[0]:
        rec.log("plan/primitive", rr.TextDocument(f"{name}{detail}"))
    rec.log(
        "plan/log",
        rr.TextLog(f"config {i}, t = {plan.t_s[i]:.2f} s: {name}{detail}, stance {stance_name}"),
    )


def _log_support(
    rec: rr.RecordingStream, plan: Plan, i: int, com_m: np.ndarray, scale_m_per_n: float
) -> None:
    s = int(plan.stance_id[i])
    st = plan.stances
    mask = np.zeros((len(LIMBS), MAX_CONTACTS), bool)
    if 0 <= s < np.shape(st.active)[0]:
        mask = np.asarray(st.active[s], bool)[:, None] & np.asarray(st.contact_mask[s], bool)
    points = np.asarray(st.point_world_m[s])[mask] if mask.any() else np.zeros((0, 3))
    colors = LIMB_RGB[np.nonzero(mask)[0]]
    forces = np.asarray(plan.forces_n[i]).reshape(*mask.shape, 3)[mask]
    rec.log("world/contacts", rr.Points3D(points, colors=colors, radii=CONTACT_RADIUS_M))
    rec.log(
        "world/forces", rr.Arrows3D(vectors=forces * scale_m_per_n, origins=points, colors=colors)
    )
    ground = np.array([com_m[0], com_m[1], 0.0])
    rec.log("world/com", rr.Points3D([com_m], colors=[COM_RGB], radii=0.02))
    rec.log("world/com_ground", rr.Points3D([ground], colors=[COM_RGB], radii=0.015))
    rec.log("world/com_drop", rr.LineStrips3D([[com_m, ground]], colors=[COM_RGB], radii=0.002))
    outline = support_polygon(points[:, :2])
    strip = np.hstack([outline, np.full((len(outline), 1), POLYGON_HEIGHT_M)])
    strips = [strip] if len(strip) >= 2 else []
    rec.log("world/support_polygon", rr.LineStrips3D(strips, colors=[COM_RGB], radii=0.004))


def _send_torques(rec: rr.RecordingStream, plan: Plan, frames: Frames) -> None:
    torques = np.asarray(plan.torques_nm)[frames.index]
    names = BODY_JOINTS if torques.shape[1] == len(BODY_JOINTS) else range(torques.shape[1])
    for j, name in enumerate(names):
        rec.send_columns(
            f"plan/torques/{rr.escape_entity_path_part(str(name))}",
            indexes=time_columns(frames),
            columns=rr.Scalars.columns(scalars=torques[:, j]),
        )


def _check_plan(plan: Plan, n: int) -> None:
    shapes = {
        "t_s": (n,),
        "stance_id": (n,),
        "primitive_id": (n,),
        "forces_n": (n, len(LIMBS) * MAX_CONTACTS, 3),
    }
    for name, shape in shapes.items():
        got = np.shape(getattr(plan, name))
        if got != shape:
            raise field_error(SpecError, f"plan.{name}.shape", got, f"{shape} (qpos has {n} rows)")


def record_plan(
    plan: Plan,
    model: mujoco.MjModel,
    path: Path | str,
    *,
    stride: int = 1,
    force_scale_m_per_n: float = FORCE_SCALE_M_PER_N,
    recording_id: str | None = None,
) -> Path:
    """Record a climbing plan: robot, ladder, contacts, forces, CoM, support polygon, text.

    Args:
        plan: The plan.
        model: The scene model the plan was made in (its ladder and variant).
        path: The ``.rrd`` file to write (parents created).
        stride: Record every ``stride``-th configuration (and the last, see
            :func:`frame_indices`).
        force_scale_m_per_n: Arrow length per newton of contact force.
        recording_id: Rerun's recording id (default: a new random one).

    Returns:
        ``path``.

    Raises:
        SpecError: ``stride`` is not a positive integer, or the plan's arrays do not fit
            ``model``.
    """
    qpos = np.asarray(plan.qpos)
    _check_plan(plan, qpos.shape[0])
    idx = frame_indices(qpos.shape[0], stride)
    frames = forward_frames(model, qpos[idx], np.asarray(plan.t_s)[idx], idx)
    rec = open_recording(path, recording_id)
    log_environment(rec, model)
    log_robot(rec, model, frames)
    _send_torques(rec, plan, frames)
    previous = (-2, -2)
    for f, i in enumerate(idx):
        rec.set_time(PLAN_TIMELINE, duration=float(frames.t_s[f]))
        rec.set_time(CONFIG_TIMELINE, sequence=int(i))
        _log_text(rec, plan, int(i), previous)
        previous = (int(plan.primitive_id[i]), int(plan.stance_id[i]))
        _log_support(rec, plan, int(i), frames.com_m[f], force_scale_m_per_n)
    rec.reset_time()
    close_recording(rec)
    return Path(path)
