"""Contact-space recursive interpolation between knots (method.md, "Paths").

Linear interpolation in joint space lets the supporting limbs skate, so each joint-space
midpoint is projected back onto its segment's stance by IK (started at, and drawn to, the
midpoint) and checked there; segments are bisected level by level (all midpoints of a level in
one request) until no two neighbours differ by more than ``eps_rad`` in any body joint. One
infeasible midpoint fails the path.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ladderjax.feasibility.holds import Stance, stack_stances
from ladderjax.planner.engine import N_CONTACT_SLOTS, Request, Response, empty_response
from ladderjax.planner.holdspec import free_stance
from ladderjax.robot.names import BODY_JOINTS

if TYPE_CHECKING:
    from ladderjax.planner.descent import PlannerSettings

ROOT_QUAT = slice(3, 7)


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
    qa, qb = a[ROOT_QUAT], b[ROOT_QUAT]
    qb = qb if np.dot(qa, qb) >= 0 else -qb
    quat = qa + qb
    m[ROOT_QUAT] = quat / np.linalg.norm(quat)
    return m


def _gap(a: np.ndarray, b: np.ndarray, adr: np.ndarray) -> float:
    return float(np.abs(a[adr] - b[adr]).max())


def interpolate(
    lane: int,
    knots: Sequence[np.ndarray],
    stances: Sequence[Stance],
    body_adr: np.ndarray,
    s: PlannerSettings,
    knot_forces: Sequence[np.ndarray] | None = None,
    knot_torques: Sequence[np.ndarray] | None = None,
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

    Returns:
        The path (``failed`` set if a midpoint was infeasible or a segment too long).
    """
    nothing = np.zeros((N_CONTACT_SLOTS, 3))
    zero_t = np.zeros(len(BODY_JOINTS))
    q = [np.asarray(k, dtype=float) for k in knots]
    seg = [*range(len(knots) - 1), len(knots) - 2]  # segment of each config (a knot: its left)
    forces = list(knot_forces) if knot_forces is not None else [nothing] * len(q)
    torques = list(knot_torques) if knot_torques is not None else [zero_t] * len(q)
    goal = free_stance()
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
        resp = yield Request(
            lane=np.full(k, lane, dtype=np.int32),
            stance=st,
            also=None,
            goal=stack_stances([goal] * k),
            q_init=mids,
            q_prior=mids,
            iters=s.project_iters,
            mode="all",
            retract=True,
        )
        if not resp.feasible.all():
            bad = int(np.flatnonzero(~resp.feasible)[0])
            return Path(q, seg, forces, torques, resp, mid_seg[bad])
        for j, i in reversed(list(enumerate(gaps))):
            q.insert(i + 1, resp.q[j])
            seg.insert(i + 1, mid_seg[j])
            forces.insert(i + 1, resp.forces_n[j])
            torques.insert(i + 1, resp.torques_nm[j])
    # Still too coarse at the largest depth: a failure with nothing to blame.
    resp_fail = empty_response(np.stack(q), len(BODY_JOINTS))
    return Path(q, seg, forces, torques, resp_fail)
