"""The feasibility check: is configuration q feasible at stance s for hardware variant h?

``check(ctx, m, stance, qpos)`` is written for ONE sample and is pure: the model ``m`` (an
``mjx.Model``, e.g. one lane of a stacked model of hardware variants), the stance and the
configuration are traced; ``ctx`` holds the static, structure-level data (pair lists, joint and
actuator indices) built once per model structure by :func:`make_context`. Batch at the edge with
``jax.vmap`` (see :func:`batched_check`), over samples, stances and stacked variants.

What is checked (method.md, "A feasible configuration"), each with a signed margin:

1. contacts met: every hold's robot points on their world points, its pinned axes aligned;
2. joint limits of the variant;
3. environment collision: robot geoms vs floor, rungs and stringers, except the pairs a hold
   intends (the holding link's geoms vs the geom it holds);
4. self collision on the pairs of :func:`ladderjax.feasibility.pairs.self_pairs`;
5. static equilibrium with friction, joint torque limits and finger grip, jointly, as one LP
   (:mod:`ladderjax.feasibility.equilibrium`); its margin t* is the stability margin.

Failure behaviour: NaN anywhere (input or result) makes the check infeasible with reason
``NON_FINITE``; an equilibrium LP that does not converge is infeasible (its own reason is kept
in ``equilibrium.reason``), never feasible.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.broad_phase import pruned_distances, verdict_is_exact
from ladderjax.feasibility.contact import ContactCheck, check_contacts
from ladderjax.feasibility.distance import box_box_sat
from ladderjax.feasibility.equilibrium import (
    EquilibriumProblem,
    EquilibriumResult,
    equilibrium_problem,
    grip_cap_from_finger_torque,
    solve_equilibrium,
)
from ladderjax.feasibility.holds import LIMBS, MAX_CONTACTS, NO_GEOM, Stance
from ladderjax.feasibility.kinematics import Kinematics, kinematics, point_jacobian
from ladderjax.feasibility.limits import LimitCheck, check_limits, hinge_joints
from ladderjax.feasibility.pairs import (
    GeomPairs,
    environment_pairs,
    link_bodies,
    pair_distances,
    self_pairs,
    world_geoms,
)
from ladderjax.robot.names import (
    BODY_JOINTS,
    FINGER_ACTUATORS,
    ROOT_BODY,
    THUMB,
)
from ladderjax.stable_jit import stable_jit


class Reason(enum.IntEnum):
    """The first constraint that fails, in the order they are listed (0 = feasible)."""

    OK = 0
    NON_FINITE = 1
    CONTACT = 2
    JOINT_LIMIT = 3
    ENV_COLLISION = 4
    SELF_COLLISION = 5
    EQUILIBRIUM = 6


@dataclass(frozen=True)
class CheckSettings:
    """Tolerances of the check.

    Attributes:
        contact_tol_m: Allowed distance of a hold's robot point from its world point.
        contact_tol_rad: Allowed angle of a hold's pinned axis from its world direction.
        env_clearance_m: Required distance between robot and environment (0 = touching is ok).
        self_clearance_m: Required distance between robot geom pairs.
        n_edges: Friction pyramid edges (inscribed: conservative).
        lp_iters: Interior-point iterations of the equilibrium LP (15: converged on every
            HiGHS-checked problem of tests/test_equilibrium.py).
        self_box_box: Box-box self-collision distances by the 15-axis separating-axis test
            (``"sat"``: exact sign and penetration depth, a lower bound of the distance when
            apart, ~5x cheaper) or exactly (``"exact"``: 24 edge-box distances when apart).
            With ``self_clearance_m = 0`` both give the same verdicts.
    """

    contact_tol_m: float = 0.005
    contact_tol_rad: float = 0.05
    env_clearance_m: float = 0.0
    self_clearance_m: float = 0.0
    n_edges: int = 4
    lp_iters: int = 15
    self_box_box: Literal["sat", "exact"] = "sat"


@dataclass(frozen=True, eq=False)
class CheckContext:
    """Static data of one model structure (numpy; closed over by the jitted check).

    Attributes:
        hinge_ids: (n_h,) limited hinge joints; ``hinge_qpos_adr`` their qpos addresses.
        act_dof: (n_a,) dof addresses of the body joints (torque rows of the LP).
        act_actuator: (n_a,) actuator ids of those joints (their force ranges are traced).
        finger_actuator: (2, 4) actuator ids of each hand's non-thumb fingers (left, right).
        env_pairs: Robot-vs-world geom pairs; ``self_pairs``: robot-vs-robot pairs.
        limb_geoms: (4, ngeom) bool, geoms of each limb's holding link (hand: wrist, palm,
            fingers; foot: ankle roll body and foot), in ``LIMBS`` order.
        world_geom: (ngeom,) bool, geoms of the world (floor, ladder).
        settings: Tolerances.
    """

    hinge_ids: np.ndarray
    hinge_qpos_adr: np.ndarray
    act_dof: np.ndarray
    act_actuator: np.ndarray
    finger_actuator: np.ndarray
    env_pairs: GeomPairs
    self_pairs: GeomPairs
    limb_geoms: np.ndarray
    world_geom: np.ndarray
    settings: CheckSettings = field(default_factory=CheckSettings)


def make_context(model: mujoco.MjModel, settings: CheckSettings | None = None) -> CheckContext:
    """Static check data of a compiled scene (any variant of the structure).

    Args:
        model: A compiled scene (robot + floor + ladder).
        settings: Tolerances (defaults: :class:`CheckSettings`).

    Returns:
        The context.
    """
    hinge_ids, hinge_adr = hinge_joints(model)
    act_dof = np.array([model.joint(j).dofadr[0] for j in BODY_JOINTS], dtype=np.int32)
    act_actuator = np.array([model.actuator(j).id for j in BODY_JOINTS], dtype=np.int32)
    fingers = [
        [model.actuator(a).id for a in FINGER_ACTUATORS[s] if not a.endswith(THUMB)] for s in "LR"
    ]
    limb_geoms = np.zeros((len(LIMBS), model.ngeom), dtype=bool)
    for i, limb in enumerate(LIMBS):
        limb_geoms[i] = np.isin(model.geom_bodyid, sorted(link_bodies(model, limb)))
    return CheckContext(
        hinge_ids=hinge_ids,
        hinge_qpos_adr=hinge_adr,
        act_dof=act_dof,
        act_actuator=act_actuator,
        finger_actuator=np.array(fingers, dtype=np.int32),
        env_pairs=environment_pairs(model, ROOT_BODY),
        self_pairs=self_pairs(model),
        limb_geoms=limb_geoms,
        world_geom=np.isin(np.arange(model.ngeom), world_geoms(model)),
        settings=settings or CheckSettings(),
    )


class CollisionCheck(NamedTuple):
    """Distances of the checked geom pairs.

    Attributes:
        distance_m: (n_pairs,) signed distances (intended pairs: +inf).
        margin: () smallest ``distance - clearance`` (m).
        worst: () index of that pair in the context's pair list.
        ok: () margin >= 0.
    """

    distance_m: jax.Array
    margin: jax.Array
    worst: jax.Array
    ok: jax.Array


class Feasibility(NamedTuple):
    """Everything the check found for one (model, stance, configuration).

    Attributes:
        feasible: () all constraints met.
        reason: () :class:`Reason` of the first failing constraint.
        contact: Contact errors and margin.
        limits: Joint-limit margins.
        env_collision: Robot-environment distances.
        self_collision: Robot-robot distances.
        equilibrium: The LP's result: stability margin t*, contact forces, joint torques.
        stability_margin: () the LP's t* (>= 0 stable; for ranking within a stance type).
        com_m: (3,) centre of mass.
    """

    feasible: jax.Array
    reason: jax.Array
    contact: ContactCheck
    limits: LimitCheck
    env_collision: CollisionCheck
    self_collision: CollisionCheck
    equilibrium: EquilibriumResult
    stability_margin: jax.Array
    com_m: jax.Array


def _collision(distance: jax.Array, clearance: float) -> CollisionCheck:
    if distance.shape[0] == 0:
        zero = jnp.asarray(jnp.inf, distance.dtype)
        return CollisionCheck(distance, zero, jnp.asarray(0), jnp.asarray(True))
    margin = distance - clearance
    worst = jnp.argmin(margin)
    return CollisionCheck(distance, margin[worst], worst, margin[worst] >= 0.0)


def intended_pairs(ctx: CheckContext, stance: Stance) -> np.ndarray | jax.Array:
    """(n_env_pairs,) bool: pairs a hold intends (its link's geoms vs the geom it holds)."""
    g1, g2 = ctx.env_pairs.geom1, ctx.env_pairs.geom2
    robot_is_1 = ~ctx.world_geom[g1]
    robot = np.where(robot_is_1, g1, g2)
    world = np.where(robot_is_1, g2, g1)
    held = stance.active[:, None] & (stance.env_geom[:, None] == world[None, :])  # (4, P)
    on_link = jnp.asarray(ctx.limb_geoms[:, robot])  # (4, P)
    return jnp.any(held & on_link & (stance.env_geom[:, None] != NO_GEOM), axis=0)


def stance_equilibrium(
    ctx: CheckContext,
    m: mjx.Model,
    kin: Kinematics,
    stance: Stance,
    robot_points_m: jax.Array,
) -> EquilibriumProblem:
    """The equilibrium + torque + grip LP of a configuration at a stance, as the check poses
    it: forces act at the holds' world points, the Jacobians at the robot's points
    ``robot_points_m`` (4, K, 3); the variant's torque limits and its fingers' grip cap."""
    n_c = len(LIMBS) * MAX_CONTACTS
    live = (stance.contact_mask & stance.active[:, None]).reshape(n_c)
    robot_pts = robot_points_m.reshape(n_c, 3)
    bodies = jnp.repeat(stance.body_id, MAX_CONTACTS)
    jac = jax.vmap(lambda b, p: point_jacobian(m, kin, b, p))(bodies, robot_pts)  # (n_c, 3, nv)
    torque_max = m.actuator_forcerange[ctx.act_actuator, 1]
    finger_nm = m.actuator_forcerange[ctx.finger_actuator, 1].min(axis=1)  # (2,)
    rung_d = jnp.asarray(stance.rung_diameter_m)[:2]  # left, right hand
    grip_cap = grip_cap_from_finger_torque(finger_nm, ctx.finger_actuator.shape[1], rung_d)
    return equilibrium_problem(
        stance.point_world_m.reshape(n_c, 3),
        stance.normal.reshape(n_c, 3),
        stance.mu.reshape(n_c),
        kin.com_m,
        kin.mass_kg,
        mask=live,
        gravity_m_s2=m.opt.gravity,
        grip_group=stance.grip_group.reshape(n_c),
        grip_cap_n=grip_cap,
        jac_act=jac[:, :, ctx.act_dof],
        gravity_torque_act_nm=kin.qfrc_gravity[ctx.act_dof],
        torque_max_nm=torque_max,
    )


class Geometry(NamedTuple):
    """The geometric part of the check of one sample (:func:`check_geometry`).

    Attributes:
        kin: Kinematics at the configuration.
        contact: The stance's contacts checked.
        limits: The joint limits checked.
        env_distance_m: (n_env,) robot-environment pair distances (intended pairs: +inf).
        self_distance_m: (n_self,) robot-robot pair distances.
        exact: () bool, the distances give the exact collision verdicts (always, unless
            ``pruned``: see :func:`check_geometry`).
    """

    kin: Kinematics
    contact: ContactCheck
    limits: LimitCheck
    env_distance_m: jax.Array
    self_distance_m: jax.Array
    exact: jax.Array


def check_geometry(
    ctx: CheckContext, m: mjx.Model, stance: Stance, qpos: jax.Array, pruned: bool = False
) -> Geometry:
    """Kinematics, contacts, joint limits and every checked pair distance of one sample: what
    :func:`check` and the sensitivities (:mod:`ladderjax.sensitivity.margins`) both start from.

    With ``pruned``, the distances come from the broad phase
    (:func:`ladderjax.feasibility.broad_phase.pruned_distances`: exact only for the pairs their
    bounding capsules cannot clear, lower bounds for the others), and ``exact`` says whether
    they give the exact collision verdicts and, where one fails, its margin and worst pair
    (:func:`~ladderjax.feasibility.broad_phase.verdict_is_exact`). A separating-axis box-box
    value is exact only in its sign, so with ``self_box_box = "sat"`` and a positive self
    clearance the self pairs are all computed exactly."""
    s = ctx.settings
    kin = kinematics(m, qpos)
    contact = check_contacts(kin, stance, s.contact_tol_m, s.contact_tol_rad)
    limits = check_limits(m, qpos, ctx.hinge_ids, ctx.hinge_qpos_adr)
    intended = intended_pairs(ctx, stance)
    box = int(mujoco.mjtGeom.mjGEOM_BOX)
    sat = s.self_box_box == "sat"
    fast = {(box, box): box_box_sat} if sat else None
    exact = jnp.asarray(True)
    xpos, xmat = kin.geom_xpos, kin.geom_xmat
    if pruned:
        env_d, env_exact = pruned_distances(m, xpos, xmat, ctx.env_pairs, skip=intended)
        exact &= verdict_is_exact(env_d, env_exact, s.env_clearance_m)
    else:
        env_d = jnp.where(intended, jnp.inf, pair_distances(m, xpos, xmat, ctx.env_pairs))
    if pruned and not (sat and s.self_clearance_m > 0.0):
        self_d, self_exact = pruned_distances(m, xpos, xmat, ctx.self_pairs, fast)
        exact &= verdict_is_exact(self_d, self_exact, s.self_clearance_m)
    else:
        self_d = pair_distances(m, xpos, xmat, ctx.self_pairs, fast)
    return Geometry(kin, contact, limits, env_d, self_d, exact)


def check(ctx: CheckContext, m: mjx.Model, stance: Stance, qpos: jax.Array) -> Feasibility:
    """Check one configuration at one stance for one model (see the module docstring).

    Args:
        ctx: Static data of the model structure (:func:`make_context`).
        m: The MJX model of one hardware variant (traced).
        stance: The stance (traced, fixed shape).
        qpos: (nq,) configuration.

    Returns:
        The feasibility verdict with every margin.
    """
    return _assess(ctx, m, stance, qpos, check_geometry(ctx, m, stance, qpos))


def check_pruned(
    ctx: CheckContext, m: mjx.Model, stance: Stance, qpos: jax.Array
) -> tuple[Feasibility, jax.Array]:
    """:func:`check` with the broad phase (:func:`check_geometry` with ``pruned``): the same
    verdict, reason and failing pair wherever the returned ``exact`` () is true; the collision
    margins and worst pairs of a sample that clears them may differ (lower bounds of some
    pairs), and the distance arrays hold bounds for the skipped pairs. Where ``exact`` is false
    the caller must use :func:`check` (the planner's engine does, for the whole batch)."""
    g = check_geometry(ctx, m, stance, qpos, pruned=True)
    return _assess(ctx, m, stance, qpos, g), g.exact


def check_batch(
    ctx: CheckContext,
    m: mjx.Model,
    stance: Stance,
    qpos: jax.Array,
    model_in_axes: object = None,
) -> tuple[Feasibility, jax.Array]:
    """The check of a batch (leading axis of ``stance`` and ``qpos``, and of ``m`` where
    ``model_in_axes`` says so) through the broad phase (:func:`check_pruned`); where any
    sample's verdict is not exact, the whole batch again with every exact distance
    (:func:`check`). The condition is one scalar for the batch, so one branch runs.

    Returns:
        The batch's :class:`Feasibility` (verdicts, reasons and failing pairs those of
        :func:`check`) and ``settled`` (): the broad phase settled the batch.
    """

    def vmapped(fn):
        return jax.vmap(fn, in_axes=(model_in_axes, 0, 0))(m, stance, qpos)

    pruned, exact = vmapped(lambda mm, st, q: check_pruned(ctx, mm, st, q))
    settled = jnp.all(exact)
    out = jax.lax.cond(
        settled, lambda: pruned, lambda: vmapped(lambda mm, st, q: check(ctx, mm, st, q))
    )
    return out, settled


def _assess(
    ctx: CheckContext, m: mjx.Model, stance: Stance, qpos: jax.Array, g: Geometry
) -> Feasibility:
    """The verdict of one sample from its geometry: collisions, the equilibrium LP, the first
    failing constraint."""
    s = ctx.settings
    kin, contact, limits = g.kin, g.contact, g.limits
    env = _collision(g.env_distance_m, s.env_clearance_m)
    selfc = _collision(g.self_distance_m, s.self_clearance_m)

    problem = stance_equilibrium(ctx, m, kin, stance, contact.point_world_m)
    eq = solve_equilibrium(problem, s.n_edges, s.lp_iters)

    finite = jnp.all(jnp.isfinite(qpos)) & jnp.isfinite(contact.margin) & jnp.isfinite(eq.margin)
    reason = jnp.select(
        [~finite, ~contact.ok, ~limits.ok, ~env.ok, ~selfc.ok, ~eq.feasible],
        [
            Reason.NON_FINITE,
            Reason.CONTACT,
            Reason.JOINT_LIMIT,
            Reason.ENV_COLLISION,
            Reason.SELF_COLLISION,
            Reason.EQUILIBRIUM,
        ],
        Reason.OK,
    ).astype(jnp.int32)
    return Feasibility(
        feasible=reason == Reason.OK,
        reason=reason,
        contact=contact,
        limits=limits,
        env_collision=env,
        self_collision=selfc,
        equilibrium=eq,
        stability_margin=eq.margin,
        com_m=kin.com_m,
    )


def batched_check(ctx: CheckContext, model_in_axes: object = None):
    """``jit(vmap(check))`` over (model, stance, qpos), compiled once per structure.

    Args:
        ctx: Static data.
        model_in_axes: ``in_axes`` of the model (a stacked model's ``StackedModel.in_axes``,
            or None to share one model across the batch).

    Returns:
        ``f(m, stance, qpos) -> Feasibility`` batched over the leading axis of stance and qpos
        (and of the model where ``model_in_axes`` says so).
    """
    return stable_jit(
        jax.vmap(lambda m, st, q: check(ctx, m, st, q), in_axes=(model_in_axes, 0, 0))
    )
