"""The primitive stages of the descent (method.md, "Planner"): one primitive instance planned
as a coroutine that yields engine requests (:func:`plan_primitive`): the lift check, the
destination samples (hold freedom, CoM shifts, weight shift), the waypoints and the
contact-space path between the knots (:mod:`ladderjax.planner.interp`). A stage that finds no
feasible sample raises :class:`Failure`, with the constraint type that rejected most samples
as its blocking constraint. The restart loop around it is :mod:`ladderjax.planner.descent`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Generator, Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ladderjax.feasibility.check import CheckContext, Reason
from ladderjax.feasibility.holds import Hold, Limb, Stance, limb_side, stack_stances
from ladderjax.planner.holdspec import HoldSpec, free_stance, offset, stance_of, to_hold, touching
from ladderjax.planner.interp import Guide, interpolate, repeat_stance
from ladderjax.planner.plan import blocking_text
from ladderjax.planner.protocol import (
    NOT_EVALUATED,
    Request,
    RequestMode,
    Response,
)
from ladderjax.planner.scratch import scratch_data
from ladderjax.planner.settings import PlannerSettings, Problem
from ladderjax.planner.wrap import wraps_at
from ladderjax.robot.root import ROOT_POS

# Index of the next primitive's lift stance among a destination's stances (new, landing, lift).
NEXT_LIFT = 2
# The blocking constraint of a step whose every feasible destination has a leg around a rung.
WRAPS_RUNG = "wraps_rung"
# The element of a path whose bisection reached ``max_depth`` with neighbours still farther
# apart than ``eps_rad`` (every midpoint feasible, so no constraint to name).
TOO_LONG = "bisection depth reached"


@dataclass
class Piece:
    """Configurations of one primitive's paths and what holds them."""

    q: list[np.ndarray]
    stance: list[int]
    forces: list[np.ndarray]
    torques: list[np.ndarray]


class Failure(Exception):
    """A step that found no feasible sample, structured as the results table stores it.

    Attributes:
        stage: ``lift``, ``destination``, ``waypoint``, ``path`` or ``cutoff``.
        reasons: Rejected samples per constraint type.
        constraint: The type that rejected most samples (a ``Reason`` name, ``wraps_rung``), or
            ``""`` where none did (a cutoff, nothing evaluated).
        element: Its most frequent element (``"<geom> / <geom>"``, a joint), or what happened
            where there is no constraint (``"time limit"``, ``"none evaluated"``, ``TOO_LONG``).
        segment: The path segment that failed (``lift``, ``swing``, ``land``, ``shift``,
            ``too long``) for a ``path`` stage; ``""`` otherwise.
    """

    def __init__(
        self, stage: str, reasons: Counter, constraint: str, element: str = "", segment: str = ""
    ) -> None:
        super().__init__(stage)
        self.stage, self.reasons, self.segment = stage, reasons, segment
        self.constraint, self.element = constraint, element

    @property
    def blocking(self) -> str:
        """``"<constraint>: <element>"`` for people."""
        return blocking_text(self.constraint, self.element)


def describe(ctx: CheckContext, model: mujoco.MjModel, reason: int, worst: int) -> tuple[str, str]:
    """``(constraint, element)`` of a failure: the constraint type and its pair's geoms or its
    joint's name (``""`` when the check names no element)."""
    name = Reason(reason).name.lower() if reason >= 0 else "not_evaluated"
    if worst < 0:
        return name, ""
    if reason == Reason.JOINT_LIMIT:
        jnt = int(ctx.hinge_ids[worst])
        return name, model.joint(jnt).name
    pairs = ctx.env_pairs if reason == Reason.ENV_COLLISION else ctx.self_pairs
    if reason in (Reason.ENV_COLLISION, Reason.SELF_COLLISION):
        g1, g2 = int(pairs.geom1[worst]), int(pairs.geom2[worst])
        return name, f"{model.geom(g1).name} / {model.geom(g2).name}"
    return name, ""


def failure_of(
    ctx: CheckContext, model: mujoco.MjModel, stage: str, resp: Response, segment: str = ""
) -> Failure:
    """The failure of a step: the constraint type that rejected most of its samples, with
    that type's most frequent element as detail (a tie goes to the type listed first in
    :class:`Reason`). Counting by type first matters: collision failures spread over many
    geom pairs, so the most frequent single description would name a rarer constraint."""
    evaluated = resp.evaluated & (resp.reason != Reason.OK) & (resp.reason != NOT_EVALUATED)
    rs, ws = resp.reason[evaluated], resp.worst[evaluated]
    reasons = Counter(Reason(int(r)).name.lower() for r in rs)
    if not reasons:
        return Failure(stage, reasons, "", "none evaluated", segment)
    top = max(reasons.values())
    worst_type = min(
        int(r) for r in set(rs.tolist()) if reasons[Reason(int(r)).name.lower()] == top
    )
    details = Counter(
        describe(ctx, model, int(r), int(w)) for r, w in zip(rs, ws, strict=True) if r == worst_type
    )
    constraint, element = details.most_common(1)[0][0]
    return Failure(stage, reasons, constraint, element, segment)


def request(
    problem: Problem,
    stance: Stance | list[Stance],
    also: Sequence[Stance | list[Stance]],
    goal: Stance | list[Stance],
    q_init: np.ndarray,
    q_prior: np.ndarray,
    iters: int,
    mode: RequestMode,
    retract: bool = True,
    posture_scale: float = 1.0,
) -> Request:
    """A request of ``len(q_init)`` samples of one problem; a single stance is repeated;
    ``also``: further stances the samples must be feasible at."""
    k = q_init.shape[0]

    def b(s: Stance | list[Stance]) -> Stance:
        return stack_stances(s) if isinstance(s, list) else repeat_stance(s, k)

    return Request(
        lane=np.full(k, problem.lane, dtype=np.int32),
        stance=b(stance),
        also=tuple(b(a) for a in ([also] if isinstance(also, Stance) else also)) or None,
        goal=b(goal),
        q_init=q_init,
        q_prior=q_prior,
        iters=iters,
        mode=mode,
        retract=retract,
        posture_scale=posture_scale,
    )


def perturb(
    problem: Problem, rng: np.random.Generator, q_seed: np.ndarray, n: int, s: PlannerSettings
) -> np.ndarray:
    """n configurations around ``q_seed`` ((nq,), or (n, nq): one per sample): sample i within
    radius ``r_max * i / (n - 1)``."""
    adr = problem.body_qpos_adr
    scale = np.arange(n) / max(n - 1, 1)
    q = np.array(np.broadcast_to(q_seed, (n, q_seed.shape[-1])))
    q[:, adr] += rng.uniform(-1, 1, (n, adr.size)) * s.joint_radius_rad * scale[:, None]
    q[:, ROOT_POS] += rng.uniform(-1, 1, (n, 3)) * s.root_radius_m * scale[:, None]
    return q


def _pick(resp: Response, q_ref: np.ndarray, adr: np.ndarray) -> int | None:
    """The feasible sample closest to ``q_ref`` ((nq,), or (k, nq): each sample's own), by
    body joints, or None."""
    ranked = _ranked(resp, q_ref, adr)
    return ranked[0] if ranked else None


def sample_request(
    problem: Problem,
    rng: np.random.Generator,
    s: PlannerSettings,
    stance: Stance | list[Stance],
    also: Sequence[Stance | list[Stance]],
    goal: Stance,
    q_ref: np.ndarray,
    posture_scale: float = 1.0,
    com_shift_m: np.ndarray | None = None,
) -> Request:
    """The request of one inner sampling step: ``n_samples`` IK starts around ``q_ref`` ((nq,),
    or (n_samples, nq): each sample's own; perturbations growing with the sample index), drawn
    to it."""
    n = s.n_samples
    q_init = perturb(problem, rng, q_ref, n, s)
    q_prior = np.array(np.broadcast_to(q_ref, q_init.shape))
    req = request(
        problem, stance, also, goal, q_init, q_prior, s.dest_iters, "any", True, posture_scale
    )
    if com_shift_m is not None:
        req = req._replace(com_shift_m=com_shift_m, com_scale=s.com_shift_weight)
    return req


def _best(
    problem: Problem, ctx: CheckContext, stage: str, req: Request
) -> Generator[Request, Response, tuple[int, Response]]:
    """Evaluate one inner sampling step (a :func:`sample_request`): the feasible result closest
    to the samples' prior; raises :class:`Failure` at ``stage`` if none."""
    resp = yield req
    j = _pick(resp, req.q_prior, problem.body_qpos_adr)
    if j is None:
        raise failure_of(ctx, problem.model, stage, resp)
    return j, resp


def _com_shifts(
    problem: Problem,
    q_seed: np.ndarray,
    loaded: Sequence[Mapping[Limb, Hold]],
    frac: np.ndarray,
    rng: np.random.Generator,
) -> np.ndarray:
    """(n, 2) CoM target shifts of a sampling step's samples (destination or waypoint),
    toward the feet that must carry the robot next (``loaded[j]``: sample j's holds that stay
    loaded when the next primitive lifts its limbs; every held point where no foot is among
    them). Sample j moves the IK's
    CoM target ``frac[j]`` of the way across (lateral) and a random part of that fore and aft:
    on 71 deg / 0.22 m the left foot on rung 0 and the right one on the ground keep the hips
    ~0.2 m behind the left foot (the left knee meets rung 1 further forward), and balancing on
    the left foot and the hands then needs the grip beyond the real hand's 91 N; a CoM 2-3 cm
    further left, over the foot, needs less (LP margin -0.005 -> +0.003..+0.009)."""
    d = scratch_data(problem.model)
    d.qpos[:] = q_seed
    mujoco.mj_kinematics(problem.model, d)
    mujoco.mj_comPos(problem.model, d)
    com = d.subtree_com[1, :2]
    fore = rng.uniform(0.0, 1.0, len(loaded))
    out = np.zeros((len(loaded), 2))
    for j, holds in enumerate(loaded):
        live = {k: h for k, h in holds.items() if h.active and h.contact_mask.any()}
        feet = {k: h for k, h in live.items() if k.endswith("foot")} or live
        pts = [h.point_world_m[h.contact_mask].mean(axis=0) for h in feet.values()]
        delta = np.mean(pts, axis=0)[:2] - com
        out[j] = frac[j] * np.array([fore[j] * delta[0], delta[1]])
    return out


def holds_of(problem: Problem, specs: Mapping[Limb, HoldSpec], mu: float) -> dict[Limb, Hold]:
    return {
        limb: to_hold(problem.model, problem.ladder, limb, spec, mu) for limb, spec in specs.items()
    }


def start_stance(problem: Problem) -> Stance:
    """The stance the robot starts in (both feet on the ground)."""
    return stance_of(holds_of(problem, problem.start_holds, problem.ladder.friction))


@dataclass(frozen=True)
class Destinations:
    """A destination step's samples (sample ``j`` of every list).

    Attributes:
        specs: The moving limbs' sampled hold specs.
        holds: Those holds.
        stances: The new stances (support + new holds).
        landing: The landing stances (new holds touching, unloaded).
        also: Further stances every sample must be feasible at: the landing stances and,
            where a next primitive follows, its lift stances.
        seed_q: (n, nq) each sample's seed (the step's seed alternatives in turn: the mink
            seeds and, with ``start_seed``, the configuration the step starts from; sample j
            perturbs alternative ``j % n_alternatives``; the first samples barely move them).
        alternative: (n,) each sample's seed alternative.
        com_shift_m: (n, 2) the samples' CoM target shifts.
    """

    specs: list[dict[Limb, HoldSpec]]
    holds: list[dict[Limb, Hold]]
    stances: list[Stance]
    landing: list[Stance]
    also: list[list[Stance]]
    seed_q: np.ndarray
    alternative: np.ndarray
    com_shift_m: np.ndarray


def destination_samples(
    problem: Problem,
    i_step: int,
    cur: Mapping[Limb, HoldSpec],
    rng: np.random.Generator,
    s: PlannerSettings,
    q_cur: np.ndarray | None = None,
) -> Destinations:
    """The ``n_samples`` (hold, stance) samples of step ``i_step``'s destination from the
    holds ``cur``: the moving limbs' seed holds moved along their rungs and, for a foot on a
    rung, the rung under another point of the sole between the ball and the mid-foot (radii
    growing with the sample index: sample 0 is the seed hold), and the stances the result
    must meet. With ``q_cur`` (the configuration the step starts from), the arms of hands that
    keep their holds start from, and are drawn to, their joints in ``q_cur`` instead of the
    seed's: a seed computed for the stance alone may hold the same rung on another branch of
    the arm (71 deg / 0.22 m: placeLFoot's seed has the left shoulder 3.7 rad from placeHands'
    result), and no path joins two branches while the hand holds on."""
    step = problem.steps[i_step]
    moving = step.primitive.limbs
    mu = problem.ladder.friction
    support = holds_of(problem, {k: h for k, h in cur.items() if k not in moving}, mu)
    n = s.n_samples
    alternatives = np.array(np.asarray(problem.seeds[i_step]).reshape(-1, problem.model.nq))
    if q_cur is not None:
        for limb in ("left_hand", "right_hand"):
            if limb in cur and limb not in moving:
                adr = problem.arm_qpos_adr[limb_side(limb)]
                alternatives[:, adr] = q_cur[adr]
    if s.start_seed and q_cur is not None:
        alternatives = np.vstack([alternatives, q_cur[None]])
    alternative = np.arange(n) % alternatives.shape[0]
    seed_q = alternatives[alternative]
    scale = np.arange(n) / max(n - 1, 1)
    shifts = rng.uniform(-1, 1, (n, len(moving))) * s.hold_radius_m * scale[:, None]
    along = rng.uniform(0, 1, (n, len(moving))) * s.foot_hold_range * scale[:, None]

    def sampled(limb: Limb, j: int, li: int) -> HoldSpec:
        spec = problem.holds[i_step][limb].shifted(float(shifts[j, li]))
        if limb.endswith("foot") and spec.kind == "rung":
            spec = spec.on_foot(float(along[j, li]))
        return spec

    new_specs: list[dict[Limb, HoldSpec]] = [
        {limb: sampled(limb, j, li) for li, limb in enumerate(moving)} for j in range(n)
    ]
    new_holds = [holds_of(problem, spec, mu) for spec in new_specs]
    s_new = [stance_of(support | h) for h in new_holds]
    s_land = [stance_of(support | {k: touching(v) for k, v in h.items()}) for h in new_holds]
    also: list[list[Stance]] = [s_land]
    nxt = problem.steps[i_step + 1].primitive.limbs if i_step + 1 < len(problem.steps) else ()
    if nxt:
        # The next primitive lifts its limbs from here: balance without them too.
        also.append(
            [
                stance_of({k: touching(v) if k in nxt else v for k, v in (support | h).items()})
                for h in new_holds
            ]
        )
    loaded: list[dict[Limb, Hold]] = [
        {k: v for k, v in (support | h).items() if k not in nxt} for h in new_holds
    ]
    shift = _com_shifts(problem, alternatives[0], loaded, s.com_shift_frac * scale, rng)
    return Destinations(new_specs, new_holds, s_new, s_land, also, seed_q, alternative, shift)


def plan_primitive(
    problem: Problem,
    ctx: CheckContext,
    i_step: int,
    q_cur: np.ndarray,
    cur: Mapping[Limb, HoldSpec],
    rng: np.random.Generator,
    s: PlannerSettings,
    stances: list[Stance],
    names: list[str],
) -> Generator[Request, Response, tuple[np.ndarray, dict[Limb, HoldSpec], Piece]]:
    """Plan one primitive instance; raises :class:`Failure`."""
    step = problem.steps[i_step]
    prim = step.primitive
    mu = problem.ladder.friction
    model = problem.model
    moving = prim.limbs
    old: dict[Limb, HoldSpec] = {limb: cur[limb] for limb in moving if limb in cur}
    support_specs: dict[Limb, HoldSpec] = {limb: h for limb, h in cur.items() if limb not in moving}
    support = holds_of(problem, support_specs, mu)
    old_holds = holds_of(problem, old, mu)

    def add(stance: Stance, name: str) -> int:
        stances.append(stance)
        names.append(f"{prim.name}[{step.cycle}]: {name}")
        return len(stances) - 1

    s_support = stance_of(support)
    s_lift = stance_of(support | {k: touching(h) for k, h in old_holds.items()})

    n = s.n_samples
    scale = np.arange(n) / max(n - 1, 1)

    # 1. Lift: balance on the other holds with the moving limbs touching, unloaded; where the
    # start does not, a weight shift first: at the current stance (every hold loaded) move the
    # CoM toward the holds that stay until the lift stance balances too.
    q_from = q_cur
    shift_knot: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    s_full = stance_of(support | old_holds)
    if old:
        resp = yield request(problem, s_lift, (), free_stance(), q_cur[None], q_cur[None], 0, "all")
        if not resp.feasible[0]:
            if not s.weight_shift:
                raise failure_of(ctx, model, "lift", resp)
            lean = _com_shifts(problem, q_cur, [support] * n, s.com_shift_frac * scale, rng)
            req = sample_request(problem, rng, s, s_full, [s_lift], free_stance(), q_cur, 1.0, lean)
            j, resp = yield from _best(problem, ctx, "lift", req)
            q_from = resp.q[j]
            shift_knot = (q_from, resp.forces_n[j], resp.torques_nm[j])

    # 2. Destination: n samples of (hold, configuration) around the seed. The result must
    # balance at the new and the landing stance, and should at the next primitive's lift
    # stance; failing only that one, the next primitive shifts its weight first.
    dest = destination_samples(problem, i_step, cur, rng, s, q_from)
    new_specs, new_holds, s_new, s_land = dest.specs, dest.holds, dest.stances, dest.landing
    seed_q, also, shift = dest.seed_q, dest.also, dest.com_shift_m
    req = sample_request(problem, rng, s, s_new, also, free_stance(), seed_q, 1.0, shift)
    resp = yield req
    ranked = _ranked(resp, seed_q, problem.body_qpos_adr)
    if not ranked and s.weight_shift and len(also) > 1:
        lift_only = resp.evaluated & (resp.failed_stance == NEXT_LIFT)
        ranked = _ranked(resp._replace(feasible=lift_only), seed_q, problem.body_qpos_adr)
    ranked, wraps = _unwrapped(problem, resp.q, ranked)
    ranked = _round_robin(ranked, dest.alternative)
    if not ranked:
        failure = failure_of(ctx, model, "destination", resp)
        if wraps:
            reasons = failure.reasons + Counter({WRAPS_RUNG: len(wraps)})
            detail = Counter(wraps).most_common(1)[0][0]
            raise Failure("destination", reasons, WRAPS_RUNG, detail)
        raise failure

    def reach(j_dest: int) -> Generator[Request, Response, Piece]:
        """3-4. Waypoints and paths from ``q_cur`` to destination sample ``j_dest``."""
        q_dest = resp.q[j_dest]
        dest_forces, dest_torques = resp.forces_n[j_dest], resp.torques_nm[j_dest]
        chosen = new_holds[j_dest]
        # 3. Waypoints of the moving limbs (lift-off from the old hold, approach to the new).
        knots = [q_cur]
        knot_f, knot_t = [np.zeros_like(dest_forces)], [np.zeros_like(dest_torques)]
        segments: list[tuple[Stance, str]] = []
        if shift_knot is not None:
            knots.append(shift_knot[0])
            knot_f.append(shift_knot[1])
            knot_t.append(shift_knot[2])
            segments.append((s_full, "shift"))
        first_stance = s_lift if old else s_support
        waypoints = []
        if prim.lift_m is not None and old:
            goal = stance_of({k: offset(h, prim.lift_m) for k, h in old_holds.items()})
            waypoints.append((goal, q_from))
        if prim.via_m is not None:
            goal = stance_of({k: offset(h, prim.via_m) for k, h in chosen.items()})
            waypoints.append((goal, q_from))
        goal = stance_of({k: offset(h, prim.approach_m) for k, h in chosen.items()})
        waypoints.append((goal, q_dest))
        for goal, q_ref in waypoints:
            # A limb swung well behind its hold moves the CoM off a marginal balance: lean the
            # samples toward the feet that carry the robot, as the destinations do.
            lean = _com_shifts(problem, q_ref, [support] * n, s.com_shift_frac * scale, rng)
            req = sample_request(
                problem, rng, s, s_support, (), goal, q_ref, s.waypoint_posture, lean
            )
            j, wresp = yield from _best(
                problem, ctx, "waypoint", req._replace(clearance=s.waypoint_clearance)
            )
            knots.append(wresp.q[j])
            knot_f.append(wresp.forces_n[j])
            knot_t.append(wresp.torques_nm[j])
        knots.append(q_dest)
        knot_f.append(dest_forces)
        knot_t.append(dest_torques)
        segments.append((first_stance, "lift"))
        segments += [(s_support, "swing")] * (len(waypoints) - 1)
        segments.append((s_land[j_dest], "land"))
        seg_stances = [st for st, _ in segments]
        seg_names = [name for _, name in segments]

        # 4. Paths between the knots.
        guide = Guide(model, chosen) if s.guide_paths else None
        path = yield from interpolate(
            problem.lane, knots, seg_stances, problem.body_qpos_adr, s, knot_f, knot_t, rng, guide
        )
        if path.failed is not None:
            if path.failed_segment < 0:
                # No midpoint failed: the bisection ran out of depth (no constraint to blame).
                raise Failure("path", Counter(), "", TOO_LONG, segment="too long")
            where = seg_names[path.failed_segment]
            raise failure_of(ctx, model, "path", path.failed, segment=where)
        seg_ids = [add(st, name) for st, name in segments]
        dest_id = add(s_new[j_dest], "hold")
        return Piece(
            q=[*path.q[1:-1], q_dest],
            stance=[seg_ids[k] for k in path.segment[1:-1]] + [dest_id],
            forces=[*path.forces[1:-1], dest_forces],
            torques=[*path.torques[1:-1], dest_torques],
        )

    # Where the waypoints or paths to a destination fail, the next feasible destination sample
    # (by distance to its seed) is tried, up to ``dest_alternatives`` of them, before the
    # descent restarts; the failure reported is the closest one's.
    first: Failure | None = None
    for j_dest in ranked[: s.dest_alternatives]:
        try:
            piece = yield from reach(j_dest)
        except Failure as f:
            first = first or f
            continue
        new_cur: dict[Limb, HoldSpec] = {**support_specs, **new_specs[j_dest]}
        return resp.q[j_dest], new_cur, piece
    assert first is not None
    raise first


def _unwrapped(problem: Problem, q: np.ndarray, ranked: list[int]) -> tuple[list[int], list[str]]:
    """``ranked`` without the destination samples that have a leg around a rung
    (:mod:`ladderjax.planner.wrap`: no path reaches them), and the first wrap of each sample
    dropped (``"<leg> / ladder_rung<i>"``)."""
    data = scratch_data(problem.model)
    kept, wraps = [], []
    for j in ranked:
        around = wraps_at(problem.model, problem.ladder, q[j], data)
        if around:
            wraps.append(around[0])
        else:
            kept.append(j)
    return kept, wraps


def _round_robin(ranked: list[int], group: np.ndarray) -> list[int]:
    """``ranked`` reordered to take the groups in turn (the best of each group, in the order
    of their best, then the second best of each, ...); within a group the order is kept."""
    queues: dict[int, list[int]] = {}
    for j in ranked:
        queues.setdefault(int(group[j]), []).append(j)
    out: list[int] = []
    while queues:
        for g in list(queues):
            out.append(queues[g].pop(0))
            if not queues[g]:
                del queues[g]
    return out


def _ranked(resp: Response, q_ref: np.ndarray, adr: np.ndarray) -> list[int]:
    """The feasible samples, closest to ``q_ref`` ((nq,), or (k, nq): each sample's own) by
    body joints first."""
    ok = np.flatnonzero(resp.feasible & resp.evaluated)
    ref = np.broadcast_to(q_ref, resp.q.shape)[ok]
    dist = np.linalg.norm(resp.q[ok][:, adr] - ref[:, adr], axis=1)
    return [int(j) for j in ok[np.argsort(dist, kind="stable")]]
