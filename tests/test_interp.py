"""Contact-space recursive interpolation (ladderjax.planner.interp), driven by a fake engine.

The engine is replaced by a numpy responder that "projects" a sample (IK) by a known map and
calls it feasible by a known predicate, so every property of the bisection can be checked
exactly: the resolution it stops at, the number of levels and their sizes, the segment (and so
the stance) each midpoint is checked at, the failure it reports and the repair it makes.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable

import numpy as np
import pytest

from ladderjax.feasibility.holds import Stance
from ladderjax.planner.holdspec import free_stance
from ladderjax.planner.interp import Path, interpolate, midpoint
from ladderjax.planner.protocol import N_CONTACT_SLOTS, Request, Response
from ladderjax.planner.settings import PlannerSettings
from ladderjax.robot.names import BODY_JOINTS
from ladderjax.robot.root import ROOT_QUAT

NQ = 11
BODY = np.arange(7, NQ)  # the resolution's joints


def _tagged(tag: int) -> Stance:
    """A free stance told apart by its ``env_geom`` field."""
    s = free_stance()
    return s._replace(env_geom=np.full_like(s.env_geom, tag))


def _knot(*body: float, yaw: float = 0.0) -> np.ndarray:
    q = np.zeros(NQ)
    q[ROOT_QUAT] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
    q[BODY] = body
    return q


class FakeEngine:
    """Answers requests: q = project(q_init); feasible = ok(q, stance tag)."""

    def __init__(
        self,
        ok: Callable[[np.ndarray, int], bool] = lambda q, tag: True,
        project: Callable[[np.ndarray], np.ndarray] = lambda q: q,
    ) -> None:
        self.ok, self.project = ok, project
        self.requests: list[Request] = []

    def __call__(self, req: Request) -> Response:
        self.requests.append(req)
        k = req.q_init.shape[0]
        q = np.stack([self.project(np.array(x)) for x in req.q_init])
        tags = np.asarray(req.stance.env_geom)[:, 0]
        feasible = np.array([self.ok(q[i], int(tags[i])) for i in range(k)])
        forces = np.zeros((k, N_CONTACT_SLOTS, 3))
        forces[:, 0, 2] = np.arange(k) + 1.0  # tells the inserted results apart
        return Response(
            q=q,
            feasible=feasible,
            reason=np.where(feasible, 0, 3),
            worst=np.full(k, -1),
            margin=np.zeros(k),
            forces_n=forces,
            torques_nm=np.zeros((k, len(BODY_JOINTS))),
            evaluated=np.ones(k, dtype=bool),
            failed_stance=np.where(feasible, -1, 0),
        )


def _drive(gen, engine: FakeEngine) -> Path:
    try:
        req = next(gen)
        while True:
            req = gen.send(engine(req))
    except StopIteration as stop:
        return stop.value


def _settings(**kw) -> PlannerSettings:
    base = {"eps_rad": 0.1, "max_depth": 8, "project_iters": 3, "repair_samples": 0}
    return PlannerSettings(**(base | kw))


def _gaps(path: Path) -> np.ndarray:
    q = np.stack(path.q)
    return np.abs(np.diff(q[:, BODY], axis=0)).max(axis=1)


def test_bisection_stops_at_the_resolution_level_by_level() -> None:
    # 1.0 rad in one joint, eps 0.1: 1/8 > 0.1 >= 1/16, so 4 levels of 1, 2, 4, 8 midpoints.
    engine = FakeEngine()
    a, b = _knot(0.0, 0.2, 0, 0), _knot(1.0, -0.2, 0, 0, yaw=0.6)
    path = _drive(interpolate(0, [a, b], [_tagged(5)], BODY, _settings()), engine)
    assert path.failed is None
    assert [r.q_init.shape[0] for r in engine.requests] == [1, 2, 4, 8]
    assert all(r.mode == "all" and r.iters == 3 and not r.clearance for r in engine.requests)
    assert len(path.q) == 17 and path.segment == [0] * 17
    np.testing.assert_array_equal(path.q[0], a)
    np.testing.assert_array_equal(path.q[-1], b)
    gaps = _gaps(path)
    assert gaps.max() <= 0.1 and gaps.max() > 0.05  # stops at the first level within eps
    # With an identity projection the path is the joint-space chord, in order.
    np.testing.assert_allclose(np.stack(path.q)[:, 7], np.linspace(0.0, 1.0, 17), atol=1e-12)
    quats = np.stack(path.q)[:, ROOT_QUAT]
    np.testing.assert_allclose(np.linalg.norm(quats, axis=1), 1.0, atol=1e-12)
    yaw = 2 * np.arctan2(quats[:, 3], quats[:, 0])
    assert np.all(np.diff(yaw) > 0) and yaw[-1] == pytest.approx(0.6)


def test_projection_results_replace_the_midpoints_with_their_forces() -> None:
    def onto_plane(q: np.ndarray) -> np.ndarray:  # a "contact" that pins joint 8 at 0
        q = q.copy()
        q[8] = 0.0
        return q

    engine = FakeEngine(project=onto_plane)
    a, b = _knot(0.0, 0.0, 0, 0), _knot(0.3, 0.0, 0, 0)
    path = _drive(interpolate(0, [a, b], [_tagged(1)], BODY, _settings()), engine)
    assert path.failed is None and len(path.q) == 5
    assert all(q[8] == 0.0 for q in path.q)
    # Knots keep their own (zero) forces; each midpoint carries its projection's forces.
    assert path.forces[0][0, 2] == 0.0 and path.forces[-1][0, 2] == 0.0
    assert all(f[0, 2] > 0.0 for f in path.forces[1:-1])


def test_each_midpoint_is_checked_at_its_own_segment_stance() -> None:
    seen: list[tuple[float, int]] = []

    def ok(q: np.ndarray, tag: int) -> bool:
        seen.append((float(q[7]), tag))
        return True

    engine = FakeEngine(ok=ok)
    knots = [_knot(0.0, 0, 0, 0), _knot(0.4, 0, 0, 0), _knot(0.4, 0.4, 0, 0)]
    path = _drive(interpolate(0, knots, [_tagged(10), _tagged(11)], BODY, _settings()), engine)
    assert path.failed is None
    q = np.stack(path.q)
    for x, tag in seen:
        # Segment 0 moves joint 7 from 0 to 0.4; segment 1 keeps it at 0.4 and moves joint 8.
        assert tag == (10 if x < 0.4 - 1e-12 else 11)
    seg = np.array(path.segment)
    assert np.all(np.diff(seg) >= 0) and set(seg.tolist()) == {0, 1}
    np.testing.assert_array_equal(q[seg == 1][:, 7], 0.4)


def test_an_infeasible_midpoint_without_repair_fails_its_segment() -> None:
    engine = FakeEngine(ok=lambda q, tag: not (tag == 21 and 0.45 < q[8] < 0.55))
    knots = [_knot(0.0, 0, 0, 0), _knot(0.4, 0, 0, 0), _knot(0.4, 0.8, 0, 0)]
    path = _drive(interpolate(0, knots, [_tagged(20), _tagged(21)], BODY, _settings()), engine)
    assert path.failed is not None and path.failed_segment == 1
    bad = ~path.failed.feasible
    assert bad.sum() == 1
    assert path.failed.q[bad][0, 8] == pytest.approx(0.5)
    assert (path.failed.q[:, 8] > 0).sum() == 4  # the failed level: segment 1's 4 midpoints


def test_a_repair_takes_the_feasible_sample_closest_to_the_midpoint() -> None:
    # The one midpoint of level 1 (joint 7 at 0.5) is infeasible where |q7 - 0.5| < 0.01.
    engine = FakeEngine(ok=lambda q, tag: abs(q[7] - 0.5) >= 0.01)
    s = _settings(eps_rad=0.75, repair_samples=12, repair_radius_rad=0.2, repair_clearance=False)
    gen = interpolate(
        0, [_knot(0.0, 0, 0, 0), _knot(1.0, 0, 0, 0)], [_tagged(1)], BODY, s,
        rng=np.random.default_rng(3),
    )  # fmt: skip
    path = _drive(gen, engine)
    assert path.failed is None and len(path.q) == 3
    repair = engine.requests[1]
    assert repair.mode == "any" and repair.q_init.shape[0] == 12
    tried = repair.q_init[:, BODY]
    feasible = np.abs(tried[:, 0] - 0.5) >= 0.01
    assert feasible.any()
    dist = np.abs(tried - np.array([0.5, 0, 0, 0])).max(axis=1)
    best = int(np.flatnonzero(feasible)[np.argmin(dist[feasible])])
    np.testing.assert_array_equal(path.q[1], repair.q_init[best])
    # Perturbations grow to the repair radius and stay inside it.
    assert dist.max() <= 0.2 + 1e-12
    # Without ``repair_clearance`` the projection and the repair run the IK without clearance
    # residuals; with it (the default) the repair alone has them, the same draws otherwise.
    assert not engine.requests[0].clearance and not repair.clearance
    engine_c = FakeEngine(ok=lambda q, tag: abs(q[7] - 0.5) >= 0.01)
    gen = interpolate(
        0, [_knot(0.0, 0, 0, 0), _knot(1.0, 0, 0, 0)], [_tagged(1)], BODY,
        dataclasses.replace(s, repair_clearance=True), rng=np.random.default_rng(3),
    )  # fmt: skip
    assert _drive(gen, engine_c).failed is None
    projection_c, repair_c = engine_c.requests[:2]
    assert not projection_c.clearance and repair_c.clearance
    np.testing.assert_array_equal(repair_c.q_init, repair.q_init)


def test_a_segment_still_too_long_at_the_largest_depth_fails_with_no_one_to_blame() -> None:
    engine = FakeEngine()
    s = _settings(eps_rad=0.01, max_depth=2)
    path = _drive(interpolate(0, [_knot(0, 0, 0, 0), _knot(1, 0, 0, 0)], [_tagged(1)], BODY, s),
                  engine)  # fmt: skip
    assert path.failed is not None and path.failed_segment == -1
    assert not path.failed.evaluated.any()
    assert len(engine.requests) == 2 and len(path.q) == 5


def test_midpoint_averages_the_root_quaternion_in_one_hemisphere() -> None:
    a, b = _knot(0, 0, 0, 0, yaw=0.4), _knot(1, 0, 0, 0, yaw=0.8)
    b[ROOT_QUAT] *= -1.0  # the same orientation, other sign
    m = midpoint(a, b)
    assert m[7] == pytest.approx(0.5)
    np.testing.assert_allclose(np.linalg.norm(m[ROOT_QUAT]), 1.0)
    assert 2 * np.arctan2(m[6], m[3]) == pytest.approx(0.6)


def test_guided_goals_are_the_moving_limbs_world_midpoints_by_mujoco() -> None:
    """With a guide, each midpoint's goal is the guide's holds at the world midpoint of the
    limb's points and axes at the two neighbours (MuJoCo C's frames, a fresh ``MjData`` per
    configuration), every other field the holds' own, and the free limbs free."""
    import mujoco

    from ladderjax.feasibility.holds import LIMBS, Hold, Limb, foot_on_ground
    from ladderjax.ladder.spec import LadderSpec
    from ladderjax.models.scene import scene_spec
    from ladderjax.planner.holdspec import stance_of
    from ladderjax.planner.interp import Guide

    model = scene_spec(LadderSpec()).spec.compile()
    holds: dict[Limb, Hold] = {
        "left_foot": foot_on_ground(model, "L", 0.1, 0.1),
        "right_hand": foot_on_ground(model, "R", 0.0, -0.1)._replace(body_id=np.array(20)),
    }
    guide = Guide(model, holds)
    adr = np.array([model.jnt_qposadr[j] for j in range(1, model.njnt)])
    rng = np.random.default_rng(5)
    knots = [np.array(model.key_qpos[0]) for _ in range(3)]
    for q in knots[1:]:
        q[adr] += rng.uniform(-0.4, 0.4, adr.size)
    knots[2][adr] += 0.3
    s = _settings(eps_rad=0.05, max_depth=2)
    engine = FakeEngine()
    _drive(interpolate(0, knots, [free_stance()] * 2, adr, s, guide=guide), engine)
    first = engine.requests[0]
    template = stance_of(holds)

    def world(q: np.ndarray, limb: Limb) -> tuple[np.ndarray, np.ndarray]:
        d = mujoco.MjData(model)
        d.qpos[:] = q
        mujoco.mj_kinematics(model, d)
        h = holds[limb]
        rot = d.xmat[int(h.body_id)].reshape(3, 3)
        return d.xpos[int(h.body_id)] + h.point_local_m @ rot.T, h.axis_local @ rot.T

    assert first.goal.point_world_m.shape[0] == 2  # one midpoint per knot gap
    for j, (a, b) in enumerate(itertools.pairwise(knots)):
        for i, limb in enumerate(LIMBS):
            for field in template._fields:
                got = np.asarray(getattr(first.goal, field))[j, i]
                want = np.asarray(getattr(template, field))[i]
                if limb in holds and field in ("point_world_m", "axis_world"):
                    (pa, xa), (pb, xb) = world(a, limb), world(b, limb)
                    if field == "point_world_m":
                        want = 0.5 * (pa + pb)
                    else:
                        want = (xa + xb) / np.maximum(
                            np.linalg.norm(xa + xb, axis=1, keepdims=True), 1e-9
                        )
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=field)
    # The later levels' goals come from the same frames: their pairs share configurations.
    assert len(engine.requests) >= 2
