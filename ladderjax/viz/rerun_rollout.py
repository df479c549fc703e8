"""Offline rerun recordings (``.rrd``) of physics rollouts (``ladderjax validate PLAN --rrd``).

Every recorded state of a :class:`ladderjax.physics.Rollout` is replayed through MuJoCo C's
``mj_forward`` in the rollout's own model (positions, velocities and the servo targets applied,
as :mod:`ladderjax.physics.metrics` does), which gives the poses, contacts and contact forces.

Entities (world frame, metres, z up):

- ``world/robot/<geom name>``: every robot geom, its shape static and its pose per record (see
  :mod:`ladderjax.viz.geoms`);
- ``world/env/<geom name>``: the floor and the ladder, static;
- ``world/contacts``: the robot-world contacts MuJoCo found at the record, at MuJoCo's contact
  point (midway between the two surfaces), coloured by limb (grey: the rest of the robot);
- ``world/forces``: the contact force *on the robot* (world frame), arrows from the contact
  points, scaled by ``force_scale_m_per_n`` (default :data:`FORCE_SCALE_M_PER_N`, 1 mm per N);
- ``world/targets/moving/{planned,actual,error}``: for each limb the current primitive moves
  onto a new hold, the hold's planned world points (the stance of the primitive's last
  configuration), the limb's matching robot points now (body-frame points through forward
  kinematics; what ``reach_error_m`` measures) and the segments between them;
- ``world/targets/support/{planned,actual}``: the same for the limbs that keep their hold
  (what ``slip_m`` measures), and for every loaded limb before the first and after the last
  primitive;
- ``rollout/primitive`` (text document, the current phase: ``settle``, the primitive's name or
  ``after the plan``), ``rollout/log`` (a line per change of phase, and where the state turned
  non-finite), ``rollout/outcome`` (static text, the measured outcome when one is given).

Records sit on two timelines: ``time_s`` (a duration, the simulated time) and ``record`` (the
index of the state in ``rollout.trajectory``). A rollout that diverged is drawn up to its last
finite state. Written to a file only; open it with ``rerun rollout.rrd``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import mujoco
import numpy as np
import rerun as rr

from ladderjax.feasibility.holds import LIMBS, Stance
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.physics.metrics import limb_bodies
from ladderjax.robot.names import ROOT_BODY
from ladderjax.viz.geoms import forward_frames, log_geom_shapes, send_geom_poses, subtree_geoms
from ladderjax.viz.rerun_plan import (
    CONTACT_RADIUS_M,
    FORCE_SCALE_M_PER_N,
    LIMB_RGB,
    ROBOT_ROOT,
    close_recording,
    frame_indices,
    log_environment,
    open_recording,
)

if TYPE_CHECKING:
    from ladderjax.physics.outcome import Outcome
    from ladderjax.physics.schedule import Schedule
    from ladderjax.physics.trajectory import Trajectory
    from ladderjax.physics.validate import Rollout
    from ladderjax.planner.plan import Plan

TIME_TIMELINE = "time_s"
RECORD_TIMELINE = "record"
OTHER_RGB = np.array([150, 150, 150], np.uint8)  # contacts of robot parts that are no limb
ACTUAL_RGB = (30, 30, 30)
TARGET_RADIUS_M = 0.018
ACTUAL_RADIUS_M = 0.008
# Phase codes beside the primitive windows 0..K-1 (see phases()).
SETTLE = -1


class Contacts(NamedTuple):
    """The robot-world contacts of one state (C contacts).

    Attributes:
        point_m: (C, 3) MuJoCo's contact points, world.
        force_n: (C, 3) contact force on the robot, world frame, N.
        robot_geom: (C,) the robot geom of each contact; ``world_geom`` the floor or ladder geom.
    """

    point_m: np.ndarray
    force_n: np.ndarray
    robot_geom: np.ndarray
    world_geom: np.ndarray


class Phase(NamedTuple):
    """What the plan asks for during one phase of the rollout.

    Attributes:
        label: Text shown: ``settle``, ``<name> (cycle c): moving <limbs>``, ``after the plan``.
        stance: Index into ``plan.stances`` of the stance whose holds are the targets.
        moving: Limbs (``LIMBS`` indices) moving onto a new hold; ``support`` those keeping
            theirs.
    """

    label: str
    stance: int
    moving: tuple[int, ...]
    support: tuple[int, ...]


def finite_records(trajectory: Trajectory) -> int:
    """Number of leading records whose positions, velocities and servo targets are all finite
    (a diverged rollout stays non-finite from its first bad record on)."""
    states = (trajectory.qpos, trajectory.qvel, trajectory.ctrl)
    ok = np.all([np.isfinite(a).all(axis=1) for a in states], axis=0)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else len(trajectory.t_s)


def replay_record(
    model: mujoco.MjModel, data: mujoco.MjData, trajectory: Trajectory, i: int
) -> None:
    """Set record ``i``'s qpos, qvel and ctrl into ``data`` and run ``mj_forward``."""
    data.qpos[:] = trajectory.qpos[i]
    data.qvel[:] = trajectory.qvel[i]
    data.ctrl[:] = trajectory.ctrl[i]
    mujoco.mj_forward(model, data)


def robot_body_mask(model: mujoco.MjModel, root_body: str = ROOT_BODY) -> np.ndarray:
    """(nbody,) bool: the body is ``root_body`` or one of its descendants (the robot)."""
    mask = np.zeros(model.nbody, dtype=bool)
    mask[sorted(subtree_bodies(model, model.body(root_body).id))] = True
    return mask


def robot_contacts(model: mujoco.MjModel, data: mujoco.MjData, robot: np.ndarray) -> Contacts:
    """The contacts between a robot geom and a world geom in ``data`` (after ``mj_forward``).

    Args:
        model: The model.
        data: Its data after ``mj_forward``.
        robot: (nbody,) bool, the robot's bodies (:func:`robot_body_mask`).

    Returns:
        The contacts; the force is ``mj_contactForce``'s (contact frame, normal from geom 1 to
        geom 2: the force on geom 2) rotated to the world frame and signed onto the robot.
    """
    points, forces, rgeoms, wgeoms = [], [], [], []
    wrench = np.zeros(6)
    for c in range(data.ncon):
        con = data.contact[c]
        g1, g2 = int(con.geom[0]), int(con.geom[1])
        on1, on2 = robot[model.geom_bodyid[g1]], robot[model.geom_bodyid[g2]]
        if on1 == on2:
            continue
        mujoco.mj_contactForce(model, data, c, wrench)
        sign = 1.0 if on2 else -1.0
        forces.append(sign * con.frame.reshape(3, 3).T @ wrench[:3])
        points.append(np.array(con.pos))
        rgeoms.append(g2 if on2 else g1)
        wgeoms.append(g1 if on2 else g2)
    return Contacts(
        point_m=np.reshape(points, (-1, 3)),
        force_n=np.reshape(forces, (-1, 3)),
        robot_geom=np.array(rgeoms, dtype=int),
        world_geom=np.array(wgeoms, dtype=int),
    )


def phases(schedule: Schedule, t_s: np.ndarray) -> np.ndarray:
    """(F,) phase of each time: ``SETTLE`` (-1) before the first primitive window, ``k`` in
    window ``k`` (``start < t <= end``, the first window from its start), ``K`` after the last.

    Args:
        schedule: The rollout's schedule (its primitive windows, s).
        t_s: (F,) simulated times.
    """
    t = np.asarray(t_s, dtype=float)
    start, end = schedule.primitive_start_s, schedule.primitive_end_s
    if len(end) == 0:
        return np.full(t.shape, SETTLE)
    phase = np.searchsorted(np.asarray(end) + 1e-9, t, side="left")
    return np.where(t < start[0] - 1e-9, SETTLE, phase)


def _loaded(st: Stance, sid: int) -> list[int]:
    """Limbs whose hold at stance ``sid`` is active with at least one contact."""
    return [
        limb
        for limb in range(len(LIMBS))
        if bool(st.active[sid, limb]) and bool(np.any(st.contact_mask[sid, limb]))
    ]


def window_phase(plan: Plan, primitive: int) -> Phase:
    """The targets of primitive ``primitive``'s window: the stance of its last configuration;
    a loaded limb of it moves unless it held the same points before the primitive (the split
    of :func:`ladderjax.physics.metrics.outcome`)."""
    st = plan.stances
    idx = np.flatnonzero(np.asarray(plan.primitive_id) == primitive)
    before, dest = int(plan.stance_id[max(idx[0] - 1, 0)]), int(plan.stance_id[idx[-1]])
    moving, support = [], []
    for limb in _loaded(st, dest):
        same = limb in _loaded(st, before) and np.allclose(
            st.point_world_m[before, limb], st.point_world_m[dest, limb], atol=1e-6
        )
        (support if same else moving).append(limb)
    p = plan.primitives[primitive]
    label = f"{p.name} (cycle {p.cycle}): moving {', '.join(LIMBS[m] for m in moving) or '-'}"
    return Phase(label, dest, tuple(moving), tuple(support))


def plan_phases(plan: Plan, n_windows: int) -> dict[int, Phase]:
    """Phase code (see :func:`phases`) -> its targets, for a schedule of ``n_windows`` windows
    (window ``k`` is the ``k``-th primitive id of the plan, ascending, as in the schedule)."""
    prim = np.asarray(plan.primitive_id)
    ids = np.unique(prim[prim >= 0])[:n_windows]
    first, last = int(plan.stance_id[0]), int(plan.stance_id[-1])
    out = {SETTLE: Phase("settle", first, (), tuple(_loaded(plan.stances, first)))}
    out |= {k: window_phase(plan, int(p)) for k, p in enumerate(ids)}
    out[len(ids)] = Phase("after the plan", last, (), tuple(_loaded(plan.stances, last)))
    return out


def hold_points(
    data: mujoco.MjData, st: Stance, sid: int, limbs: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Planned and actual hold points of ``limbs`` at stance ``sid``.

    Args:
        data: Data after forward kinematics (its ``xpos``, ``xmat``).
        st: The plan's stances; ``sid`` the stance.
        limbs: Limbs (``LIMBS`` indices).

    Returns:
        ``planned`` (N, 3) the holds' world points, ``actual`` (N, 3) the matching robot points
        (body frame -> world), ``limb`` (N,) the limb of each; over the contacts of the limbs.
    """
    planned, actual, which = [], [], []
    for limb in limbs:
        mask = np.asarray(st.contact_mask[sid, limb], bool)
        body = int(st.body_id[sid, limb])
        rot = data.xmat[body].reshape(3, 3)
        planned.append(np.asarray(st.point_world_m[sid, limb])[mask])
        actual.append(data.xpos[body] + np.asarray(st.point_local_m[sid, limb])[mask] @ rot.T)
        which.append(np.full(int(mask.sum()), limb))
    if not planned:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int)
    return np.concatenate(planned), np.concatenate(actual), np.concatenate(which)


def _log_contacts(
    rec: rr.RecordingStream, contacts: Contacts, limb_of_geom: np.ndarray, scale_m_per_n: float
) -> None:
    limb = limb_of_geom[contacts.robot_geom]
    colors = np.where(limb[:, None] >= 0, LIMB_RGB[np.maximum(limb, 0)], OTHER_RGB)
    rec.log("world/contacts", rr.Points3D(contacts.point_m, colors=colors, radii=CONTACT_RADIUS_M))
    rec.log(
        "world/forces",
        rr.Arrows3D(
            vectors=contacts.force_n * scale_m_per_n, origins=contacts.point_m, colors=colors
        ),
    )


def _log_targets(rec: rr.RecordingStream, data: mujoco.MjData, st: Stance, phase: Phase) -> None:
    for group, limbs in (("moving", phase.moving), ("support", phase.support)):
        planned, actual, limb = hold_points(data, st, phase.stance, limbs)
        colors = LIMB_RGB[limb]
        root = f"world/targets/{group}"
        rec.log(f"{root}/planned", rr.Points3D(planned, colors=colors, radii=TARGET_RADIUS_M))
        rec.log(f"{root}/actual", rr.Points3D(actual, colors=ACTUAL_RGB, radii=ACTUAL_RADIUS_M))
        if group == "moving":
            segments = np.stack([planned, actual], axis=1)
            rec.log(f"{root}/error", rr.LineStrips3D(segments, colors=colors, radii=0.003))


def _set_time(rec: rr.RecordingStream, trajectory: Trajectory, i: int) -> None:
    rec.set_time(TIME_TIMELINE, duration=float(trajectory.t_s[i]))
    rec.set_time(RECORD_TIMELINE, sequence=int(i))


def _log_robot(
    rec: rr.RecordingStream, model: mujoco.MjModel, trajectory: Trajectory, idx: np.ndarray
) -> None:
    """The robot's geoms: shapes once, poses at records ``idx`` (forward kinematics)."""
    geoms = subtree_geoms(model, ROOT_BODY)
    paths = log_geom_shapes(rec, model, geoms, ROBOT_ROOT)
    if not len(idx):
        return
    frames = forward_frames(model, trajectory.qpos[idx], trajectory.t_s[idx], idx)
    indexes = [
        rr.TimeColumn(TIME_TIMELINE, duration=frames.t_s),
        rr.TimeColumn(RECORD_TIMELINE, sequence=frames.index),
    ]
    send_geom_poses(rec, paths, geoms, frames.geom_xpos_m, frames.geom_xmat, indexes)


def outcome_text(outcome: Outcome) -> str:
    """A markdown summary of a measured outcome: verdict, then one line per primitive."""
    verdict = "completed" if outcome.success else f"failed: {outcome.reason}"
    lines = [
        f"**{outcome.variant}** ({outcome.backend}, {outcome.simulated_s:.2f} s simulated): "
        f"{outcome.primitives_completed}/{outcome.n_primitives} primitives completed; {verdict}",
        "",
    ]
    for p in outcome.primitives:
        reach = ", ".join(f"{k} {v * 100:.1f} cm" for k, v in p.reach_error_m.items())
        state = "ok" if p.completed else p.reason
        lines.append(f"- {p.name} (cycle {p.cycle}, {p.start_s:.2f}-{p.end_s:.2f} s): {state}")
        if reach:
            lines.append(f"  reach error {reach}")
    return "\n".join(lines)


def record_rollout(
    rollout: Rollout,
    path: Path | str,
    *,
    stride: int = 1,
    targets: bool = True,
    outcome: Outcome | None = None,
    force_scale_m_per_n: float = FORCE_SCALE_M_PER_N,
    recording_id: str | None = None,
) -> Path:
    """Record a physics rollout: robot, ladder, contacts, forces, planned vs actual holds, text.

    Args:
        rollout: The rollout (:func:`ladderjax.physics.rollout_plans`); its ``model`` is
            replayed, its ``plan`` and ``schedule`` give the targets and the phases.
        path: The ``.rrd`` file to write (parents created).
        stride: Record every ``stride``-th state (and the last finite one, see
            :func:`ladderjax.viz.frame_indices`).
        targets: Draw the plan's hold points and the limbs' actual points.
        outcome: The rollout's measured outcome, logged as static text.
        force_scale_m_per_n: Arrow length per newton of contact force.
        recording_id: Rerun's recording id (default: a new random one).

    Returns:
        ``path``.

    Raises:
        SpecError: ``stride`` is not a positive integer.
    """
    model, traj, plan = rollout.model, rollout.trajectory, rollout.plan
    n_ok = finite_records(traj)
    idx = frame_indices(n_ok, stride)
    rec = open_recording(path, recording_id)
    log_environment(rec, model)
    _log_robot(rec, model, traj, idx)
    if outcome is not None:
        rec.log("rollout/outcome", rr.TextDocument(outcome_text(outcome)), static=True)
    codes = phases(rollout.schedule, traj.t_s[idx])
    table = plan_phases(plan, len(rollout.schedule.primitive_end_s))
    robot = robot_body_mask(model)
    limb_of_geom = limb_bodies(model)[model.geom_bodyid]
    data = mujoco.MjData(model)
    previous = None
    for i, code in zip(idx, codes, strict=True):
        _set_time(rec, traj, int(i))
        replay_record(model, data, traj, int(i))
        _log_contacts(rec, robot_contacts(model, data, robot), limb_of_geom, force_scale_m_per_n)
        phase = table[int(code)]
        if targets:
            _log_targets(rec, data, plan.stances, phase)
        if code != previous:
            rec.log("rollout/primitive", rr.TextDocument(phase.label))
            rec.log("rollout/log", rr.TextLog(f"t = {traj.t_s[i]:.2f} s: {phase.label}"))
            previous = code
    if n_ok < len(traj.t_s):
        _set_time(rec, traj, n_ok)
        msg = f"t = {traj.t_s[n_ok]:.2f} s: the state turned non-finite (not drawn from here)"
        rec.log("rollout/log", rr.TextLog(msg, level=rr.TextLogLevel.ERROR))
    rec.reset_time()
    close_recording(rec)
    return Path(path)
