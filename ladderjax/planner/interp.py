"""Contact-space recursive interpolation between knots (method.md, "Paths").

Linear interpolation in joint space lets the supporting limbs skate, so each joint-space
midpoint is projected back onto its segment's stance by IK (started at, and drawn to, the
midpoint) and checked there; segments are bisected level by level (all midpoints of a level in
one request) until no two neighbours differ by more than ``eps_rad`` in any body joint. An
infeasible midpoint is repaired as the paper pushes waypoints into the feasible space:
``repair_samples`` perturbations around it (radius growing to ``repair_radius_rad``) are
projected and checked, and the feasible one closest to the midpoint takes its place; a midpoint
that cannot be repaired fails the path. Projections and repairs run the IK without its
clearance residuals (``Request.clearance``; colliding results are retracted): pushed off the
chord by them, neighbouring midpoints no longer converge and the bisection runs out of depth
(71 deg / 0.22 m: placeLFoot's path "too long" in every attempt).

With a ``guide`` (the moving limbs' holds), each projection also draws the moving limbs to the
world-space midpoint of their end points (points and pinned axes) at the two neighbours, a soft
goal: the limb's end point then travels the straight line between waypoints instead of the
chord of joint space, which swings an arm through a stringer or a rung.
"""

from __future__ import annotations

from collections.abc import Generator, Mapping, Sequence
from typing import TYPE_CHECKING, NamedTuple

import mujoco
import numpy as np

from ladderjax.feasibility.holds import LIMBS, Hold, Limb, Stance, stack_stances
from ladderjax.planner.holdspec import free_stance, stance_of
from ladderjax.planner.protocol import (
    N_CONTACT_SLOTS,
    Request,
    Response,
    empty_response,
    rows,
)
from ladderjax.planner.scratch import scratch_data
from ladderjax.robot.names import BODY_JOINTS
from ladderjax.robot.root import ROOT_QUAT, blend_quat

if TYPE_CHECKING:
    from ladderjax.planner.settings import PlannerSettings


class Path(NamedTuple):
    """A path through the knots.

    Attributes:
        q: Configurations, knots included, in order.
        segment: Segment index (into the knots' segments) of each configuration.
        forces: Contact forces of each (zeros for the knots, whose own checks hold them).
        torques: Joint torques of each.
        failed: The response of the level that failed (None: the path is feasible).
        failed_segment: The segment of the first infeasible midpoint (-1: none or too long).
    """

    q: list[np.ndarray]
    segment: list[int]
    forces: list[np.ndarray]
    torques: list[np.ndarray]
    failed: Response | None
    failed_segment: int = -1


def midpoint(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Joint-space midpoint; the root quaternion by normalized averaging (same hemisphere)."""
    m = 0.5 * (a + b)
    m[ROOT_QUAT] = blend_quat(a[ROOT_QUAT], b[ROOT_QUAT], 0.5)
    return m


def _gap(a: np.ndarray, b: np.ndarray, adr: np.ndarray) -> float:
    return float(np.abs(a[adr] - b[adr]).max())


class Guide(NamedTuple):
    """The moving limbs of a path (their holds give the bodies, points and axes to follow)."""

    model: mujoco.MjModel
    holds: Mapping[Limb, Hold]


def _limb_frames(guide: Guide, data: mujoco.MjData, q: np.ndarray) -> dict:
    data.qpos[:] = q
    mujoco.mj_kinematics(guide.model, data)
    out = {}
    for limb, h in guide.holds.items():
        rot = data.xmat[h.body_id].reshape(3, 3)
        out[limb] = (data.xpos[h.body_id] + h.point_local_m @ rot.T, h.axis_local @ rot.T)
    return out


def repeat_stance(stance: Stance, n: int) -> Stance:
    """``n`` copies of ``stance`` along a new leading axis (:func:`stack_stances` of
    ``[stance] * n``, without stacking ``n`` arrays per field)."""
    return Stance(*(np.repeat(np.asarray(f)[None], n, axis=0) for f in stance))


def _guide_goals(guide: Guide | None, pairs: Sequence[tuple[np.ndarray, np.ndarray]]) -> Stance:
    """Goal stances (one per pair of neighbours) at the moving limbs' world midpoints: the
    guide's holds with their world points and axes moved there (each configuration's frames
    computed once: neighbouring pairs share one)."""
    if guide is None:
        return repeat_stance(free_stance(), len(pairs))
    goals = repeat_stance(stance_of(guide.holds), len(pairs))
    data = scratch_data(guide.model)
    frames: dict[int, dict] = {}

    def frames_of(q: np.ndarray) -> dict:
        key = id(q)  # the pairs' configurations are alive throughout: ids stay theirs
        if key not in frames:
            frames[key] = _limb_frames(guide, data, q)
        return frames[key]

    for j, (a, b) in enumerate(pairs):
        fa, fb = frames_of(a), frames_of(b)
        for limb in guide.holds:
            i = LIMBS.index(limb)
            axes = fa[limb][1] + fb[limb][1]
            axes = axes / np.maximum(np.linalg.norm(axes, axis=1, keepdims=True), 1e-9)
            goals.point_world_m[j, i] = 0.5 * (fa[limb][0] + fb[limb][0])
            goals.axis_world[j, i] = axes
    return goals


def _copy(resp: Response) -> Response:
    return resp._replace(
        q=np.array(resp.q), forces_n=np.array(resp.forces_n), torques_nm=np.array(resp.torques_nm)
    )


def _repair(
    lane: int,
    mid: np.ndarray,
    stances: Stance,
    j: int,
    body_adr: np.ndarray,
    s: PlannerSettings,
    rng: np.random.Generator,
    goal: Stance,
) -> Generator[Request, Response, tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """A feasible configuration near an infeasible midpoint (module docstring), or None."""
    n = s.repair_samples
    scale = (np.arange(n) + 1) / n
    q_init = np.repeat(mid[None], n, axis=0)
    q_init[:, body_adr] += (
        rng.uniform(-1, 1, (n, body_adr.size)) * s.repair_radius_rad * scale[:, None]
    )
    stance = rows(stances, np.full(n, j))
    resp = yield Request(
        lane=np.full(n, lane, dtype=np.int32),
        stance=stance,
        also=None,
        goal=rows(goal, np.full(n, j)),
        q_init=q_init,
        q_prior=np.repeat(mid[None], n, axis=0),
        iters=s.dest_iters,
        mode="any",
        retract=True,
        clearance=s.repair_clearance,
    )
    ok = np.flatnonzero(resp.feasible & resp.evaluated)
    if ok.size == 0:
        return None
    best = int(ok[np.argmin(np.abs(resp.q[ok][:, body_adr] - mid[body_adr]).max(axis=1))])
    return resp.q[best], resp.forces_n[best], resp.torques_nm[best]


def interpolate(
    lane: int,
    knots: Sequence[np.ndarray],
    stances: Sequence[Stance],
    body_adr: np.ndarray,
    s: PlannerSettings,
    knot_forces: Sequence[np.ndarray] | None = None,
    knot_torques: Sequence[np.ndarray] | None = None,
    rng: np.random.Generator | None = None,
    guide: Guide | None = None,
) -> Generator[Request, Response, Path]:
    """Interpolate through ``knots``; segment i (knots i to i+1) is checked at ``stances[i]``.

    Args:
        lane: The problem's lane.
        knots: Configurations to pass through (each feasible at its neighbouring segments).
        stances: One stance per segment.
        body_adr: qpos addresses of the body joints (the resolution's joints).
        s: Planner settings (``eps_rad``, ``max_depth``, ``project_iters``).
        knot_forces: Contact forces of each knot (from its own check); zeros if None.
        knot_torques: Joint torques of each knot.
        rng: Draws of the midpoint repairs (None: no repair; one infeasible midpoint fails).
        guide: The moving limbs, drawn to their world-space midpoints (None: none).

    Returns:
        The path (``failed`` set if a midpoint was infeasible or a segment too long).
    """
    nothing = np.zeros((N_CONTACT_SLOTS, 3))
    zero_t = np.zeros(len(BODY_JOINTS))
    q = [np.asarray(k, dtype=float) for k in knots]
    seg = [*range(len(knots) - 1), len(knots) - 2]  # segment of each config (a knot: its left)
    forces = list(knot_forces) if knot_forces is not None else [nothing] * len(q)
    torques = list(knot_torques) if knot_torques is not None else [zero_t] * len(q)
    for depth in range(s.max_depth + 1):
        gaps = [i for i in range(len(q) - 1) if _gap(q[i], q[i + 1], body_adr) > s.eps_rad]
        if not gaps:
            return Path(q, seg, forces, torques, None)
        if depth == s.max_depth:
            break
        mids = np.stack([midpoint(q[i], q[i + 1]) for i in gaps])
        mid_seg = [seg[i] for i in gaps]  # a midpoint lies in its left neighbour's segment
        st = stack_stances([stances[k] for k in mid_seg])
        k = len(gaps)
        goals = _guide_goals(guide, [(q[i], q[i + 1]) for i in gaps])
        resp = yield Request(
            lane=np.full(k, lane, dtype=np.int32),
            stance=st,
            also=None,
            goal=goals,
            q_init=mids,
            q_prior=mids,
            iters=s.project_iters,
            mode="all",
            retract=True,
            clearance=False,
        )
        if not resp.feasible.all():
            resp = _copy(resp)
            for bad in np.flatnonzero(~resp.feasible).tolist():
                fixed = None
                if rng is not None and s.repair_samples > 0:
                    fixed = yield from _repair(lane, mids[bad], st, bad, body_adr, s, rng, goals)
                if fixed is None:
                    return Path(q, seg, forces, torques, resp, mid_seg[bad])
                q_fix, f_fix, t_fix = fixed
                resp.q[bad], resp.forces_n[bad], resp.torques_nm[bad] = q_fix, f_fix, t_fix
        for j, i in reversed(list(enumerate(gaps))):
            q.insert(i + 1, resp.q[j])
            seg.insert(i + 1, mid_seg[j])
            forces.insert(i + 1, resp.forces_n[j])
            torques.insert(i + 1, resp.torques_nm[j])
    # Still too coarse at the largest depth: a failure with nothing to blame.
    resp_fail = empty_response(np.stack(q), len(BODY_JOINTS))
    return Path(q, seg, forces, torques, resp_fail)
