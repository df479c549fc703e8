"""MJX backend: ``jax.vmap`` over (plan, variant) lanes, ``lax.scan`` over time, chunked.

One lane is one rollout: its model (a slice of the stacked variants' ``mjx.Model``), its
schedule (knots padded to a common count) and its state. The program runs ``chunk_steps``
steps of every lane and returns every ``record_every``-th state; the host calls it chunk after
chunk, carrying the state on the device. It is compiled once per (batch size, knot count,
chunk, model structure) and reused; compilation is timed apart (``Trajectory.compile_s``).

The servo targets of a step are the schedule at the step's start time ``step * dt`` (as in the
MuJoCo C backend). MJX runs in the precision JAX is configured for (float32 unless
``jax_enable_x64``).

On several devices (``devices``, or those of an enclosing :func:`sharded_lanes`, which reaches
callers such as ``validate_plans`` whose API carries no devices) the lanes are sharded over a
1-D mesh of them, the stacked model replicated; the lanes are padded to a
multiple of the device count with copies of lane 0, whose records are dropped. A lane's
trajectory does not depend on the devices.
"""

from __future__ import annotations

import contextlib
import contextvars
import time
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from jax import lax
from jax.sharding import Mesh
from mujoco import mjx

from ladderjax.errors import ModelError
from ladderjax.physics.schedule import Schedule, interpolate, pad_schedule
from ladderjax.physics.settings import PhysicsSettings
from ladderjax.physics.trajectory import Trajectory, n_steps
from ladderjax.sharding import axis_mesh, replicated_and_split
from ladderjax.stable_jit import fresh_trace_caches, signature
from ladderjax.variants.stack import stack_models

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type


def lane_chunk(
    m: mjx.Model,
    d: mjx.Data,
    step: jax.Array,
    t_knot_s: jax.Array,
    ctrl_knot: jax.Array,
    n_records: int,
    every: int,
) -> tuple[mjx.Data, jax.Array, tuple[jax.Array, jax.Array, jax.Array]]:
    """``n_records * every`` steps of one lane, recording every ``every``-th state.

    Args:
        m: The lane's model; ``d`` its state; ``step`` the index of its next step.
        t_knot_s: (K,) knot times; ``ctrl_knot`` (K, nu) servo targets.
        n_records: Records per chunk (static); ``every`` steps per record (static).

    Returns:
        The state and step index after the chunk, and (qpos, qvel, ctrl) of the records.
    """

    def one(carry: tuple[mjx.Data, jax.Array], _: None) -> tuple[tuple[mjx.Data, jax.Array], None]:
        d, k = carry
        ctrl = interpolate(t_knot_s, ctrl_knot, k * m.opt.timestep, xp=jnp)
        d = mjx.step(m, d.replace(ctrl=ctrl))
        return (d, k + 1), None

    def record(
        carry: tuple[mjx.Data, jax.Array], _: None
    ) -> tuple[tuple[mjx.Data, jax.Array], tuple[jax.Array, jax.Array, jax.Array]]:
        carry, _ = lax.scan(one, carry, None, length=every)
        d = carry[0]
        return carry, (d.qpos, d.qvel, d.ctrl)

    (d, step), frames = lax.scan(record, (d, step), None, length=n_records)
    return d, step, frames


def _select(model: mjx.Model, axes: tuple[int | None, ...], idx: jax.Array) -> mjx.Model:
    """The lane's model: batched leaves (axis 0) indexed by ``idx``, shared ones as they are."""
    leaves, treedef = jax.tree_util.tree_flatten(model)
    picked = [x if ax is None else x[idx] for x, ax in zip(leaves, axes, strict=True)]
    return jax.tree_util.tree_unflatten(treedef, picked)


LANE_AXIS = "lanes"


# Devices an enclosing ``sharded_lanes`` block gives rollout_mjx calls that name none.
_LANE_DEVICES: contextvars.ContextVar[tuple[Device, ...] | None] = contextvars.ContextVar(
    "lane_devices", default=None
)


@contextlib.contextmanager
def sharded_lanes(devices: Sequence[Device] | None) -> Iterator[None]:
    """Within the block, :func:`rollout_mjx` calls without ``devices`` shard over ``devices``
    (``None`` or one device: unsharded)."""
    token = _LANE_DEVICES.set(None if devices is None else tuple(devices))
    try:
        yield
    finally:
        _LANE_DEVICES.reset(token)


_PROGRAMS: dict[Any, Callable[..., Any]] = {}
_COMPILED: dict[Any, Any] = {}


def _compiled(program: Callable[..., Any], args: tuple[Any, ...]) -> tuple[Any, float]:
    """The program compiled for the shapes of ``args`` (cached) and the seconds it took."""
    key = (id(program), signature(args))
    if key in _COMPILED:
        return _COMPILED[key], 0.0
    t0 = time.perf_counter()
    fresh_trace_caches()  # its persistent-cache key then independent of history
    exe = program.lower(*args).compile()  # pyright: ignore[reportFunctionMemberAccess]
    _COMPILED[key] = exe
    return exe, time.perf_counter() - t0


def _program(axes: Any, n_records: int, every: int, mesh: Mesh | None) -> Callable[..., Any]:
    """The jitted batch program for one in_axes tree and mesh (cached, so jit's cache is
    reused); on a mesh, lanes split over it and the model replicated."""
    leaves, treedef = jax.tree_util.tree_flatten(axes, is_leaf=lambda x: x is None)
    flat = tuple(leaves)
    key = (treedef, flat, n_records, every, mesh)
    if key not in _PROGRAMS:

        def lane(m: mjx.Model, idx: jax.Array, d: mjx.Data, step: jax.Array, tk: Any, ck: Any):
            return lane_chunk(_select(m, flat, idx), d, step, tk, ck, n_records, every)

        batched = jax.vmap(lane, in_axes=(None, 0, 0, 0, 0, 0))
        if mesh is None:
            _PROGRAMS[key] = jax.jit(batched)
        else:
            rep, rows = replicated_and_split(mesh)
            _PROGRAMS[key] = jax.jit(
                batched, in_shardings=(rep, rows, rows, rows, rows, rows), out_shardings=rows
            )
    return _PROGRAMS[key]


def _initial_data(model: mujoco.MjModel, qpos0: np.ndarray) -> mjx.Data:
    """Lanes' initial states: at rest at their first configurations, stacked, with the dtypes
    ``mjx.step`` returns (so the scan's carry keeps one type under ``jax_enable_x64``)."""
    d0 = mjx.put_data(model, mujoco.MjData(model))
    shapes = jax.eval_shape(mjx.step, mjx.put_model(model), d0)
    d0 = jax.tree_util.tree_map(lambda x, s: np.asarray(x, dtype=s.dtype), d0, shapes)
    b = qpos0.shape[0]
    batched = jax.tree_util.tree_map(lambda x: np.broadcast_to(x, (b, *np.shape(x))).copy(), d0)
    dtype = np.asarray(d0.qpos).dtype
    return jax.device_put(
        batched.replace(qpos=qpos0.astype(dtype), qvel=np.zeros((b, model.nv), dtype=dtype))
    )


def rollout_mjx(
    models: Sequence[mujoco.MjModel],
    schedules: Sequence[Schedule],
    qpos0: Sequence[np.ndarray],
    settings: PhysicsSettings,
    threads: int = 1,
    *,
    devices: Sequence[Device] | None = None,
) -> list[Trajectory]:
    """Roll out each (model, schedule) lane with MJX, all lanes in one batch.

    Args:
        models: Validation models (one structure, one time step); the same object may serve
            several lanes (it is stacked once).
        schedules: One schedule per lane.
        qpos0: (nq,) initial positions per lane.
        settings: Physics settings.
        threads: Unused (the interface of the MuJoCo C backend); XLA picks its threads.
        devices: Local devices to shard the lanes over (``None``: those of an enclosing
            :func:`sharded_lanes`, else JAX's default device, unsharded).

    Returns:
        One trajectory per lane.
    """
    del threads
    n_lanes = len(models)
    if not (len(schedules) == len(qpos0) == n_lanes) or n_lanes == 0:
        raise ModelError(
            f"models, schedules, qpos0 have lengths {n_lanes}, {len(schedules)}, "
            f"{len(qpos0)}; expected one of each per rollout (and at least one)"
        )
    mesh = axis_mesh(devices if devices is not None else _LANE_DEVICES.get(), LANE_AXIS)
    if mesh is not None:  # pad the lanes to a multiple of the devices with copies of lane 0
        extra = -n_lanes % mesh.size
        models = [*models, *[models[0]] * extra]
        schedules = [*schedules, *[schedules[0]] * extra]
        qpos0 = [*qpos0, *[qpos0[0]] * extra]
    b = len(models)
    unique: list[mujoco.MjModel] = []
    lane_model = np.zeros(b, dtype=np.int32)
    for i, m in enumerate(models):
        j = next((k for k, u in enumerate(unique) if u is m), None)
        if j is None:
            unique.append(m)
            j = len(unique) - 1
        lane_model[i] = j
    dt = float(unique[0].opt.timestep)
    if any(float(m.opt.timestep) != dt for m in unique):
        raise ModelError("models have different time steps; expected one time step per batch")
    stacked = stack_models(unique)
    n_knots = max(s.t_knot_s.shape[0] for s in schedules)
    padded = [pad_schedule(s, n_knots) for s in schedules]
    tk = jnp.asarray(np.stack([s.t_knot_s for s in padded]))
    ck = jnp.asarray(np.stack([s.ctrl_knot for s in padded]))
    total = max(n_steps(m, s, settings) for m, s in zip(models, schedules, strict=True))
    chunk, every = settings.chunk_steps, settings.record_every
    program = _program(stacked.in_axes, chunk // every, every, mesh)
    d = _initial_data(unique[0], np.stack([np.asarray(q, dtype=float) for q in qpos0]))
    step = jnp.zeros(b, dtype=jnp.int32)
    idx = jnp.asarray(lane_model)
    args = (stacked.model, idx, d, step, tk, ck)
    if mesh is not None:
        rep, rows = replicated_and_split(mesh)
        args = jax.device_put(args, (rep, rows, rows, rows, rows, rows))
    model, idx, d, step, tk, ck = args
    compiled, compile_s = _compiled(program, args)
    t0 = time.perf_counter()
    recs: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for _ in range(0, total, chunk):
        d, step, frames = compiled(model, idx, d, step, tk, ck)
        recs.append(jax.device_get(frames))
    wall = time.perf_counter() - t0
    q = np.concatenate([r[0] for r in recs], axis=1)
    v = np.concatenate([r[1] for r in recs], axis=1)
    c = np.concatenate([r[2] for r in recs], axis=1)
    q0 = np.stack([np.asarray(x, dtype=float) for x in qpos0])
    c0 = np.stack([interpolate(s.t_knot_s, s.ctrl_knot, 0.0) for s in padded])
    t_frames = np.arange(1 + total // every) * every * dt
    out = []
    for i in range(n_lanes):
        out.append(
            Trajectory(
                t_frames,
                np.concatenate([q0[i : i + 1], q[i]]).astype(float),
                np.concatenate([np.zeros((1, v.shape[-1])), v[i]]).astype(float),
                np.concatenate([c0[i : i + 1], c[i]]).astype(float),
                total,
                wall,
                compile_s,
            )
        )
    return out
