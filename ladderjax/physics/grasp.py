"""Palm drift while the fingers close on a fixed rung: where the closed hand ends up.

The scene is the validation scene (:func:`.model.physics_spec`) with the robot in a planned
configuration whose hands lie on a rung, optionally with the torso pinned to the world at its
planned pose (the root joint removed), so that only the arms' servos hold the hands and what
moves them is the grasp, not the whole body's sag. The fingers close as a rollout closes them
(:mod:`.schedule`): open for ``open_s``, then the targets ramp over ``grip_ramp_s`` to the
closed limit (a stopped finger squeezes with its torque limit), then held; every other servo
holds the configuration. Stepped with MuJoCo C (``mujoco.mj_step``).

Drift of a hand: the displacement of its ``grasp`` site (the point the plan puts on the rung
axis) from its planned position, split along the rung's axis and normal to it; penetration:
the deepest contact of the hand's geoms with that rung.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from ladderjax.errors import ModelError
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.build import ladder_names
from ladderjax.ladder.spec import LadderSpec
from ladderjax.physics.model import physics_spec
from ladderjax.physics.schedule import interpolate
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.robot.names import (
    FINGER_ACTUATORS,
    ROOT_BODY,
    ROOT_JOINT,
    SIDES,
    WRIST_BODY,
    Side,
    hand_site,
)
from ladderjax.variants.hardware import HardwareVariant


class PlacedHands(NamedTuple):
    """A validation model with the robot in a configuration (hands on a rung).

    Attributes:
        model: The compiled model.
        qpos: (nq,) the configuration in this model (without the root when pinned).
        rung_geom: Per side, the rung geom the hand's grasp site is closest to.
    """

    model: mujoco.MjModel
    qpos: np.ndarray
    rung_geom: dict[Side, str]


class HandDrift(NamedTuple):
    """How far one hand moved while its fingers closed.

    Attributes:
        along_m: Grasp site displacement along the rung axis, at the end (signed).
        normal_m: Its size normal to the rung axis, at the end.
        max_m: The largest displacement (3D) over the run.
        penetration_m: Deepest contact of the hand's geoms with the rung over the run (>= 0).
        finger_rad: (5,) knuckle-1 angles at the end (F1..F5).
    """

    along_m: float
    normal_m: float
    max_m: float
    penetration_m: float
    finger_rad: np.ndarray


def placed_hands(
    ladder: LadderSpec,
    variant: HardwareVariant,
    settings: PhysicsSettings,
    qpos: np.ndarray,
    *,
    pin_torso: bool = True,
) -> PlacedHands:
    """The validation scene of (ladder, variant) with the robot at ``qpos`` (module docstring).

    Args:
        ladder: The ladder.
        variant: The hardware variant (finger and thumb torque limits).
        settings: Physics settings (hand contacts, friction, solver).
        qpos: (nq,) a configuration of the full model with the hands on a rung.
        pin_torso: Remove the root joint and fix the torso at ``qpos``'s root pose.

    Returns:
        The model, its configuration and the rung of each hand.
    """
    spec = physics_spec(ladder, variant, settings)
    q = np.asarray(qpos, dtype=float)
    if pin_torso:
        torso = spec.body(ROOT_BODY)
        torso.pos, torso.quat = q[:3], q[3:7]
        spec.delete(spec.joint(ROOT_JOINT))
        for key in list(spec.keys):  # keyframes hold the root's coordinates
            spec.delete(key)
        q = q[7:]
    model = spec.compile()
    if q.shape != (model.nq,):
        raise ModelError(f"qpos has {q.shape} coordinates here; the model expects ({model.nq},)")
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    rungs = ladder_names(ladder.n_rungs).rung_geoms
    rung_of: dict[Side, str] = {}
    for side in SIDES:
        site = data.site(hand_site(side, "grasp")).xpos
        dist = [_axis_distance(data, model.geom(r).id, site) for r in rungs]
        rung_of[side] = rungs[int(np.argmin(dist))]
    return PlacedHands(model, q, rung_of)


def _axis_distance(data: mujoco.MjData, geom: int, point: np.ndarray) -> float:
    axis = data.geom_xmat[geom].reshape(3, 3)[:, 2]
    rel = point - data.geom_xpos[geom]
    return float(np.linalg.norm(rel - (rel @ axis) * axis))


def _hand_geoms(model: mujoco.MjModel) -> set[int]:
    bodies: set[int] = set()
    for side in SIDES:
        bodies |= subtree_bodies(model, model.body(WRIST_BODY[side]).id)
    return {g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in bodies}


def closing_controls(
    model: mujoco.MjModel, qpos: np.ndarray, settings: PhysicsSettings, open_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Knots ``(t_s (3,), ctrl (3, nu))`` of the closing: open until ``open_s``, closed
    ``grip_ramp_s`` later (the schedule's finger command; other servos hold ``qpos``)."""
    adr = model.jnt_qposadr[model.actuator_trnid[:, 0]]
    held = np.asarray(qpos, dtype=float)[adr]
    closed = held.copy()
    for side in SIDES:
        rows = [model.actuator(n).id for n in FINGER_ACTUATORS[side]]
        closed[rows] = model.actuator_ctrlrange[rows, 1]
    ramp = max(settings.grip_ramp_s, 1e-6)
    t = np.array([0.0, open_s, open_s + ramp])
    return t, np.stack([held, held, closed])


def closing_drift(
    placed: PlacedHands,
    settings: PhysicsSettings,
    *,
    open_s: float = 0.2,
    hold_s: float | None = None,
) -> dict[Side, HandDrift]:
    """Close both hands on their rungs and measure how far each moved (module docstring).

    Args:
        placed: The scene (:func:`placed_hands`).
        settings: Physics settings (the finger ramp ``grip_ramp_s``; the model was built with
            the same settings).
        open_s: Time the hands are held open first.
        hold_s: Time the closed fingers are held after the ramp (default: the rest of the
            schedule's grip dwell, ``grip_dwell_s - grip_ramp_s``: where a rollout moves on and
            the hand takes weight).

    Returns:
        Per side, the hand's drift.
    """
    model, q0 = placed.model, placed.qpos
    hold = settings.grip_dwell_s - settings.grip_ramp_s if hold_s is None else hold_s
    t_knot, ctrl_knot = closing_controls(model, q0, settings, open_s)
    data = mujoco.MjData(model)
    data.qpos[:] = q0
    mujoco.mj_forward(model, data)
    sites = [model.site(hand_site(side, "grasp")).id for side in SIDES]
    start = [data.site_xpos[i].copy() for i in sites]
    rung = [model.geom(placed.rung_geom[side]).id for side in SIDES]
    axis = [data.geom_xmat[g].reshape(3, 3)[:, 2].copy() for g in rung]
    hand_geoms = _hand_geoms(model)
    peak = np.zeros(len(SIDES))
    deepest = np.zeros(len(SIDES))
    n_steps = int(np.ceil((t_knot[-1] + hold) / model.opt.timestep - 1e-9))
    for k in range(n_steps):
        data.ctrl[:] = interpolate(t_knot, ctrl_knot, k * model.opt.timestep)
        mujoco.mj_step(model, data)
        if not np.isfinite(data.qpos).all():
            raise ModelError(f"the closing diverged at {data.time:.3f} s")
        for h, site in enumerate(sites):
            peak[h] = max(peak[h], float(np.linalg.norm(data.site_xpos[site] - start[h])))
        for c in range(data.ncon):
            g1, g2 = int(data.contact[c].geom[0]), int(data.contact[c].geom[1])
            for h, g in enumerate(rung):
                if g in (g1, g2) and (g2 if g1 == g else g1) in hand_geoms:
                    deepest[h] = max(deepest[h], -float(data.contact[c].dist))
    out: dict[Side, HandDrift] = {}
    for h, side in enumerate(SIDES):
        disp = data.site_xpos[sites[h]] - start[h]
        along = float(disp @ axis[h])
        joints = [model.joint(name).qposadr[0] for name in FINGER_ACTUATORS[side]]
        out[side] = HandDrift(
            along_m=along,
            normal_m=float(np.linalg.norm(disp - along * axis[h])),
            max_m=float(peak[h]),
            penetration_m=float(deepest[h]),
            finger_rad=np.asarray(data.qpos[joints], dtype=float),
        )
    return out
