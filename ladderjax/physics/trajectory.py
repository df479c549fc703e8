"""What a rollout returns, whichever engine ran it: the recorded states of one plan.

Both backends record the same frames (every ``record_every`` steps, and the initial state), so
the outcome metrics (:mod:`.metrics`) are computed by one function from either.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from ladderjax.errors import ModelError
from ladderjax.physics.schedule import Schedule, interpolate
from ladderjax.physics.settings import PhysicsSettings


class Trajectory(NamedTuple):
    """Recorded states of one rollout.

    Attributes:
        t_s: (F,) simulated time of each frame (frame 0 is the initial state).
        qpos: (F, nq) positions; non-finite once the rollout diverged.
        qvel: (F, nv) velocities.
        ctrl: (F, nu) servo targets applied during the step that ended at the frame.
        n_steps: Physics steps simulated.
        wall_s: Wall time of the rollout (shared by a batch: the batch's time), compilation
            excluded.
        compile_s: Time spent compiling the rollout program (MJX; 0 for MuJoCo C or when a
            compiled program was reused).
    """

    t_s: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    n_steps: int
    wall_s: float
    compile_s: float = 0.0


def n_steps(model: mujoco.MjModel, schedule: Schedule, settings: PhysicsSettings) -> int:
    """Steps that cover the schedule (or the horizon), rounded up to whole chunks."""
    duration = schedule.duration_s
    if settings.horizon_s is not None:
        duration = min(duration, settings.horizon_s)
    steps = int(np.ceil(duration / model.opt.timestep - 1e-9))
    chunk = settings.chunk_steps
    return max(chunk, int(np.ceil(steps / chunk)) * chunk)


def step_controls(schedule: Schedule, dt_s: float, first_step: int, n: int) -> np.ndarray:
    """(n, nu) servo targets of steps ``first_step .. first_step + n - 1`` (step j applies the
    targets at its start time ``j * dt_s``)."""
    t = (first_step + np.arange(n)) * dt_s
    return interpolate(schedule.t_knot_s, schedule.ctrl_knot, t)


def initial_qpos(plan_qpos0: np.ndarray, model: mujoco.MjModel) -> np.ndarray:
    """The plan's first configuration as the rollout's initial positions (checked shape)."""
    q0 = np.asarray(plan_qpos0, dtype=float)
    if q0.shape != (model.nq,):
        raise ModelError(f"plan qpos[0] has shape {q0.shape}; the model expects ({model.nq},)")
    return q0
