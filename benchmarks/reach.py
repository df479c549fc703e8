"""Can the moving limb reach its hold at all? An independent search where the planner reports
``contact``.

For every (ladder, variant) problem, one step of the primitive sequence (default placeLFoot) is
posed as the planner poses it (``stages.destination_samples``: the moving limb's holds sampled
around its seed hold, the other holds the seed holds of the step before), and searched with an
optimiser other than the planner's: scipy's trust-region-reflective least squares (exact joint
limits as bounds, the root free, the Jacobian by autodiff) on the stance's contact residuals
alone, from ``--starts`` starts (the planner's seed alternatives perturbed by up to
``--radius`` rad, half of them, and the body joints uniform within their ranges, the other
half), each run to convergence (``--nfev`` evaluations at most). Collisions, balance and torque
limits are left out of the search, so a step that no start reaches is out of the robot's reach
at those holds (a relaxation: the planner's step is harder); the configurations that reach go
through the planner's full check (contacts, limits, collisions, equilibrium at the step's
stances) to say what else blocks them.

    python benchmarks/reach.py --ladders sweeps/paper_subset9.yaml \
        --variants configs/paper_grip.yaml --only stock legpitch+10_knees-1.5cm

Prints one row per problem: the smallest point and axis errors over the starts, the starts
that reach (point error under the check's 5 mm and axis error under 0.05 rad), and of those the
ones the full check accepts, with the first failing constraint of the rest.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from mujoco import mjx
from problem_args import add_problem_args, problems_of
from scipy.optimize import least_squares

from ladderjax.feasibility.check import CheckSettings, intended_pairs, make_context
from ladderjax.feasibility.contact import axes_world, points_world
from ladderjax.feasibility.holds import Stance
from ladderjax.feasibility.pairs import pair_distances
from ladderjax.planner.clearance import SAT_FUNCTIONS
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.ik import IKContext, integrate, make_ik_context
from ladderjax.planner.run import build_setup
from ladderjax.planner.settings import PlannerSettings, problem_rng
from ladderjax.planner.stages import describe, destination_samples, request


def kinematics(m: mjx.Model, q: jax.Array) -> mjx.Data:
    return mjx.kinematics(m, mjx.make_data(m).replace(qpos=q))


def residual(ictx: IKContext, m: mjx.Model, stance: Stance, q0: jax.Array, x: jax.Array):
    """The live contact points' offsets from their world points (m) and the live pinned axes'
    offsets from their directions, at ``q0`` moved by ``x`` over the IK's unknowns."""
    d = kinematics(m, integrate(ictx, q0, x))
    live = (stance.contact_mask & stance.active[:, None]).astype(q0.dtype)
    alive = (stance.axis_mask & stance.active[:, None]).astype(q0.dtype)
    r_pts = (points_world(d.xpos, d.xmat, stance) - stance.point_world_m) * live[..., None]
    r_ax = (axes_world(d.xmat, stance) - stance.axis_world) * alive[..., None]
    return jnp.concatenate([r_pts.reshape(-1), r_ax.reshape(-1)])


def clear_residual(
    ictx: IKContext,
    m: mjx.Model,
    stance: Stance,
    q0: jax.Array,
    x: jax.Array,
    margin_m: float,
    weight: float,
):
    """:func:`residual` and ``relu(margin - d)`` of every checked pair, environment (the
    stance's intended pairs skipped) and self, by their exact distances (box-box pairs by the
    separating-axis value, as the check), times ``weight``: the contacts met (the check allows 5
    mm) and the robot clear."""
    q = integrate(ictx, q0, x)
    d = kinematics(m, q)
    ctx = ictx.check
    env = pair_distances(m, d.geom_xpos, d.geom_xmat, ctx.env_pairs, SAT_FUNCTIONS)
    env = jnp.where(intended_pairs(ctx, stance), jnp.inf, env)
    own = pair_distances(m, d.geom_xpos, d.geom_xmat, ctx.self_pairs, SAT_FUNCTIONS)
    pen = jnp.maximum(margin_m - jnp.concatenate([env, own]), 0.0)
    return jnp.concatenate([residual(ictx, m, stance, q0, x), weight * pen])


def contact_errors(m: mjx.Model, stance: Stance, q: jax.Array) -> tuple[jax.Array, jax.Array]:
    """The largest live point distance (m) and pinned-axis angle (rad) of ``q`` at ``stance``
    (the check's contact measures)."""
    d = kinematics(m, q)
    live = stance.contact_mask & stance.active[:, None]
    e_pts = jnp.linalg.norm(points_world(d.xpos, d.xmat, stance) - stance.point_world_m, axis=-1)
    alive = stance.axis_mask & stance.active[:, None]
    cos = jnp.sum(axes_world(d.xmat, stance) * stance.axis_world, axis=-1)
    e_ax = jnp.arccos(jnp.clip(cos, -1.0, 1.0))
    return jnp.max(jnp.where(live, e_pts, 0.0)), jnp.max(jnp.where(alive, e_ax, 0.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    add_problem_args(ap, 78.0, 0.32)
    ap.add_argument("--primitive", default="placeLFoot")
    ap.add_argument("--starts", type=int, default=32)
    ap.add_argument("--radius", type=float, default=0.6, help="perturbation of the seeds, rad")
    ap.add_argument("--nfev", type=int, default=200)
    ap.add_argument(
        "--clear-mm",
        type=float,
        default=0.0,
        help="then, from each start's result, search with every pair kept this far apart "
        "too (0: contacts only)",
    )
    ap.add_argument("--clear-weight", type=float, default=10.0, help="of the pairs' residuals")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    jax.config.update("jax_enable_x64", True)
    jax.config.update(
        "jax_compilation_cache_dir", str(Path.home() / ".cache" / "ladderjax" / "jax")
    )
    ladders, variants = problems_of(a)
    settings = PlannerSettings(seed=a.seed)
    tol = CheckSettings()
    t0 = time.perf_counter()
    setup = build_setup(ladders, variants, settings, batch=a.starts)
    print(f"setup {time.perf_counter() - t0:.1f} s", flush=True)
    # Every problem's scene has the robot's structure: one IK context for all.
    first = setup.problems[0].model
    ictx = make_ik_context(first, make_context(first))
    res_fn = jax.jit(lambda m, st, q0, x: residual(ictx, m, st, q0, x))
    jac_fn = jax.jit(jax.jacfwd(lambda m, st, q0, x: residual(ictx, m, st, q0, x), argnums=3))
    err_fn = jax.jit(contact_errors)
    margin_m = a.clear_mm / 1000.0
    cres_fn = jax.jit(
        lambda m, st, q0, x: clear_residual(ictx, m, st, q0, x, margin_m, a.clear_weight)
    )
    cjac_fn = jax.jit(
        jax.jacfwd(
            lambda m, st, q0, x: clear_residual(ictx, m, st, q0, x, margin_m, a.clear_weight),
            argnums=3,
        )
    )

    def solve(fn, jac, m, stance, q0, lo, hi):
        q0j = jnp.asarray(q0)
        bounds = (
            np.concatenate([np.full(n_root, -np.inf), lo - q0[adr]]),
            np.concatenate([np.full(n_root, np.inf), hi - q0[adr]]),
        )
        # scipy's stubs type ``jac`` as a method name only; a callable is documented too.
        jacobian: Any = lambda x: np.asarray(jac(m, stance, q0j, jnp.asarray(x)))  # noqa: E731
        sol = least_squares(
            lambda x: np.asarray(fn(m, stance, q0j, jnp.asarray(x))),
            np.zeros(ictx.dof.size),
            jac=jacobian,
            bounds=bounds,
            method="trf",
            max_nfev=a.nfev,
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
        )
        return np.array(integrate(ictx, q0j, jnp.asarray(sol.x)))

    adr = ictx.body_qpos_adr
    n_root = ictx.dof.size - adr.size
    n_env = ictx.check.env_pairs.geom1.size
    n_pairs = n_env + ictx.check.self_pairs.geom1.size
    rows = []
    for p in setup.problems:
        i = next(k for k, st in enumerate(p.steps) if st.primitive.name == a.primitive)
        m = mjx.put_model(p.model)
        rng = problem_rng(p, a.seed * 1000 + i)
        cur = p.start_holds if i == 0 else p.holds[i - 1]
        dest = destination_samples(p, i, cur, rng, settings)
        lo, hi = p.model.jnt_range[ictx.body_jnt].T
        t1 = time.perf_counter()
        found: list[tuple[np.ndarray, int]] = []
        best_pt = best_ax = np.inf
        blocker = ""
        for j in range(a.starts):
            stance = dest.stances[j % len(dest.stances)]
            q0 = np.array(dest.seed_q[j % len(dest.seed_q)])
            if j % 2 == 0:
                q0[adr] += rng.uniform(-1, 1, adr.size) * a.radius
            else:
                q0[adr] = rng.uniform(lo, hi)
            q0[adr] = np.clip(q0[adr], lo + 1e-6, hi - 1e-6)
            q = solve(res_fn, jac_fn, m, stance, q0, lo, hi)
            if margin_m > 0:
                q[adr] = np.clip(q[adr], lo + 1e-9, hi - 1e-9)
                q = solve(cres_fn, cjac_fn, m, stance, q, lo, hi)
            e_pt, e_ax = (float(e) for e in err_fn(m, stance, jnp.asarray(q)))
            if e_pt < best_pt and margin_m > 0:
                # The deepest pair of the closest start: what keeps the limb off its hold.
                r = np.asarray(cres_fn(m, stance, jnp.asarray(q), jnp.zeros(ictx.dof.size)))
                pen = r[r.size - n_pairs :] / a.clear_weight
                k = int(np.argmax(pen))
                pairs = ictx.check.env_pairs if k < n_env else ictx.check.self_pairs
                g1, g2 = (int(g[k if k < n_env else k - n_env]) for g in (pairs.geom1, pairs.geom2))
                blocker = (
                    f"{p.model.geom(g1).name} / {p.model.geom(g2).name} "
                    f"{1000 * (margin_m - pen[k]):.1f} mm"
                )
            best_pt, best_ax = min(best_pt, e_pt), min(best_ax, e_ax)
            if e_pt < tol.contact_tol_m and e_ax < tol.contact_tol_rad:
                found.append((q, j))
        search_s = time.perf_counter() - t1
        ok, why = 0, Counter()
        if found:
            js = [j for _, j in found]
            qs = np.stack([q for q, _ in found])
            req = request(
                p,
                [dest.stances[j % len(dest.stances)] for j in js],
                [[al[j % len(al)] for j in js] for al in dest.also],
                free_stance(),
                qs,
                qs,
                0,
                "all",
                retract=False,
            )
            resp = setup.engine.evaluate(req)
            ok = int(resp.feasible.sum())
            bad = ~resp.feasible
            why = Counter(
                ": ".join(describe(ictx.check, p.model, int(r), int(w)))
                for r, w in zip(resp.reason[bad], resp.worst[bad], strict=True)
            )
        row = {
            "variant": p.variant.name,
            "incline_deg": p.ladder.incline_deg,
            "spacing_m": p.ladder.rung_spacing_m,
            "primitive": a.primitive,
            "starts": a.starts,
            "best_point_mm": 1000 * best_pt,
            "best_axis_rad": best_ax,
            "reach": len(found),
            "feasible": ok,
            "rejected": dict(why),
            "closest_start_blocked_by": blocker,
            "search_s": search_s,
        }
        rows.append(row)
        print(
            f"{row['variant']:>24} {row['incline_deg']:5.1f} {row['spacing_m']:.3f} "
            f"{a.primitive}: best point {row['best_point_mm']:7.1f} mm, axis "
            f"{best_ax:.3f} rad; reach {len(found):3d}/{a.starts}, feasible {ok:3d}  "
            f"{dict(why)}  {blocker}  ({search_s:.0f} s)",
            flush=True,
        )
    if a.json is not None:
        a.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
