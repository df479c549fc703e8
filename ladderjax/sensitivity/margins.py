"""The check's margins as a pure function of the model, and their forward derivatives.

:func:`margin_values` composes the check's own pieces exactly as
:func:`ladderjax.feasibility.check.check` does (kinematics, contacts, joint limits, environment and
self distances, the equilibrium + torque + grip LP) and returns every signed margin as a vector:

* ``stability``: the LP's t* (>= 0: stable), body-weight units;
* ``env_distance_m`` / ``self_distance_m``: signed distance per checked geom pair (intended
  pairs +inf), m;
* ``joint_margin_rad``: ``min(q - lo, hi - q)`` per limited hinge joint, rad;
* ``grip_slack_n``: per hand (left, right), grip cap minus the total normal force on that hand's
  gripped contacts in the LP's solution, N.

:func:`margin_tangents` is the forward derivative (``jax.jvp``) of those w.r.t. chosen model fields
along given tangents (one per hardware parameter, :mod:`.parameters`), vmapped over the
tangents. Two derivatives of t* come out:

* ``stability`` (the robust one, from the LP's dual solution): by the envelope theorem the
  optimum V of ``min cᵀx + ½xᵀDx s.t. Mx = r, x >= 0`` moves with the data as the Lagrangian
  ``cᵀx + ½xᵀDx − yᵀ(Mx − r)`` at the optimum (x, y held fixed), and t* = 1 − s* with
  V = s* + (ε/2)‖μ*‖² (ε = 1e-6), so dt* = −dV up to the regularisation's own change;
* ``stability_ipm``: autodiff through the fixed interior-point iterates (an alternative; compared
  with the dual route and a finite difference in the tests).

The other margins are smooth functions of the fields (distances by the custom JVPs of
:mod:`ladderjax.feasibility.distance`); a *tightest* margin (a min over pairs or joints) is
differentiated at its argmin, which is reported (:mod:`.explain` selects the element).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from mujoco import mjx

from ladderjax.feasibility.check import CheckContext, check_geometry, stance_equilibrium
from ladderjax.feasibility.equilibrium import build_lp, solve_lp
from ladderjax.feasibility.holds import LIMBS, MAX_CONTACTS, Stance
from ladderjax.feasibility.lp import IPMSettings

N_HANDS = 2


class MarginValues(NamedTuple):
    """Every margin of one (model, stance, configuration) (see the module docstring).

    Attributes:
        stability: () t* (value of the check's LP); its derivative from the dual solution.
        stability_ipm: () the same t*; its derivative through the IPM's iterates.
        env_distance_m: (n_env,) robot-environment pair distances (intended pairs: +inf).
        self_distance_m: (n_self,) robot-robot pair distances.
        joint_margin_rad: (n_hinge,) joint-limit margins.
        grip_slack_n: (2,) grip cap minus gripped normal force, left and right hand.
        converged: () the LP converged (derivatives of t* mean nothing otherwise).
    """

    stability: jax.Array
    stability_ipm: jax.Array
    env_distance_m: jax.Array
    self_distance_m: jax.Array
    joint_margin_rad: jax.Array
    grip_slack_n: jax.Array
    converged: jax.Array


def margin_values(ctx: CheckContext, m: mjx.Model, stance: Stance, qpos: jax.Array) -> MarginValues:
    """The check's margins of one sample, pure in ``m`` (traced), ``stance`` and ``qpos``.

    Args:
        ctx: Static data of the model structure (:func:`~ladderjax.feasibility.check.make_context`).
        m: The MJX model of one variant.
        stance: The stance (one sample).
        qpos: (nq,) configuration.

    Returns:
        The margins; their values equal the check's (``tests/test_sensitivity.py``).
    """
    s = ctx.settings
    g = check_geometry(ctx, m, stance, qpos)
    kin, contact, limits = g.kin, g.contact, g.limits
    env_d, self_d = g.env_distance_m, g.self_distance_m

    # The LP exactly as solve_equilibrium builds and solves it.
    problem = stance_equilibrium(ctx, m, kin, stance, contact.point_world_m)
    lp = build_lp(problem, s.n_edges)
    n_c = problem.pos_m.shape[0]
    K = n_c * s.n_edges
    sol = solve_lp(lp, problem, s.n_edges, IPMSettings(iters=s.lp_iters))
    t_ipm = 1.0 - sol.x[K]

    # Dual route: the Lagrangian at the (fixed) optimum, as a function of the LP's data.
    x, y = jax.lax.stop_gradient(sol.x), jax.lax.stop_gradient(sol.y)
    n = K + 1
    me = lp.A.shape[0]
    xv, w = x[:n], x[n:]
    lagr = lp.c @ xv + 0.5 * lp.d @ (xv * xv) - y[:me] @ (lp.A @ xv - lp.b)
    if lp.G.shape[0]:
        lagr = lagr - y[me:] @ (lp.G @ xv + w - lp.h)
    t_dual = jax.lax.stop_gradient(t_ipm) - (lagr - jax.lax.stop_gradient(lagr))

    # Grip slack: n·v = 1 for every generator, so a contact's normal force is m g Σ_k λ_k.
    lam = (sol.x[:K].reshape(n_c, s.n_edges) + t_ipm) * problem.mask[:, None]
    normal_n = lp.mg_n * lam.sum(axis=1)
    member = problem.grip_group[None, :] == jnp.arange(N_HANDS)[:, None]  # (2, n_c)
    used = jnp.sum(jnp.where(member & problem.mask[None, :], normal_n[None, :], 0.0), axis=1)
    slack = problem.grip_cap_n[:N_HANDS] - used
    return MarginValues(
        stability=t_dual,
        stability_ipm=t_ipm,
        env_distance_m=env_d,
        self_distance_m=self_d,
        joint_margin_rad=limits.margin_rad,
        grip_slack_n=slack,
        converged=sol.converged,
    )


def gripped_hands(stance: Stance) -> np.ndarray:
    """(2,) bool: which hands (left, right) have live contacts in a grip group."""
    n_c = len(LIMBS) * MAX_CONTACTS
    live = (np.asarray(stance.contact_mask) & np.asarray(stance.active)[:, None]).reshape(n_c)
    group = np.asarray(stance.grip_group).reshape(n_c)
    return np.array([bool(np.any(live & (group == g))) for g in range(N_HANDS)])


def tangent_batch(
    tangents: list[Mapping[str, np.ndarray]], model: mjx.Model
) -> dict[str, np.ndarray]:
    """Stack per-parameter field tangents into one batch over the union of their fields.

    Args:
        tangents: One ``{field: d field / d θ}`` per parameter.
        model: The model (host or device) whose fields they perturb (for shapes and dtypes).

    Returns:
        ``{field: (P, *shape)}``, zeros where a parameter does not change a field.
    """
    keys = sorted({k for t in tangents for k in t})
    out = {}
    for k in keys:
        ref = np.asarray(getattr(model, k))
        rows = [np.asarray(t.get(k, np.zeros_like(ref)), dtype=ref.dtype).reshape(ref.shape)
                for t in tangents]  # fmt: skip
        out[k] = np.stack(rows)
    return out


def margin_tangents(
    ctx: CheckContext,
    m: mjx.Model,
    stance: Stance,
    qpos: jax.Array,
    tangents: Mapping[str, jax.Array],
) -> tuple[MarginValues, MarginValues]:
    """Margins and their derivatives along each of P field tangents.

    Args:
        ctx: Static data.
        m: The model (one variant).
        stance: The stance.
        qpos: (nq,) configuration.
        tangents: ``{field: (P, *field shape)}`` (:func:`tangent_batch`).

    Returns:
        ``(values, derivatives)``: the margins, and per margin a leading axis of P with its
        derivative along each tangent (per unit of the tangent's parameter).
    """
    keys = sorted(tangents)
    primal = {k: getattr(m, k) for k in keys}

    def f(fields: dict[str, jax.Array]) -> MarginValues:
        return margin_values(ctx, m.replace(**fields), stance, qpos)

    def one(tangent: dict[str, jax.Array]) -> tuple[MarginValues, MarginValues]:
        return jax.jvp(f, (primal,), (tangent,))

    values, derivs = jax.vmap(one)({k: tangents[k] for k in keys})
    values = jax.tree_util.tree_map(lambda v: v[0], values)
    return values, derivs
