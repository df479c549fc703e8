"""Batched inverse kinematics in JAX: damped least squares (Levenberg-Marquardt) onto a stance.

``solve_ik(ictx, m, stance, goal, q_init, q_prior, weights, ...)`` moves ONE configuration so that
the stance's robot points meet their world points and its pinned link axes align (hard
residuals), the ``goal`` stance's points and axes are approached (soft residuals: the moving
limb's waypoint), and the body joints stay near ``q_prior`` (posture regularization). Joint limits
of the model's variant are enforced by projection after every step (projected LM). With a
collision gain, a configuration that penetrates (``P = sum relu(c - d)^2`` over every checked
geom pair, environment and self, except the pairs the stance intends) takes a Gauss-Newton step
on P instead, along P's gradient projected onto the null space of the contact Jacobian, and the
LM steps again once it is clear: the retraction step of the paper's Algorithm 1 (like Iterative
Constraint Enforcement). P and its gradient come from the clearance residuals of the candidate
pairs (:mod:`ladderjax.planner.clearance`: the closest pairs of each type group, refreshed every
few iterations, their distance gradients chained through the geoms' Jacobians), which equal
:func:`penetration` and its autodiff gradient wherever every penetrating pair is a candidate, at
a small fraction of the cost of differentiating all 5390 pair distances.

The unknowns are the floating base (6 dofs: world linear, body-frame angular, as MuJoCo's free
joint velocity) and the 27 body joints; the fingers keep their values. Pure and written for one
sample; batch with ``jax.vmap`` at the edge.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.check import CheckContext, intended_pairs
from ladderjax.feasibility.contact import axes_world, points_world
from ladderjax.feasibility.holds import MAX_CONTACTS, Stance
from ladderjax.feasibility.pairs import pair_distances, subtree_bodies
from ladderjax.planner import clearance as clr
from ladderjax.planner.clearance import ClearanceContext, make_clearance_context
from ladderjax.robot.names import BODY_JOINTS, ROOT_JOINT

N_ROOT_DOF = 6
LIMIT_INSET_RAD = 1e-3  # the IK keeps joints this far inside their ranges


@dataclass(frozen=True, eq=False)
class IKContext:
    """Static indices of one model structure (numpy; closed over by jitted code).

    Attributes:
        dof: (n_x,) the dofs the IK moves: the root's 6, then the body joints' (``BODY_JOINTS``).
        root_qpos_adr: () qpos address of the root's position (quaternion follows at +3).
        body_qpos_adr: (27,) qpos addresses of the body joints.
        body_jnt: (27,) their joint ids (for the variant's ranges).
        robot_bodies: (n_b,) bodies of the robot (the subtree of body 1), for the CoM.
        check: The feasibility check's context (pair lists for the collision residual).
        clearance: Static data of the clearance residual (:mod:`ladderjax.planner.clearance`).
    """

    dof: np.ndarray
    root_qpos_adr: int
    body_qpos_adr: np.ndarray
    body_jnt: np.ndarray
    robot_bodies: np.ndarray
    check: CheckContext
    clearance: ClearanceContext


def make_ik_context(model: mujoco.MjModel, check: CheckContext) -> IKContext:
    """IK indices of a compiled scene."""
    root = model.joint(ROOT_JOINT)
    root_dof = int(root.dofadr[0])
    body_jnt = np.array([model.joint(j).id for j in BODY_JOINTS], dtype=np.int32)
    dof = np.concatenate(
        [np.arange(root_dof, root_dof + N_ROOT_DOF), model.jnt_dofadr[body_jnt]]
    ).astype(np.int32)
    return IKContext(
        dof=dof,
        root_qpos_adr=int(root.qposadr[0]),
        body_qpos_adr=model.jnt_qposadr[body_jnt].astype(np.int32),
        body_jnt=body_jnt,
        robot_bodies=np.array(sorted(subtree_bodies(model, 1)), dtype=np.int32),
        check=check,
        clearance=make_clearance_context(model, check.env_pairs, check.self_pairs, dof),
    )


class IKWeights(NamedTuple):
    """Residual weights (per metre for points, per unit for axes, per radian for joints).

    Attributes:
        contact: Hard contact points and axes of the stance.
        goal: Soft goal points and axes (the moving limb's waypoint).
        posture: Body joints toward the prior.
        root: Root position (per m) and orientation (per rad) toward the prior.
        com: Horizontal centre of mass toward the prior's (per m): keeps the seed's balance.
        collision: Gain of the retraction step (0: plain IK; 1: a full Gauss-Newton step on the
            penetration; while penetrating, the retraction replaces the LM step).
        collision_self: Include the self pairs in the penetration residual.
        collision_all_pairs: The retraction's penetration and gradient over every checked pair
            by autodiff through kinematics and the distances (the reference the candidate
            pairs are tested against, many times the cost) instead of over the candidate pairs.
        clearance_m: Distance the collision residual pushes pairs apart to.
        damping: LM damping added to the normal equations' diagonal.
        max_step: Largest step (2-norm over the IK's unknowns) per iteration.
        polish_iters: Last iterations (of ``n_iters``) with the soft terms off (goal and
            CoM weights 0): the soft goal of an unreachable waypoint pulls the hard contacts
            off by a few mm in the weighted least squares; these steps put them back (the
            posture drawn to where the soft steps ended).
        clearance: Weight (per m) of the clearance residuals in the LM step (0: off): every
            checked pair closer than its margin (environment pairs but the intended ones,
            self pairs) is pushed apart in the same least squares as the contacts
            (:mod:`ladderjax.planner.clearance`).
        clearance_env_m: Margin of the environment pairs; ``clearance_self_m`` of the self
            pairs (the check demands > 0; the margin keeps the result clear of it).
        clearance_pairs: Candidate pairs per type-pair group (the broad phase's k).
        clearance_refresh: Iterations between refreshes of the candidates.
        clearance_prefilter: The refresh's two stages (:func:`ladderjax.planner.clearance.select`):
            exact distances for only this many pairs of each group (at least 1/16 of it), those
            with the smallest bounding-capsule bounds (0: every pair's exact distance). At 64
            the IK of 128 samples runs 2.3x faster on a 2-core CPU with the same share feasible
            (benchmarks/RESULTS.md).
    """

    contact: float = 10.0
    goal: float = 1.0
    posture: float = 0.03
    root: float = 0.03
    com: float = 0.3
    collision: float = 0.0
    collision_self: bool = False
    collision_all_pairs: bool = False
    clearance_m: float = 0.004
    damping: float = 1e-3
    max_step: float = 0.25
    polish_iters: int = 0
    clearance: float = 0.0
    clearance_env_m: float = 0.006
    clearance_self_m: float = 0.004
    clearance_pairs: int = 16
    clearance_refresh: int = 8
    clearance_prefilter: int = 64


# The weights' fields that shape a compiled program (the others may be traced arguments).
STATIC_WEIGHT_FIELDS = ("clearance_pairs", "collision_all_pairs", "clearance_prefilter")


class IKTerms(NamedTuple):
    """The terms a compiled IK program contains (static). By default they follow the weights
    (a term whose weight is 0 is left out); with traced weights (:func:`weight_arguments`) the
    program holds the terms named here and a weight of 0 turns one off at run time, so that the
    IK with clearance and the retraction can be one program.

    Attributes:
        clearance: The clearance residuals in the LM step.
        retraction: The retraction step on the penetration (skipped where ``collision`` is 0).
    """

    clearance: bool
    retraction: bool


def ik_terms(w: IKWeights) -> IKTerms:
    """The terms of weights given as numbers: those with a positive weight."""
    return IKTerms(clearance=w.clearance > 0.0, retraction=w.collision > 0.0)


def weight_arguments(w: IKWeights) -> IKWeights:
    """``w`` as arguments of a compiled program: numpy scalars, the static fields
    (:data:`STATIC_WEIGHT_FIELDS`) ``None``; :func:`with_static` restores them."""
    return IKWeights._make(
        None if f in STATIC_WEIGHT_FIELDS else np.asarray(getattr(w, f)) for f in IKWeights._fields
    )


def with_static(traced: IKWeights, w: IKWeights) -> IKWeights:
    """The traced weights ``traced`` with the static fields of ``w``."""
    return traced._replace(**{f: getattr(w, f) for f in STATIC_WEIGHT_FIELDS})


def _quat_mul(a: jax.Array, b: jax.Array) -> jax.Array:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return jnp.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def _quat_exp(omega: jax.Array) -> jax.Array:
    """Unit quaternion of the rotation vector ``omega`` (safe at 0)."""
    angle = jnp.sqrt(jnp.sum(omega**2) + 1e-30)
    half = 0.5 * angle
    return jnp.concatenate([jnp.cos(half)[None], jnp.sin(half) / angle * omega])


def _quat_log(q: jax.Array) -> jax.Array:
    """Rotation vector of a unit quaternion (shortest: w >= 0)."""
    q = jnp.where(q[0] < 0, -q, q)
    v = q[1:]
    s = jnp.sqrt(jnp.sum(v**2) + 1e-30)
    return 2.0 * jnp.arctan2(s, q[0]) / s * v


def integrate(ictx: IKContext, qpos: jax.Array, dx: jax.Array) -> jax.Array:
    """Move ``qpos`` by the step ``dx`` (n_x,) over the IK's unknowns (root: world linear,
    body-frame angular, as MuJoCo's ``mj_integratePos``)."""
    a = ictx.root_qpos_adr
    pos = qpos[a : a + 3] + dx[:3]
    quat = _quat_mul(qpos[a + 3 : a + 7], _quat_exp(dx[3:6]))
    quat = quat / jnp.linalg.norm(quat)
    q = qpos.at[a : a + 3].set(pos).at[a + 3 : a + 7].set(quat)
    return q.at[ictx.body_qpos_adr].add(dx[N_ROOT_DOF:])


def clamp_to_limits(
    ictx: IKContext, m: mjx.Model, qpos: jax.Array, inset_rad: float = LIMIT_INSET_RAD
) -> jax.Array:
    """Project the body joints into the variant's ranges (``inset_rad`` inside them)."""
    rng = m.jnt_range[ictx.body_jnt]
    q = qpos[ictx.body_qpos_adr]
    return qpos.at[ictx.body_qpos_adr].set(
        jnp.clip(q, rng[:, 0] + inset_rad, rng[:, 1] - inset_rad)
    )


def stance_residual(
    m: mjx.Model, d: mjx.Data, stance: Stance, dof: np.ndarray, weight: float
) -> tuple[jax.Array, jax.Array]:
    """Weighted residuals (points then axes) and their Jacobians over ``dof``."""
    pts = points_world(d.xpos, d.xmat, stance)  # (4, K, 3)
    live = (stance.contact_mask & stance.active[:, None]).astype(pts.dtype)
    r_pts = (pts - stance.point_world_m) * live[..., None] * weight

    def jac_point(b: jax.Array, p: jax.Array) -> tuple[jax.Array, jax.Array]:
        jacp, jacr = mjx.jac(m, d, p, b)
        return jacp[dof], jacr[dof]  # (n_x, 3)

    bodies = jnp.repeat(stance.body_id, MAX_CONTACTS)
    jp, jr = jax.vmap(jac_point)(bodies, pts.reshape(-1, 3))  # (4K, n_x, 3)
    j_pts = jp * (live.reshape(-1) * weight)[:, None, None]

    axes = axes_world(d.xmat, stance)  # (4, A, 3)
    alive = (stance.axis_mask & stance.active[:, None]).astype(pts.dtype)
    r_ax = (axes - stance.axis_world) * alive[..., None] * weight
    jr_limb = jr.reshape(4, MAX_CONTACTS, -1, 3)[:, 0]  # (4, n_x, 3): same body per limb
    # d(R a)/dx_j = w_j x (R a), w_j the dof's world angular velocity column.
    j_ax = jnp.cross(jr_limb[:, None, :, :], axes[:, :, None, :])  # (4, A, n_x, 3)
    j_ax = j_ax * (alive * weight)[..., None, None]
    r = jnp.concatenate([r_pts.reshape(-1), r_ax.reshape(-1)])
    jac = jnp.concatenate(
        [
            jnp.transpose(j_pts, (0, 2, 1)).reshape(-1, dof.size),
            jnp.transpose(j_ax, (0, 1, 3, 2)).reshape(-1, dof.size),
        ]
    )
    return r, jac


def penetration(
    ictx: IKContext,
    m: mjx.Model,
    stance: Stance,
    qpos: jax.Array,
    clearance_m: float,
    with_self: bool = False,
) -> jax.Array:
    """``sum relu(clearance - d)^2`` over the checked environment pairs (intended pairs of
    ``stance`` skipped) and, with ``with_self``, the self pairs (4x the cost), box-box pairs by
    their separating-axis value: the definition of what the retraction drives to zero
    (:func:`penetration_and_gradient` evaluates it over the candidate pairs)."""
    d = mjx.kinematics(m, mjx.make_data(m).replace(qpos=qpos))
    ctx = ictx.check
    env = pair_distances(m, d.geom_xpos, d.geom_xmat, ctx.env_pairs, clr.SAT_FUNCTIONS)
    env = jnp.where(intended_pairs(ctx, stance), jnp.inf, env)
    pen = jnp.maximum(clearance_m - env, 0.0)
    if with_self:
        selfd = pair_distances(m, d.geom_xpos, d.geom_xmat, ctx.self_pairs, clr.SAT_FUNCTIONS)
        pen = jnp.concatenate([pen, jnp.maximum(clearance_m - selfd, 0.0)])
    return jnp.sum(pen**2)


def penetration_and_gradient(
    ictx: IKContext,
    m: mjx.Model,
    d: mjx.Data,
    stance: Stance,
    cand: clr.Candidates,
    k: int,
    clearance_m: float,
    with_self: bool = False,
) -> tuple[jax.Array, jax.Array]:
    """:func:`penetration` over the candidate pairs ``cand`` (``k`` per type group) and its
    gradient (n_x,) with respect to the IK's unknowns (``d`` after kinematics and
    ``com_pos``): the clearance residuals ``r = relu(clearance - d)`` give ``P = |r|^2`` and
    ``dP/dx = 2 J^T r``."""
    intended = intended_pairs(ictx.check, stance)
    terms = clr.pair_terms(ictx.clearance, m, d, cand, intended, k)
    return _penetration_of(terms, clearance_m, with_self)


def _penetration_of(
    terms: clr.PairTerms, clearance_m: jax.Array | float, with_self: jax.Array | bool
) -> tuple[jax.Array, jax.Array]:
    """``P`` and ``dP/dx`` of :func:`penetration_and_gradient` from the pairs' terms."""
    self_m = jnp.where(with_self, clearance_m, -jnp.inf)
    r, jac = clr.relu_residual(terms, clearance_m, self_m, 1.0)
    return jnp.sum(r**2), 2.0 * (jac.T @ r)


def _posture_residual(
    ictx: IKContext, qpos: jax.Array, q_prior: jax.Array, w: IKWeights
) -> tuple[jax.Array, jax.Array]:
    a = ictx.root_qpos_adr
    r_body = (qpos[ictx.body_qpos_adr] - q_prior[ictx.body_qpos_adr]) * w.posture
    r_pos = (qpos[a : a + 3] - q_prior[a : a + 3]) * w.root
    rel = _quat_mul(
        q_prior[a + 3 : a + 7] * jnp.array([1.0, -1.0, -1.0, -1.0]), qpos[a + 3 : a + 7]
    )
    r_rot = _quat_log(rel) * w.root
    r = jnp.concatenate([r_pos, r_rot, r_body])
    n_x = ictx.dof.size
    jac = jnp.eye(n_x) * jnp.concatenate(
        [jnp.full(N_ROOT_DOF, w.root), jnp.full(n_x - N_ROOT_DOF, w.posture)]
    )
    return r, jac


def robot_com(m: mjx.Model, d: mjx.Data) -> jax.Array:
    """Centre of mass of the robot (the subtree of body 1) after ``com_pos``."""
    return d.subtree_com[1]


def _com_residual(
    ictx: IKContext, m: mjx.Model, d: mjx.Data, com_prior_m: jax.Array, weight: float
) -> tuple[jax.Array, jax.Array]:
    """Horizontal CoM residual and its Jacobian (mass-weighted body-COM Jacobians)."""
    bodies = ictx.robot_bodies
    jp = jax.vmap(lambda b: mjx.jac(m, d, d.xipos[b], b)[0][ictx.dof])(bodies)  # (nb, n_x, 3)
    mass = m.body_mass[bodies]
    jac = jnp.einsum("b,bxk->kx", mass, jp) / jnp.sum(mass)  # (3, n_x)
    r = (robot_com(m, d) - com_prior_m)[:2] * weight
    return r, jac[:2] * weight


def _bounded_step(
    ictx: IKContext, m: mjx.Model, qpos: jax.Array, hess: jax.Array, grad: jax.Array
) -> jax.Array:
    """The LM step ``-hess^-1 grad`` with the joint limits as an active set: body joints whose
    step would leave their range move to the bound (``LIMIT_INSET_RAD`` inside) and are held
    there while the other unknowns are solved again, so the limit does not undo the step's
    contact correction (clipping after the step would)."""
    dx = -jnp.linalg.solve(hess, grad)
    rng = m.jnt_range[ictx.body_jnt]
    q = qpos[ictx.body_qpos_adr]
    lo = rng[:, 0] + LIMIT_INSET_RAD - q
    hi = rng[:, 1] - LIMIT_INSET_RAD - q
    body = dx[N_ROOT_DOF:]
    blocked_body = (body < lo) | (body > hi)
    blocked = jnp.concatenate([jnp.zeros(N_ROOT_DOF, bool), blocked_body])
    fixed = jnp.concatenate([jnp.zeros(N_ROOT_DOF), jnp.clip(body, lo, hi)])
    fixed = jnp.where(blocked, fixed, 0.0)
    free = (~blocked).astype(hess.dtype)
    # Free rows: H_ff dx_f = -(g_f + H_fb dx_b); blocked rows: dx_b as fixed.
    h2 = hess * free[:, None] * free[None, :] + jnp.diag(1.0 - free)
    rhs = (-(grad + hess @ fixed)) * free + fixed
    return jnp.linalg.solve(h2, rhs)


def ik_step(
    ictx: IKContext,
    m: mjx.Model,
    stance: Stance,
    goal: Stance,
    qpos: jax.Array,
    q_prior: jax.Array,
    com_prior_m: jax.Array,
    w: IKWeights,
    cand: clr.Candidates | None = None,
    terms: IKTerms | None = None,
) -> jax.Array:
    """One projected LM step (with ``cand``: the clearance residuals of those pairs too, and
    the retraction's penetration over them rather than over every pair; one evaluation of the
    pairs serves both). ``terms``: the terms to compute (default :func:`ik_terms` of ``w``)."""
    terms = ik_terms(w) if terms is None else terms
    d = mjx.kinematics(m, mjx.make_data(m).replace(qpos=qpos))
    d = mjx.com_pos(m, d)
    r1, j1 = stance_residual(m, d, stance, ictx.dof, w.contact)
    r2, j2 = stance_residual(m, d, goal, ictx.dof, w.goal)
    r3, j3 = _posture_residual(ictx, qpos, q_prior, w)
    r4, j4 = _com_residual(ictx, m, d, com_prior_m, w.com)
    parts_r, parts_j = [r1, r2, r3, r4], [j1, j2, j3, j4]
    pairs = None
    if cand is not None and (terms.clearance or (terms.retraction and not w.collision_all_pairs)):
        intended = intended_pairs(ictx.check, stance)
        pairs = clr.pair_terms(ictx.clearance, m, d, cand, intended, w.clearance_pairs)
    if pairs is not None and terms.clearance:
        r5, j5 = clr.relu_residual(pairs, w.clearance_env_m, w.clearance_self_m, w.clearance)
        parts_r.append(r5)
        parts_j.append(j5)
    r = jnp.concatenate(parts_r)
    jac = jnp.concatenate(parts_j)
    hess = jac.T @ jac
    grad = jac.T @ r
    n_x = ictx.dof.size
    dx = _bounded_step(ictx, m, qpos, hess + w.damping * jnp.eye(n_x), grad)
    if terms.retraction:

        def retraction(dx: jax.Array) -> jax.Array:
            # Retraction (like Iterative Constraint Enforcement): a Gauss-Newton step that
            # drives the penetration P to zero, dx = -2 P g / |g|^2 along the gradient g of P
            # projected onto the null space of the contact Jacobian (the holds stay where they
            # are), added to the LM step.
            if pairs is None or w.collision_all_pairs:  # by autodiff, every pair

                def pen_fn(dx: jax.Array) -> jax.Array:
                    q = integrate(ictx, qpos, dx)
                    return penetration(ictx, m, stance, q, w.clearance_m, w.collision_self)

                pen, g = jax.value_and_grad(pen_fn)(jnp.zeros(n_x, qpos.dtype))
            else:
                pen, g = _penetration_of(pairs, w.clearance_m, w.collision_self)
            # Joints at a bound that the descent direction -g pushes further out are held, as
            # the contacts are: their unit rows join the contact Jacobian of the projection.
            rng = m.jnt_range[ictx.body_jnt]
            q_b = qpos[ictx.body_qpos_adr]
            g_b = g[N_ROOT_DOF:]
            at_lo = (q_b <= rng[:, 0] + 2.0 * LIMIT_INSET_RAD) & (g_b > 0.0)
            at_hi = (q_b >= rng[:, 1] - 2.0 * LIMIT_INSET_RAD) & (g_b < 0.0)
            held = jnp.concatenate([jnp.zeros(N_ROOT_DOF), (at_lo | at_hi).astype(g.dtype)])
            jc = jnp.concatenate([j1, jnp.diag(held)])
            # The 0 * sum(dx) orders this solve after the LM one: jaxlib's CPU backend can
            # deadlock with two batched LAPACK calls in flight at once.
            reg = 1e-6 + 0.0 * jnp.sum(dx)
            g_null = g - jc.T @ jnp.linalg.solve(jc @ jc.T + reg * jnp.eye(jc.shape[0]), jc @ g)
            step = -2.0 * pen * g_null / (jnp.sum(g_null**2) + 1e-12)
            return dx + step * w.collision * (pen > 0.0)

        if isinstance(w.collision, (int, float)):
            dx = retraction(dx)
        else:  # a traced gain, the same for every sample: a branch, not computed at 0
            dx = jax.lax.cond(w.collision > 0.0, retraction, lambda dx: dx, dx)
    norm = jnp.linalg.norm(dx)
    dx = dx * jnp.minimum(1.0, w.max_step / (norm + 1e-12))
    dx = jnp.where(jnp.all(jnp.isfinite(dx)), dx, 0.0)
    return clamp_to_limits(ictx, m, integrate(ictx, qpos, dx))


def solve_ik(
    ictx: IKContext,
    m: mjx.Model,
    stance: Stance,
    goal: Stance,
    q_init: jax.Array,
    q_prior: jax.Array,
    weights: IKWeights,
    n_iters: int,
    posture_scale: jax.Array | float = 1.0,
    com_shift_m: jax.Array | None = None,
    com_scale: jax.Array | float = 1.0,
    terms: IKTerms | None = None,
) -> jax.Array:
    """``n_iters`` projected LM steps from ``q_init`` (see the module docstring).

    Args:
        ictx: Static indices (:func:`make_ik_context`).
        m: The MJX model of the variant (traced).
        stance: Holds to meet (hard residuals).
        goal: Holds to approach (soft; an all-inactive stance for none).
        q_init: (nq,) start.
        q_prior: (nq,) posture the body joints and root are drawn to.
        weights: Residual weights (static).
        n_iters: Iterations, the last ``weights.polish_iters`` of them polish (may be traced).
        posture_scale: Factor on the posture and root weights (may be traced): below 1 for a
            waypoint, whose soft goal may lie a long way from the prior (a hand raised 10 cm
            above its hold from a stretched pose).
        com_shift_m: (2,) horizontal shift of the CoM target from the prior's CoM (None: 0),
            e.g. toward the holds that must carry the robot next.
        com_scale: Factor on the CoM weight (may be traced): above 1 to move the CoM.
        terms: The terms of the program (default :func:`ik_terms` of ``weights``); given,
            the weights but :data:`STATIC_WEIGHT_FIELDS` may be traced.

    Returns:
        (nq,) the configuration, within the variant's joint ranges.
    """
    weights = weights._replace(
        posture=weights.posture * posture_scale,
        root=weights.root * posture_scale,
        com=weights.com * com_scale,
    )
    q0 = clamp_to_limits(ictx, m, q_init)
    d = mjx.com_pos(m, mjx.kinematics(m, mjx.make_data(m).replace(qpos=q_prior)))
    com_prior = robot_com(m, d)
    if com_shift_m is not None:
        com_prior = com_prior.at[:2].add(com_shift_m)
    first_polish = n_iters - weights.polish_iters

    terms = ik_terms(weights) if terms is None else terms
    # Candidate pairs serve the clearance residuals and the retraction's penetration.
    with_candidates = terms.clearance or (terms.retraction and not weights.collision_all_pairs)

    def candidates(q: jax.Array) -> clr.Candidates:
        d = mjx.kinematics(m, mjx.make_data(m).replace(qpos=q))
        intended = intended_pairs(ictx.check, stance)
        return clr.select(
            ictx.clearance, m, d, intended, weights.clearance_pairs, weights.clearance_prefilter
        )

    def body(i, carry):
        # One loop body for both phases (a second loop would compile the step twice). The
        # polish draws the posture to where the soft phase ended, not to the prior: it only
        # restores the contacts.
        q, anchor, cand = carry
        anchor = jnp.where(i == first_polish, q, anchor)
        soft = i < first_polish
        w = weights._replace(
            goal=jnp.where(soft, weights.goal, 0.0), com=jnp.where(soft, weights.com, 0.0)
        )
        prior = jnp.where(soft, q_prior, anchor)
        if with_candidates:
            # The broad phase every ``clearance_refresh`` iterations (the loop index is not
            # batched, so under vmap this stays a branch, not a select of both).
            refresh = (i % weights.clearance_refresh == 0) & (i > 0)
            cand = jax.lax.cond(refresh, candidates, lambda _: cand, q)
        q = ik_step(
            ictx, m, stance, goal, q, prior, com_prior, w, cand if with_candidates else None, terms
        )
        return q, anchor, cand

    cand0 = candidates(q0) if with_candidates else clr.Candidates(jnp.zeros(0), jnp.zeros(0))
    return jax.lax.fori_loop(0, n_iters, body, (q0, q0, cand0))[0]
