"""MuJoCo C backend: ``mujoco.rollout`` over a batch of (model, schedule), chunked in time.

``mujoco.rollout`` steps many open-loop rollouts on a thread pool; the servo targets are known
in advance (:func:`.trajectory.step_controls`), so a whole chunk of controls goes in at once.
Chunks bound the memory (``rollout`` returns every step's state): each chunk starts from the
previous one's last state, and only every ``record_every``-th state is kept. A rollout whose
state turns non-finite or faster than ``thresholds.max_qvel`` is dropped from the next chunks
(its frames stay non-finite from there on), so a diverged plan costs no more time.

The constraint solver's warm start is not carried across chunks (``rollout`` does not return
it); the solver converges from a cold start, so the effect is at the solver's tolerance.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import mujoco
import numpy as np
from mujoco import rollout

from ladderjax.errors import ModelError
from ladderjax.physics.schedule import Schedule, interpolate
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.physics.trajectory import Trajectory, n_steps, step_controls

_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _initial_state(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    data.qvel[:] = 0.0
    state = np.empty(mujoco.mj_stateSize(model, _STATE))
    mujoco.mj_getState(model, data, state, _STATE)
    return state


def _state_slices(model: mujoco.MjModel) -> tuple[slice, slice]:
    """Where qpos and qvel sit in a FULLPHYSICS state vector (time comes first)."""
    nq, nv = model.nq, model.nv
    return slice(1, 1 + nq), slice(1 + nq, 1 + nq + nv)


def rollout_mujoco(
    models: Sequence[mujoco.MjModel],
    schedules: Sequence[Schedule],
    qpos0: Sequence[np.ndarray],
    settings: PhysicsSettings,
    threads: int = 1,
) -> list[Trajectory]:
    """Roll out each (model, schedule) from its initial positions.

    Args:
        models: Validation models (one structure, one time step).
        schedules: One schedule per model.
        qpos0: (nq,) initial positions per model (velocities start at zero).
        settings: Physics settings (record interval, chunk length, horizon, thresholds).
        threads: Threads of ``mujoco.rollout``'s pool.

    Returns:
        One trajectory per model; all have the batch's longest number of frames.
    """
    b = len(models)
    if not (len(schedules) == len(qpos0) == b) or b == 0:
        raise ModelError(
            f"models, schedules, qpos0 have lengths {b}, {len(schedules)}, {len(qpos0)}; "
            "expected one of each per rollout (and at least one)"
        )
    dt = float(models[0].opt.timestep)
    if any(float(m.opt.timestep) != dt for m in models):
        raise ModelError("models have different time steps; expected one time step per batch")
    m0 = models[0]
    qs, vs = _state_slices(m0)
    total = max(n_steps(m, s, settings) for m, s in zip(models, schedules, strict=True))
    chunk, every = settings.chunk_steps, settings.record_every
    n_frames = 1 + total // every
    qpos = np.full((b, n_frames, m0.nq), np.nan)
    qvel = np.full((b, n_frames, m0.nv), np.nan)
    ctrl = np.full((b, n_frames, m0.nu), np.nan)
    state = np.stack([_initial_state(m, q) for m, q in zip(models, qpos0, strict=True)])
    qpos[:, 0], qvel[:, 0] = state[:, qs], state[:, vs]
    ctrl[:, 0] = [step_controls(s, dt, 0, 1)[0] for s in schedules]
    alive = np.ones(b, dtype=bool)
    datas = [mujoco.MjData(m0) for _ in range(max(1, threads))]
    t0 = time.perf_counter()
    with rollout.Rollout(nthread=max(1, threads)) as pool:
        for first in range(0, total, chunk):
            lanes = np.flatnonzero(alive)
            if lanes.size == 0:
                break
            ids = [int(i) for i in lanes]
            controls = np.stack([step_controls(schedules[i], dt, first, chunk) for i in ids])
            result = pool.rollout(
                [models[i] for i in ids], datas, state[lanes], controls, nstep=chunk
            )
            out = np.asarray(result[0])
            frames = slice(1 + first // every, 1 + (first + chunk) // every)
            rec = out[:, every - 1 :: every]
            qpos[lanes, frames] = rec[:, :, qs]
            qvel[lanes, frames] = rec[:, :, vs]
            state[lanes] = out[:, -1]
            bad = ~np.isfinite(out).all(axis=(1, 2))
            bad |= np.abs(out[:, :, vs]).max(axis=(1, 2)) > settings.thresholds.max_qvel
            alive[lanes[bad]] = False
    wall = time.perf_counter() - t0
    # The targets are known whatever the state: record them for dropped rollouts too.
    steps = np.arange(1, n_frames) * every - 1
    for i, sch in enumerate(schedules):
        ctrl[i, 1:] = interpolate(sch.t_knot_s, sch.ctrl_knot, steps * dt)
    t_frames = np.arange(n_frames) * every * dt
    return [Trajectory(t_frames, qpos[i], qvel[i], ctrl[i], total, wall) for i in range(b)]
