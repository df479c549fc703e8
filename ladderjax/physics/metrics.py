"""Outcome metrics of a recorded rollout, computed the same way for every backend.

Each record is replayed through the C engine's ``mj_forward`` (positions, velocities and the
applied servo targets), which gives its contacts, contact forces and actuator forces; the
primitive windows and planned holds come from the plan and its :class:`.schedule.Schedule`.
Peaks are over the records (every ``record_every`` steps), so a spike between two records is
not seen.

Limb bodies: a hand is the subtree of its wrist-pitch body (housing, palm, fingers), a foot
the subtree of its ankle-roll body (ankle housing, sole). A contact of a limb with the world
geom its hold names (in the stance of the current segment, at either end) is planned; every
other robot-world contact with at least ``thresholds.contact_force_n`` is unplanned.

The same records give the :class:`.failure.FailureTrace` (:func:`failure_trace`) from which
:func:`.failure.first_failure` names the first failure (``Outcome.failure``): besides the
outcome's own measures, the torso's pitch and displacement from its plan relative to the ladder
(the ladder plane's normal, toward the robot's side) and the lower legs' contacts with the
ladder and the net force the ladder puts on them along that normal (a lower leg is the subtree
of the knee-pitch body without the foot: the shin's bands and the ankle-pitch housing; the
ladder is its body's rungs and stringers).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from ladderjax.feasibility.holds import LIMBS, NO_GEOM, Stance, limb_side
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.build import ladder_names
from ladderjax.physics.failure import (
    COMPLETED,
    OTHER,
    FailureMode,
    FailureThresholds,
    FailureTrace,
    WindowTrace,
    first_failure,
)
from ladderjax.physics.model import ladder_from_dict
from ladderjax.physics.outcome import Outcome, PrimitiveOutcome, UnplannedContact
from ladderjax.physics.schedule import Schedule, interpolate
from ladderjax.physics.settings import PhysicsSettings, Thresholds
from ladderjax.physics.trajectory import Trajectory
from ladderjax.planner.plan import Plan
from ladderjax.robot.names import BODY_JOINTS, ROOT_BODY, ROOT_JOINT, SHIN_BODY, SIDES, WRIST_BODY

_ANKLE_ROLL_BODY = {"R": "Body_RAR", "L": "Body_LAR"}
log = logging.getLogger(__name__)


def exceeds(value: float, limit: float) -> bool:
    """``value`` is over ``limit`` or not a number: a NaN measurement fails every threshold
    (``nan > limit`` is False, which once let a NaN reach error pass as a hold made)."""
    return not value <= limit


def non_finite_field(plan: Plan) -> str | None:
    """The first float array of ``plan`` (``qpos`` ... ``stances.rung_diameter_m``) holding a
    NaN or an infinity, or ``None``: such a plan never validates as completed."""
    arrays = {
        "qpos": plan.qpos,
        "t_s": plan.t_s,
        "forces_n": plan.forces_n,
        "torques_nm": plan.torques_nm,
        **{f"stances.{k}": v for k, v in plan.stances._asdict().items()},
    }
    for name, value in arrays.items():
        a = np.asarray(value)
        if a.dtype.kind in "fc" and not np.isfinite(a).all():
            return name
    return None


def limb_bodies(model: mujoco.MjModel) -> np.ndarray:
    """(nbody,) limb index (``LIMBS`` order) of every body, -1 for the rest of the robot and the
    world."""
    out = np.full(model.nbody, -1, dtype=np.int32)
    for i, limb in enumerate(LIMBS):
        side = limb_side(limb)
        root = WRIST_BODY[side] if limb.endswith("hand") else _ANKLE_ROLL_BODY[side]
        out[sorted(subtree_bodies(model, model.body(root).id))] = i
    return out


@dataclass(frozen=True)
class _Frames:
    """Per-record quantities (F records) replayed through mj_forward."""

    finite: np.ndarray  # (F,) bool: state and servo targets finite, speeds under the limit
    ctrl_ok: np.ndarray  # (F,) bool: servo targets finite
    points_m: np.ndarray  # (F, S, 4, K, 3) world positions of every stance's robot points
    torso_drop_m: np.ndarray  # (F,)
    torso_tilt_deg: np.ndarray  # (F,)
    limb_force_n: np.ndarray  # (F, 5): norm of the net contact force on 4 limbs + the rest
    torque_nm: np.ndarray  # (F, nu)
    unplanned: list[list[tuple[int, int, float]]]  # per record: (robot geom, world geom, N)
    pitch_back_deg: np.ndarray  # (F,) torso pitch from plan, + away from the ladder
    away_m: np.ndarray  # (F,) torso displacement from plan along the ladder's outward normal
    leg_push_n: np.ndarray  # (F,) net ladder force on the lower legs along that normal


def _planned_root(schedule: Schedule, root_adr: int, t_s: np.ndarray) -> np.ndarray:
    """(F, 7) planned root position and (normalized) quaternion at the record times."""
    root = interpolate(schedule.t_knot_s, schedule.q_knot[:, root_adr : root_adr + 7], t_s)
    root[:, 3:] /= np.linalg.norm(root[:, 3:], axis=1, keepdims=True)
    return root


def _intended(plan: Plan, schedule: Schedule, t_s: float) -> set[tuple[int, int]]:
    """(limb, world geom) pairs the stances around time ``t_s`` intend."""
    k = len(schedule.t_knot_s)
    j = int(np.clip(np.searchsorted(schedule.t_knot_s, t_s, side="right") - 1, 0, k - 2))
    out = set()
    for cfg in (schedule.config_knot[j], schedule.config_knot[j + 1]):
        sid = int(plan.stance_id[cfg])
        for limb in range(len(LIMBS)):
            geom = int(plan.stances.env_geom[sid, limb])
            if bool(plan.stances.active[sid, limb]) and geom != NO_GEOM:
                out.add((limb, geom))
    return out


def _away_normal(plan: Plan) -> np.ndarray:
    """(3,) unit normal of the ladder plane pointing to the robot's side: ``(-sin a, 0, cos a)``
    for incline ``a`` (the stringers rise along ``(cos a, 0, sin a)`` from the robot's +x)."""
    a = ladder_from_dict(plan.ladder).incline_rad
    return np.array([-np.sin(a), 0.0, np.cos(a)])


def _pitch_deg(up: np.ndarray, away: np.ndarray) -> float:
    """Angle of ``up`` from vertical in the plane of ``away``'s horizontal direction, positive
    leaning that way."""
    h = np.array([away[0], away[1], 0.0])
    h /= np.linalg.norm(h)
    return float(np.degrees(np.arctan2(up @ h, up[2])))


def _lower_legs_and_ladder(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """(nbody,) bool: the lower legs' bodies (knee-pitch subtrees without the feet), and the
    ladder's (none in a model without one)."""
    limb_of = limb_bodies(model)
    leg = np.zeros(model.nbody, dtype=bool)
    for side in SIDES:
        leg[sorted(subtree_bodies(model, model.body(SHIN_BODY[side]).id))] = True
    leg &= limb_of < 0
    ladder = np.zeros(model.nbody, dtype=bool)
    try:
        root = model.body(ladder_names(0).body).id
    except KeyError:
        return leg, ladder
    ladder[sorted(subtree_bodies(model, root))] = True
    return leg, ladder


def _replay(
    model: mujoco.MjModel, plan: Plan, schedule: Schedule, traj: Trajectory, th: Thresholds
) -> _Frames:
    data = mujoco.MjData(model)
    n = len(traj.t_s)
    st: Stance = plan.stances
    n_stances = st.body_id.shape[0]
    limb_of = limb_bodies(model)
    robot = np.zeros(model.nbody, dtype=bool)
    robot[sorted(subtree_bodies(model, model.body(ROOT_BODY).id))] = True
    torso = model.body(ROOT_BODY).id
    root_adr = int(model.joint(ROOT_JOINT).qposadr[0])
    planned = _planned_root(schedule, root_adr, traj.t_s)
    finite = np.isfinite(traj.qpos).all(axis=1) & np.isfinite(traj.qvel).all(axis=1)
    finite &= np.abs(np.nan_to_num(traj.qvel, nan=np.inf)).max(axis=1) <= th.max_qvel
    ctrl_ok = np.asarray(np.isfinite(traj.ctrl).all(axis=1))
    finite &= ctrl_ok
    points = np.full((n, n_stances, 4, st.point_local_m.shape[-2], 3), np.nan)
    drop = np.full(n, np.nan)
    tilt = np.full(n, np.nan)
    force = np.zeros((n, len(LIMBS) + 1))
    torque = np.zeros((n, model.nu))
    unplanned: list[list[tuple[int, int, float]]] = [[] for _ in range(n)]
    normal = _away_normal(plan)
    pitch_back = np.full(n, np.nan)
    away = np.full(n, np.nan)
    leg_push = np.zeros(n)
    leg, ladder = _lower_legs_and_ladder(model)
    wrench = np.zeros(6)
    for f in range(n):
        if not finite[f]:
            continue
        data.qpos[:] = traj.qpos[f]
        data.qvel[:] = traj.qvel[f]
        data.ctrl[:] = traj.ctrl[f]
        mujoco.mj_forward(model, data)
        rot = data.xmat[st.body_id].reshape(n_stances, 4, 3, 3)
        points[f] = data.xpos[st.body_id][:, :, None, :] + np.einsum(
            "slij,slkj->slki", rot, st.point_local_m
        )
        drop[f] = planned[f, 2] - data.xpos[torso, 2]
        up = data.xmat[torso].reshape(3, 3)[:, 2]
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, planned[f, 3:])
        planned_up = mat.reshape(3, 3)[:, 2]
        tilt[f] = np.degrees(np.arccos(np.clip(up @ planned_up, -1.0, 1.0)))
        pitch_back[f] = _pitch_deg(up, normal) - _pitch_deg(planned_up, normal)
        away[f] = float((data.xpos[torso] - planned[f, :3]) @ normal)
        torque[f] = data.actuator_force
        intended = None
        net = np.zeros((len(LIMBS) + 1, 3))
        for c in range(data.ncon):
            con = data.contact[c]
            g1, g2 = int(con.geom[0]), int(con.geom[1])
            b1, b2 = model.geom_bodyid[g1], model.geom_bodyid[g2]
            if robot[b1] == robot[b2]:
                continue
            rg, wg = (g1, g2) if robot[b1] else (g2, g1)
            mujoco.mj_contactForce(model, data, c, wrench)
            fn = float(wrench[0])
            limb = int(limb_of[model.geom_bodyid[rg]])
            # Force on the robot, world frame (the contact frame's rows are its axes; its normal
            # points from geom 1 to geom 2).
            sign = 1.0 if rg == g2 else -1.0
            on_robot = sign * con.frame.reshape(3, 3).T @ wrench[:3]
            net[limb if limb >= 0 else len(LIMBS)] += on_robot
            if leg[model.geom_bodyid[rg]] and ladder[model.geom_bodyid[wg]]:
                leg_push[f] += float(on_robot @ normal)
            if fn < th.contact_force_n:
                continue
            if intended is None:
                intended = _intended(plan, schedule, float(traj.t_s[f]))
            if limb < 0 or (limb, wg) not in intended:
                unplanned[f].append((rg, wg, fn))
        force[f] = np.linalg.norm(net, axis=1)
    return _Frames(
        finite, ctrl_ok, points, drop, tilt, force, torque, unplanned, pitch_back, away, leg_push
    )


def _merge_unplanned(
    model: mujoco.MjModel, frames: _Frames, t_s: np.ndarray, sel: np.ndarray
) -> tuple[UnplannedContact, ...]:
    seen: dict[tuple[int, int], tuple[float, float]] = {}
    for f in np.flatnonzero(sel):
        for rg, wg, fn in frames.unplanned[f]:
            first, peak = seen.get((rg, wg), (float(t_s[f]), 0.0))
            seen[(rg, wg)] = (first, max(peak, fn))
    return tuple(
        UnplannedContact(model.geom(rg).name, model.geom(wg).name, first, peak)
        for (rg, wg), (first, peak) in sorted(seen.items(), key=lambda kv: kv[1][0])
    )


def _loaded(st: Stance, sid: int, limb: int) -> bool:
    return bool(st.active[sid, limb]) and bool(np.any(st.contact_mask[sid, limb]))


def _point_err(frames: _Frames, st: Stance, f: int, sid: int, limb: int) -> float:
    mask = st.contact_mask[sid, limb]
    err = np.linalg.norm(frames.points_m[f, sid, limb] - st.point_world_m[sid, limb], axis=-1)
    return float(np.max(err[mask]))


def _limbs(plan: Plan, p: int) -> tuple[int, list[int], list[int]]:
    """Primitive ``p``'s destination stance, its moving limbs and its holding limbs."""
    st = plan.stances
    idx = np.flatnonzero(np.asarray(plan.primitive_id) == p)
    before, dest = int(plan.stance_id[idx[0] - 1]), int(plan.stance_id[idx[-1]])
    moving, support = [], []
    for limb in range(len(LIMBS)):
        if not _loaded(st, dest, limb):
            continue
        same = _loaded(st, before, limb) and np.allclose(
            st.point_world_m[before, limb], st.point_world_m[dest, limb], atol=1e-6
        )
        (support if same else moving).append(limb)
    return dest, moving, support


def _window(schedule: Schedule, t: np.ndarray, p: int) -> tuple[float, float, np.ndarray]:
    """Primitive ``p``'s window: start, end and its records (mask)."""
    start, end = float(schedule.primitive_start_s[p]), float(schedule.primitive_end_s[p])
    return start, end, (t >= start - 1e-9) & (t <= end + 1e-9)


def _slip_series(frames: _Frames, st: Stance, sel: np.ndarray, dest: int, limb: int) -> np.ndarray:
    """(F,) largest displacement of the limb's contact points from the window's first record
    (NaN outside the window, and where a record is not finite)."""
    out = np.full(len(sel), np.nan)
    if not sel.any():
        return out
    f_start = int(np.flatnonzero(sel)[0])
    mask = st.contact_mask[dest, limb]
    disp = frames.points_m[sel, dest, limb] - frames.points_m[f_start, dest, limb]
    out[sel] = np.linalg.norm(disp, axis=-1)[:, mask].max(axis=1)
    return out


def _primitive(
    model: mujoco.MjModel,
    plan: Plan,
    schedule: Schedule,
    traj: Trajectory,
    frames: _Frames,
    p: int,
    th: Thresholds,
) -> PrimitiveOutcome:
    status = plan.primitives[p]
    t = traj.t_s
    start, end, sel = _window(schedule, t, p)
    st = plan.stances
    dest, moving, support = _limbs(plan, p)
    base = PrimitiveOutcome(status.name, status.cycle, False, "", start, end)
    if end > t[-1] + 1e-9:
        return replace(base, reason="beyond the simulated horizon")
    if not frames.finite[sel].all():
        bad = float(t[sel][~frames.finite[sel]][0])
        return replace(base, reason=f"diverged at {bad:.3f} s")
    f_end = int(np.flatnonzero(sel)[-1])
    reach = {LIMBS[limb]: _point_err(frames, st, f_end, dest, limb) for limb in moving}
    slip = {
        LIMBS[limb]: float(np.max(_slip_series(frames, st, sel, dest, limb)[sel]))
        for limb in support
    }
    drop = float(np.max(frames.torso_drop_m[sel]))
    tilt = float(np.max(frames.torso_tilt_deg[sel]))
    unplanned = _merge_unplanned(model, frames, t, sel)
    reasons = []
    if exceeds(drop, th.fall_drop_m) or exceeds(tilt, th.fall_tilt_deg):
        reasons.append(f"fell (torso {drop:.3f} m low, tilted {tilt:.1f} deg)")
    reasons += [
        f"{limb} missed its hold by {e:.3f} m (> {th.reach_m} m)"
        for limb, e in reach.items()
        if exceeds(e, th.reach_m)
    ]
    reasons += [
        f"{limb} slipped {s:.3f} m (> {th.slip_m} m)"
        for limb, s in slip.items()
        if exceeds(s, th.slip_m)
    ]
    reasons += [
        f"unplanned contact {u.robot_geom} / {u.world_geom} ({u.peak_force_n:.0f} N)"
        for u in unplanned
        if exceeds(u.peak_force_n, th.unplanned_force_n)
    ]
    return PrimitiveOutcome(
        name=status.name,
        cycle=status.cycle,
        completed=not reasons,
        reason="; ".join(reasons),
        start_s=start,
        end_s=end,
        reach_error_m=reach,
        slip_m=slip,
        torso_drop_m=drop,
        torso_tilt_deg=tilt,
        unplanned=unplanned,
    )


def _trace(
    model: mujoco.MjModel, plan: Plan, schedule: Schedule, traj: Trajectory, frames: _Frames
) -> FailureTrace:
    t = traj.t_s
    n = len(t)
    leg, ladder = _lower_legs_and_ladder(model)
    body = model.geom_bodyid
    leg_n, other_n = np.zeros(n), np.zeros(n)
    leg_pair, other_pair = [""] * n, [""] * n
    for f, contacts in enumerate(frames.unplanned):
        for rg, wg, fn in contacts:
            on_ladder = bool(leg[body[rg]] and ladder[body[wg]])
            force, pairs = (leg_n, leg_pair) if on_ladder else (other_n, other_pair)
            if fn > force[f]:
                force[f] = fn
                pairs[f] = f"{model.geom(rg).name} / {model.geom(wg).name}"
    st = plan.stances
    windows = []
    for p in range(len(schedule.primitive_end_s)):
        status = plan.primitives[p]
        start, end, sel = _window(schedule, t, p)
        dest, moving, support = _limbs(plan, p)
        measured = end <= t[-1] + 1e-9 and bool(sel.any())
        f_end = int(np.flatnonzero(sel)[-1]) if measured else 0
        reach = {
            LIMBS[limb]: _point_err(frames, st, f_end, dest, limb) if measured else float("nan")
            for limb in moving
        }
        slip = {LIMBS[limb]: _slip_series(frames, st, sel, dest, limb) for limb in support}
        windows.append(WindowTrace(status.name, status.cycle, start, end, slip, reach))
    corrupt = non_finite_field(plan)
    return FailureTrace(
        t_s=t,
        finite=frames.finite,
        torso_drop_m=frames.torso_drop_m,
        torso_tilt_deg=frames.torso_tilt_deg,
        pitch_back_deg=frames.pitch_back_deg,
        away_m=frames.away_m,
        lower_leg_force_n=leg_n,
        lower_leg_push_n=frames.leg_push_n,
        lower_leg_pair=tuple(leg_pair),
        other_unplanned_n=other_n,
        other_unplanned_pair=tuple(other_pair),
        windows=tuple(windows),
        duration_s=float(schedule.duration_s),
        plan_fault="" if corrupt is None else f"the plan holds a non-finite value in {corrupt}",
    )


def failure_trace(
    model: mujoco.MjModel,
    plan: Plan,
    schedule: Schedule,
    traj: Trajectory,
    settings: PhysicsSettings,
) -> FailureTrace:
    """What one recorded rollout measured, record by record, for
    :func:`.failure.first_failure` (arguments as :func:`outcome`)."""
    frames = _replay(model, plan, schedule, traj, settings.thresholds)
    return _trace(model, plan, schedule, traj, frames)


def outcome(
    model: mujoco.MjModel,
    plan: Plan,
    schedule: Schedule,
    traj: Trajectory,
    settings: PhysicsSettings,
    backend: str,
    variant: str,
    failure_thresholds: FailureThresholds | None = None,
) -> Outcome:
    """The outcome of one recorded rollout (module docstring).

    Args:
        model: The validation model the rollout ran in (C engine copy).
        plan: The plan; ``schedule`` its schedule in ``model``.
        traj: The recorded rollout.
        settings: Physics settings (thresholds).
        backend: Backend name, for the record; ``variant`` the variant's name.
        failure_thresholds: The failure modes' onset thresholds (default:
            ``FailureThresholds()``).

    Returns:
        The outcome.
    """
    th = settings.thresholds
    frames = _replay(model, plan, schedule, traj, th)
    t = traj.t_s
    prims = tuple(
        _primitive(model, plan, schedule, traj, frames, p, th)
        for p in range(len(schedule.primitive_end_s))
    )
    corrupt = non_finite_field(plan)
    if corrupt is not None:
        # Nothing of a corrupt plan counts as done, whatever the rollout made of it.
        corrupt = f"the plan holds a non-finite value in {corrupt}"
        prims = tuple(replace(po, completed=False, reason=po.reason or corrupt) for po in prims)
    completed = 0
    for po in prims:
        if not po.completed:
            break
        completed += 1
    diverged = not bool(frames.finite.all())
    diverged_at = float(t[~frames.finite][0]) if diverged else None
    drop = float(np.nanmax(frames.torso_drop_m)) if frames.finite.any() else float("nan")
    tilt = float(np.nanmax(frames.torso_tilt_deg)) if frames.finite.any() else float("nan")
    # No finite record at all is divergence, not a fall.
    fell = bool(frames.finite.any()) and (
        exceeds(drop, th.fall_drop_m) or exceeds(tilt, th.fall_tilt_deg)
    )
    body_acts = [model.actuator(n).id for n in BODY_JOINTS]
    limits = model.actuator_forcerange[body_acts, 1]
    peak_torque = np.abs(frames.torque_nm).max(axis=0)
    truncated = schedule.duration_s > t[-1] + 1e-9
    reason = ""
    bad_ctrl_s = float(t[~frames.ctrl_ok][0]) if not frames.ctrl_ok.all() else None
    if bad_ctrl_s is not None and (diverged_at is None or bad_ctrl_s <= diverged_at):
        reason = f"non-finite servo targets (a corrupt plan configuration) from {bad_ctrl_s:.3f} s"
    elif diverged:
        reason = f"diverged: non-finite or too fast state at {diverged_at:.3f} s"
    elif completed < len(prims):
        bad = prims[completed]
        reason = f"{bad.name}[{bad.cycle}]: {bad.reason}"
    elif truncated:
        reason = f"simulated {t[-1]:.3f} s of the plan's {schedule.duration_s:.3f} s"
    elif fell:
        reason = f"fell (torso {drop:.3f} m low, tilted {tilt:.1f} deg)"
    if corrupt is not None:
        reason = reason or corrupt
    failure = first_failure(_trace(model, plan, schedule, traj, frames), th, failure_thresholds)
    if reason and failure.mode == COMPLETED:  # not expected: the same criteria (failure.py)
        log.warning("failure modes missed a failure: %s", reason)
        failure = FailureMode(OTHER, detail=reason)
    elif not reason and failure.mode != COMPLETED:
        log.warning("failure modes named a success %s: %s", failure.mode, failure.detail)
        failure = FailureMode(COMPLETED)
    return Outcome(
        success=not reason,
        reason=reason,
        primitives_completed=completed,
        n_primitives=len(prims),
        primitives=prims,
        diverged=diverged,
        diverged_at_s=diverged_at,
        fell=fell,
        torso_drop_m=drop,
        torso_tilt_deg=tilt,
        unplanned=_merge_unplanned(model, frames, t, frames.finite),
        peak_contact_force_n={
            name: float(v)
            for name, v in zip((*LIMBS, "other"), frames.limb_force_n.max(axis=0), strict=True)
        },
        peak_joint_torque_nm={
            model.actuator(a).name: float(peak_torque[a]) for a in range(model.nu)
        },
        peak_torque_fraction=float(np.max(peak_torque[body_acts] / limits)),
        simulated_s=float(t[-1]),
        n_steps=traj.n_steps,
        wall_s=traj.wall_s,
        backend=backend,
        variant=variant,
        failure=failure,
    )
