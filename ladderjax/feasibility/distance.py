"""Signed distances between MuJoCo primitives (plane, sphere, capsule, box) in pure JAX.

Every function takes two geoms as MuJoCo describes them: ``size`` (3,) (sphere ``[r, -, -]``,
capsule ``[r, half_length, -]`` along its local z, box half sizes, plane: unused, the plane is
infinite with its normal along local z), ``pos`` (3,) the world centre and ``mat`` (3, 3) the
world orientation (columns = local axes, i.e. ``geom_xmat`` reshaped). Each returns the signed
distance (): the separation distance when apart, minus the penetration depth (the shortest
translation that separates them) when overlapping. Written for one pair; vmap at the edge.

Accuracy, per pair (both branches exact up to float rounding, ~1e-15 m in float64):

* plane-{sphere, capsule, box}: the plane is a half-space; the value is the height of the
  lowest point of the other geom above the plane, exact on both sides.
* sphere-sphere, sphere-capsule, capsule-capsule: point/segment distances minus the radii.
  Exact on both sides: the Minkowski difference of two points or segments is a point, segment
  or flat parallelogram, and for such a set ``S`` the signed distance to ``S + ball(r)`` is
  ``dist(S) - r`` also inside.
* sphere-box: point-box signed distance minus the radius, exact on both sides.
* capsule-box: separated, the segment-box distance is the minimum of a convex piecewise
  quadratic in the segment parameter, found in closed form (``_segment_box_closest``);
  overlapping, the segment's penetration depth is a separating-axis test over the 6 face
  normals of the box-minus-segment polytope (3 box faces, 3 box edges x segment), exact; minus
  the radius.
* box-box: separated, the minimum over the 24 edge-box distances (12 edges of each box against
  the other box); some closest pair always has a point on an edge, so this is exact.
  Overlapping, the separating-axis test over the 15 axes (6 faces, 9 edge-edge cross
  products), which contain every face normal of the Minkowski difference, so the minimum
  overlap is the exact penetration depth.

Gradients: closest-point parameters and best axes are found on ``stop_gradient`` copies of the
inputs and the distance is re-evaluated there (Danskin's theorem: the gradient of a minimum is
the gradient at the minimiser); norms and divisions are guarded, so gradients are finite
wherever the value is, and where two features tie (e.g. exactly parallel faces) they are one
valid subgradient.

Speed: internally 3-vectors are tuples of scalars, so a batch of pairs is one fused elementwise
loop for XLA (small ``(3,)`` arrays, stacks and 3x3 dots would become many kernels, about 30
times slower on CPU).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco

from ladderjax.errors import ModelError, field_error

PLANE = int(mujoco.mjtGeom.mjGEOM_PLANE)
SPHERE = int(mujoco.mjtGeom.mjGEOM_SPHERE)
CAPSULE = int(mujoco.mjtGeom.mjGEOM_CAPSULE)
BOX = int(mujoco.mjtGeom.mjGEOM_BOX)

# Squared lengths below this count as zero (a guard, far below any geom size in metres).
_TINY_SQ = 1e-24
# Cross-product axes with a squared norm below this are dropped from a separating-axis test: the
# edges are parallel and the axis duplicates a face normal (it carries no information).
_AXIS_EPS_SQ = 1e-18

Vec = tuple[jax.Array, jax.Array, jax.Array]

# ----------------------------------------------------------------------------------------------
# Scalar-tuple vector algebra.


def _vec(x: jax.Array) -> Vec:
    return (x[0], x[1], x[2])


def _columns(mat: jax.Array) -> tuple[Vec, Vec, Vec]:
    """The local axes of a (3, 3) orientation."""
    return tuple((mat[0, j], mat[1, j], mat[2, j]) for j in range(3))  # type: ignore[return-value]


def _add(u: Vec, v: Vec) -> Vec:
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


def _sub(u: Vec, v: Vec) -> Vec:
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def _scale(u: Vec, s: jax.Array | float) -> Vec:
    return (u[0] * s, u[1] * s, u[2] * s)


def _dot(u: Vec, v: Vec) -> jax.Array:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(u: Vec, v: Vec) -> Vec:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _unit_cross(i: int, v: Vec) -> Vec:
    """``e_i x v`` for the unit axis ``e_i``."""
    zero = jnp.zeros_like(v[0])
    return ((zero, -v[2], v[1]), (v[2], zero, -v[0]), (-v[1], v[0], zero))[i]


def _to_local(axes: tuple[Vec, Vec, Vec], v: Vec) -> Vec:
    """Coordinates of ``v`` in the frame of ``axes`` (``mat.T @ v``)."""
    return (_dot(axes[0], v), _dot(axes[1], v), _dot(axes[2], v))


def _safe_sqrt(sq: jax.Array) -> jax.Array:
    """Square root with a finite gradient at zero (where it is 0)."""
    ok = sq > _TINY_SQ
    return jnp.where(ok, jnp.sqrt(jnp.where(ok, sq, 1.0)), 0.0)


def _safe_div(num: jax.Array, den: jax.Array) -> jax.Array:
    """``num / den`` where ``den`` is non-zero, else 0."""
    ok = jnp.abs(den) > _TINY_SQ
    return jnp.where(ok, num / jnp.where(ok, den, 1.0), 0.0)


def _excess(x: jax.Array, half: jax.Array) -> jax.Array:
    """How far ``x`` lies beyond ``[-half, half]`` (signed: negative below)."""
    return x - jnp.clip(x, -half, half)


def _argmax_weights(values: Sequence[jax.Array]) -> list[jax.Array]:
    """One-hot weights (not differentiated) of the first largest of ``values``."""
    best, best_k = values[0], jnp.zeros(jnp.shape(values[0]), jnp.int32)
    for k, v in enumerate(values[1:], start=1):
        best_k = jnp.where(v > best, k, best_k)
        best = jnp.maximum(best, v)
    return [jax.lax.stop_gradient((best_k == k).astype(best.dtype)) for k in range(len(values))]


def _select(weights: Sequence[jax.Array], vectors: Sequence[Vec]) -> Vec:
    """The vector of the one-hot ``weights`` (a weighted sum: no gather)."""
    out = _scale(vectors[0], weights[0])
    for w, v in zip(weights[1:], vectors[1:], strict=True):
        out = _add(out, _scale(v, w))
    return out


def _stopped(*args: jax.Array) -> tuple[jax.Array, ...]:
    return tuple(jax.lax.stop_gradient(a) for a in args)


def _capsule_segment(size: jax.Array, pos: jax.Array, mat: jax.Array) -> tuple[Vec, Vec]:
    """End points of a capsule's axis segment."""
    axis = _scale(_columns(mat)[2], size[1])
    centre = _vec(pos)
    return _sub(centre, axis), _add(centre, axis)


def _axis_separation(n: Vec, sep_along_n: jax.Array) -> jax.Array:
    """Separation per unit length along the unnormalised axis ``n``; ``-inf`` where ``n`` is
    degenerate (parallel edges: it duplicates a face normal)."""
    nn = _dot(n, n)
    ok = nn > _AXIS_EPS_SQ
    return jnp.where(ok, sep_along_n / jnp.sqrt(jnp.where(ok, nn, 1.0)), -jnp.inf)


# ----------------------------------------------------------------------------------------------
# Points and segments.


def _point_segment_sq(p: Vec, a: Vec, b: Vec) -> jax.Array:
    d = _sub(b, a)
    t = jnp.clip(_safe_div(_dot(_sub(p, a), d), _dot(d, d)), 0.0, 1.0)
    e = _sub(p, _add(a, _scale(d, t)))
    return _dot(e, e)


def _segment_segment_sq(a1: Vec, b1: Vec, a2: Vec, b2: Vec) -> jax.Array:
    d1, d2, r = _sub(b1, a1), _sub(b2, a2), _sub(a1, a2)
    aa, ee, bb = _dot(d1, d1), _dot(d2, d2), _dot(d1, d2)
    cc, ff = _dot(d1, r), _dot(d2, r)
    denom = aa * ee - bb * bb
    regular = denom > 1e-12 * aa * ee + _TINY_SQ
    den = jnp.where(regular, denom, 0.0)
    s = jax.lax.stop_gradient(_safe_div(bb * ff - cc * ee, den))
    t = jax.lax.stop_gradient(_safe_div(aa * ff - bb * cc, den))
    inside = regular & (s >= 0.0) & (s <= 1.0) & (t >= 0.0) & (t <= 1.0)
    e = _sub(_add(a1, _scale(d1, s)), _add(a2, _scale(d2, t)))
    interior = jnp.where(inside, _dot(e, e), jnp.inf)
    ends = (
        _point_segment_sq(a1, a2, b2),
        _point_segment_sq(b1, a2, b2),
        _point_segment_sq(a2, a1, b1),
        _point_segment_sq(b2, a1, b1),
    )
    return jnp.minimum(
        jnp.minimum(jnp.minimum(ends[0], ends[1]), jnp.minimum(ends[2], ends[3])), interior
    )


# ----------------------------------------------------------------------------------------------
# Segment and box (box frame: the box is |x_i| <= half_i).


def _segment_box_closest(a: Vec, b: Vec, half: Vec) -> jax.Array:
    """Parameter ``t`` () in [0, 1] of a point of the segment ``a + t (b - a)`` closest to the
    box ``|x_i| <= half_i`` (box frame).

    The squared distance ``g(t)`` is convex, continuously differentiable and quadratic between
    the (at most 6) parameters where a coordinate crosses a face plane. With ``L`` the largest
    of those parameters and 0, 1 where ``g' <= 0`` and ``U`` the smallest where ``g' >= 0``, no
    crossing lies strictly between them, so the minimiser is the stationary point of the one
    quadratic on ``[L, U]`` (clipped to it): exact, no sorting, no iteration.
    """
    d = _sub(b, a)
    knots = [jnp.zeros_like(a[0]), jnp.ones_like(a[0])]
    for i in range(3):
        for face in (-half[i], half[i]):
            knots.append(jnp.clip(_safe_div(face - a[i], d[i]), 0.0, 1.0))
    lower, upper = knots[0], knots[1]
    for t in knots:
        slope = sum(_excess(a[i] + t * d[i], half[i]) * d[i] for i in range(3))  # g'(t) / 2
        lower = jnp.where(slope <= 0.0, jnp.maximum(lower, t), lower)
        upper = jnp.where(slope >= 0.0, jnp.minimum(upper, t), upper)
    # upper < lower only inside a flat zero stretch, where every t in between is optimal.
    lo, hi = jnp.minimum(lower, upper), jnp.maximum(lower, upper)
    mid = 0.5 * (lo + hi)
    num = jnp.zeros_like(a[0])
    den = jnp.zeros_like(a[0])
    for i in range(3):
        p_mid = a[i] + mid * d[i]
        # Beyond a face on this piece: that coordinate's term is (a_i + t d_i - face)^2.
        active = jnp.abs(p_mid) > half[i]
        face = jnp.clip(p_mid, -half[i], half[i])
        num = num - jnp.where(active, d[i] * (a[i] - face), 0.0)
        den = den + jnp.where(active, d[i] * d[i], 0.0)
    t_star = jnp.where(den > _TINY_SQ, num / jnp.where(den > _TINY_SQ, den, 1.0), mid)
    return jnp.clip(t_star, lo, hi)


def _segment_box_gap_sq(a: Vec, b: Vec, half: Vec, t: jax.Array) -> jax.Array:
    """Squared distance () from the point ``a + t (b - a)`` to the box."""
    g = [_excess(a[i] + t * (b[i] - a[i]), half[i]) for i in range(3)]
    return g[0] * g[0] + g[1] * g[1] + g[2] * g[2]


def _segment_box_sq(a: Vec, b: Vec, half: Vec, a_s: Vec, b_s: Vec, half_s: Vec) -> jax.Array:
    """Squared segment-box distance: searched on the stopped ``*_s``, evaluated on the rest."""
    return _segment_box_gap_sq(a, b, half, _segment_box_closest(a_s, b_s, half_s))


def _segment_box_axes(d: Vec) -> list[Vec]:
    """Candidate axes (box frame) of edges x segment; the 3 face axes are handled apart."""
    return [_unit_cross(i, d) for i in range(3)]


def _segment_box_sep(n: Vec, a: Vec, b: Vec, half: Vec) -> jax.Array:
    pa, pb = _dot(n, a), _dot(n, b)
    radius = jnp.abs(n[0]) * half[0] + jnp.abs(n[1]) * half[1] + jnp.abs(n[2]) * half[2]
    sep = jnp.maximum(jnp.minimum(pa, pb) - radius, -radius - jnp.maximum(pa, pb))
    return _axis_separation(n, sep)


def _segment_box_sat(a: Vec, b: Vec, half: Vec, a_s: Vec, b_s: Vec, half_s: Vec) -> jax.Array:
    def faces(a: Vec, b: Vec, half: Vec) -> list[jax.Array]:
        return [
            jnp.maximum(jnp.minimum(a[i], b[i]) - half[i], -half[i] - jnp.maximum(a[i], b[i]))
            for i in range(3)
        ]

    axes_s = _segment_box_axes(_sub(b_s, a_s))
    weights = _argmax_weights(
        faces(a_s, b_s, half_s) + [_segment_box_sep(n, a_s, b_s, half_s) for n in axes_s]
    )
    # Re-evaluate the winner differentiably: a face's separation, or one cross axis.
    face_part = sum(w * f for w, f in zip(weights[:3], faces(a, b, half), strict=True))
    cross = _segment_box_sep(_select(weights[3:], _segment_box_axes(_sub(b, a))), a, b, half)
    in_cross = weights[3] + weights[4] + weights[5]
    return face_part + jnp.where(in_cross > 0.0, cross, 0.0)


# ----------------------------------------------------------------------------------------------
# Box and box.


class _BoxPair:
    """Box 2 seen from box 1: its axes and centre in the box-1 frame, and both half sizes."""

    def __init__(
        self, size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
        size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
    ) -> None:  # fmt: skip
        axes1, axes2 = _columns(mat1), _columns(mat2)
        self.rot: tuple[Vec, Vec, Vec] = tuple(_to_local(axes1, c) for c in axes2)  # type: ignore[assignment]
        self.t: Vec = _to_local(axes1, _sub(_vec(pos2), _vec(pos1)))
        self.h1: Vec = _vec(size1)
        self.h2: Vec = _vec(size2)

    def axes(self) -> list[Vec]:
        """The 9 edge-edge axes ``e_i x rot_j`` (box-1 frame)."""
        return [_unit_cross(i, self.rot[j]) for i in range(3) for j in range(3)]

    def separation(self, n: Vec) -> jax.Array:
        """Separation along the unnormalised axis ``n`` (box-1 frame), per unit length."""
        r2 = sum(jnp.abs(_dot(n, self.rot[j])) * self.h2[j] for j in range(3))
        r1 = jnp.abs(n[0]) * self.h1[0] + jnp.abs(n[1]) * self.h1[1] + jnp.abs(n[2]) * self.h1[2]
        return _axis_separation(n, jnp.abs(_dot(n, self.t)) - r1 - r2)

    def faces(self) -> list[jax.Array]:
        """Separations along the 3 face normals of box 1, then the 3 of box 2."""
        rot, t, h1, h2 = self.rot, self.t, self.h1, self.h2
        out = []
        for i in range(3):  # e_i: rot_j . e_i = rot[j][i]
            r2 = sum(jnp.abs(rot[j][i]) * h2[j] for j in range(3))
            out.append(jnp.abs(t[i]) - h1[i] - r2)
        for j in range(3):  # rot_j, a unit vector
            r1 = sum(jnp.abs(rot[j][i]) * h1[i] for i in range(3))
            out.append(jnp.abs(_dot(rot[j], t)) - r1 - h2[j])
        return out

    def view(self, v: int) -> tuple[Vec, tuple[Vec, Vec, Vec], Vec, Vec]:
        """(centre, axes, half size) of one box and the half size of the other, in the other's
        frame: view 0 is box 2 in the box-1 frame, view 1 box 1 in the box-2 frame."""
        if v == 0:
            return self.t, self.rot, self.h2, self.h1
        rot = self.rot
        # Axis i of box 1 has box-2 coordinates (rot[j][i])_j.
        rows = tuple((rot[0][i], rot[1][i], rot[2][i]) for i in range(3))
        return _scale(_to_local(rot, self.t), -1.0), rows, self.h1, self.h2  # type: ignore[return-value]

    def edges(self) -> list[tuple[Vec, Vec, Vec]]:
        """The 24 edges (start, end, other box's half size): the 12 of box 2 in the box-1
        frame, then the 12 of box 1 in the box-2 frame."""
        out = []
        for v in range(2):
            centre, axes, size, other = self.view(v)
            half_edges = [_scale(axes[q], size[q]) for q in range(3)]
            for k in range(3):
                j, m = (k + 1) % 3, (k + 2) % 3
                for s1 in (-1.0, 1.0):
                    side = _add(centre, _scale(half_edges[j], s1))
                    for s2 in (-1.0, 1.0):
                        mid = _add(side, _scale(half_edges[m], s2))
                        start, end = _sub(mid, half_edges[k]), _add(mid, half_edges[k])
                        out.append((start, end, other))
        return out


def _box_box_value(pair: _BoxPair) -> jax.Array:
    """Signed distance (), unrolled over axes and edges: one fused elementwise loop."""
    sat = _max_separation(pair)
    gap = None
    for start, end, half in pair.edges():
        g = _segment_box_gap_sq(start, end, half, _segment_box_closest(start, end, half))
        gap = g if gap is None else jnp.minimum(gap, g)
    assert gap is not None
    return jnp.where(sat > 0.0, _safe_sqrt(gap), sat)


def _max_separation(pair: _BoxPair) -> jax.Array:
    """The largest separation over the 15 axes (unrolled)."""
    sat = None
    for sep in pair.faces() + [pair.separation(n) for n in pair.axes()]:
        sat = sep if sat is None else jnp.maximum(sat, sep)
    assert sat is not None
    return sat


def _stacked_edges(pair: _BoxPair) -> tuple[Vec, Vec, Vec]:
    """The 24 edges of :meth:`_BoxPair.edges`, each coordinate a (24,) array."""
    edges = pair.edges()
    return tuple(  # type: ignore[return-value]
        tuple(jnp.stack([e[part][i] for e in edges], axis=-1) for i in range(3))
        for part in range(3)
    )


def _stacked_axes(pair: _BoxPair) -> tuple[jax.Array, Vec]:
    """Face separations (6,) and the edge-edge axes, each coordinate a (9,) array."""
    axes = pair.axes()
    return jnp.stack(pair.faces(), axis=-1), tuple(
        jnp.stack([n[i] for n in axes], axis=-1) for i in range(3)
    )  # type: ignore[return-value]


class _BoxBoxChoice(NamedTuple):
    """What the box-box search found (not differentiated): where to re-evaluate."""

    separated: jax.Array  # (): a separating axis exists
    axis: jax.Array  # (15,) one-hot: least-overlap axis (6 faces, then e_i x rot_j)
    edge: jax.Array  # (24,) one-hot: the closest edge
    edge_t: jax.Array  # (24,) closest parameter on each edge


def _box_box_choose(pair: _BoxPair) -> tuple[jax.Array, _BoxBoxChoice]:
    """Signed distance () and the chosen features, vectorised over axes and edges (a small
    graph, compiled in seconds; slower than :func:`_box_box_value`, used for derivatives)."""
    faces, axes = _stacked_axes(pair)
    seps = jnp.concatenate([faces, pair.separation(axes)], axis=-1)
    edges = _stacked_edges(pair)
    t = _segment_box_closest(*edges)
    gap = _segment_box_gap_sq(*edges, t)
    sat = jnp.max(seps, axis=-1)
    value = jnp.where(sat > 0.0, _safe_sqrt(jnp.min(gap, axis=-1)), sat)
    axis = jax.nn.one_hot(jnp.argmax(seps, axis=-1), 15, dtype=seps.dtype)
    edge = jax.nn.one_hot(jnp.argmin(gap, axis=-1), 24, dtype=gap.dtype)
    return value, _BoxBoxChoice(sat > 0.0, axis, edge, t)


def _box_box_at(pair: _BoxPair, choice: _BoxBoxChoice) -> jax.Array:
    """The chosen feature's signed distance, differentiable in the geometry."""
    faces, axes = _stacked_axes(pair)
    face_part = jnp.sum(choice.axis[..., :6] * faces, axis=-1)
    w = choice.axis[..., 6:]
    cross = pair.separation(tuple(jnp.sum(w * c, axis=-1) for c in axes))  # type: ignore[arg-type]
    sat = face_part + jnp.where(jnp.sum(w, axis=-1) > 0.0, cross, 0.0)
    edge = tuple(tuple(jnp.sum(choice.edge * c, axis=-1) for c in p) for p in _stacked_edges(pair))
    t = jnp.sum(choice.edge * choice.edge_t, axis=-1)
    gap = _safe_sqrt(_segment_box_gap_sq(*edge, t))  # type: ignore[arg-type]
    return jnp.where(choice.separated, gap, sat)


def box_box_sat(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Largest separation () of two boxes over the 15 axes: minus the exact penetration depth
    when overlapping, a lower bound of the distance when apart."""
    return _max_separation(_BoxPair(size1, pos1, mat1, size2, pos2, mat2))


# ----------------------------------------------------------------------------------------------
# Pair functions: (size1, pos1, mat1, size2, pos2, mat2) -> signed distance ().


def plane_sphere(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Plane (normal = local z) to sphere; exact."""
    del size1, mat2
    return _dot(_columns(mat1)[2], _sub(_vec(pos2), _vec(pos1))) - size2[0]


def plane_capsule(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Plane to capsule: lowest end cap; exact."""
    del size1
    n = _columns(mat1)[2]
    height = _dot(n, _sub(_vec(pos2), _vec(pos1)))
    return height - jnp.abs(_dot(n, _columns(mat2)[2])) * size2[1] - size2[0]


def plane_box(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Plane to box: lowest corner; exact."""
    del size1
    n = _columns(mat1)[2]
    extent = sum(jnp.abs(_dot(n, c)) * size2[i] for i, c in enumerate(_columns(mat2)))
    return _dot(n, _sub(_vec(pos2), _vec(pos1))) - extent


def sphere_sphere(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Sphere to sphere; exact."""
    del mat1, mat2
    d = _sub(_vec(pos2), _vec(pos1))
    return _safe_sqrt(_dot(d, d)) - size1[0] - size2[0]


def sphere_capsule(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Sphere to capsule; exact."""
    del mat1
    a, b = _capsule_segment(size2, pos2, mat2)
    return _safe_sqrt(_point_segment_sq(_vec(pos1), a, b)) - size1[0] - size2[0]


def sphere_box(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Sphere to box; exact (inside the box: minus the depth below the nearest face)."""
    del mat1
    p = _to_local(_columns(mat2), _sub(_vec(pos1), _vec(pos2)))
    h = _vec(size2)
    e = [_excess(p[i], h[i]) for i in range(3)]
    outside = _safe_sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    depth = jnp.minimum(
        jnp.minimum(h[0] - jnp.abs(p[0]), h[1] - jnp.abs(p[1])), h[2] - jnp.abs(p[2])
    )
    return jnp.where(depth < 0.0, outside, -depth) - size1[0]


def capsule_capsule(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Capsule to capsule; exact."""
    a1, b1 = _capsule_segment(size1, pos1, mat1)
    a2, b2 = _capsule_segment(size2, pos2, mat2)
    return _safe_sqrt(_segment_segment_sq(a1, b1, a2, b2)) - size1[0] - size2[0]


def capsule_box(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Capsule to box; exact (segment distance when apart, 6-axis SAT depth when crossing)."""

    def in_box_frame(size1, pos1, mat1, size2, pos2, mat2) -> tuple[Vec, Vec, Vec]:
        axes, centre = _columns(mat2), _vec(pos2)
        a, b = _capsule_segment(size1, pos1, mat1)
        return _to_local(axes, _sub(a, centre)), _to_local(axes, _sub(b, centre)), _vec(size2)

    args = (size1, pos1, mat1, size2, pos2, mat2)
    seg, seg_s = in_box_frame(*args), in_box_frame(*_stopped(*args))
    dist = _safe_sqrt(_segment_box_sq(*seg, *seg_s))
    return jnp.where(dist > 0.0, dist, _segment_box_sat(*seg, *seg_s)) - size1[0]


@jax.custom_jvp
def box_box(
    size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Box to box; exact (24 edge-box distances when apart, 15-axis SAT depth when overlapping).

    The value is one unrolled, fused search. Its derivative (a custom JVP, so forward and
    reverse mode both work) searches again in vectorised form, which records the chosen axis
    or edge, and differentiates only that feature: differentiating the unrolled search itself
    takes XLA minutes to compile.
    """
    return _box_box_value(_BoxPair(size1, pos1, mat1, size2, pos2, mat2))


@box_box.defjvp
def _box_box_jvp(
    primals: tuple[jax.Array, ...], tangents: tuple[jax.Array, ...]
) -> tuple[jax.Array, jax.Array]:
    value, choice = _box_box_choose(_BoxPair(*_stopped(*primals)))
    choice = jax.lax.stop_gradient(choice)
    _, tangent = jax.jvp(lambda *a: _box_box_at(_BoxPair(*a), choice), primals, tangents)
    return value, tangent


PairFn = Callable[..., jax.Array]

# Keyed by (type1, type2) with type1 <= type2 (MuJoCo's order of mjtGeom values).
PAIR_FUNCTIONS: dict[tuple[int, int], PairFn] = {
    (PLANE, SPHERE): plane_sphere,
    (PLANE, CAPSULE): plane_capsule,
    (PLANE, BOX): plane_box,
    (SPHERE, SPHERE): sphere_sphere,
    (SPHERE, CAPSULE): sphere_capsule,
    (SPHERE, BOX): sphere_box,
    (CAPSULE, CAPSULE): capsule_capsule,
    (CAPSULE, BOX): capsule_box,
    (BOX, BOX): box_box,
}


def pair_function(type1: int, type2: int) -> PairFn:
    """The distance function of a geom type pair, arguments in the order given.

    Args:
        type1: ``mujoco.mjtGeom`` value of the first geom (a static Python int).
        type2: Same for the second geom.

    Returns:
        ``f(size1, pos1, mat1, size2, pos2, mat2) -> ()`` for geoms of these types.

    Raises:
        ModelError: The pair is not one of :data:`PAIR_FUNCTIONS` (either order).
    """
    key = (int(type1), int(type2))
    flipped = (key[1], key[0])
    if key in PAIR_FUNCTIONS:
        return PAIR_FUNCTIONS[key]
    if flipped in PAIR_FUNCTIONS:
        fn = PAIR_FUNCTIONS[flipped]

        def swapped(s1, p1, m1, s2, p2, m2):
            return fn(s2, p2, m2, s1, p1, m1)

        return swapped
    names = {int(v): k for k, v in mujoco.mjtGeom.__members__.items()}
    raise field_error(
        ModelError,
        "geom type pair",
        tuple(names.get(t, t) for t in key),
        "two of mjGEOM_PLANE, mjGEOM_SPHERE, mjGEOM_CAPSULE, mjGEOM_BOX (not plane-plane)",
    )


def geom_distance(
    type1: int, size1: jax.Array, pos1: jax.Array, mat1: jax.Array,
    type2: int, size2: jax.Array, pos2: jax.Array, mat2: jax.Array,
) -> jax.Array:  # fmt: skip
    """Signed distance () between two geoms.

    Args:
        type1: ``mujoco.mjtGeom`` value of geom 1, a static Python int: each type pair traces
            to its own function.
        size1: (3,) MuJoCo size of geom 1.
        pos1: (3,) world position of geom 1.
        mat1: (3, 3) world orientation of geom 1 (columns: local axes).
        type2: Type of geom 2.
        size2: (3,) size of geom 2.
        pos2: (3,) position of geom 2.
        mat2: (3, 3) orientation of geom 2.

    Returns:
        Distance when apart (> 0), minus the penetration depth when overlapping (< 0).

    Raises:
        ModelError: Unsupported type pair.
    """
    return pair_function(type1, type2)(size1, pos1, mat1, size2, pos2, mat2)
