"""HiGHS oracles of the equilibrium + torque + grip LP (scipy's ``linprog``), independent of
the project's interior-point solver: the feasibility LP in N and N m, and the max-margin LP in
units of m g. Shared by the equilibrium tests and the planner's re-checks."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from ladderjax.feasibility.equilibrium import EquilibriumProblem


def _pyramid(n: np.ndarray, mu: float, up: np.ndarray, n_edges: int = 4) -> np.ndarray:
    """(n_edges, 3) inscribed pyramid edges, edge 0 along 'up' projected into the plane."""
    n = n / np.linalg.norm(n)
    t1 = up - (up @ n) * n
    if np.linalg.norm(t1) < 1e-9:
        e = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        t1 = e - (e @ n) * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    th = 2.0 * np.pi * np.arange(n_edges) / n_edges
    return n + mu * (np.cos(th)[:, None] * t1 + np.sin(th)[:, None] * t2)


def _parts(p: EquilibriumProblem):
    idx = np.flatnonzero(p.mask)
    gravity = np.asarray(p.gravity_m_s2, dtype=float)
    up = -gravity / np.linalg.norm(gravity)
    mg = float(p.mass_kg) * float(np.linalg.norm(gravity))
    normal, mu = np.asarray(p.normal, dtype=float), np.asarray(p.mu, dtype=float)
    gens = [_pyramid(normal[i], float(mu[i]), up) for i in idx]
    return idx, gens, up, mg


def _torque_rows(p: EquilibriumProblem, idx, gens) -> list[tuple[np.ndarray, float, float]]:
    """(B_j, g_j, tmax_j) for limited joints: tau_j = g_j - B_j lam (forces in N)."""
    rows = []
    if p.torque_max_nm.shape[0] == 0:
        return rows
    B = np.concatenate([p.jac_act[i].T @ v.T for i, v in zip(idx, gens, strict=True)], axis=1)
    for j in range(B.shape[0]):
        if p.torque_mask[j] and np.isfinite(p.torque_max_nm[j]):
            rows.append((B[j], float(p.gravity_torque_act_nm[j]), float(p.torque_max_nm[j])))
    return rows


def highs_feasible(p: EquilibriumProblem) -> bool:
    """Feasibility LP in N and N m, moments about the world origin: lam >= 0, sum f = -m g,
    sum p x f = -c x m g, grip and torque limits."""
    idx, gens, up, mg = _parts(p)
    if len(idx) == 0:
        return False
    force = np.concatenate([v.T for v in gens], axis=1)
    moment = np.concatenate([np.cross(p.pos_m[i], v).T for i, v in zip(idx, gens, strict=True)], 1)
    a_eq = np.vstack([force, moment])
    b_eq = np.concatenate([mg * up, np.cross(p.com_m, mg * up)])
    a_ub, b_ub = [], []
    for g, cap in enumerate(p.grip_cap_n):
        if np.isfinite(cap):
            a_ub.append(np.concatenate([np.full(4, float(p.grip_group[i] == g)) for i in idx]))
            b_ub.append(cap)
    for b, g_j, tmax in _torque_rows(p, idx, gens):
        a_ub += [b, -b]
        b_ub += [g_j + tmax, tmax - g_j]
    res = linprog(
        np.zeros(force.shape[1]),
        A_ub=np.array(a_ub) if a_ub else None,
        b_ub=np.array(b_ub) if b_ub else None,
        A_eq=a_eq,
        b_eq=b_eq,
        bounds=(0, None),
        method="highs",
    )
    assert res.status in (0, 2), res.message
    return res.status == 0


def highs_margin(p: EquilibriumProblem) -> float:
    """Max-margin LP (units of m g, moments about the CoM): max t, lam >= t, grip/torque slack
    >= t * limit, t <= 1. NaN where HiGHS finds it infeasible (rank-deficient contacts)."""
    idx, gens, up, mg = _parts(p)
    if len(idx) == 0:
        return np.nan
    k = 4 * len(idx)
    force = np.concatenate([v.T for v in gens], axis=1)
    lever = [np.cross(p.pos_m[i] - p.com_m, v).T for i, v in zip(idx, gens, strict=True)]
    a_eq = np.hstack([np.vstack([force, np.concatenate(lever, 1)]), np.zeros((6, 1))])
    b_eq = np.concatenate([up, np.zeros(3)])
    a_ub = [np.hstack([-np.eye(k), np.ones((k, 1))])]
    b_ub = [np.zeros(k)]
    for g, cap in enumerate(p.grip_cap_n):
        if np.isfinite(cap):
            row = np.concatenate([np.full(4, float(p.grip_group[i] == g)) for i in idx])
            a_ub.append(np.append(row, cap / mg)[None])
            b_ub.append(np.array([cap / mg]))
    for b, g_j, tmax in _torque_rows(p, idx, gens):
        t, g = tmax / mg, g_j / mg
        a_ub += [np.append(b, t)[None], np.append(-b, t)[None]]
        b_ub += [np.array([t + g]), np.array([t - g])]
    cost = np.zeros(k + 1)
    cost[-1] = -1.0
    res = linprog(
        cost,
        A_ub=np.vstack(a_ub),
        b_ub=np.concatenate(b_ub),
        A_eq=a_eq,
        b_eq=b_eq,
        bounds=[(None, None)] * k + [(None, 1.0)],
        method="highs",
    )
    assert res.status in (0, 2), res.message
    return -res.fun if res.status == 0 else np.nan
