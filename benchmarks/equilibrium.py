"""Throughput of the static-equilibrium LP (``ladderjax.feasibility.equilibrium``).

Prints LP solves per second at several batch sizes, for static-only problems (equilibrium +
friction + 2 grip caps) and for problems with torque rows (27 actuated joints, the Hubo-II+'s
count), on whatever device JAX picks. Compilation is timed apart from execution.

    python benchmarks/equilibrium.py                       # batches 1, 1k, 16k, 64k
    python benchmarks/equilibrium.py --batches 1,1000 --iters 12
    timeout 900 python benchmarks/equilibrium.py           # CI: guard against a hung LAPACK call

Problems are random ladder stances (2 rung feet + 2 hands = 6 contacts, padded to
``--contacts``) with random-chain Jacobians; the IPM runs a fixed number of iterations, so the
data do not change the cost.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from ladderjax.feasibility.equilibrium import (
    DEFAULT_ITERS,
    EquilibriumProblem,
    EquilibriumResult,
    solve_equilibrium,
)

N_JOINTS_HUBO = 27  # 2 legs x 6 + 2 arms x 6 + waist + 2 neck (hubo2plus.yaml: dof_model)


def random_problems(seed: int, batch: int, n_contacts: int, n_joints: int) -> EquilibriumProblem:
    """Random ladder stances: feet on a rung, both hands on a higher rung (push + pull)."""
    rng = np.random.default_rng(seed)
    mass_kg, g = 40.0, 9.81
    mg = mass_kg * g
    pos = np.zeros((batch, n_contacts, 3))
    normal = np.tile(np.array([0.0, 0.0, 1.0]), (batch, n_contacts, 1))
    mask = np.zeros((batch, n_contacts), bool)
    group = np.full((batch, n_contacts), -1, np.int32)
    x0 = 0.25 + rng.uniform(-0.02, 0.02, batch)
    y_feet, y_hands = 0.1, 0.2
    layout = [
        (0.32, -y_feet, 0.0, (0, 0, 1), -1),
        (0.32, y_feet, 0.0, (0, 0, 1), -1),
        (1.52, y_hands, 0.0, (0, 0, 1), -1),
        (1.50, y_hands, 0.02, (1, 0, 0), 0),
        (1.52, -y_hands, 0.0, (0, 0, 1), -1),
        (1.50, -y_hands, 0.02, (1, 0, 0), 1),
    ][:n_contacts]
    for i, (z, y, dx, n, grp) in enumerate(layout):
        pos[:, i] = np.stack([x0 + dx, np.full(batch, y), np.full(batch, z)], axis=1)
        normal[:, i] = n
        mask[:, i] = True
        group[:, i] = grp
    com = np.stack(
        [rng.uniform(-0.3, 0.25, batch), rng.uniform(-0.1, 0.1, batch), np.full(batch, 0.9)], 1
    )
    jac = rng.normal(0.0, 0.3, (batch, n_contacts, 3, n_joints)) * mask[:, :, None, None]
    return EquilibriumProblem(
        pos_m=jnp.asarray(pos),
        normal=jnp.asarray(normal),
        mu=jnp.full((batch, n_contacts), 0.4),
        mask=jnp.asarray(mask),
        grip_group=jnp.asarray(group),
        grip_cap_n=jnp.asarray(rng.uniform(0.05, 0.5, (batch, 2)) * mg),
        com_m=jnp.asarray(com),
        mass_kg=jnp.full((batch,), mass_kg),
        gravity_m_s2=jnp.tile(jnp.array([0.0, 0.0, -g]), (batch, 1)),
        jac_act=jnp.asarray(jac),
        gravity_torque_act_nm=jnp.asarray(rng.uniform(-0.05, 0.05, (batch, n_joints)) * mg),
        torque_max_nm=jnp.asarray(rng.uniform(0.1, 0.4, (batch, n_joints)) * mg),
        torque_mask=jnp.ones((batch, n_joints), bool),
    )


def batched_solver(
    iters: int, chunk: int, batch: int
) -> Callable[[EquilibriumProblem], EquilibriumResult]:
    """``jit(vmap(solve))``, or ``lax.map`` over chunks of ``chunk`` problems if that divides."""
    solve = jax.vmap(partial(solve_equilibrium, iters=iters))
    if chunk <= 0 or batch <= chunk or batch % chunk:
        return jax.jit(solve)

    def chunked(problems: EquilibriumProblem) -> EquilibriumResult:
        split = jax.tree.map(lambda a: a.reshape(batch // chunk, chunk, *a.shape[1:]), problems)
        out = jax.lax.map(solve, split)
        return jax.tree.map(lambda a: a.reshape(batch, *a.shape[2:]), out)

    return jax.jit(chunked)


def time_one(
    batch: int, n_contacts: int, n_joints: int, iters: int, chunk: int, repeats: int
) -> tuple[float, float, float]:
    """Returns (compile s, run s per call (best of repeats), fraction feasible)."""
    problems = random_problems(0, batch, n_contacts, n_joints)
    fn = batched_solver(iters, chunk, batch)
    t0 = time.perf_counter()
    compiled = fn.lower(problems).compile()  # pyright: ignore[reportFunctionMemberAccess]
    compile_s = time.perf_counter() - t0
    out = jax.block_until_ready(compiled(problems))
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = jax.block_until_ready(compiled(problems))
        best = min(best, time.perf_counter() - t0)
    return compile_s, best, float(np.mean(np.asarray(out.feasible)))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print one table row per (problem kind, batch)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--batches", default="1,1000,16384,65536")
    parser.add_argument("--iters", type=int, default=DEFAULT_ITERS)
    parser.add_argument("--contacts", type=int, default=8)
    parser.add_argument("--joints", type=int, default=N_JOINTS_HUBO)
    parser.add_argument("--chunk", type=int, default=-1, help="lax.map chunk; -1: 256 on CPU")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--kinds", default="static,torque")
    args = parser.parse_args(argv)
    jax.config.update("jax_enable_x64", True)
    device = jax.devices()[0]
    chunk = args.chunk if args.chunk >= 0 else (256 if device.platform == "cpu" else 0)
    print(f"device: {device.device_kind} ({device.platform}), jax {jax.__version__}")
    print(f"iters {args.iters}, contacts {args.contacts} (4 edges), chunk {chunk}")
    print(f"{'kind':8} {'batch':>7} {'compile s':>10} {'call ms':>10} {'solves/s':>12} {'feas':>5}")
    for kind in args.kinds.split(","):
        n_joints = args.joints if kind == "torque" else 0
        for batch in (int(b) for b in args.batches.split(",")):
            compile_s, run_s, feas = time_one(
                batch, args.contacts, n_joints, args.iters, chunk, args.repeats
            )
            print(
                f"{kind:8} {batch:7d} {compile_s:10.2f} {run_s * 1e3:10.2f} "
                f"{batch / run_s:12,.0f} {feas:5.2f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
