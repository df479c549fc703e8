"""Fixed-iteration primal-dual interior-point solver for small LPs / diagonal QPs, in pure JAX.

Standard form (``../shared/notes/stability.md`` §1.4, §4)::

    min  cᵀx + ½ xᵀ diag(d) x     s.t.  M x = r,  x ≥ 0

Mehrotra predictor-corrector from the infeasible start ``x = z = 1, y = 0``, one step length for
primal and dual (fraction 0.99 of the step to the boundary), a fixed number of
``lax.fori_loop`` iterations (no ``while_loop``: under ``vmap`` every lane runs to the slowest
one anyway, and a fixed count gives a fixed cost). Written for ONE problem; batch it with
``jax.vmap`` at the edge.

Linear algebra: :func:`solve_standard_form` reduces the Newton system to the m×m normal matrix
``M Θ Mᵀ + δI``, ``Θ = diag(1/(d + z/x))``, factored ONCE per iteration; predictor and corrector
share the factor. For m ≤ ``UNROLL_MAX`` the Cholesky and the solves are unrolled into scalar
ops (vectorised across the batch, no LAPACK / cuSOLVER call). :func:`solve_inequality_form`
takes rows ``G x ≤ h`` (slacks implicit); with more such rows than variables it eliminates them
in x-space: one LAPACK Cholesky of ``H = Θx⁻¹ + Gᵀ Θw⁻¹ G`` (n×n) and an unrolled Cholesky of the
equality Schur complement ``A H⁻¹ Aᵀ``. Every LAPACK call depends on the one before it, so no two
are ever in flight together: two concurrent batched LAPACK calls (Choleskys, or triangular solves
sharing one factor) deadlock jaxlib 0.10 on a 2-vCPU CPU (note §6.1; seen again here).

Accuracy (float64, rows scaled to O(1)): converged lanes end with primal and dual residuals
≲ 1e-9 and complementarity ``xᵀz`` ≲ 1e-9 after 12–20 iterations; the objective is then within
``xᵀz`` of the optimum (the equilibrium LP's margin matched HiGHS to p99 ≤ 2e-8, max 2.4e-7).
float32 is NOT accurate enough (the residual stalls near 1e-2, note §6.2): the solvers raise
:class:`ModelError` unless ``jax_enable_x64`` is on.

Failure behaviour: nothing raises inside traced code. A step is rejected (the lane keeps its
iterate) if it is not finite (failed factorisation, 0/0) or makes the residuals grow more than
10× (late iterations are very ill-conditioned); a lane that meets the freeze tolerances stops
moving (else μ → 0 gives 0/0). A lane is reported ``converged`` only if its primal residual, dual
residual and gap are within tolerance AND every output is finite. A primal-infeasible problem
(e.g. rank-deficient ``M`` with ``r`` outside its range) keeps a large primal residual and
``converged = False``, as does a lane that stalls. Callers must treat ``converged = False`` as "no
answer", i.e. infeasible, never feasible.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, NamedTuple

import jax
import jax.numpy as jnp
from jax.scipy.linalg import cho_solve

from ladderjax.errors import ModelError

# Matrices up to this size are factored by hand-unrolled scalar code instead of LAPACK.
UNROLL_MAX = 10


class IPMSettings(NamedTuple):
    """Static solver settings (hashable; pass them as Python values, not traced arrays).

    Attributes:
        iters: Number of predictor-corrector iterations (every lane runs all of them).
        delta: Regularisation δ added to the diagonal of every factored matrix (survives
            rank-deficient ``M``; a non-zero residual then flags the problem).
        step_fraction: Fraction of the step to the boundary that is taken (0.99).
        freeze_residual: A lane with primal and dual residual below this ...
        freeze_gap: ... and complementarity ``xᵀz`` below this stops moving.
        tol_residual: ``converged`` requires the primal and dual residuals (∞-norm) below this.
        tol_gap: ``converged`` requires ``xᵀz`` below this.
    """

    iters: int = 15
    delta: float = 1e-10
    step_fraction: float = 0.99
    freeze_residual: float = 1e-10
    freeze_gap: float = 1e-10
    tol_residual: float = 1e-6
    tol_gap: float = 1e-6


DEFAULT_SETTINGS = IPMSettings()


class LPSolution(NamedTuple):
    """Result of one solve (standard-form vectors).

    Attributes:
        x: (n,) primal solution (for :func:`solve_inequality_form`: ``(x, w)`` with the slacks
            ``w = h − Gx`` appended).
        y: (m,) equality multipliers (inequality form: equality rows first, then inequality rows).
        z: (n,) bound multipliers, ``z ≥ 0``.
        primal_residual: () ``‖Mx − r‖∞``.
        dual_residual: () ``‖d∘x + c − Mᵀy − z‖∞``.
        duality_gap: () complementarity ``xᵀz`` (primal minus dual objective at a feasible pair).
        converged: () bool: residuals and gap within tolerance and everything finite.
    """

    x: jax.Array
    y: jax.Array
    z: jax.Array
    primal_residual: jax.Array
    dual_residual: jax.Array
    duality_gap: jax.Array
    converged: jax.Array


def require_x64(what: str) -> None:
    """Raise :class:`ModelError` unless float64 is enabled (checked at trace time).

    Args:
        what: Name of the caller, for the message.

    Raises:
        ModelError: ``jax_enable_x64`` is off (float32 is not accurate enough for these LPs).
    """
    if jnp.zeros((), dtype=float).dtype != jnp.float64:
        raise ModelError(
            f"{what} needs float64: jax_enable_x64 = False is not allowed; expected True "
            '(call jax.config.update("jax_enable_x64", True) or use `with jax.enable_x64():`)'
        )


# --------------------------------------------------------------------------- small linear algebra


def cholesky_unrolled(a: jax.Array) -> jax.Array:
    """Lower Cholesky factor of a small SPD matrix, unrolled into scalar (elementwise) ops.

    Normal matrices of rank-deficient problems are singular, and rounding (≈ eps · max diagonal)
    can make them slightly indefinite. A pivot below ``1e-15 · max diagonal`` is therefore
    replaced by a huge one (1e64): that row's multiplier step becomes ≈ 0 and the rest of the
    factor stays finite (pivot replacement, S. Wright, "Modified Cholesky factorizations in
    interior-point algorithms for linear programming", SIAM J. Optim. 9, 1999).

    Args:
        a: (m, m) symmetric positive (semi)definite, m small (static).

    Returns:
        (m, m) lower-triangular ``L`` with ``L Lᵀ = a`` (up to replaced pivots).
    """
    m = a.shape[-1]
    tol = 1e-15 * jnp.max(jnp.abs(jnp.diagonal(a))) + 1e-300
    lower: list[list[jax.Array]] = [[jnp.zeros((), a.dtype)] * m for _ in range(m)]
    for j in range(m):
        s = a[j, j]
        for k in range(j):
            s = s - lower[j][k] * lower[j][k]
        piv = jnp.where(s > tol, jnp.sqrt(jnp.maximum(s, tol)), 1e64)
        lower[j][j] = piv
        inv = 1.0 / piv
        for i in range(j + 1, m):
            s = a[i, j]
            for k in range(j):
                s = s - lower[i][k] * lower[j][k]
            lower[i][j] = s * inv
    return jnp.stack([jnp.stack(row) for row in lower])


def cho_solve_unrolled(lower: jax.Array, b: jax.Array) -> jax.Array:
    """Solve ``L Lᵀ x = b`` by unrolled forward and back substitution.

    Args:
        lower: (m, m) lower Cholesky factor.
        b: (m,) or (m, k) right-hand side.

    Returns:
        ``x`` with the shape of ``b``.
    """
    m = lower.shape[-1]
    u: list[jax.Array] = []
    for i in range(m):
        s = b[i]
        for k in range(i):
            s = s - lower[i, k] * u[k]
        u.append(s / lower[i, i])
    x: list[jax.Array] = [u[0]] * m
    for i in reversed(range(m)):
        s = u[i]
        for k in range(i + 1, m):
            s = s - lower[k, i] * x[k]
        x[i] = s / lower[i, i]
    return jnp.stack(x)


def _factor(a: jax.Array) -> jax.Array:
    if a.shape[-1] <= UNROLL_MAX:
        return cholesky_unrolled(a)
    return jax.lax.linalg.cholesky(a, symmetrize_input=False)


def _solve(lower: jax.Array, b: jax.Array) -> jax.Array:
    # LAPACK triangular solves are safe here: each one depends on the one before (the corrector's
    # right-hand side needs the predictor's step), so no two are ever in flight together.
    if lower.shape[-1] <= UNROLL_MAX:
        return cho_solve_unrolled(lower, b)
    return cho_solve((lower, True), b)


# --------------------------------------------------------------------------- the IPM core

# A Newton solver: given Θ and Θ⁻¹ = d + z/x, returns solve(rhs_p, g) -> (dx, dy) for
#   dx = Θ (g + Mᵀ dy),   M dx = rhs_p.
_Solve = Callable[[jax.Array, jax.Array], tuple[jax.Array, jax.Array]]
_NewtonFactory = Callable[[jax.Array, jax.Array], _Solve]


def _ipm(
    mv: Callable[[jax.Array], jax.Array],
    rmv: Callable[[jax.Array], jax.Array],
    newton: _NewtonFactory,
    r: jax.Array,
    c: jax.Array,
    d: jax.Array,
    m: int,
    settings: IPMSettings,
) -> LPSolution:
    n = c.shape[0]
    dtype = c.dtype
    tiny = jnp.asarray(1e-300, dtype)

    def residuals(x, y, z):
        rp = mv(x) - r
        rd = d * x + c - rmv(y) - z
        return rp, rd

    def max_step(v, dv):
        ratio = jnp.where(dv < 0, -v / jnp.where(dv < 0, dv, -1.0), jnp.inf)
        return jnp.minimum(1.0, jnp.min(ratio))

    def body(_, state):
        x, y, z, rp, rd = state
        gap = x @ z
        mu = gap / n
        hdiag = d + z / x
        theta = 1.0 / hdiag
        solve = newton(theta, hdiag)

        def direction(rc):
            g = -rd + rc / x
            dx, dy = solve(-rp, g)
            dz = (rc - z * dx) / x
            return dx, dy, dz

        # Predictor (affine scaling), then Mehrotra's centring + second-order corrector.
        dxa, _, dza = direction(-x * z)
        alpha_aff = jnp.minimum(max_step(x, dxa), max_step(z, dza))
        mu_aff = (x + alpha_aff * dxa) @ (z + alpha_aff * dza) / n
        sigma = jnp.clip((mu_aff / jnp.maximum(mu, tiny)) ** 3, 0.0, 1.0)
        dx, dy, dz = direction(-x * z + sigma * mu - dxa * dza)
        # One step length for primal and dual: separate ones break the dual equation through
        # the quadratic term and were measured to stall (and need more iterations) here.
        alpha = settings.step_fraction * jnp.minimum(max_step(x, dx), max_step(z, dz))

        res = jnp.maximum(jnp.max(jnp.abs(rp)), jnp.max(jnp.abs(rd)))
        frozen = (res < settings.freeze_residual) & (gap < settings.freeze_gap)
        xn, yn, zn = x + alpha * dx, y + alpha * dy, z + alpha * dz
        rpn, rdn = residuals(xn, yn, zn)
        # Safeguard: late iterations are very ill-conditioned and a step can be numerically
        # wrong although finite; reject a step that makes the residuals grow.
        res_n = jnp.maximum(jnp.max(jnp.abs(rpn)), jnp.max(jnp.abs(rdn)))
        # A non-finite step (failed factorisation, 0/0) shows up as a non-finite residual.
        ok = ~frozen & jnp.isfinite(res_n) & (res_n <= jnp.maximum(10.0 * res, 1e-8))
        keep = lambda new, old: jnp.where(ok, new, old)  # noqa: E731
        return keep(xn, x), keep(yn, y), keep(zn, z), keep(rpn, rp), keep(rdn, rd)

    x0 = jnp.ones(n, dtype)
    z0 = jnp.ones(n, dtype)
    y0 = jnp.zeros(m, dtype)
    rp0, rd0 = residuals(x0, y0, z0)
    x, y, z, rp, rd = jax.lax.fori_loop(0, settings.iters, body, (x0, y0, z0, rp0, rd0))
    primal_residual = jnp.max(jnp.abs(rp))
    dual_residual = jnp.max(jnp.abs(rd))
    gap = x @ z
    finite = (
        jnp.all(jnp.isfinite(x))
        & jnp.all(jnp.isfinite(y))
        & jnp.all(jnp.isfinite(z))
        & jnp.isfinite(primal_residual)
        & jnp.isfinite(dual_residual)
    )
    converged = (
        finite
        & (primal_residual <= settings.tol_residual)
        & (dual_residual <= settings.tol_residual)
        & (gap <= settings.tol_gap)
    )
    return LPSolution(x, y, z, primal_residual, dual_residual, gap, converged)


def solve_standard_form(
    M: jax.Array,
    r: jax.Array,
    c: jax.Array,
    d: jax.Array,
    settings: IPMSettings = DEFAULT_SETTINGS,
) -> LPSolution:
    """Solve ``min cᵀx + ½ xᵀdiag(d)x  s.t.  Mx = r, x ≥ 0`` for one problem.

    Normal equations ``(M Θ Mᵀ + δI) dy = …`` with one Cholesky per iteration (hand-unrolled for
    m ≤ ``UNROLL_MAX``, LAPACK otherwise). Cost per iteration ~ m²n + m³/6 flops.

    Args:
        M: (m, n) equality matrix (rows should be O(1) in scale).
        r: (m,) right-hand side.
        c: (n,) linear cost.
        d: (n,) diagonal quadratic cost, ``d ≥ 0`` (a small ``d > 0`` keeps the optimum unique).
        settings: Static solver settings.

    Returns:
        The :class:`LPSolution`; see the module docstring for accuracy and failure behaviour.

    Raises:
        ModelError: float64 is disabled.
    """
    require_x64("solve_standard_form")
    M, r, c, d = (jnp.asarray(v, jnp.float64) for v in (M, r, c, d))
    m = M.shape[0]
    eye = jnp.eye(m, dtype=M.dtype)

    def newton(theta, hdiag):
        del hdiag
        lower = _factor((M * theta) @ M.T + settings.delta * eye)

        def solve(rhs_p, g):
            dy = _solve(lower, rhs_p - M @ (theta * g))
            return theta * (g + M.T @ dy), dy

        return solve

    return _ipm(lambda x: M @ x, lambda y: M.T @ y, newton, r, c, d, m, settings)


def solve_inequality_form(
    A: jax.Array,
    b: jax.Array,
    G: jax.Array,
    h: jax.Array,
    c: jax.Array,
    d: jax.Array,
    settings: IPMSettings = DEFAULT_SETTINGS,
    strategy: Literal["auto", "normal", "reduced"] = "auto",
    gram: Callable[[jax.Array], jax.Array] | None = None,
) -> LPSolution:
    """Solve ``min cᵀx + ½ xᵀdiag(d)x  s.t.  Ax = b, Gx ≤ h, x ≥ 0`` for one problem.

    This is the standard form with slacks ``w = h − Gx ≥ 0`` appended (``d_w = c_w = 0``), i.e.
    ``M = [[A, 0], [G, I]]``, solved by the same IPM. With few inequality rows (``p ≤ n``) it is
    handed to :func:`solve_standard_form`. Otherwise the Newton system is reduced in x-space:
    ``H = Θx⁻¹ + Gᵀ Θw⁻¹ G + δI`` (n×n, one LAPACK Cholesky per iteration, four chained
    triangular-solve pairs) and the equality Schur complement ``A H⁻¹ Aᵀ`` (mₑ×mₑ, unrolled,
    needs mₑ ≤ ``UNROLL_MAX``). The directions equal the normal-equation ones in exact arithmetic.

    Args:
        A: (mₑ, n) equality rows.
        b: (mₑ,) equality right-hand side.
        G: (p, n) inequality rows (O(1) in scale; pad with rows that are trivially satisfied).
        h: (p,) inequality right-hand side.
        c: (n,) linear cost.
        d: (n,) diagonal quadratic cost, ``d ≥ 0``.
        settings: Static solver settings.
        strategy: ``"auto"`` (above), or force ``"normal"`` / ``"reduced"``.
        gram: Optional ``w ↦ Gᵀ diag(w) G`` (n×n) that exploits the structure of ``G``; the
            default forms it densely (n²p flops, the dominant cost per iteration).

    Returns:
        The :class:`LPSolution` of the standard form: ``x`` is ``(n + p,)`` (variables, then
        slacks), ``y`` is ``(mₑ + p,)`` (equality rows, then inequality rows), ``z`` ``(n + p,)``.

    Raises:
        ModelError: float64 is disabled, or the x-space reduction is needed with mₑ > UNROLL_MAX.
    """
    require_x64("solve_inequality_form")
    A, b, G, h, c, d = (jnp.asarray(v, jnp.float64) for v in (A, b, G, h, c, d))
    me, n = A.shape
    p = G.shape[0]
    dtype = A.dtype
    delta = settings.delta
    c_full = jnp.concatenate([c, jnp.zeros(p, dtype)])
    d_full = jnp.concatenate([d, jnp.zeros(p, dtype)])
    r_full = jnp.concatenate([b, h])

    def mv(x):
        xv, w = x[:n], x[n:]
        return jnp.concatenate([A @ xv, G @ xv + w])

    def rmv(y):
        ye, yi = y[:me], y[me:]
        return jnp.concatenate([A.T @ ye + G.T @ yi, yi])

    def newton_reduced(theta, hdiag):
        del theta
        # Use Θ⁻¹ = d + z/x directly: 1/Θ overflows (inf·0 = NaN) when Θ underflows.
        wgt = hdiag[n:]
        gtwg = (G.T * wgt) @ G if gram is None else gram(wgt)
        hess = gtwg + jnp.diag(hdiag[:n]) + delta * jnp.eye(n, dtype=dtype)
        # One LAPACK Cholesky. Every later use of it is a triangular solve, and each solve
        # depends on the one before, so no two LAPACK calls are ever in flight together
        # (note §6.1): the first solve takes Aᵀ and the predictor's right-hand side at once.
        lh = jax.lax.linalg.cholesky(hess, symmetrize_input=False)
        cache: dict[str, jax.Array] = {}

        def solve(rhs_p, g):
            rhs_e, rhs_i = rhs_p[:me], rhs_p[me:]
            g_v, g_w = g[:n], g[n:]
            g_hat = g_v + G.T @ (wgt * rhs_i - g_w)
            if not cache:
                both = cho_solve((lh, True), jnp.concatenate([A.T, g_hat[:, None]], axis=1))
                cache["hinv_at"] = both[:, :me]
                hinv_g = both[:, me]
                schur = A @ cache["hinv_at"] + delta * jnp.eye(me, dtype=dtype)
                cache["ls"] = cholesky_unrolled(schur)
            else:
                hinv_g = cho_solve((lh, True), g_hat)
            dy_e = cho_solve_unrolled(cache["ls"], rhs_e - A @ hinv_g)
            # A fresh solve rather than hinv_g + hinv_at @ dy_e keeps the step's dual residual
            # small when dy_e is large (nearly rank-deficient equality rows).
            dv = cho_solve((lh, True), g_hat + A.T @ dy_e)
            dy_i = wgt * (rhs_i - G @ dv) - g_w
            dw = rhs_i - G @ dv
            return jnp.concatenate([dv, dw]), jnp.concatenate([dy_e, dy_i])

        return solve

    if not (strategy == "reduced" or (strategy == "auto" and p > n)):
        # Few inequality rows: the plain standard form, slack columns written out.
        M = jnp.block([[A, jnp.zeros((me, p), dtype)], [G, jnp.eye(p, dtype=dtype)]])
        return solve_standard_form(M, r_full, c_full, d_full, settings)
    if me > UNROLL_MAX:
        raise ModelError(
            f"solve_inequality_form: equality rows = {me} is not allowed with p = {p} > "
            f"n = {n}; expected at most {UNROLL_MAX}"
        )
    return _ipm(mv, rmv, newton_reduced, r_full, c_full, d_full, me + p, settings)
