"""The engine's jitted programs: IK with and without clearance, the retraction, the check, each
vmapped over samples of a stacked model and taking that model as its first argument.

:func:`build_programs` traces nothing: the programs trace and compile on their first call.
Because the model is an argument, not a constant closed over, they depend only on the
:class:`ProgramSpec` (contexts, weights, solver and check choices), the stacked model's
structure and shapes, and the devices, which :func:`programs_key` digests: engines of equal keys
(other ladders of as many rungs, for example) can share one :class:`EnginePrograms` and pay one
trace and one compile between them (:class:`ladderjax.planner.engine.Engine`'s ``share``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import pickle
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import jax
import jax.numpy as jnp
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.check import CheckContext, Feasibility, Reason, check, check_batch
from ladderjax.planner.ik import (
    STATIC_WEIGHT_FIELDS,
    IKContext,
    IKTerms,
    IKWeights,
    solve_ik,
    weight_arguments,
    with_static,
)
from ladderjax.sharding import replicated_and_split
from ladderjax.stable_jit import stable_jit
from ladderjax.variants.stack import StackedModel

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type


@dataclass(frozen=True)
class ProgramSpec:
    """What the programs compute, apart from the model: the structure's feasibility and IK
    contexts, the IK's and the retraction's weights, the retraction's iterations, the check
    through the broad phase or not, and the IK with clearance and the retraction as one program
    where they allow it (:attr:`ladderjax.planner.engine.Engine.one_solver`)."""

    ctx: CheckContext
    ictx: IKContext
    weights: IKWeights
    retract_weights: IKWeights
    retract_iters: int
    broad_phase: bool
    one_solver: bool

    def one(self) -> bool:
        """Whether the IK with clearance and the retraction compile as one program: they differ
        only in weights (clearance in the IK, the penetration residual in the retraction, the
        same candidate count and candidate pairs)."""
        w, wr = self.weights, self.retract_weights
        return (
            self.one_solver
            and w.clearance > 0.0
            and wr.clearance == 0.0
            and w.collision == 0.0
            and wr.collision > 0.0
            and all(getattr(w, f) == getattr(wr, f) for f in STATIC_WEIGHT_FIELDS)
            and not w.collision_all_pairs
        )


@dataclass(frozen=True)
class EnginePrograms:
    """An engine's jitted functions, each taking the stacked model first, and the
    :func:`programs_key` they were built for. ``one``: the IK and the retraction are one
    program (:meth:`ProgramSpec.one`)."""

    key: Hashable
    ik: Callable
    ik_plain: Callable
    retract: Callable
    check: Callable
    one: bool


def programs_key(
    spec: ProgramSpec, stacked: StackedModel, devices: Sequence[Device] | None
) -> Hashable:
    """What programs are a function of: a digest of ``spec``, the stacked model's lane axes,
    size and leaf shapes and dtypes (not its values: the model is an argument) and the devices,
    with the model's pytree structure (its static metadata:
    :func:`ladderjax.variants.stack.adopt_statics`). Equal keys, interchangeable programs."""
    leaves, treedef = jax.tree_util.tree_flatten(stacked.model)
    parts = (
        tuple(getattr(spec, f.name) for f in dataclasses.fields(spec)),
        stacked.size,
        jax.tree_util.tree_leaves(stacked.in_axes, is_leaf=lambda x: x is None),
        [(np.shape(x), str(getattr(x, "dtype", type(x)))) for x in leaves],
        None if devices is None else [d.id for d in devices],
    )
    plain = jax.tree_util.tree_map(lambda x: np.asarray(x) if hasattr(x, "shape") else x, parts)
    return hashlib.sha256(pickle.dumps(plain)).hexdigest(), treedef


def _gather(stacked: StackedModel, lane: jax.Array) -> mjx.Model:
    return jax.tree_util.tree_map(
        lambda x, a: x if a is None else x[lane], stacked.model, stacked.in_axes
    )


def _worst(f: Feasibility) -> jax.Array:
    return jnp.select(
        [
            f.reason == Reason.JOINT_LIMIT,
            f.reason == Reason.ENV_COLLISION,
            f.reason == Reason.SELF_COLLISION,
        ],
        [f.limits.worst, f.env_collision.worst, f.self_collision.worst],
        -1,
    ).astype(jnp.int32)


def build_programs(
    spec: ProgramSpec,
    stacked: StackedModel,
    key: Hashable,
    mesh: jax.sharding.Mesh | None,
) -> EnginePrograms:
    """The jitted functions of ``spec`` over models shaped as ``stacked`` (traced and compiled
    on first use), sharded over ``mesh`` where given; ``key``: their :func:`programs_key`."""
    ctx, ictx, axes = spec.ctx, spec.ictx, stacked.in_axes
    w, wr = spec.weights, spec.retract_weights
    w_plain = w._replace(clearance=0.0)

    # Per sample: the model lane, stance, goal, q_init, q_prior, CoM shift, posture and CoM
    # scales; per call (static): the iteration count (and the one solver's weights).
    def ik_one(m, st, goal, q0, qp, shift, scale, com_scale, iters):
        return solve_ik(ictx, m, st, goal, q0, qp, w, iters, scale, shift, com_scale)

    def ik_plain_one(m, st, goal, q0, qp, shift, scale, com_scale, iters):
        return solve_ik(ictx, m, st, goal, q0, qp, w_plain, iters, scale, shift, com_scale)

    def retract_one(m, st, goal, q0, qp, shift, scale, com_scale):
        n = spec.retract_iters
        return solve_ik(ictx, m, st, goal, q0, qp, wr, n, scale, shift, com_scale)

    # The IK with clearance and the retraction as ONE program, their weights arguments: the same
    # kinematics, candidate pairs and LM step, the retraction's step a branch its gain turns off
    # (one compile fewer: on one core of a 2-core Xeon the merged program compiles 5.6 s longer
    # than the IK alone and the retraction's 49 s of XLA and 16 s of tracing go; the retraction
    # alone took 127 s to compile on an H200).
    terms = IKTerms(clearance=True, retraction=True)

    def solve_one(m, st, goal, q0, qp, shift, scale, com_scale, w_args, iters):
        wt = with_static(w_args, w)
        return solve_ik(ictx, m, st, goal, q0, qp, wt, iters, scale, shift, com_scale, terms)

    def outputs(f: Feasibility) -> tuple[jax.Array, ...]:
        return (
            f.feasible,
            f.reason,
            _worst(f),
            f.stability_margin,
            f.equilibrium.forces_n,
            f.equilibrium.joint_torque_nm,
        )

    def check_one(m, st, q):
        return outputs(check(ctx, m, st, q))

    def check_broad(m, st, q):
        # The broad phase; the batch again with every exact distance where it cannot settle it
        # (check_batch).
        f, _ = check_batch(ctx, m, st, q, axes)
        return outputs(f)

    def batched(fn, n_rows, n_static=0, whole_batch=False):
        # The stacked model is an argument, not a constant closed over: the compiled programs
        # then depend on the grid's shape only (the persistent cache serves every grid of that
        # size, and no model data is baked into them). ``whole_batch``: ``fn`` takes the batch
        # itself (it vmaps inside).
        def run(model, lane, *args):
            m = _gather(StackedModel(model, axes, stacked.size), lane)
            if whole_batch:
                return fn(m, *args)
            in_axes = (axes, *([0] * n_rows), *([None] * n_static))
            return jax.vmap(fn, in_axes=in_axes)(m, *args)

        # The model (first) stays out of the signature: every engine sharing the program passes
        # a model of the same tree and shapes (programs_key).
        if mesh is None:
            return stable_jit(run, n_unsigned=1)
        # Samples (lane and every per-sample argument) split over the devices; the model and
        # the static scalars on every device; results stay split until the host gathers them.
        rep, rows = replicated_and_split(mesh)
        shardings = (rep, rows, *([rows] * n_rows), *([rep] * n_static))
        return stable_jit(run, n_unsigned=1, in_shardings=shardings, out_shardings=rows)

    ik_plain = batched(ik_plain_one, n_rows=7, n_static=1)
    one = spec.one()
    if one:
        solve = batched(solve_one, n_rows=7, n_static=2)
        w_ik, w_r, n_r = weight_arguments(w), weight_arguments(wr), spec.retract_iters

        def ik(*a):  # model, lane, 7 rows, iters
            return solve(*a[:9], w_ik, *a[9:])

        def retract(*a):  # model, lane, 7 rows
            return solve(*a, w_r, n_r)

    else:
        ik = batched(ik_one, n_rows=7, n_static=1)
        retract = batched(retract_one, n_rows=7)
    if spec.broad_phase:
        check_fn = batched(check_broad, n_rows=2, whole_batch=True)
    else:
        check_fn = batched(check_one, n_rows=2)
    return EnginePrograms(key, ik, ik_plain, retract, check_fn, one)
