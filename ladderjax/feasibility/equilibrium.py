"""Static equilibrium + joint-torque + grip feasibility of one configuration, as one LP.

The max-margin LP of ``../shared/notes/stability.md`` (§1.4, §2), in units of body weight
(forces / (m g), torques / (m g) in metres), moments about the CoM::

    max t   s.t.  Σ_i f_i = −m g⃗ / (m g),   Σ_i (p_i − c) × f_i = 0,      f_i = Σ_k λ_ik v_ik
                  λ_ik ≥ t                                   (every generator of every contact)
                  Σ_{i∈g} n_iᵀ f_i ≤ F_g (1 − t)                  (grip cap g, F_g = cap/(m g))
                  |τ_j| ≤ τmax_j (1 − t),  τ = g_a − Σ_i J_iᵀ f_i    (masked-in actuated joints)
                  t ≤ 1

Statics on the actuated dofs (MuJoCo convention): ``qfrc_bias = τ + Σ_i J_iᵀ f_i`` at zero
velocity, hence ``τ = qfrc_bias − Σ J_iᵀ f_i``. The LP is always feasible and bounded, and the
configuration is feasible ⇔ ``t* ≥ 0`` (so no infeasibility detection is needed); ``t*`` is also
a ranking margin (it scales like 1/K with K generators: compare within one stance type).

Friction cones are linearised by the INSCRIBED pyramid ``v_k = n + μ (cos θ_k t₁ + sin θ_k t₂)``,
``θ_k = 2πk/n_e``: every edge lies on the Coulomb cone, so every pyramid force satisfies
``‖f_t‖ ≤ μ f_n`` (conservative; the worst direction only gets ``μ cos(π/n_e)``). ``t₁`` is the
"up" direction (−gravity) projected into the contact plane, so the friction that holds weight
(e.g. vertical friction on a horizontal-normal pull contact) is exactly ``μ f_n`` along an edge.

Padding (fixed shapes): masked-out contacts get zero columns (and cost 1, so their weights go
to 0); masked-out joints, joints with ``τmax = inf``, and groups with ``cap = inf`` become the
O(1) row ``0·λ + t ≤ 1`` (a big-M row would slow the IPM, note §6.3). Torque and grip rows are
divided by ``max(limit, floor)`` so that they stay O(1). A cap of 0 forces ``t* ≤ 0`` (every
generator weight is ≥ t): mask such contacts out instead.

Solver (:mod:`ladderjax.feasibility.lp`): with ``λ = μ + t``, ``t = 1 − s`` every inequality is a
bound, ``min s + ε/2‖μ‖²`` over ``μ, s ≥ 0`` (ε = 1e-6), 6 equality rows, ``n_g`` grip rows and 2
rows per actuated joint. Without torque rows the (6 + n_g)² normal matrix is factored by unrolled
code; with them (56 rows for the Hubo's 27 joints) the rows are eliminated in x-space, the
(K+1)² matrix built from the joint-row pairs ``±B_j`` (half the dense cost).
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax.typing import ArrayLike

from ladderjax.errors import SpecError, field_error
from ladderjax.feasibility.lp import (
    IPMSettings,
    LPSolution,
    require_x64,
    solve_inequality_form,
    solve_standard_form,
)

# Quadratic regularisation ε/2‖μ‖² on the generator weights (keeps the optimum unique and
# bounded under internal squeezing forces; shifts t* by O(ε‖μ‖²) ≲ 1e-7).
_EPS_REG = 1e-6
# Torque (m g · m) and grip (m g) limits below these floors are honoured exactly, but their rows
# are scaled by the floor instead of the limit (so coefficients stay ≤ ~1e3).
_TORQUE_FLOOR = 1e-3
_GRIP_FLOOR = 1e-3

DEFAULT_N_EDGES = 4
# Fixed IPM iterations. Measured against HiGHS on 2000 random ground/ladder problems (tests):
# 4 edges: static-only needs 12, with 27 torque rows 13 (0 unconverged); 8 edges: 15 and 20.
DEFAULT_ITERS = 15
DEFAULT_ITERS_8_EDGES = 20


class EquilibriumReason(enum.IntEnum):
    """Why a check came out as it did (``EquilibriumResult.reason``).

    Attributes:
        OK: Feasible: ``t* ≥ −margin_tol``, residual small, solver converged.
        UNSTABLE: The LP solved, but ``t* < −margin_tol``: no contact forces inside the friction
            cones (and grip caps, and torque limits) balance gravity.
        NO_EQUILIBRIUM: The equality residual stayed above ``residual_tol``: the equilibrium rows
            cannot be met even with unbounded forces, typically rank-deficient contact sets
            (a single point contact off the CoM's vertical, note §7.2).
        NOT_CONVERGED: The solver did not converge in the fixed iterations, or some input or
            output is NaN/inf (or the mass / gravity is not positive). Never reported feasible.
        NO_CONTACT: Every contact is masked out.
    """

    OK = 0
    UNSTABLE = 1
    NO_EQUILIBRIUM = 2
    NOT_CONVERGED = 3
    NO_CONTACT = 4


class EquilibriumProblem(NamedTuple):
    """One static-feasibility problem (fixed shapes: pad and mask; vmap over a leading axis).

    n_c contacts, n_g grip groups, n_a actuated dofs (any of them may be 0).

    Attributes:
        pos_m: (n_c, 3) contact points, world frame.
        normal: (n_c, 3) unit contact normals, direction of the force ON the robot.
        mu: (n_c,) Coulomb friction coefficients (0 allowed: normal force only).
        mask: (n_c,) bool, True = contact in use.
        grip_group: (n_c,) int32, -1 = no grip cap, g ≥ 0 = the contact's normal force counts
            against ``grip_cap_n[g]``.
        grip_cap_n: (n_g,) maximum total normal force of each group, N (``inf`` = no cap).
        com_m: (3,) centre of mass, world frame.
        mass_kg: () total mass.
        gravity_m_s2: (3,) gravity vector, e.g. (0, 0, −9.81).
        jac_act: (n_c, 3, n_a) translational Jacobian of each contact point w.r.t. the actuated
            dofs (columns of MuJoCo's ``mj_jac``).
        gravity_torque_act_nm: (n_a,) generalised gravity force on those dofs (``qfrc_bias`` at
            zero velocity).
        torque_max_nm: (n_a,) actuator limits, N·m (``inf`` = unlimited).
        torque_mask: (n_a,) bool, True = limit enforced.
    """

    pos_m: jax.Array
    normal: jax.Array
    mu: jax.Array
    mask: jax.Array
    grip_group: jax.Array
    grip_cap_n: jax.Array
    com_m: jax.Array
    mass_kg: jax.Array
    gravity_m_s2: jax.Array
    jac_act: jax.Array
    gravity_torque_act_nm: jax.Array
    torque_max_nm: jax.Array
    torque_mask: jax.Array


class EquilibriumResult(NamedTuple):
    """Result of :func:`solve_equilibrium` for one problem.

    Attributes:
        margin: () ``t*`` of the max-margin LP (≥ 0 ⇔ feasible; meaningful only if converged).
        feasible: () bool: ``reason == EquilibriumReason.OK``.
        reason: () int32, a :class:`EquilibriumReason` value.
        forces_n: (n_c, 3) contact forces on the robot, N (zero for masked contacts; inside the
            friction pyramids only when feasible).
        joint_torque_nm: (n_a,) actuator torques ``g_a − Σ J_iᵀ f_i`` that go with ``forces_n``.
        residual: () primal residual ‖Mx − r‖∞ of the LP (equality rows in units of m g and
            m g · m, torque and grip rows relative to their limits).
        converged: () bool, the IPM's converged flag.
    """

    margin: jax.Array
    feasible: jax.Array
    reason: jax.Array
    forces_n: jax.Array
    joint_torque_nm: jax.Array
    residual: jax.Array
    converged: jax.Array


def equilibrium_problem(
    pos_m: ArrayLike,
    normal: ArrayLike,
    mu: ArrayLike,
    com_m: ArrayLike,
    mass_kg: ArrayLike,
    *,
    mask: ArrayLike | None = None,
    gravity_m_s2: ArrayLike | None = None,
    grip_group: ArrayLike | None = None,
    grip_cap_n: ArrayLike | None = None,
    jac_act: ArrayLike | None = None,
    gravity_torque_act_nm: ArrayLike | None = None,
    torque_max_nm: ArrayLike | None = None,
    torque_mask: ArrayLike | None = None,
) -> EquilibriumProblem:
    """Build an :class:`EquilibriumProblem` for one configuration, filling defaults.

    Defaults: all contacts in use, gravity (0, 0, −9.81), no grip groups (n_g = 0), no torque
    rows (n_a = 0) unless ``jac_act`` is given (then all joints limited).

    Args:
        pos_m: (n_c, 3) contact points.
        normal: (n_c, 3) unit normals.
        mu: (n_c,) friction coefficients (or a scalar).
        com_m: (3,) centre of mass.
        mass_kg: Total mass.
        mask: (n_c,) bool.
        gravity_m_s2: (3,) gravity.
        grip_group: (n_c,) int32 group per contact (-1 = none).
        grip_cap_n: (n_g,) caps, N.
        jac_act: (n_c, 3, n_a) contact Jacobians on the actuated dofs.
        gravity_torque_act_nm: (n_a,) gravity generalised force (default 0).
        torque_max_nm: (n_a,) limits (default inf).
        torque_mask: (n_a,) bool (default all True).

    Returns:
        The problem, float64 / bool / int32 arrays.

    Raises:
        ModelError: float64 is disabled.
    """
    require_x64("equilibrium_problem")
    f64 = jnp.float64
    pos = jnp.asarray(pos_m, f64)
    n_c = pos.shape[0]
    jac = jnp.zeros((n_c, 3, 0), f64) if jac_act is None else jnp.asarray(jac_act, f64)
    n_a = jac.shape[2]
    if grip_group is None:
        grip_group = jnp.full((n_c,), -1, jnp.int32)
    if grip_cap_n is None:
        grip_cap_n = jnp.zeros((0,), f64)
    return EquilibriumProblem(
        pos_m=pos,
        normal=jnp.asarray(normal, f64),
        mu=jnp.broadcast_to(jnp.asarray(mu, f64), (n_c,)),
        mask=jnp.ones(n_c, bool) if mask is None else jnp.asarray(mask, bool),
        grip_group=jnp.asarray(grip_group, jnp.int32),
        grip_cap_n=jnp.asarray(grip_cap_n, f64),
        com_m=jnp.asarray(com_m, f64),
        mass_kg=jnp.asarray(mass_kg, f64),
        gravity_m_s2=jnp.asarray((0.0, 0.0, -9.81) if gravity_m_s2 is None else gravity_m_s2, f64),
        jac_act=jac,
        gravity_torque_act_nm=(
            jnp.zeros(n_a, f64)
            if gravity_torque_act_nm is None
            else jnp.asarray(gravity_torque_act_nm, f64)
        ),
        torque_max_nm=(
            jnp.full(n_a, jnp.inf, f64)
            if torque_max_nm is None
            else jnp.asarray(torque_max_nm, f64)
        ),
        torque_mask=jnp.ones(n_a, bool) if torque_mask is None else jnp.asarray(torque_mask, bool),
    )


def _unit(v: jax.Array) -> jax.Array:
    return v / jnp.maximum(jnp.linalg.norm(v, axis=-1, keepdims=True), 1e-300)


def friction_generators(
    normal: jax.Array, mu: jax.Array, up: jax.Array, n_edges: int = DEFAULT_N_EDGES
) -> jax.Array:
    """Edges of the inscribed friction pyramid of each contact.

    Args:
        normal: (n_c, 3) unit normals.
        mu: (n_c,) friction coefficients.
        up: (3,) unit vector opposite gravity; edge 0 points along its projection into the
            contact plane (any tangent if the normal is parallel to it).
        n_edges: Edges per pyramid (static).

    Returns:
        (n_c, n_edges, 3) generators ``v_k = n + μ (cos θ_k t₁ + sin θ_k t₂)``, ``nᵀv_k = 1``.
    """
    n = _unit(normal)
    u = up[None, :] - (n @ up)[:, None] * n
    u_norm = jnp.linalg.norm(u, axis=-1, keepdims=True)
    axis = jnp.where(jnp.abs(n[:, :1]) < 0.9, jnp.array([1.0, 0.0, 0.0]), jnp.array([0, 1.0, 0]))
    u_fallback = axis - jnp.sum(axis * n, axis=-1, keepdims=True) * n
    t1 = jnp.where(u_norm > 1e-9, u, u_fallback)
    t1 = _unit(t1)
    t2 = jnp.cross(n, t1)
    theta = 2.0 * jnp.pi * jnp.arange(n_edges) / n_edges
    tang = (
        jnp.cos(theta)[None, :, None] * t1[:, None, :]
        + jnp.sin(theta)[None, :, None] * t2[:, None, :]
    )
    return n[:, None, :] + mu[:, None, None] * tang


class EquilibriumLP(NamedTuple):
    """The max-margin LP of one problem in (μ, s) (:func:`build_lp`): equalities ``A x = b``,
    inequalities ``G x <= h`` (grip, then torque rows), cost ``c`` and proximal weights ``d``;
    ``gens`` the friction-pyramid edges, ``mg_n`` the weight (N). Public for the
    sensitivities (:mod:`ladderjax.sensitivity`), which differentiate its Lagrangian."""

    A: jax.Array  # (6, K+1) equality rows in (μ, s)
    b: jax.Array  # (6,)
    G: jax.Array  # (p, K+1)
    h: jax.Array  # (p,)
    c: jax.Array  # (K+1,)
    d: jax.Array  # (K+1,)
    gens: jax.Array  # (n_c, n_e, 3)
    mg_n: jax.Array  # ()


def _to_mu_s(rows: jax.Array, alpha: jax.Array, beta: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Rows ``a λ + α t (≤ or =) β`` → rows in (μ, s) with ``λ = μ + t·1``, ``t = 1 − s``."""
    coef_t = rows.sum(axis=-1) + alpha
    return jnp.concatenate([rows, -coef_t[:, None]], axis=-1), beta - coef_t


def build_lp(problem: EquilibriumProblem, n_edges: int) -> EquilibriumLP:
    """The LP of ``problem`` with ``n_edges``-edge friction pyramids (:class:`EquilibriumLP`)."""
    p = problem
    grav = p.gravity_m_s2
    g_norm = jnp.linalg.norm(grav)
    up = -grav / jnp.maximum(g_norm, 1e-300)
    mg = p.mass_kg * g_norm
    inv_mg = 1.0 / jnp.where(mg > 0, mg, 1.0)
    n_c = p.pos_m.shape[0]
    K = n_c * n_edges
    gens = friction_generators(p.normal, p.mu, up, n_edges)  # (n_c, n_e, 3)
    active = p.mask.astype(gens.dtype)
    cols = gens * active[:, None, None]
    lever = p.pos_m - p.com_m[None, :]
    moments = jnp.cross(lever[:, None, :], cols)
    A_lam = jnp.concatenate([cols.reshape(K, 3).T, moments.reshape(K, 3).T], axis=0)
    b_lam = jnp.concatenate([up, jnp.zeros(3, up.dtype)])
    A, b = _to_mu_s(A_lam, jnp.zeros(6, up.dtype), b_lam)

    rows = []
    rhs = []
    # Grip rows: Σ_{i∈g} n_iᵀ f_i = Σ_{i∈g} Σ_k λ_ik  ≤  F_g (1 − t).
    n_g = p.grip_cap_n.shape[0]
    if n_g:
        cap = p.grip_cap_n * inv_mg
        finite = jnp.isfinite(cap)
        scale = jnp.maximum(jnp.where(finite, cap, 1.0), _GRIP_FLOOR)
        member = (p.grip_group[None, :] == jnp.arange(n_g)[:, None]).astype(gens.dtype) * active
        a = jnp.repeat(member, n_edges, axis=1) / scale[:, None]
        a = jnp.where(finite[:, None], a, 0.0)
        alpha = jnp.where(finite, cap / scale, 1.0)
        g_rows, g_rhs = _to_mu_s(a, alpha, alpha)
        rows.append(g_rows)
        rhs.append(g_rhs)
    # Torque rows: ±(g − Bλ) ≤ τmax (1 − t), B = Jᵀ V (torques per unit of m g).
    n_a = p.torque_max_nm.shape[0]
    if n_a:
        B = jnp.einsum("cxa,cex->ace", p.jac_act, cols).reshape(n_a, K)
        g_hat = p.gravity_torque_act_nm * inv_mg
        tmax = p.torque_max_nm * inv_mg
        on = p.torque_mask & jnp.isfinite(tmax)
        scale = jnp.maximum(jnp.where(on, tmax, 1.0), _TORQUE_FLOOR)
        Bs = jnp.where(on[:, None], B / scale[:, None], 0.0)
        alpha = jnp.where(on, tmax / scale, 1.0)
        lo_rows, lo_rhs = _to_mu_s(Bs, alpha, jnp.where(on, (tmax + g_hat) / scale, 1.0))
        up_rows, up_rhs = _to_mu_s(-Bs, alpha, jnp.where(on, (tmax - g_hat) / scale, 1.0))
        rows += [lo_rows, up_rows]
        rhs += [lo_rhs, up_rhs]
    if rows:
        G = jnp.concatenate(rows, axis=0)
        h = jnp.concatenate(rhs, axis=0)
    else:
        G = jnp.zeros((0, K + 1), A.dtype)
        h = jnp.zeros((0,), A.dtype)
    c_mu = jnp.repeat(1.0 - active, n_edges)
    c = jnp.concatenate([c_mu, jnp.ones(1, A.dtype)])
    d = jnp.concatenate([jnp.full(K, _EPS_REG, A.dtype), jnp.zeros(1, A.dtype)])
    return EquilibriumLP(A, b, G, h, c, d, gens, mg)


def gram_operator(G: jax.Array, K: int, n_g: int, n_a: int) -> Callable[[jax.Array], jax.Array]:
    """``w ↦ Gᵀ diag(w) G`` using the torque rows' structure (half the dense cost).

    The two rows of joint j differ only in the sign of their λ part (``±B_j``), so their λλ block
    is ``B_jᵀ (w_lo + w_up) B_j``.
    """
    grip = G[:n_g]
    lo = G[n_g : n_g + n_a]
    bt = lo[:, :K].T  # (K, n_a)
    s_lo = lo[:, K]
    s_up = G[n_g + n_a :, K]

    def gram(w: jax.Array) -> jax.Array:
        w_g, w_lo, w_up = w[:n_g], w[n_g : n_g + n_a], w[n_g + n_a :]
        mm = (bt * (w_lo + w_up)) @ bt.T
        ms = bt @ (w_lo * s_lo - w_up * s_up)
        ss = w_lo @ (s_lo * s_lo) + w_up @ (s_up * s_up)
        full = jnp.block([[mm, ms[:, None]], [ms[None, :], ss[None, None]]])
        if n_g:
            full = full + (grip.T * w_g) @ grip
        return full

    return gram


def _inputs_valid(p: EquilibriumProblem) -> jax.Array:
    finite = [jnp.all(jnp.isfinite(v)) for v in (
        p.pos_m, p.normal, p.mu, p.com_m, p.mass_kg, p.gravity_m_s2, p.jac_act,
        p.gravity_torque_act_nm,
    )]  # fmt: skip
    # +inf is allowed in the limits (= no limit); NaN and negative limits are not.
    finite += [jnp.all(p.grip_cap_n >= 0), jnp.all(p.torque_max_nm >= 0)]
    finite += [p.mass_kg > 0, jnp.linalg.norm(p.gravity_m_s2) > 0, jnp.all(p.mu >= 0)]
    return jnp.stack(finite).all()


def solve_lp(
    lp: EquilibriumLP, problem: EquilibriumProblem, n_edges: int, settings: IPMSettings
) -> LPSolution:
    """Solve ``lp`` (:func:`build_lp` of ``problem``): in standard form when it has no
    inequality rows, else in inequality form with the torque rows' Gram structure
    (:func:`gram_operator`). Its variables are ``(μ, s)``: ``t* = 1 - x[n_c * n_edges]``."""
    K = problem.pos_m.shape[0] * n_edges
    if lp.G.shape[0] == 0:
        return solve_standard_form(lp.A, lp.b, lp.c, lp.d, settings)
    n_g, n_a = problem.grip_cap_n.shape[0], problem.torque_max_nm.shape[0]
    gram = gram_operator(lp.G, K, n_g, n_a)
    return solve_inequality_form(lp.A, lp.b, lp.G, lp.h, lp.c, lp.d, settings, gram=gram)


def solve_equilibrium(
    problem: EquilibriumProblem,
    n_edges: int = DEFAULT_N_EDGES,
    iters: int | None = None,
    *,
    margin_tol: float = 1e-7,
    residual_tol: float = 1e-4,
    ipm: IPMSettings | None = None,
) -> EquilibriumResult:
    """Test static equilibrium with friction, grip caps and torque limits for ONE problem.

    Solves the max-margin LP (module docstring) with the fixed-iteration IPM of
    :mod:`ladderjax.feasibility.lp` in float64. Batch with ``jax.jit(jax.vmap(...))`` at the edge.

    ``n_edges = 4`` is the default: it is what the note validated (its reference values, e.g.
    t* = 1/32 for two flat feet, are 4-edge values), and with edge 0 aligned with "up" the
    friction that carries weight is exact; 8 edges (worst-case friction 0.92 μ instead of 0.71 μ)
    doubles the number of LP variables.

    Args:
        problem: The problem (fixed shapes).
        n_edges: Edges per friction pyramid (static, ≥ 3).
        iters: IPM iterations (static); default ``DEFAULT_ITERS`` = 15 for ``n_edges ≤ 4``,
            ``DEFAULT_ITERS_8_EDGES`` = 20 otherwise (12 suffice for static-only 4-edge problems).
        margin_tol: Feasible needs ``t* ≥ −margin_tol``.
        residual_tol: Feasible needs the LP residual ≤ this (catches rank-deficient contacts).
        ipm: Full solver settings (overrides ``iters``); default ``IPMSettings(iters=iters)``.

    Returns:
        The :class:`EquilibriumResult`.

    Raises:
        ModelError: float64 is disabled.
        SpecError: ``n_edges < 3`` or ``iters < 1``.
    """
    require_x64("solve_equilibrium")
    if n_edges < 3:
        raise field_error(SpecError, "n_edges", n_edges, "an int >= 3 (4 or 8)")
    if iters is None:
        iters = DEFAULT_ITERS if n_edges <= 4 else DEFAULT_ITERS_8_EDGES
    if iters < 1:
        raise field_error(SpecError, "iters", iters, "an int >= 1")
    lp = build_lp(problem, n_edges)
    settings = IPMSettings(iters=iters) if ipm is None else ipm
    n_c = problem.pos_m.shape[0]
    K = n_c * n_edges
    sol = solve_lp(lp, problem, n_edges, settings)
    t = 1.0 - sol.x[K]
    lam = sol.x[:K].reshape(n_c, n_edges) + t
    lam = lam * problem.mask[:, None]
    forces_n = lp.mg_n * jnp.einsum("ce,cex->cx", lam, lp.gens)
    torque_nm = problem.gravity_torque_act_nm - jnp.einsum("cxa,cx->a", problem.jac_act, forces_n)

    valid = _inputs_valid(problem)
    has_contact = jnp.any(problem.mask)
    res = sol.primal_residual
    good_res = res <= residual_tol
    stable = t >= -margin_tol
    reason = jnp.select(
        [
            ~valid,
            ~has_contact,
            ~jnp.isfinite(res) | ~jnp.isfinite(t),
            ~good_res,
            ~sol.converged,
            ~stable,
        ],
        [
            EquilibriumReason.NOT_CONVERGED,
            EquilibriumReason.NO_CONTACT,
            EquilibriumReason.NOT_CONVERGED,
            EquilibriumReason.NO_EQUILIBRIUM,
            EquilibriumReason.NOT_CONVERGED,
            EquilibriumReason.UNSTABLE,
        ],
        EquilibriumReason.OK,
    ).astype(jnp.int32)
    return EquilibriumResult(
        margin=t,
        feasible=reason == EquilibriumReason.OK,
        reason=reason,
        forces_n=forces_n,
        joint_torque_nm=torque_nm,
        residual=res,
        converged=sol.converged,
    )


def grip_cap_from_finger_torque(
    finger_torque_nm: float | jax.Array,
    n_fingers: int = 4,
    rung_diameter_m: float | jax.Array = 0.04,
    *,
    finger_half_thickness_m: float = 0.008,
    palm_offset_m: float = 0.007,
    min_moment_arm_m: float = 0.01,
) -> jax.Array:
    """Maximum pull (normal) force of a hook grasp on a cylindrical rung (note §2.2).

    Model: ``n_fingers`` fingers wrap over the rung; the pull reaction on the far-side phalanges
    acts normal to the rung surface through its axis. Each finger motor (one per finger, knuckles
    coupled) balances it about the flexion axis with moment arm
    ``d = rung radius + finger half thickness + palm offset``, so
    ``F_grip = n_fingers · τ_f / max(d, d_min)``. The thumb is excluded: in a hook grasp it cannot
    resist the pull, so the Hubo hand counts 4 fingers. Numbers: finger half thickness 0.008 m
    (``hubo2plus.yaml`` ``finger_thickness: 0.016``); palm offset 0.007 m, chosen so that the 4 cm
    rung gives d = 0.035 m, the upper (conservative) end of the note's 0.03–0.035 m; ``d_min`` =
    0.01 m guards the hook-like wrap where the line of action nears the joint axes (d → 0).
    Example: τ_f = 0.8 N·m, 4 fingers, 4 cm rung → 91 N per hand.

    Args:
        finger_torque_nm: Torque of one finger motor, N·m (array ok).
        n_fingers: Fingers that resist the pull (thumb excluded).
        rung_diameter_m: Rung diameter (array ok).
        finger_half_thickness_m: Half the finger's thickness.
        palm_offset_m: Extra distance from the flexion axis to the rung surface.
        min_moment_arm_m: Floor on the moment arm.

    Returns:
        () or broadcast shape: the grip cap, N (use it in ``EquilibriumProblem.grip_cap_n``).

    Raises:
        SpecError: ``n_fingers < 1`` or ``min_moment_arm_m <= 0``.
    """
    if n_fingers < 1:
        raise field_error(SpecError, "n_fingers", n_fingers, "an int >= 1")
    if min_moment_arm_m <= 0:
        raise field_error(SpecError, "min_moment_arm_m", min_moment_arm_m, "> 0")
    arm_m = jnp.asarray(rung_diameter_m) / 2 + finger_half_thickness_m + palm_offset_m
    return n_fingers * jnp.asarray(finger_torque_nm) / jnp.maximum(arm_m, min_moment_arm_m)
