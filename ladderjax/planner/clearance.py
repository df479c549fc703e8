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

import math
from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.broad_phase import K_SHARE, group_bounds
from ladderjax.feasibility.distance import BOX, box_box_sat, pair_function
from ladderjax.feasibility.pairs import GeomPairs, pair_distances

# Box-box pairs by their separating-axis value (exact sign and penetration); the retraction's
# penetration (ik.penetration) evaluates pairs with the same functions.
SAT_FUNCTIONS = {(BOX, BOX): box_box_sat}
# Cross-product axes shorter than this (squared) are dropped, as box_box_sat drops them.
AXIS_EPS_SQ = 1e-18


def box_box_sat_active(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """:func:`~ladderjax.feasibility.distance.box_box_sat`'s value (the largest separation over
    the 15 axes: 6 face normals, 9 edge-edge cross products), differentiable through the active
    axis alone (Danskin: where the largest is unique, the gradient of the max is that axis's),
    the axis's own dependence on the orientations included. Reverse mode through all 15 axes
    costs ~46x the value on a CPU (benchmarks/RESULTS.md); the IK's candidate pairs need the
    gradient every iteration."""
    a = jnp.swapaxes(mat1.reshape(3, 3), 0, 1)  # rows: box 1's axes (world)
    b = jnp.swapaxes(mat2.reshape(3, 3), 0, 1)
    cross = jnp.cross(a[:, None, :], b[None, :, :]).reshape(9, 3)
    axes = jnp.concatenate([a, b, cross])  # (15, 3)
    t = pos2 - pos1

    def separation(n: jax.Array) -> jax.Array:
        nn = jnp.dot(n, n)
        ok = nn > AXIS_EPS_SQ
        r1 = jnp.sum(jnp.abs(a @ n) * size1)
        r2 = jnp.sum(jnp.abs(b @ n) * size2)
        sep = (jnp.abs(jnp.dot(n, t)) - r1 - r2) / jnp.sqrt(jnp.where(ok, nn, 1.0))
        return jnp.where(ok, sep, -jnp.inf)

    active = jnp.argmax(jax.lax.stop_gradient(jax.vmap(separation)(axes)))
    return separation(axes[active])


# Pair functions whose value and gradient the IK's candidate terms take (every iteration).
GRADIENT_FUNCTIONS = {(BOX, BOX): box_box_sat_active}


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
    cctx: ClearanceContext,
    m: mjx.Model,
    d: mjx.Data,
    intended_env: jax.Array | np.ndarray,
    k: int,
    prefilter: int = 0,
) -> Candidates:
    """The broad phase: the ``k`` closest pairs of each group (intended environment pairs left
    out). With ``prefilter`` 0, by every pair's exact distance; else in two stages: the
    ``max(prefilter, k, size / 16)`` pairs of each group with the smallest bounding-capsule
    bounds (:func:`ladderjax.feasibility.broad_phase.group_bounds`, never above a pair's exact
    signed distance) get exact distances, and the ``k`` closest of those are the candidates (a group
    that small is computed whole). Where a group's ``k``-th candidate is no farther than the
    smallest bound it left out, no pair left out is closer than a candidate. Box-box pairs rank
    by their separating-axis value (the exact penetration where they overlap, a lower bound of
    the distance where apart), so a pair apart whose value is under the margin but whose
    distance is not may be a candidate of the exact refresh and not of this one."""
    if prefilter <= 0:
        env = pair_distances(m, d.geom_xpos, d.geom_xmat, cctx.env_pairs, SAT_FUNCTIONS)
        env = jnp.where(intended_env, jnp.inf, env)
        slf = pair_distances(m, d.geom_xpos, d.geom_xmat, cctx.self_pairs, SAT_FUNCTIONS)
        return Candidates(
            _group_top_k(env, cctx.env_pairs, k), _group_top_k(slf, cctx.self_pairs, k)
        )
    return Candidates(
        _prefiltered_top_k(m, d, cctx.env_pairs, k, prefilter, intended_env),
        _prefiltered_top_k(m, d, cctx.self_pairs, k, prefilter, None),
    )


def _prefiltered_top_k(
    m: mjx.Model,
    d: mjx.Data,
    pairs: GeomPairs,
    k: int,
    prefilter: int,
    skip: jax.Array | np.ndarray | None,
) -> jax.Array:
    """Per group: indices (into ``pairs``) of the ``min(k, group size)`` smallest values of the
    ``max(prefilter, k, size / 16)`` pairs with the smallest bounds (a group that small: of
    all)."""
    xmat = d.geom_xmat.reshape(-1, 3, 3)
    out = []
    for g, (t1, t2) in enumerate(pairs.group_types.tolist()):
        lo, hi = int(pairs.group_starts[g]), int(pairs.group_starts[g + 1])
        n = hi - lo
        kg = min(k, n)
        if kg == 0:
            continue
        g1, g2 = pairs.geom1[lo:hi], pairs.geom2[lo:hi]
        fn = SAT_FUNCTIONS.get((t1, t2)) or pair_function(t1, t2)
        n_exact = max(prefilter, kg, math.ceil(K_SHARE * n))
        if n <= n_exact:  # the whole group
            sel = jnp.arange(n)
        else:
            bound = group_bounds((t1, t2), m.geom_size, d.geom_xpos, xmat, g1, g2)
            if skip is not None:
                bound = jnp.where(jnp.asarray(skip)[lo:hi], jnp.inf, bound)
            _, sel = jax.lax.top_k(-bound, n_exact)
        e1, e2 = jnp.asarray(g1)[sel], jnp.asarray(g2)[sel]
        dist = jax.vmap(fn)(m.geom_size[e1], d.geom_xpos[e1], xmat[e1],
                            m.geom_size[e2], d.geom_xpos[e2], xmat[e2])  # fmt: skip
        if skip is not None:
            dist = jnp.where(jnp.asarray(skip)[lo:hi][sel], jnp.inf, dist)
        _, pick = jax.lax.top_k(-dist, kg)
        out.append(sel[pick] + lo)
    if not out:
        return jnp.zeros((0,), dtype=jnp.int32)
    return jnp.concatenate(out).astype(jnp.int32)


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


class PairTerms(NamedTuple):
    """The candidate pairs' distances and their derivatives, before any margin: what the IK's
    clearance residuals and the retraction's penetration are both made of (one evaluation of
    the pairs serves both, :func:`relu_residual`).

    Attributes:
        dist: (n,) signed distances (box-box: the separating-axis value), environment pairs
            first, then self pairs.
        grad: (n, n_x) ``dd/dx`` over the IK's unknowns.
        valid: (n,) the pair counts: not intended, distance and gradient finite.
        is_self: (n,) numpy bool: a self pair.
    """

    dist: jax.Array
    grad: jax.Array
    valid: jax.Array
    is_self: np.ndarray


def _terms_of(
    m: mjx.Model,
    d: mjx.Data,
    pairs: GeomPairs,
    idx: jax.Array,
    k: int,
    skip: jax.Array | np.ndarray | None,
    frames: _Frames,
) -> tuple[list[jax.Array], list[jax.Array], list[jax.Array]]:
    """Per group of ``pairs``: the candidates' distances, their derivatives over the unknowns
    and whether they count; ``skip`` (n_all,) bool: pairs that never count (intended)."""
    xmat = d.geom_xmat.reshape(-1, 3, 3)
    dists, grads, valid = [], [], []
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
        fn = GRADIENT_FUNCTIONS.get((t1, t2)) or pair_function(t1, t2)
        value_grad = jax.vmap(jax.value_and_grad(fn, argnums=(1, 2, 4, 5)))
        dist, (gp1, gm1, gp2, gm2) = value_grad(
            m.geom_size[g1], d.geom_xpos[g1], xmat[g1], m.geom_size[g2], d.geom_xpos[g2], xmat[g2]
        )

        def torque(mat: jax.Array, gm: jax.Array) -> jax.Array:
            # sum_k c_k x dd/dc_k over the orientation's columns.
            return jnp.sum(jnp.cross(jnp.swapaxes(mat, -1, -2), jnp.swapaxes(gm, -1, -2)), -2)

        tq1, tq2 = torque(xmat[g1], gm1), torque(xmat[g2], gm2)
        grad_x = _rows(frames, g1, gp1, tq1) + _rows(frames, g2, gp2, tq2)
        ok = jnp.isfinite(dist) & jnp.all(jnp.isfinite(grad_x), axis=-1)
        if skip is not None:
            ok = ok & ~jnp.asarray(skip)[sel]
        dists.append(dist)
        grads.append(grad_x)
        valid.append(ok)
    return dists, grads, valid


def pair_terms(
    cctx: ClearanceContext,
    m: mjx.Model,
    d: mjx.Data,
    cand: Candidates,
    intended_env: jax.Array | np.ndarray,
    k: int,
) -> PairTerms:
    """:class:`PairTerms` of the candidate pairs ``cand`` (``d`` after kinematics and
    ``com_pos``; ``intended_env`` the environment pairs the stance intends, never counted)."""
    frames = _frames(cctx, d)
    d1, g1, v1 = _terms_of(m, d, cctx.env_pairs, cand.env, k, intended_env, frames)
    d2, g2, v2 = _terms_of(m, d, cctx.self_pairs, cand.self, k, None, frames)
    n_env = sum(x.shape[0] for x in d1)
    n_self = sum(x.shape[0] for x in d2)
    if n_env + n_self == 0:
        n_x = cctx.dof.size
        return PairTerms(
            jnp.zeros((0,)), jnp.zeros((0, n_x)), jnp.zeros((0,), bool), np.zeros(0, bool)
        )
    is_self = np.concatenate([np.zeros(n_env, bool), np.ones(n_self, bool)])
    return PairTerms(
        jnp.concatenate(d1 + d2), jnp.concatenate(g1 + g2), jnp.concatenate(v1 + v2), is_self
    )


def relu_residual(
    terms: PairTerms,
    env_margin_m: jax.Array | float,
    self_margin_m: jax.Array | float,
    weight: jax.Array | float,
) -> tuple[jax.Array, jax.Array]:
    """Weighted residuals ``relu(margin - d)`` of the pairs that count and their Jacobians
    ``-dd/dx`` (a margin of ``-inf`` leaves that kind of pair out)."""
    margin = jnp.where(terms.is_self, self_margin_m, env_margin_m)
    live = terms.valid & (terms.dist < margin)
    r = jnp.where(live, margin - terms.dist, 0.0)
    jac = jnp.where(live[:, None], -terms.grad, 0.0)
    return r * weight, jac * weight
