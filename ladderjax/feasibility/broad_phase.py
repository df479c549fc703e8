"""Broad phase of the check's collision distances: a lower bound of every pair's distance from
bounding capsules, and exact distances only for the pairs a bound cannot clear.

Every geom gets a bounding capsule from its type and (traced) size: a sphere is a point segment
with its radius; a capsule and a cylinder are their axis segment with their radius; a box is a
segment along its longest half-size with the norm of the other two as radius; an ellipsoid is a
point with its largest half-size. A pair's bound is the distance of the two segments minus the
two radii; a plane pair's is the height of the capsule's lowest point above the plane. A bound
never exceeds the pair's exact signed distance (less a rounding allowance of
:data:`BOUND_SLACK_M`), whatever the configuration: tests/test_broad_phase.py checks it against
the exact distances on random configurations near the ladder.

:func:`pruned_distances` computes the exact distance of the ``k`` pairs with the smallest bounds
of each type group (:func:`group_k`: fixed sizes, so shapes stay static under ``jit``). A
skipped pair keeps its bound where the bound is >= 0 (the pair is apart: an exact distance is at
least the bound, and the separating-axis box-box value is >= 0), and ``-inf`` where it is not
(nothing is known of a pair whose bounding capsules overlap). Where the smallest value of that
array is >= the clearance, every pair clears it; where it falls on a pair computed exactly, it
is the exact smallest value, at the same index. In both cases (:func:`verdict_is_exact`) the
collision verdict equals that of every exact distance, and where the verdict is a collision so
do its margin and worst pair. Otherwise the caller must compute every distance
(:func:`ladderjax.feasibility.check.check_pruned` says so; the planner's engine then checks the
whole batch exactly).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.errors import ModelError
from ladderjax.feasibility.distance import PairFn, pair_function
from ladderjax.feasibility.pairs import GeomPairs

# Our choices: exact distances for at least this many pairs of each type group, plus this share
# of the group (a group smaller than that is computed whole).
K_MIN = 8
K_SHARE = 1.0 / 16.0
# Rounding allowance subtracted from every bound (m): the segment distance is computed in the
# working precision, and a bound must stay below the exact distance.
BOUND_SLACK_M = 1e-6

_SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _PLANE = (
    int(mujoco.mjtGeom.mjGEOM_SPHERE),
    int(mujoco.mjtGeom.mjGEOM_CAPSULE),
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID),
    int(mujoco.mjtGeom.mjGEOM_CYLINDER),
    int(mujoco.mjtGeom.mjGEOM_BOX),
    int(mujoco.mjtGeom.mjGEOM_PLANE),
)


def group_k(n_pairs: int) -> int:
    """Pairs of a type group of ``n_pairs`` whose distance is computed exactly."""
    return min(n_pairs, K_MIN + math.ceil(K_SHARE * n_pairs))


def bounding_capsules(
    geom_type: int, size: jax.Array, mat: jax.Array
) -> tuple[jax.Array, jax.Array, jax.Array]:
    """Bounding capsules of geoms of one type, about their centres.

    Args:
        geom_type: The geoms' ``mjtGeom`` type (static; not a plane).
        size: (n, 3) geom sizes (MuJoCo's convention per type).
        mat: (n, 3, 3) world orientations.

    Returns:
        ``axis`` (n, 3) unit segment directions, ``half_m`` (n,) segment half-lengths and
        ``radius_m`` (n,) radii: each geom lies within ``radius_m`` of the segment
        ``centre +- half_m * axis``.
    """
    z_axis = mat[:, :, 2]
    if geom_type == _SPHERE:
        return z_axis, jnp.zeros_like(size[:, 0]), size[:, 0]
    if geom_type in (_CAPSULE, _CYLINDER):
        return z_axis, size[:, 1], size[:, 0]
    if geom_type == _ELLIPSOID:
        return z_axis, jnp.zeros_like(size[:, 0]), jnp.max(size, axis=1)
    if geom_type == _BOX:
        longest = jnp.argmax(size, axis=1)
        half = jnp.max(size, axis=1)
        rest_sq = jnp.maximum(jnp.sum(size * size, axis=1) - half * half, 0.0)
        axis = jnp.take_along_axis(mat, longest[:, None, None], axis=2)[:, :, 0]
        return axis, half, jnp.sqrt(rest_sq)
    raise ModelError(
        f"broad phase: geom type {mujoco.mjtGeom(geom_type).name} has no bounding capsule; "
        "expected sphere, capsule, ellipsoid, cylinder or box"
    )


def _dot(u: jax.Array, v: jax.Array) -> jax.Array:
    return jnp.sum(u * v, axis=-1)


def segment_distance(
    c1: jax.Array, u1: jax.Array, h1: jax.Array, c2: jax.Array, u2: jax.Array, h2: jax.Array
) -> jax.Array:
    """Distance between the segments ``c1 + s u1`` (|s| <= h1) and ``c2 + t u2`` (|t| <= h2),
    unit directions, batched over the leading axis: the closest points by clamping each
    parameter in turn (the parallel case included), exact up to rounding."""
    r = c1 - c2
    b = _dot(u1, u2)
    c = _dot(u1, r)
    f = _dot(u2, r)
    denom = 1.0 - b * b
    parallel = denom < 1e-12
    s = jnp.where(parallel, 0.0, (b * f - c) / jnp.where(parallel, 1.0, denom))
    s = jnp.clip(s, -h1, h1)
    t = jnp.clip(b * s + f, -h2, h2)
    s = jnp.clip(b * t - c, -h1, h1)
    t = jnp.clip(b * s + f, -h2, h2)
    gap = r + s[:, None] * u1 - t[:, None] * u2
    return jnp.sqrt(jnp.maximum(_dot(gap, gap), 0.0))


def group_bounds(
    types: tuple[int, int],
    size: jax.Array,
    geom_xpos: jax.Array,
    geom_xmat: jax.Array,
    g1: np.ndarray,
    g2: np.ndarray,
) -> jax.Array:
    """(n,) lower bounds of the signed distances of pairs ``(g1, g2)`` of one type group
    (``types``, ascending: a plane is ``g1``)."""
    t1, t2 = types
    if t2 == _PLANE:
        raise ModelError("broad phase: a plane-plane pair has no distance to bound")
    axis2, half2, radius2 = bounding_capsules(t2, size[g2], geom_xmat[g2])
    if t1 == _PLANE:
        normal = geom_xmat[g1][:, :, 2]
        height = _dot(normal, geom_xpos[g2] - geom_xpos[g1])
        lowest = height - half2 * jnp.abs(_dot(normal, axis2))
        return lowest - radius2 - BOUND_SLACK_M
    axis1, half1, radius1 = bounding_capsules(t1, size[g1], geom_xmat[g1])
    apart = segment_distance(geom_xpos[g1], axis1, half1, geom_xpos[g2], axis2, half2)
    return apart - radius1 - radius2 - BOUND_SLACK_M


def pair_bounds(
    m: mjx.Model, geom_xpos: jax.Array, geom_xmat: jax.Array, pairs: GeomPairs
) -> jax.Array:
    """(pairs.size,) lower bounds of every pair's signed distance, in the order of ``pairs``."""
    geom_xmat = geom_xmat.reshape(-1, 3, 3)
    out = []
    for k, (t1, t2) in enumerate(pairs.group_types.tolist()):
        lo, hi = int(pairs.group_starts[k]), int(pairs.group_starts[k + 1])
        g1, g2 = pairs.geom1[lo:hi], pairs.geom2[lo:hi]
        out.append(group_bounds((t1, t2), m.geom_size, geom_xpos, geom_xmat, g1, g2))
    if not out:
        return jnp.zeros((0,), dtype=geom_xpos.dtype)
    return jnp.concatenate(out)


def pruned_distances(
    m: mjx.Model,
    geom_xpos: jax.Array,
    geom_xmat: jax.Array,
    pairs: GeomPairs,
    overrides: Mapping[tuple[int, int], PairFn] | None = None,
    skip: jax.Array | np.ndarray | None = None,
) -> tuple[jax.Array, jax.Array]:
    """Pair distances of one configuration, exact for the pairs a bound cannot clear.

    Args:
        m, geom_xpos, geom_xmat, pairs, overrides: As for
            :func:`ladderjax.feasibility.pairs.pair_distances`.
        skip: (pairs.size,) bool, pairs that do not count (their value is ``+inf``, e.g. the
            pairs a hold intends), or None.

    Returns:
        ``distance_m`` (pairs.size,): per pair, the exact signed distance for the
        :func:`group_k` pairs of each type group with the smallest bounds; for the others their
        bound where it is >= 0, else ``-inf``; ``+inf`` where ``skip``. And ``selected``
        (pairs.size,) bool, the pairs computed exactly. See :func:`verdict_is_exact`.
    """
    geom_xmat = geom_xmat.reshape(-1, 3, 3)
    values, chosen = [], []
    for k, (t1, t2) in enumerate(pairs.group_types.tolist()):
        lo, hi = int(pairs.group_starts[k]), int(pairs.group_starts[k + 1])
        g1, g2 = pairs.geom1[lo:hi], pairs.geom2[lo:hi]
        bound = group_bounds((t1, t2), m.geom_size, geom_xpos, geom_xmat, g1, g2)
        if skip is not None:
            bound = jnp.where(skip[lo:hi], jnp.inf, bound)
        kept = jnp.where(bound >= 0.0, bound, -jnp.inf)  # a skipped pair's value
        n_exact = group_k(hi - lo)
        _, idx = jax.lax.top_k(-bound, n_exact)
        e1, e2 = jnp.asarray(g1)[idx], jnp.asarray(g2)[idx]
        fn = (overrides or {}).get((t1, t2)) or pair_function(t1, t2)
        exact = jax.vmap(fn)(
            m.geom_size[e1], geom_xpos[e1], geom_xmat[e1],
            m.geom_size[e2], geom_xpos[e2], geom_xmat[e2],
        )  # fmt: skip
        if skip is not None:
            exact = jnp.where(skip[lo:hi][idx], jnp.inf, exact)
        values.append(kept.at[idx].set(exact))
        chosen.append(jnp.zeros(hi - lo, dtype=bool).at[idx].set(True))
    if not values:
        empty = jnp.zeros((0,), dtype=geom_xpos.dtype)
        return empty, jnp.zeros((0,), dtype=bool)
    return jnp.concatenate(values), jnp.concatenate(chosen)


def verdict_is_exact(distance_m: jax.Array, selected: jax.Array, clearance_m: float) -> jax.Array:
    """() bool: :func:`pruned_distances`' array gives the verdict of every exact distance
    (``min >= clearance_m``) and, where that fails, its margin and worst pair: its minimum is
    >= ``clearance_m``, or falls on a pair computed exactly, or is ``+inf`` (or there are no
    pairs). The skipped pairs' values must be lower bounds of theirs (the module docstring)."""
    if distance_m.shape[0] == 0:
        return jnp.asarray(True)
    worst = jnp.argmin(distance_m)
    low = distance_m[worst]
    return (low >= clearance_m) | selected[worst] | jnp.isposinf(low)
