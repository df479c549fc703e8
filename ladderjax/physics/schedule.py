"""From a plan to servo targets over time: retiming, finger commands, knots.

A plan is a sequence of configurations, each feasible at a stance (``Plan.stance_id``). The
execution (ours, after method.md):

* the first configuration is held ``settle_s`` (the robot settles on it);
* every primitive's motion is stretched to ``primitive_duration_s`` keeping the plan's relative
  timing inside it, and eased in and out with a minimum-jerk time law (zero speed at the
  primitive's ends, no jerk at the start of a swing);
* fingers: a hand whose hold at a configuration's stance is active *with* contacts (it carries
  load) is closed there; a hand that only touches (landing, lift-off) or is free is open. The
  fingers of a segment between two configurations are closed only if closed at both, so they
  close after the hand has landed and open before it leaves; where that changes, the robot
  pauses ``grip_dwell_s`` and the finger targets ramp over ``grip_ramp_s``;
* the last configuration is held ``end_hold_s``.

The result is a piecewise-linear function of time: knots (time, servo targets, planned
configuration). :func:`interpolate` evaluates it, in numpy (MuJoCo C) or in ``jax.numpy``
inside a traced rollout (MJX), so both backends are driven by the same targets.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any, NamedTuple

import mujoco
import numpy as np

from ladderjax.errors import ModelError
from ladderjax.feasibility.holds import LIMBS
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.planner.plan import Plan
from ladderjax.robot.names import BODY_JOINTS, FINGER_ACTUATORS, SIDES

# Hands in LIMBS order: index 0 = left hand, 1 = right hand.
HAND_LIMBS = (LIMBS.index("left_hand"), LIMBS.index("right_hand"))
_HAND_SIDE = ("L", "R")


class Schedule(NamedTuple):
    """Servo targets of one plan as knots of a piecewise-linear function of time.

    Attributes:
        t_knot_s: (K,) strictly increasing knot times (the first is 0).
        ctrl_knot: (K, nu) servo targets at the knots.
        q_knot: (K, nq) planned configuration at the knots (root included).
        config_knot: (K,) plan configuration index of each knot.
        closed_knot: (K, 2) finger closure (0 open .. 1 closed) of the left, right hand.
        primitive_end_s: (P,) time each planned primitive is over (its motion, the closing of
            its fingers; the last one also the end hold).
        primitive_start_s: (P,) the previous one's end (the first: the end of the settling).
        duration_s: The last knot's time.
    """

    t_knot_s: np.ndarray
    ctrl_knot: np.ndarray
    q_knot: np.ndarray
    config_knot: np.ndarray
    closed_knot: np.ndarray
    primitive_end_s: np.ndarray
    primitive_start_s: np.ndarray
    duration_s: float


def hands_loaded(plan: Plan) -> np.ndarray:
    """(T, 2) bool: at each configuration, the left / right hand's hold carries load."""
    st = plan.stances
    loaded = np.asarray(st.active) & np.asarray(st.contact_mask).any(axis=-1)  # (S, 4)
    return loaded[np.asarray(plan.stance_id)][:, list(HAND_LIMBS)]


def min_jerk_inverse(s: np.ndarray, iters: int = 60) -> np.ndarray:
    """u in [0, 1] with ``10u^3 - 15u^4 + 6u^5 = s`` (the time at which a minimum-jerk motion
    has covered fraction ``s`` of its path), by bisection."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    lo, hi = np.zeros_like(s), np.ones_like(s)
    for _ in range(iters):
        mid = (lo + hi) / 2
        val = mid**3 * (10 - 15 * mid + 6 * mid**2)
        lo, hi = np.where(val < s, mid, lo), np.where(val < s, hi, mid)
    # Near the ends the polynomial rounds to 0 or 1 before u does: pin them exactly.
    return np.where(s >= 1.0, 1.0, np.where(s <= 0.0, 0.0, (lo + hi) / 2))


def _segment_times(plan: Plan, settings: PhysicsSettings) -> np.ndarray:
    """(T-1,) duration of each segment k -> k+1 (without dwells)."""
    t = np.asarray(plan.t_s, dtype=float)
    prim = np.asarray(plan.primitive_id)
    n = len(t)
    out = np.diff(t)
    if settings.primitive_duration_s is None or n < 2:
        return out
    arrival = np.zeros(n)
    for p in np.unique(prim[1:]):
        idx = np.flatnonzero(prim == p)
        a, b = idx[0], idx[-1]
        tau = t[a : b + 1] - t[a - 1]
        u = min_jerk_inverse(tau / max(tau[-1], 1e-12)) * settings.primitive_duration_s
        arrival[a : b + 1] = u
    # Arrival times relative to each primitive's start -> per-segment durations.
    seg = np.empty(n - 1)
    for k in range(1, n):
        start = 0.0 if prim[k] != prim[k - 1] else arrival[k - 1]
        seg[k - 1] = arrival[k] - start
    return seg


def _actuated_qpos_adr(model: mujoco.MjModel) -> np.ndarray:
    joints = model.actuator_trnid[:, 0]
    return model.jnt_qposadr[joints]


def _feedforward_offsets(model: mujoco.MjModel, plan: Plan) -> np.ndarray:
    """(T, nu) servo target offsets that feed the plan's joint torques forward.

    A body joint's servo is affine, ``force = kp (target - q) - kv qdot``, so a target moved by
    ``torque / kp`` adds ``torque`` at zero error: the servo holds the planned configuration
    with the torque the equilibrium LP found for it (``Plan.torques_nm``: gravity minus the
    planned contact forces, MuJoCo's sign) instead of sagging until its error makes that
    torque. Fingers get none (their targets are grip commands).
    """
    torques = np.asarray(plan.torques_nm, dtype=float)
    out = np.zeros((torques.shape[0], model.nu))
    for i, name in enumerate(BODY_JOINTS):
        row = [a for a in range(model.nu) if model.actuator_trnid[a, 0] == model.joint(name).id]
        if row:
            out[:, row[0]] = torques[:, i] / model.actuator_gainprm[row[0], 0]
    return out


def _finger_rows(model: mujoco.MjModel) -> list[np.ndarray]:
    """Actuator ids of the left and right fingers."""
    return [np.array([model.actuator(n).id for n in FINGER_ACTUATORS[side]]) for side in _HAND_SIDE]


def build_schedule(model: mujoco.MjModel, plan: Plan, settings: PhysicsSettings) -> Schedule:
    """The knots of ``plan`` executed in ``model`` (module docstring).

    Args:
        model: The validation model (actuators looked up by name, targets by joint).
        plan: The plan (at least one configuration).
        settings: Timing settings.

    Returns:
        The schedule.
    """
    assert set(_HAND_SIDE) == set(SIDES)
    q = np.asarray(plan.qpos, dtype=float)
    n = q.shape[0]
    adr = _actuated_qpos_adr(model)
    fingers = _finger_rows(model)
    closed_target = model.actuator_ctrlrange[:, 1]
    loaded = hands_loaded(plan).astype(float)  # (T, 2)
    seg_cmd = loaded[:-1] * loaded[1:] if n > 1 else loaded[:0]
    out_cmd = np.concatenate([seg_cmd, loaded[-1:]])  # command leaving config k
    in_cmd = np.concatenate([out_cmd[:1], seg_cmd])  # command arriving at config k
    seg_s = _segment_times(plan, settings)
    prim = np.asarray(plan.primitive_id)

    offset = _feedforward_offsets(model, plan) if settings.torque_feedforward else None

    def ctrl(k: int, closed: np.ndarray) -> np.ndarray:
        c = q[k, adr].copy()
        if offset is not None:
            c += offset[k]
        for h, rows in enumerate(fingers):
            c[rows] = (1 - closed[h]) * q[k, adr[rows]] + closed[h] * closed_target[rows]
        return c

    times: list[float] = []
    configs: list[int] = []
    closed: list[np.ndarray] = []

    def knot(t: float, k: int, c: np.ndarray) -> None:
        times.append(t)
        configs.append(k)
        closed.append(np.asarray(c, dtype=float))

    ends: dict[int, float] = {}
    t = 0.0
    knot(t, 0, out_cmd[0])
    t += settings.settle_s
    knot(t, 0, out_cmd[0])
    settle_end = t
    for k in range(1, n):
        t += seg_s[k - 1]
        knot(t, k, in_cmd[k])
        arrival = t
        if np.any(out_cmd[k] != in_cmd[k]):
            knot(t + settings.grip_ramp_s, k, out_cmd[k])
            t += settings.grip_dwell_s
            knot(t, k, out_cmd[k])
        if prim[k] >= 0 and (k == n - 1 or prim[k + 1] != prim[k]):
            # A closing pause ends this primitive; an opening one starts the next.
            ends[int(prim[k])] = t if np.any(out_cmd[k] > in_cmd[k]) else arrival
    t += settings.end_hold_s
    knot(t, n - 1, out_cmd[-1])
    if n > 1 and prim[-1] >= 0:
        ends[int(prim[-1])] = t

    t_knot = np.array(times)
    # Knots of equal time (zero-length segments, zero dwells) are nudged apart so the time is
    # strictly increasing and the interpolation never divides by zero.
    t_knot = t_knot + 1e-9 * np.arange(len(t_knot))
    cfg = np.array(configs, dtype=np.int32)
    closed_arr = np.stack(closed)
    ctrl_knot = np.stack([ctrl(int(k), c) for k, c in zip(cfg, closed_arr, strict=True)])
    order = sorted(ends)
    end_s = np.array([ends[p] for p in order])
    start_s = np.concatenate([[settle_end], end_s[:-1]]) if len(order) else np.zeros(0)
    return Schedule(
        t_knot_s=t_knot,
        ctrl_knot=ctrl_knot,
        q_knot=q[cfg],
        config_knot=cfg,
        closed_knot=closed_arr,
        primitive_end_s=end_s,
        primitive_start_s=start_s,
        duration_s=float(t_knot[-1]),
    )


def interpolate(t_knot_s: Any, values: Any, t_s: Any, xp: ModuleType = np) -> Any:
    """Values of the piecewise-linear function with knots ``(t_knot_s, values)`` at ``t_s``.

    Args:
        t_knot_s: (K,) strictly increasing times.
        values: (K, ...) values at the knots.
        t_s: () or (n,) query times (held constant outside the knots).
        xp: ``numpy`` or ``jax.numpy`` (the latter inside traced code).

    Returns:
        (..., ) or (n, ...) interpolated values.
    """
    k = t_knot_s.shape[0]
    i = xp.clip(xp.searchsorted(t_knot_s, t_s, side="right") - 1, 0, k - 2)
    t0, t1 = t_knot_s[i], t_knot_s[i + 1]
    w = xp.clip((t_s - t0) / (t1 - t0), 0.0, 1.0)
    w = xp.reshape(w, xp.shape(w) + (1,) * (values.ndim - 1))
    return values[i] * (1 - w) + values[i + 1] * w


def pad_schedule(schedule: Schedule, n_knots: int) -> Schedule:
    """The schedule with its last knot repeated (1 s apart) up to ``n_knots`` knots, so
    schedules of different plans stack into one batch (the function is unchanged)."""
    k = schedule.t_knot_s.shape[0]
    extra = n_knots - k
    if extra < 0:
        raise ModelError(f"n_knots = {n_knots} is less than the schedule's {k} knots")

    def pad(a: np.ndarray) -> np.ndarray:
        return np.concatenate([a, np.repeat(a[-1:], extra, axis=0)])

    t = np.concatenate([schedule.t_knot_s, schedule.t_knot_s[-1] + 1.0 + np.arange(extra)])
    return schedule._replace(
        t_knot_s=t,
        ctrl_knot=pad(schedule.ctrl_knot),
        q_knot=pad(schedule.q_knot),
        config_knot=pad(schedule.config_knot),
        closed_knot=pad(schedule.closed_knot),
    )
