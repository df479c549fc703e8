"""Clearance residuals for the IK: the geom pairs closer than a margin, pushed apart.

The planner's IK meets the contacts and keeps the robot clear of the ladder and of itself in ONE
least-squares problem: every checked pair (environment pairs, except the ones the stance
intends, and self pairs) closer than its margin contributes the residual
``w * (margin - d)`` with the Jacobian ``-w * dd/dx``, so a Levenberg-Marquardt step trades
contact error against penetration instead of meeting the contacts first and repairing the
collisions after (which fails where the repair must move the holding limbs).

Cost: a broad phase picks, per type-pair group, the ``k`` closest pairs (exact signed distances
of every pair, ``jax.lax.top_k``: static shapes), refreshed every few iterations; between
refreshes only those pairs are evaluated, with their gradients. The gradient of a pair's
distance with respect to the two geoms' poses comes from autodiff through the exact distance
functions (Danskin: the gradient at the minimiser); it is chained to the IK's unknowns by the
geoms' point and rotation Jacobians:

    dd/dx = Jp_a^T dd/dp_a + Jr_a^T (sum_k c_ak x dd/dc_ak) + (same for geom b)

with ``c_ak`` the columns of geom a's orientation (``dc = w x c`` under a rotation ``w``),
evaluated as one product of each pair's 6-d gradient with the unknowns' motion axes (``cdof``)
rather than by gathering per-geom Jacobians (1.25x faster IK on this CPU, benchmarks/RESULTS.md).
Box-box pairs use the separating-axis value (exact sign and penetration, a lower bound of the
distance when apart: pushing it above the margin is conservative).

Pure and written for one sample; batch with ``jax.vmap`` at the edge.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.distance import BOX, box_box_sat, pair_function
from ladderjax.feasibility.pairs import GeomPairs, pair_distances

# Box-box pairs by their separating-axis value (exact sign and penetration); the retraction's
# penetration (ik.penetration) evaluates pairs with the same functions.
SAT_FUNCTIONS = {(BOX, BOX): box_box_sat}


@dataclass(frozen=True, eq=False)
class ClearanceContext:
    """Static data of one model structure (numpy; closed over by jitted code).

    Attributes:
        env_pairs: Robot-vs-world pairs (the check's); ``self_pairs`` robot-vs-robot.
        geom_body: (ngeom,) body of each geom.
        body_root: (nbody,) root body of each body's tree (MuJoCo's ``body_rootid``).
        moves: (nbody, n_x) bool: the IK unknown ``j`` moves body ``b``.
        dof: (n_x,) the dofs of the IK's unknowns.
    """

    env_pairs: GeomPairs
    self_pairs: GeomPairs
    geom_body: np.ndarray
    body_root: np.ndarray
    moves: np.ndarray
    dof: np.ndarray


def make_clearance_context(
    model: mujoco.MjModel, env_pairs: GeomPairs, self_pairs: GeomPairs, dof: np.ndarray
) -> ClearanceContext:
    """Clearance data of a compiled scene for the IK's unknowns ``dof``."""
    moves = np.zeros((model.nbody, dof.size), dtype=bool)
    for b in range(model.nbody):
        chain = set()
        a = b
        while a > 0:
            chain.add(a)
            a = int(model.body_parentid[a])
        moves[b] = [int(model.dof_bodyid[j]) in chain for j in dof]
    return ClearanceContext(
        env_pairs=env_pairs,
        self_pairs=self_pairs,
        geom_body=np.asarray(model.geom_bodyid, dtype=np.int32),
        body_root=np.asarray(model.body_rootid, dtype=np.int32),
        moves=moves,
        dof=np.asarray(dof, dtype=np.int32),
    )


class Candidates(NamedTuple):
    """Pair indices the residual evaluates: per type-pair group of each list, the ``k``
    closest (indices into the whole list)."""

    env: jax.Array
    self: jax.Array


def _group_top_k(dist: jax.Array, pairs: GeomPairs, k: int) -> jax.Array:
    """Indices (into ``pairs``) of the ``min(k, group size)`` smallest distances per group."""
    out = []
    for g in range(pairs.group_types.shape[0]):
        lo, hi = int(pairs.group_starts[g]), int(pairs.group_starts[g + 1])
        kg = min(k, hi - lo)
        if kg == 0:
            continue
        _, idx = jax.lax.top_k(-dist[lo:hi], kg)
        out.append(idx + lo)
    if not out:
        return jnp.zeros((0,), dtype=jnp.int32)
    return jnp.concatenate(out).astype(jnp.int32)


def select(
    cctx: ClearanceContext, m: mjx.Model, d: mjx.Data, intended_env: jax.Array | np.ndarray, k: int
) -> Candidates:
    """The broad phase: every pair's distance (intended environment pairs left out), the
    ``k`` closest of each group."""
    env = pair_distances(m, d.geom_xpos, d.geom_xmat, cctx.env_pairs, SAT_FUNCTIONS)
    env = jnp.where(intended_env, jnp.inf, env)
    slf = pair_distances(m, d.geom_xpos, d.geom_xmat, cctx.self_pairs, SAT_FUNCTIONS)
    return Candidates(_group_top_k(env, cctx.env_pairs, k), _group_top_k(slf, cctx.self_pairs, k))


class _Frames(NamedTuple):
    """What chains a pair's pose gradient to the IK's unknowns (after ``com_pos``)."""

    cdof: jax.Array  # (n_x, 6): the unknowns' motion axes (angular, linear) at the root's CoM
    moves: jax.Array  # (ngeom, n_x): 1 where the unknown moves the geom
    offset: jax.Array  # (ngeom, 3): geom centre minus the CoM of its tree's root


def _frames(cctx: ClearanceContext, d: mjx.Data) -> _Frames:
    body = cctx.geom_body
    cdof = d.cdof[cctx.dof]
    return _Frames(
        cdof=cdof,
        moves=jnp.asarray(cctx.moves[body], dtype=cdof.dtype),
        offset=d.geom_xpos - d.subtree_com[cctx.body_root[body]],
    )


def _rows(frames: _Frames, geom: jax.Array, grad_p: jax.Array, torque: jax.Array) -> jax.Array:
    """(n, n_x) derivatives of n pair distances over the unknowns from their gradients with
    respect to one geom's position (n, 3) and rotation (n, 3): with MuJoCo's ``mj_jac`` from
    ``cdof`` (point velocity ``v + w x offset``), ``dd/dx_j = w_j . (offset x g_p + torque) +
    v_j . g_p``, one (n, 6) x (6, n_x) product rather than gathering each geom's (n_x, 3)
    Jacobians."""
    wrench = jnp.concatenate([jnp.cross(frames.offset[geom], grad_p) + torque, grad_p], axis=-1)
    return (wrench @ frames.cdof.T) * frames.moves[geom]


def _residual_of(
    cctx: ClearanceContext,
    m: mjx.Model,
    d: mjx.Data,
    pairs: GeomPairs,
    idx: jax.Array,
    k: int,
    skip: jax.Array | np.ndarray | None,
    margin_m: float,
    frames: _Frames,
) -> tuple[jax.Array, jax.Array]:
    """Residuals ``relu(margin - d)`` (n,) of the candidate pairs and their Jacobians
    (n, n_x); ``skip`` (n_all,) bool: pairs that never count (intended)."""
    xmat = d.geom_xmat.reshape(-1, 3, 3)
    res, jac = [], []
    s = 0
    for g, (t1, t2) in enumerate(pairs.group_types.tolist()):
        lo, hi = int(pairs.group_starts[g]), int(pairs.group_starts[g + 1])
        kg = min(k, hi - lo)
        if kg == 0:
            continue
        sel = idx[s : s + kg]
        s += kg
        g1 = jnp.asarray(pairs.geom1)[sel]
        g2 = jnp.asarray(pairs.geom2)[sel]
        fn = SAT_FUNCTIONS.get((t1, t2)) or pair_function(t1, t2)
        value_grad = jax.vmap(jax.value_and_grad(fn, argnums=(1, 2, 4, 5)))
        dist, (gp1, gm1, gp2, gm2) = value_grad(
            m.geom_size[g1], d.geom_xpos[g1], xmat[g1], m.geom_size[g2], d.geom_xpos[g2], xmat[g2]
        )

        def torque(mat: jax.Array, gm: jax.Array) -> jax.Array:
            # sum_k c_k x dd/dc_k over the orientation's columns.
            return jnp.sum(jnp.cross(jnp.swapaxes(mat, -1, -2), jnp.swapaxes(gm, -1, -2)), -2)

        tq1, tq2 = torque(xmat[g1], gm1), torque(xmat[g2], gm2)
        grad_x = _rows(frames, g1, gp1, tq1) + _rows(frames, g2, gp2, tq2)
        live = dist < margin_m
        if skip is not None:
            live = live & ~jnp.asarray(skip)[sel]
        ok = live & jnp.isfinite(dist) & jnp.all(jnp.isfinite(grad_x), axis=-1)
        res.append(jnp.where(ok, margin_m - dist, 0.0))
        jac.append(jnp.where(ok[:, None], -grad_x, 0.0))
    if not res:
        n_x = cctx.dof.size
        return jnp.zeros((0,)), jnp.zeros((0, n_x))
    return jnp.concatenate(res), jnp.concatenate(jac)


def residual(
    cctx: ClearanceContext,
    m: mjx.Model,
    d: mjx.Data,
    cand: Candidates,
    intended_env: jax.Array | np.ndarray,
    k: int,
    env_margin_m: float,
    self_margin_m: float,
    weight: float,
) -> tuple[jax.Array, jax.Array]:
    """Weighted clearance residuals of the candidate pairs and their Jacobians over the IK's
    unknowns (``d`` after kinematics and ``com_pos``)."""
    frames = _frames(cctx, d)
    r1, j1 = _residual_of(
        cctx, m, d, cctx.env_pairs, cand.env, k, intended_env, env_margin_m, frames
    )
    r2, j2 = _residual_of(cctx, m, d, cctx.self_pairs, cand.self, k, None, self_margin_m, frames)
    return jnp.concatenate([r1, r2]) * weight, jnp.concatenate([j1, j2]) * weight
