"""Static equilibrium + torque + grip LP (ladderjax.feasibility.equilibrium, .lp).

Oracles: scipy's HiGHS on independently written LPs (a feasibility LP in newtons and newton-metres,
and the max-margin LP in units of m g), on random ground and ladder stances with random-chain
Jacobians; and the exact reference cases of ../shared/notes/stability.md §7.

Every solve goes through two jitted, vmapped functions (static: 8 contacts, 2 grip groups, no
torque rows; torque: the same plus 27 actuated joints) called on batches of BATCH problems, so
the module compiles each once.
"""

# The tests build problems from numpy host arrays, which jax accepts wherever the library's
# NamedTuples are annotated with jax.Array.
# pyright: reportArgumentType=false

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from highs_oracle import highs_feasible, highs_margin

from ladderjax.errors import ModelError, SpecError
from ladderjax.feasibility.equilibrium import (
    EquilibriumProblem,
    EquilibriumReason,
    EquilibriumResult,
    equilibrium_problem,
    friction_generators,
    grip_cap_from_finger_torque,
    solve_equilibrium,
)
from ladderjax.feasibility.lp import IPMSettings, solve_standard_form

N_C = 8  # contact slots (2 ground feet = 8 sole corners)
N_G = 2  # grip groups (left, right hand)
N_A = 27  # actuated joints: 4 limbs x 6, waist, 2 neck
BATCH = 256
G0 = 9.81
MASS = 40.0
MG = MASS * G0
N_RANDOM = 2000
# Verdicts are compared where HiGHS's margin is outside this band: HiGHS's own primal
# feasibility tolerance is 1e-7, and the IPM accepts t* >= -1e-7.
BAND = 1e-6


@pytest.fixture(scope="module", autouse=True)
def _x64() -> Iterator[None]:
    with jax.enable_x64(True):
        yield


Solver = Callable[[Sequence[EquilibriumProblem]], EquilibriumResult]


def _stack(problems: Sequence[EquilibriumProblem]) -> EquilibriumProblem:
    fields = zip(*problems, strict=True)
    return EquilibriumProblem(*[np.stack([np.asarray(f) for f in fs]) for fs in fields])


def _make_solver() -> Solver:
    fn = jax.jit(jax.vmap(solve_equilibrium))

    def solve(problems: Sequence[EquilibriumProblem]) -> EquilibriumResult:
        outs = []
        for start in range(0, len(problems), BATCH):
            part = list(problems[start : start + BATCH])
            n = len(part)
            part += [part[-1]] * (BATCH - n)  # one shape: one compile
            out = fn(_stack(part))
            outs.append(jax.tree.map(lambda a, n=n: np.asarray(a)[:n], out))
        return EquilibriumResult(*[np.concatenate(f) for f in zip(*outs, strict=True)])

    return solve


@pytest.fixture(scope="module")
def solve() -> Solver:
    return _make_solver()


# --------------------------------------------------------------------------- problem builders


def _pad(
    contacts: Sequence[tuple[Sequence[float], Sequence[float], int]],
    com: Sequence[float],
    *,
    mu: float | np.ndarray = 0.4,
    caps_n: Sequence[float] = (np.inf, np.inf),
    n_a: int = 0,
) -> EquilibriumProblem:
    """Contacts (pos, normal, grip group) padded to N_C slots; n_a torque-free joints."""
    pos = np.zeros((N_C, 3))
    nor = np.tile([0.0, 0.0, 1.0], (N_C, 1))
    grp = np.full(N_C, -1, np.int32)
    mask = np.zeros(N_C, bool)
    for i, (p, n, g) in enumerate(contacts):
        pos[i], nor[i], grp[i], mask[i] = p, n, g, True
    return equilibrium_problem(
        pos,
        nor,
        np.broadcast_to(mu, (N_C,)),
        com,
        MASS,
        mask=mask,
        grip_group=grp,
        grip_cap_n=np.asarray(caps_n, float),
        jac_act=np.zeros((N_C, 3, n_a)),
    )


def _two_feet(com: Sequence[float], mu: float = 0.4) -> EquilibriumProblem:
    corners = [
        ((sx, yc + sy, 0.0), (0, 0, 1.0), -1)
        for yc in (0.1, -0.1)
        for sx in (0.11, -0.11)
        for sy in (0.06, -0.06)
    ]
    return _pad(corners, com, mu=mu)


def _ladder(cx: float, cap_mg: float | None = None, mu: float = 0.4) -> EquilibriumProblem:
    """Note §7.5: vertical ladder, rungs at x = 0.25, feet at z = 0.32, hands at z = 1.5."""
    contacts = [
        ((0.25, 0.1, 0.32), (0, 0, 1.0), -1),
        ((0.25, -0.1, 0.32), (0, 0, 1.0), -1),
        ((0.25, 0.2, 1.52), (0, 0, 1.0), -1),
        ((0.27, 0.2, 1.50), (1.0, 0, 0), 0),
        ((0.25, -0.2, 1.52), (0, 0, 1.0), -1),
        ((0.27, -0.2, 1.50), (1.0, 0, 0), 1),
    ]
    caps = (np.inf, np.inf) if cap_mg is None else (cap_mg * MG, cap_mg * MG)
    return _pad(contacts, (cx, 0.0, 0.9), mu=mu, caps_n=caps)


# --------------------------------------------------------------------------- random stances

FAMILIES = (
    "ground2",
    "ground1",
    "ground2_hand1",
    "ground_hands2",
    "rung2_hands2",
    "rung2_hand1",
    "rung1_hands2",
)
LIMBS = ("lfoot", "rfoot", "lhand", "rhand")


def _tilt(rng: np.random.Generator, n: np.ndarray, max_deg: float) -> np.ndarray:
    a = rng.normal(size=3)
    a -= (a @ n) * n
    ang = np.deg2rad(rng.uniform(0.0, max_deg))
    return np.cos(ang) * n + np.sin(ang) * a / np.linalg.norm(a)


def _stance(rng: np.random.Generator, family: str) -> list[tuple[str, np.ndarray, np.ndarray, int]]:
    """Contacts (limb, point, normal, grip group) of one random stance (≤ N_C contacts)."""
    inc = np.deg2rad(rng.uniform(65.0, 90.0))
    ez, ex = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    out: list[tuple[str, np.ndarray, np.ndarray, int]] = []

    def rung(k: int) -> np.ndarray:  # rung axis centre, spacing 0.30 m, radius 0.02 m
        return np.array([0.25 + 0.3 * k * np.cos(inc), 0.0, 0.3 * k * np.sin(inc)])

    def ground_foot(limb: str, y: float, corners: int = 4) -> None:
        cx, cy, yaw = rng.uniform(-0.25, 0.05), y + rng.uniform(-0.03, 0.03), rng.uniform(-0.3, 0.3)
        rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        pts = [(0.11, 0.06), (-0.11, -0.06), (0.11, -0.06), (-0.11, 0.06)][:corners]
        for sx, sy in pts:
            xy = np.array([cx, cy]) + rot @ np.array([sx, sy])
            out.append((limb, np.array([xy[0], xy[1], 0.0]), _tilt(rng, ez, 2.0), -1))

    def rung_foot(limb: str, y: float, k: int) -> None:
        p = rung(k) + np.array([0.0, y + rng.uniform(-0.03, 0.03), 0.02])
        out.append((limb, p, _tilt(rng, ez, 8.0), -1))

    def hand(limb: str, y: float, k: int, group: int) -> None:
        c = rung(k) + np.array([0.0, y + rng.uniform(-0.03, 0.03), 0.0])
        out.append((limb, c + 0.02 * ez, _tilt(rng, ez, 8.0), -1))  # push on the rung top
        out.append((limb, c + 0.02 * ex, _tilt(rng, ex, 8.0), group))  # pull, far side

    kf = int(rng.integers(1, 3))
    kh = kf + int(rng.integers(3, 5))
    side = 1.0 if rng.random() < 0.5 else -1.0
    if family == "ground2":
        ground_foot("lfoot", 0.1)
        ground_foot("rfoot", -0.1)
    elif family == "ground1":
        ground_foot("lfoot" if side > 0 else "rfoot", 0.0)
    elif family == "ground2_hand1":
        ground_foot("lfoot", 0.1, 3)
        ground_foot("rfoot", -0.1, 3)
        hand("lhand" if side > 0 else "rhand", 0.2 * side, 3, 0)
    elif family == "ground_hands2":
        ground_foot("lfoot", 0.1, 2)
        ground_foot("rfoot", -0.1, 2)
        hand("lhand", 0.2, 3, 0)
        hand("rhand", -0.2, 3, 1)
    elif family == "rung2_hands2":
        rung_foot("lfoot", 0.1, kf)
        rung_foot("rfoot", -0.1, kf)
        hand("lhand", 0.2, kh, 0)
        hand("rhand", -0.2, kh, 1)
    elif family == "rung2_hand1":
        rung_foot("lfoot", 0.1, kf)
        rung_foot("rfoot", -0.1, kf)
        hand("lhand" if side > 0 else "rhand", 0.2 * side, kh, 0)
    else:  # rung1_hands2
        rung_foot("lfoot" if side > 0 else "rfoot", 0.1 * side, kf)
        hand("lhand", 0.2, kh, 0)
        hand("rhand", -0.2, kh, 1)
    return out


def _random_problem(rng: np.random.Generator, family: str, torque: bool) -> EquilibriumProblem:
    """One random stance, CoM in a box around it, and (torque) random revolute chains per limb
    (6 joints each, the arms also on a waist joint, 2 neck joints that touch no contact)."""
    cs = _stance(rng, family)
    pos = np.zeros((N_C, 3))
    nor = np.tile([0.0, 0.0, 1.0], (N_C, 1))
    mask = np.zeros(N_C, bool)
    grp = np.full(N_C, -1, np.int32)
    limb_of = np.full(N_C, -1)
    for i, (limb, p, n, g) in enumerate(cs):
        pos[i], nor[i], mask[i], grp[i], limb_of[i] = p, n, True, g, LIMBS.index(limb)
    mu = np.where(rng.random(N_C) < 0.8, 0.4, rng.uniform(0.2, 0.9, N_C))
    lo, hi = pos[mask].min(0), pos[mask].max(0)
    behind = 0.45 if any(c[0].endswith("hand") for c in cs) else 0.08
    com = np.array(
        [
            rng.uniform(lo[0] - behind, hi[0] + 0.08),
            rng.uniform(lo[1] - 0.06, hi[1] + 0.06),
            rng.uniform(0.6, 1.3),
        ]
    )
    caps = rng.uniform(0.05, 0.5, N_G) * MG
    if rng.random() < 0.15:
        caps[rng.integers(N_G)] = np.inf
    n_a = N_A if torque else 0
    jac = np.zeros((N_C, 3, n_a))
    g_nm = np.zeros(n_a)
    tmax = np.full(n_a, np.inf)
    tmask = np.ones(n_a, bool)
    if torque:
        pelvis = com + np.array([0.0, 0.0, -0.1])
        for limb_i, limb in enumerate(LIMBS):
            side = 1.0 if limb[0] == "l" else -1.0
            leg = limb.endswith("foot")
            hip_or_shoulder = np.array([0, side * 0.09, -0.05] if leg else [0, side * 0.21, 0.35])
            base = pelvis + hip_or_shoulder
            on = mask & (limb_of == limb_i)
            end = pos[on].mean(0) if on.any() else base + np.array([0.0, 0.0, -0.45])
            js = slice(6 * limb_i, 6 * limb_i + 6)
            origin = base + np.linspace(0.0, 0.85, 6)[:, None] * (end - base)
            origin += rng.normal(0.0, 0.03, (6, 3))
            axis = rng.normal(size=(6, 3))
            axis /= np.linalg.norm(axis, axis=1, keepdims=True)
            for i in np.flatnonzero(on):
                jac[i, :, js] = np.cross(axis, pos[i] - origin).T
                if not leg:
                    jac[i, :, 24] = np.cross([0.0, 0.0, 1.0], pos[i] - pelvis)
            limit = rng.uniform(0.1, 0.4, 6) if leg else rng.uniform(0.07, 0.25, 6)
            tmax[js] = limit * MG
            # A free limb must hold only itself: keep its gravity torque inside the limits.
            half_range = 0.1 if on.any() else 0.5 * limit
            g_nm[js] = rng.uniform(-1.0, 1.0, 6) * half_range * MG
        tmax[24], g_nm[24] = 0.17 * MG, rng.uniform(-0.05, 0.05) * MG
        tmax[25:], g_nm[25:] = 0.0066 * MG, rng.uniform(-0.004, 0.004, 2) * MG
        tmask = rng.random(n_a) > 0.05
    return EquilibriumProblem(
        pos, nor, mu, mask, grp, caps, com, np.float64(MASS), np.array([0.0, 0.0, -G0]),
        jac, g_nm, tmax, tmask,
    )  # fmt: skip


def _random_problems(seed: int, n: int, torque: bool) -> list[EquilibriumProblem]:
    rng = np.random.default_rng(seed)
    return [_random_problem(rng, FAMILIES[i % len(FAMILIES)], torque) for i in range(n)]


# --------------------------------------------------------------------------- HiGHS oracles


# --------------------------------------------------------------------------- (a) HiGHS agreement


def _check_against_highs(solve: Solver, problems: list[EquilibriumProblem]) -> EquilibriumResult:
    out = solve(problems)
    ref_feasible = np.array([highs_feasible(p) for p in problems])
    ref_margin = np.array([highs_margin(p) for p in problems])
    # The two HiGHS LPs agree with each other (MM-LP sign <=> feasibility LP).
    assert np.array_equal(np.nan_to_num(ref_margin, nan=-1.0) >= -1e-9, ref_feasible)
    decided = ~(np.abs(np.nan_to_num(ref_margin, nan=1.0)) <= BAND)
    agree = out.feasible == ref_feasible
    assert agree[decided].mean() >= 0.999, np.flatnonzero(~agree & decided)[:10]
    assert 0.2 <= out.feasible.mean() <= 0.8
    assert 0.2 <= ref_feasible.mean() <= 0.8
    solved = ~np.isnan(ref_margin) & out.converged
    assert solved.mean() > 0.95
    err = np.abs(out.margin - ref_margin)[solved]
    assert np.quantile(err, 0.999) <= 1e-5, err.max()
    return out


def test_random_static_agrees_with_highs(solve: Solver) -> None:
    problems = _random_problems(1, N_RANDOM, torque=False)
    out = _check_against_highs(solve, problems)
    # Friction: every force found for a feasible problem lies inside its Coulomb cone.
    for p, f, ok in zip(problems[:300], out.forces_n[:300], out.feasible[:300], strict=True):
        if ok:
            n = p.normal / np.linalg.norm(p.normal, axis=1, keepdims=True)
            fn = np.sum(f * n, axis=1)
            ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
            assert np.all(ft <= p.mu * fn + 1e-6 * MG)
            assert np.all(fn >= -1e-6 * MG)


def test_random_torque_agrees_with_highs(solve: Solver) -> None:
    problems = _random_problems(2, N_RANDOM, torque=True)
    out = _check_against_highs(solve, problems)
    # Torque and grip rows bind in a good fraction, and only ever remove feasibility.
    static = solve([p._replace(torque_mask=np.zeros(N_A, bool)) for p in problems])
    assert not np.any(out.feasible & ~static.feasible)
    assert (static.feasible & ~out.feasible).mean() >= 0.05
    # The reported torques are g - sum J^T f, within the limits when feasible.
    p, f, tau = problems[0], out.forces_n[0], out.joint_torque_nm[0]
    np.testing.assert_allclose(tau, p.gravity_torque_act_nm - np.einsum("cxa,cx->a", p.jac_act, f))
    for p, tau, ok in zip(problems, out.joint_torque_nm, out.feasible, strict=True):
        if ok:
            lim = np.where(p.torque_mask, p.torque_max_nm, np.inf)
            assert np.all(np.abs(tau) <= lim * (1 + 1e-6) + 1e-6)


# --------------------------------------------------------------------------- (b) reference cases


def test_two_feet_support_region_is_the_hull(solve: Solver) -> None:
    coms = [(0, 0, 0.8), (0.10, 0.15, 0.8), (0.109, 0.159, 2.0), (0.111, 0, 0.8), (0, 0.161, 0.8)]
    expected = [1 / 32, 1 / 512, 1 / 5120, -1 / 3520, -1 / 5120]
    out = solve([_two_feet(c) for c in coms])
    np.testing.assert_allclose(out.margin, expected, atol=1e-9)
    assert list(out.feasible) == [True, True, True, False, False]
    assert list(out.reason[3:]) == [EquilibriumReason.UNSTABLE] * 2
    # Hull membership on a grid, any mu > 0, any CoM height.
    rng = np.random.default_rng(3)
    xy = rng.uniform([-0.2, -0.25], [0.2, 0.25], (200, 2))
    xy = xy[(np.abs(np.abs(xy[:, 0]) - 0.11) > 1e-3) & (np.abs(np.abs(xy[:, 1]) - 0.16) > 1e-3)]
    inside = (np.abs(xy[:, 0]) < 0.11) & (np.abs(xy[:, 1]) < 0.16)
    for mu in (0.1, 1.0):
        probs = [_two_feet((x, y, rng.uniform(0.5, 2.0)), mu) for x, y in xy]
        assert np.array_equal(solve(probs).feasible, inside)


def test_single_point_contact_is_rank_deficient(solve: Solver) -> None:
    one = [((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), -1)]
    out = solve([_pad(one, com) for com in [(0, 0, 0.8), (0.01, 0, 0.8), (1e-4, 0, 0.8)]])
    assert out.margin[0] == pytest.approx(0.25, abs=1e-9)
    assert list(out.feasible) == [True, False, False]
    # Off the CoM's vertical no force balances the moment: the residual stays (0.01 m: far
    # above residual_tol; 1e-4 m: a residual of a few 1e-5, left unconverged).
    assert out.reason[1] == EquilibriumReason.NO_EQUILIBRIUM
    assert out.residual[1] > 1e-3
    assert out.reason[2] in (EquilibriumReason.NO_EQUILIBRIUM, EquilibriumReason.NOT_CONVERGED)
    assert out.residual[2] > 1e-6


def _min_feasible_cx(solve: Solver, build: Callable[[float], EquilibriumProblem]) -> float:
    """Bisection on c_x (c_y = 0) with 32 probes per call."""
    lo, hi = -1.0, 0.25
    for _ in range(4):
        xs = np.linspace(lo, hi, 32)
        ok = solve([build(x) for x in xs]).feasible
        assert ok[-1] and not ok[0]
        k = int(np.argmax(ok))
        assert ok[k:].all()  # the feasible set along the line is an interval
        lo, hi = xs[k - 1], xs[k]
    return hi


def test_vertical_ladder_hands_pulling(solve: Solver) -> None:
    out = solve([_ladder(0.0), _ladder(-0.1), _ladder(0.25)])
    np.testing.assert_allclose(out.margin, [1 / 36, 0.019744, 1 / 36], atol=1e-6)
    assert out.feasible.all()  # CoM 0.25 m behind every contact, still feasible
    for cap, expected in [(None, -0.315714), (0.05, -0.0584), (0.1, -0.1268), (0.2, -0.2636),
                          (0.5, -0.315714)]:  # fmt: skip
        cx = _min_feasible_cx(solve, lambda x, cap=cap: _ladder(x, cap))
        assert cx == pytest.approx(expected, abs=2e-4), cap


def test_ladder_without_friction_needs_com_over_contacts(solve: Solver) -> None:
    xs = (0.24, 0.249, 0.25, 0.251, 0.26)
    out = solve([_ladder(x, mu=0.0) for x in xs])
    # No horizontal reaction: min c_x = 0.25 exactly, where the pulls carry nothing (t* = 0).
    assert list(out.feasible[[0, 1, 3, 4]]) == [False] * 4
    assert abs(out.margin[2]) < 1e-6 and out.converged[2]
    ladders = [_ladder(x, mu=0.0) for x in xs]
    out = solve([p._replace(mask=p.mask & (p.grip_group < 0)) for p in ladders])
    assert list(out.feasible) == [False, False, True, False, False]
    assert out.margin[2] > 0.01


def test_grip_cap_sweep_is_monotone(solve: Solver) -> None:
    caps = np.linspace(0.0, 0.6, 61)
    for cx in (-0.05, -0.2, -0.3):
        out = solve([_ladder(cx, c) for c in caps] + [_ladder(cx, 2.0), _ladder(cx)])
        feas, margin = out.feasible[:-2], out.margin[:-2]
        assert np.all(np.diff(feas.astype(int)) >= 0), cx
        assert np.all(np.diff(margin) >= -1e-7), cx
        assert feas[-1] and out.feasible[-1]
        # Past the friction limit the cap no longer matters.
        assert out.margin[-2] == pytest.approx(out.margin[-1], abs=1e-7)


def test_torque_limit_toggles_a_stable_configuration(solve: Solver) -> None:
    base = _two_feet((0.0, 0.0, 0.8))
    jac = np.zeros((N_C, 3, N_A))
    g_nm = np.zeros(N_A)
    g_nm[25] = 5.0  # neck gravity torque that no contact force can help with
    with_torques = [
        base._replace(
            jac_act=jac,
            gravity_torque_act_nm=g_nm,
            torque_max_nm=np.full(N_A, tmax),
            torque_mask=np.ones(N_A, bool),
        )
        for tmax in (2.7, 4.9, 5.1, 100.0)
    ]
    out = solve(with_torques)
    assert list(out.feasible) == [False, False, True, True]
    assert out.margin[0] < 0 < out.margin[2]
    assert out.reason[0] == EquilibriumReason.UNSTABLE
    np.testing.assert_allclose(out.joint_torque_nm[:, 25], 5.0)
    static = solve([p._replace(torque_mask=np.zeros(N_A, bool)) for p in with_torques[:1]])
    assert static.feasible[0] and static.margin[0] == pytest.approx(1 / 32, abs=1e-9)


def test_pyramid_is_inscribed_and_aligned_with_up() -> None:
    rng = np.random.default_rng(4)
    normal = rng.normal(size=(20, 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    normal[0] = (1.0, 0.0, 0.0)  # a pull contact
    normal[1] = (0.0, 0.0, 1.0)  # parallel to up: any tangent
    mu = rng.uniform(0.0, 1.0, 20)
    up = jnp.array([0.0, 0.0, 1.0])
    for n_edges in (4, 8):
        v = np.asarray(friction_generators(jnp.asarray(normal), jnp.asarray(mu), up, n_edges))
        fn = np.einsum("cex,cx->ce", v, normal)
        ft = np.linalg.norm(v - fn[..., None] * normal[:, None], axis=-1)
        np.testing.assert_allclose(fn, 1.0, atol=1e-12)  # n^T v = 1
        # Every edge lies ON the Coulomb cone, so the pyramid (their hull) lies inside it.
        np.testing.assert_allclose(ft, mu[:, None] * np.ones(n_edges), atol=1e-12)
        np.testing.assert_allclose(v[0, 0], [1.0, 0.0, mu[0]], atol=1e-12)  # vertical friction


def test_grip_cap_from_finger_torque() -> None:
    assert float(grip_cap_from_finger_torque(0.8)) == pytest.approx(4 * 0.8 / 0.035)
    caps = grip_cap_from_finger_torque(jnp.array([0.8, 1.6]), 4, 0.04)
    np.testing.assert_allclose(caps, [91.428571, 182.857143], rtol=1e-6)
    tiny = grip_cap_from_finger_torque(
        0.8, 4, 0.004, finger_half_thickness_m=0.0, palm_offset_m=0.0, min_moment_arm_m=0.01
    )
    assert float(tiny) == pytest.approx(320.0)  # d = 0.002 m clamped to 0.01 m
    with pytest.raises(SpecError, match="n_fingers"):
        grip_cap_from_finger_torque(0.8, 0)


# --------------------------------------------------------------------------- (c) bad inputs


def test_no_contact_and_nan_inputs_are_infeasible(solve: Solver) -> None:
    base = _ladder(0.0)
    none = base._replace(mask=np.zeros(N_C, bool))
    bad = {
        "pos_m": base.pos_m.at[2, 1].set(jnp.nan),
        "normal": base.normal.at[0, 2].set(jnp.nan),
        "mu": base.mu.at[3].set(jnp.nan),
        "grip_cap_n": base.grip_cap_n.at[0].set(jnp.nan),
        "com_m": base.com_m.at[0].set(jnp.nan),
        "mass_kg": jnp.asarray(jnp.nan),
        "gravity_m_s2": base.gravity_m_s2.at[2].set(jnp.nan),
    }
    probs = [base, none] + [base._replace(**{k: v}) for k, v in bad.items()]
    probs.append(base._replace(mass_kg=jnp.asarray(-1.0)))
    out = solve(probs)
    assert out.feasible[0]
    assert not out.feasible[1:].any()
    assert out.reason[1] == EquilibriumReason.NO_CONTACT
    assert np.all(out.reason[2:] == EquilibriumReason.NOT_CONVERGED)


def test_nan_in_torque_inputs_is_infeasible(solve: Solver) -> None:
    base = _random_problems(5, 1, torque=True)[0]._replace(torque_mask=np.zeros(N_A, bool))
    bad = [
        base._replace(jac_act=base.jac_act.copy()),
        base._replace(gravity_torque_act_nm=base.gravity_torque_act_nm.copy()),
        base._replace(torque_max_nm=base.torque_max_nm.copy()),
    ]
    bad[0].jac_act[0, 0, 0] = np.nan
    bad[1].gravity_torque_act_nm[3] = np.nan
    bad[2].torque_max_nm[5] = np.nan
    out = solve(bad)
    assert not out.feasible.any()
    assert np.all(out.reason == EquilibriumReason.NOT_CONVERGED)


def test_x64_is_required() -> None:
    problem = _two_feet((0.0, 0.0, 0.8))
    with jax.enable_x64(False), pytest.raises(ModelError, match="jax_enable_x64"):
        solve_equilibrium(problem)
    with jax.enable_x64(False), pytest.raises(ModelError, match="jax_enable_x64"):
        equilibrium_problem(problem.pos_m, problem.normal, 0.4, problem.com_m, MASS)


def test_eight_edge_pyramids() -> None:
    solve8 = jax.jit(jax.vmap(partial(solve_equilibrium, n_edges=8)))
    coms = [(0, 0, 0.8), (0.10, 0.15, 0.8), (0.111, 0, 0.8), (0, 0.161, 0.8)]
    out = solve8(_stack([_two_feet(c) for c in coms]))
    assert float(out.margin[0]) == pytest.approx(1 / 64, abs=1e-9)  # 64 equal generators
    assert list(np.asarray(out.feasible)) == [True, True, False, False]


def test_bad_static_arguments() -> None:
    with pytest.raises(SpecError, match="n_edges"):
        solve_equilibrium(_two_feet((0.0, 0.0, 0.8)), n_edges=2)


def test_lp_reports_an_infeasible_standard_form_as_not_converged() -> None:
    # x1 + x2 = 1 and x1 + x2 = 2: no solution; the residual stays and converged is False.
    M = jnp.array([[1.0, 1.0], [1.0, 1.0]])
    sol = solve_standard_form(M, jnp.array([1.0, 2.0]), jnp.ones(2), jnp.zeros(2), IPMSettings())
    assert not bool(sol.converged)
    assert float(sol.primal_residual) > 0.1
    ok = solve_standard_form(M[:1], jnp.array([1.0]), jnp.array([1.0, 2.0]), jnp.zeros(2))
    assert bool(ok.converged)
    np.testing.assert_allclose(ok.x, [1.0, 0.0], atol=1e-6)


# --------------------------------------------------------------------------- (d) vmap = one by one


def test_vmap_equals_one_by_one(solve: Solver) -> None:
    problems = _random_problems(6, 6, torque=True)
    batched = solve(problems)
    single = jax.jit(solve_equilibrium)
    for i, p in enumerate(problems):
        one = single(jax.tree.map(jnp.asarray, p))
        assert bool(one.feasible) == batched.feasible[i]
        assert int(one.reason) == batched.reason[i]
        np.testing.assert_allclose(float(one.margin), batched.margin[i], atol=1e-9)
        np.testing.assert_allclose(np.asarray(one.forces_n), batched.forces_n[i], atol=1e-6 * MG)
