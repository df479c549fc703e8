"""Rerun recordings of plans and physics rollouts, read back with ``rerun.chunk.RrdReader``
and checked against MuJoCo's own forward kinematics, contacts and constraint forces."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader

from ladderjax.errors import SpecError
from ladderjax.feasibility.holds import LIMBS, stack_stances, standing_stance
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.physics import PhysicsSettings, Rollout, rollout_plans
from ladderjax.planner.plan import Plan, PrimitiveStatus
from ladderjax.planner.plan_file import load_plan
from ladderjax.robot.names import HAND_BODY, ROOT_BODY
from ladderjax.viz import (
    FORCE_SCALE_M_PER_N,
    frame_indices,
    geom_shape,
    record_configs,
    record_plan,
    record_rollout,
    static_geoms,
    subtree_geoms,
    support_polygon,
)

N_CONFIGS = 5
MOVED_JOINTS = {"RSP": -0.8, "LEP": -0.5, "RKP": 0.3, "TSY": 0.2}  # rad reached at the end
PRIMITIVE_ID = np.array([-1, -1, 0, 0, 1])

Rows = dict[str, list[tuple[int, object]]]  # component -> [(config, value)], temporal rows


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return scene_spec(LadderSpec()).spec.compile()


@pytest.fixture(scope="module")
def plan(model: mujoco.MjModel) -> Plan:
    q0 = model.key_qpos[0].copy()
    qpos = np.tile(q0, (N_CONFIGS, 1))
    ramp = np.linspace(0.0, 1.0, N_CONFIGS)
    for joint, angle in MOVED_JOINTS.items():
        qpos[:, model.joint(joint).qposadr[0]] += angle * ramp
    stance = standing_stance(model, q0)
    stances = stack_stances([stance, stance._replace(active=np.array([0, 0, 1, 0], bool))])
    rng = np.random.default_rng(0)
    return Plan(
        ladder={},
        variant={},
        seed=0,
        mode="sequential",
        primitives=[
            PrimitiveStatus("placeHands", 0, "planned"),
            PrimitiveStatus("liftFoot", 0, "failed"),
        ],
        qpos=qpos,
        t_s=np.linspace(0.0, 2.0, N_CONFIGS),
        stance_id=np.array([0, 0, 0, 0, 1]),
        primitive_id=PRIMITIVE_ID,
        forces_n=rng.uniform(-50.0, 150.0, (N_CONFIGS, 16, 3)),
        torques_nm=rng.normal(size=(N_CONFIGS, 27)),
        stances=stances,
        stance_names=["stand", "left_foot_only"],
        timings={},
        attempts=1,
    )


def _read(
    path: Path, index: str = "config"
) -> tuple[dict[str, Rows], dict[str, dict[str, object]]]:
    """Temporal rows per entity and component (sorted by the ``index`` timeline: ``config``
    for plans, ``record`` for rollouts), and static components."""
    temporal: dict[str, Rows] = defaultdict(lambda: defaultdict(list))
    static: dict[str, dict[str, object]] = defaultdict(dict)
    for chunk in RrdReader(path).stream().to_chunks():
        batch = chunk.to_record_batch().to_pydict()
        components = [c for c in batch if ":" in c]
        if chunk.is_static:
            static[chunk.entity_path].update({c: batch[c][-1] for c in components})
            continue
        for c in components:
            temporal[chunk.entity_path][c] += zip(batch[index], batch[c], strict=True)
    for rows in temporal.values():
        for c in rows:
            rows[c].sort(key=lambda r: r[0])
    return temporal, static


def _kinematics(model: mujoco.MjModel, q: np.ndarray) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return data


def _quat_mat(xyzw: list[float]) -> np.ndarray:
    x, y, z, w = xyzw
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.array([w, x, y, z]))
    return mat.reshape(3, 3)


@pytest.fixture(scope="module")
def recorded(
    plan: Plan, model: mujoco.MjModel, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, dict[str, Rows], dict[str, dict[str, object]]]:
    path = record_plan(plan, model, tmp_path_factory.mktemp("rrd") / "sub" / "plan.rrd")
    return (path, *_read(path))


def test_file_written(recorded) -> None:
    path, _, _ = recorded
    assert path.name == "plan.rrd" and path.is_file()
    assert path.stat().st_size > 50_000  # ~100 geom shapes alone are tens of kB


def test_robot_geom_poses_match_mujoco(recorded, model: mujoco.MjModel, plan: Plan) -> None:
    _, temporal, _ = recorded
    hand = model.body(HAND_BODY["R"]).id
    geom = int(np.flatnonzero(model.geom_bodyid == hand)[0])
    rows = temporal[f"/world/robot/{model.geom(geom).name}"]
    assert [r[0] for r in rows["Transform3D:translation"]] == list(range(N_CONFIGS))
    for i, (_, translation), (_, quat) in zip(
        range(N_CONFIGS),
        rows["Transform3D:translation"],
        rows["Transform3D:quaternion"],
        strict=True,
    ):
        data = _kinematics(model, plan.qpos[i])
        np.testing.assert_allclose(translation[0], data.geom_xpos[geom], atol=1e-6)
        np.testing.assert_allclose(
            _quat_mat(quat[0]), data.geom_xmat[geom].reshape(3, 3), atol=1e-6
        )
    first, last = rows["Transform3D:translation"][0][1], rows["Transform3D:translation"][-1][1]
    assert np.linalg.norm(np.subtract(last, first)) > 0.05  # the oracle sees a moving hand


def test_every_robot_geom_logged_once_per_frame(recorded, model: mujoco.MjModel) -> None:
    _, temporal, static = recorded
    robot = subtree_geoms(model, ROOT_BODY)
    env = static_geoms(model)  # the floor and the ladder: every geom is one or the other
    assert not set(robot) & set(env) and len(robot) + len(env) == model.ngeom
    assert {model.geom(int(g)).name.split("_")[0] for g in env} == {"floor", "ladder"}
    for g in robot:
        entity = f"/world/robot/{model.geom(int(g)).name}"
        assert len(temporal[entity]["Transform3D:translation"]) == N_CONFIGS
        shape = [c for c in static[entity] if c.endswith(("half_sizes", "radii", "lengths"))]
        assert shape, entity  # its shape is static, logged once
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            np.testing.assert_allclose(
                static[entity]["Boxes3D:half_sizes"][0], model.geom_size[g], atol=1e-7
            )


def test_environment_static(recorded, model: mujoco.MjModel) -> None:
    _, temporal, static = recorded
    env = sorted(e.removeprefix("/world/env/") for e in static if e.startswith("/world/env/"))
    assert "floor" in env and "ladder_rung0" in env and "ladder_stringer_left" in env
    assert not [e for e in temporal if e.startswith("/world/env")]
    rung = model.geom("ladder_rung3")
    data = _kinematics(model, model.key_qpos[0])
    entity = static["/world/env/ladder_rung3"]
    np.testing.assert_allclose(
        entity["Transform3D:translation"][0], data.geom_xpos[rung.id], atol=1e-6
    )
    np.testing.assert_allclose(entity["Capsules3D:lengths"], [2 * rung.size[1]], atol=1e-7)


def test_contacts_forces_com(recorded, model: mujoco.MjModel, plan: Plan) -> None:
    _, temporal, _ = recorded
    points = temporal["/world/contacts"]["Points3D:positions"]
    arrows = temporal["/world/forces"]["Arrows3D:vectors"]
    com = temporal["/world/com"]["Points3D:positions"]
    ground = temporal["/world/com_ground"]["Points3D:positions"]
    assert len(points) == len(arrows) == len(com) == N_CONFIGS
    for i in range(N_CONFIGS):
        s = plan.stance_id[i]
        mask = plan.stances.active[s][:, None] & plan.stances.contact_mask[s]
        assert len(points[i][1]) == mask.sum() == (8 if s == 0 else 4)
        np.testing.assert_allclose(points[i][1], plan.stances.point_world_m[s][mask], atol=1e-6)
        forces = plan.forces_n[i].reshape(4, 4, 3)[mask] * FORCE_SCALE_M_PER_N
        np.testing.assert_allclose(arrows[i][1], forces, atol=1e-6)
        data = _kinematics(model, plan.qpos[i])
        expected = data.subtree_com[model.body(ROOT_BODY).id]
        np.testing.assert_allclose(com[i][1][0], expected, atol=1e-6)
        np.testing.assert_allclose(ground[i][1][0], [*expected[:2], 0.0], atol=1e-6)


def test_support_polygon_encloses_contacts(recorded, plan: Plan) -> None:
    _, temporal, _ = recorded
    strip = np.array(temporal["/world/support_polygon"]["LineStrips3D:strips"][0][1][0])
    np.testing.assert_allclose(strip[0], strip[-1])  # closed
    loop = strip[:-1, :2]
    contacts = plan.stances.point_world_m[0][plan.stances.contact_mask[0]][:, :2]
    assert len(loop) >= 4 and all(np.min(np.linalg.norm(contacts - v, axis=1)) < 1e-6 for v in loop)
    edges = np.roll(loop, -1, axis=0) - loop
    rel = contacts[:, None] - loop[None]
    cross = edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0]
    assert np.all(cross >= -1e-9)  # every contact on the left of every ccw edge: inside


def test_primitive_text(recorded) -> None:
    _, temporal, _ = recorded
    docs = temporal["/plan/primitive"]["TextDocument:text"]
    assert [(c, t[0].split(" ")[0]) for c, t in docs] == [
        (0, "start"),
        (2, "placeHands"),
        (4, "liftFoot"),
    ]
    log = temporal["/plan/log"]["TextLog:text"]
    assert [c for c, _ in log] == [0, 2, 4] and "left_foot_only" in log[-1][1][0]
    torques = temporal["/plan/torques/RSP"]["Scalars:scalars"]
    assert len(torques) == N_CONFIGS


def test_stride(plan: Plan, model: mujoco.MjModel, tmp_path: Path) -> None:
    np.testing.assert_array_equal(frame_indices(5, 2), [0, 2, 4])
    np.testing.assert_array_equal(frame_indices(5, 3), [0, 3, 4])  # ends on the last pose
    np.testing.assert_array_equal(frame_indices(1, 10), [0])
    temporal, _ = _read(record_plan(plan, model, tmp_path / "s.rrd", stride=3))
    rows = temporal[f"/world/robot/{model.geom(int(subtree_geoms(model, ROOT_BODY)[0])).name}"]
    assert [c for c, _ in rows["Transform3D:translation"]] == [0, 3, 4]
    assert [c for c, _ in temporal["/world/com"]["Points3D:positions"]] == [0, 3, 4]
    for bad in (0, -1, 1.5, True):
        with pytest.raises(SpecError, match="stride"):
            record_plan(plan, model, tmp_path / "bad.rrd", stride=bad)  # type: ignore[arg-type]


def test_plan_shape_errors(plan: Plan, model: mujoco.MjModel, tmp_path: Path) -> None:
    from dataclasses import replace

    with pytest.raises(SpecError, match="forces_n"):
        record_plan(replace(plan, forces_n=plan.forces_n[:, :8]), model, tmp_path / "f.rrd")
    with pytest.raises(SpecError, match="qpos"):
        record_configs(model, plan.qpos[:, :-1], plan.t_s, tmp_path / "q.rrd")


def test_record_configs_robot_only(plan: Plan, model: mujoco.MjModel, tmp_path: Path) -> None:
    path = record_configs(model, plan.qpos[:3], plan.t_s[:3], tmp_path / "c.rrd")
    temporal, static = _read(path)
    assert not [e for e in static if e.startswith("/world/env")]
    assert not [e for e in temporal if not e.startswith("/world/robot/")]
    assert len(temporal) == len(subtree_geoms(model, ROOT_BODY))
    assert all(len(rows["Transform3D:translation"]) == 3 for rows in temporal.values())
    with_env = record_configs(
        model, plan.qpos[:3], plan.t_s[:3], tmp_path / "e.rrd", environment=True
    )
    assert "/world/env/floor" in _read(with_env)[1]


def test_support_polygon_degenerate() -> None:
    assert support_polygon(np.zeros((0, 2))).shape == (0, 2)
    np.testing.assert_allclose(support_polygon([[1.0, 2.0], [1.0, 2.0]]), [[1.0, 2.0]])
    line = support_polygon([[0.0, 0.0], [2.0, 2.0], [1.0, 1.0]])
    np.testing.assert_allclose(sorted(map(tuple, line)), [(0.0, 0.0), (2.0, 2.0)])
    square = support_polygon([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
    assert len(square) == 5 and np.allclose(square[0], square[-1])
    area = 0.5 * np.sum(square[:-1, 0] * square[1:, 1] - square[1:, 0] * square[:-1, 1])
    assert area == pytest.approx(1.0)  # counter-clockwise, the interior point dropped


def test_geom_shapes_of_every_type() -> None:
    spec = mujoco.MjSpec()
    spec.add_mesh(
        name="tet",
        uservert=[0, 0, 0, 0.2, 0, 0, 0, 0.4, 0, 0, 0, 0.6],
        userface=[0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
    )
    g = mujoco.mjtGeom
    body = spec.worldbody.add_body(name="b")
    body.add_geom(name="cap", type=g.mjGEOM_CAPSULE, size=[0.05, 0.2, 0])
    body.add_geom(name="cyl", type=g.mjGEOM_CYLINDER, size=[0.05, 0.3, 0])
    body.add_geom(name="sph", type=g.mjGEOM_SPHERE, size=[0.07, 0, 0])
    body.add_geom(name="ell", type=g.mjGEOM_ELLIPSOID, size=[0.1, 0.2, 0.3])
    body.add_geom(name="mesh", type=g.mjGEOM_MESH, meshname="tet")
    spec.worldbody.add_geom(name="ground", type=g.mjGEOM_PLANE, size=[0, 0, 1])
    model = spec.compile()

    def components(name: str) -> dict[str, list]:
        shape = geom_shape(model, model.geom(name).id)
        return {
            f"{b.component_descriptor().component}": b.as_arrow_array().to_pylist()
            for b in shape.as_component_batches()
        }

    cap = components("cap")
    assert cap["Capsules3D:lengths"] == pytest.approx([0.4]) and cap[
        "Capsules3D:radii"
    ] == pytest.approx([0.05])
    np.testing.assert_allclose(cap["Capsules3D:translations"], [[0, 0, -0.2]], atol=1e-7)  # centred
    assert components("cyl")["Cylinders3D:lengths"] == pytest.approx([0.6])
    np.testing.assert_allclose(
        components("sph")["Ellipsoids3D:half_sizes"], [[0.07] * 3], atol=1e-7
    )
    np.testing.assert_allclose(
        components("ell")["Ellipsoids3D:half_sizes"], [[0.1, 0.2, 0.3]], atol=1e-7
    )
    mesh = components("mesh")
    aabb = model.geom_aabb[model.geom("mesh").id]
    np.testing.assert_allclose(mesh["Boxes3D:half_sizes"], [aabb[3:]], atol=1e-7)
    np.testing.assert_allclose(mesh["Boxes3D:centers"], [aabb[:3]], atol=1e-7)
    ground = components("ground")["Boxes3D:half_sizes"][0]
    assert ground[:2] == pytest.approx([5.0, 5.0]) and ground[2] < 0.01  # infinite plane: 10 m


# --- Physics rollouts (``record_rollout``, ``ladderjax validate --rrd``) ---------------------

DATA = Path(__file__).parent / "data"
# A short rollout of the stored placeHands plan: its one primitive squeezed into 1 s, so the
# whole plan (settle, the window, the end hold) is 1.7 s simulated, 101 records (~0.2 s wall).
SHORT = PhysicsSettings(
    primitive_duration_s=1.0, settle_s=0.2, grip_dwell_s=0.3, grip_ramp_s=0.1, end_hold_s=0.2
)
GRAVITY = 9.81
F32_M = 1e-6  # rerun stores points and arrows as float32: ~1e-7 m at a few metres


@pytest.fixture(scope="module")
def place_hands() -> Plan:
    return load_plan(DATA / "plan_place_hands")


@pytest.fixture(scope="module")
def rollout(place_hands: Plan) -> Rollout:
    return rollout_plans([place_hands], None, SHORT)[0][0]


@pytest.fixture(scope="module")
def rollout_recorded(
    rollout: Rollout, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, dict[str, Rows], dict[str, dict[str, object]]]:
    outcome = rollout.measure(SHORT)
    path = record_rollout(
        rollout, tmp_path_factory.mktemp("rrd") / "r" / "rollout.rrd", outcome=outcome
    )
    return (path, *_read(path, "record"))


def _records(rows: Rows, component: str) -> list[int]:
    return [r for r, _ in rows[component]]


def _strided(n: int, stride: int) -> list[int]:
    """Records a recording of stride ``stride`` holds: every ``stride``-th and the last."""
    return sorted(set(range(0, n, stride)) | {n - 1})


def test_rollout_file_written(rollout_recorded, rollout: Rollout) -> None:
    path, temporal, static = rollout_recorded
    assert path.name == "rollout.rrd" and path.is_file()
    assert path.stat().st_size > 100_000  # ~100 geoms x 101 poses, contacts, targets
    assert "/world/env/ladder_rung0" in static and "/world/env/floor" in static
    assert {"/world/contacts", "/world/forces", "/rollout/primitive"} <= set(temporal)
    assert np.isfinite(rollout.trajectory.qpos).all()  # the tests below expect no divergence


def test_rollout_robot_poses_match_mujoco(rollout_recorded, rollout: Rollout) -> None:
    _, temporal, _ = rollout_recorded
    model, traj = rollout.model, rollout.trajectory
    n = len(traj.t_s)
    for g in subtree_geoms(model, ROOT_BODY):  # one pose per record for every robot geom
        rows = temporal[f"/world/robot/{model.geom(int(g)).name}"]
        assert _records(rows, "Transform3D:translation") == list(range(n))
    hand = model.body(HAND_BODY["L"]).id
    geom = int(np.flatnonzero(model.geom_bodyid == hand)[0])
    rows = temporal[f"/world/robot/{model.geom(geom).name}"]
    for i in (0, n // 2, n - 1):
        data = _kinematics(model, traj.qpos[i])  # oracle: mj_kinematics of the record's qpos
        np.testing.assert_allclose(
            rows["Transform3D:translation"][i][1][0], data.geom_xpos[geom], atol=1e-6
        )
        np.testing.assert_allclose(
            _quat_mat(rows["Transform3D:quaternion"][i][1][0]),
            data.geom_xmat[geom].reshape(3, 3),
            atol=1e-6,
        )
    first, last = rows["Transform3D:translation"][0][1], rows["Transform3D:translation"][-1][1]
    assert np.linalg.norm(np.subtract(last, first)) > 0.05  # the hand moved


def test_rollout_stride(rollout: Rollout, tmp_path: Path) -> None:
    n = len(rollout.trajectory.t_s)
    temporal, _ = _read(record_rollout(rollout, tmp_path / "s.rrd", stride=7), "record")
    model = rollout.model
    rows = temporal[f"/world/robot/{model.geom(int(subtree_geoms(model, ROOT_BODY)[0])).name}"]
    assert _records(rows, "Transform3D:translation") == _strided(n, 7)
    assert len(_strided(n, 7)) == -(-n // 7) + ((n - 1) % 7 != 0)  # n / stride, and the last
    assert _records(temporal["/world/contacts"], "Points3D:positions") == _strided(n, 7)
    for bad in (0, -2, 2.5):
        with pytest.raises(SpecError, match="stride"):
            record_rollout(rollout, tmp_path / "bad.rrd", stride=bad)  # type: ignore[arg-type]


def test_rollout_contacts_match_mujoco(rollout_recorded, rollout: Rollout) -> None:
    """Contact points are MuJoCo's robot-world contacts; the forces on the robot sum to what
    ``mj_rnePostConstraint`` puts on the robot's bodies (``cfrc_ext``), and to its weight while
    it settles."""
    _, temporal, _ = rollout_recorded
    model, traj = rollout.model, rollout.trajectory
    points = temporal["/world/contacts"]["Points3D:positions"]
    arrows = temporal["/world/forces"]["Arrows3D:vectors"]
    origins = temporal["/world/forces"]["Arrows3D:origins"]
    assert len(points) == len(arrows) == len(traj.t_s)
    robot_geoms = set(subtree_geoms(model, ROOT_BODY).tolist())
    robot_bodies = np.unique(model.geom_bodyid[list(robot_geoms)])
    settle_end = int(np.flatnonzero(traj.t_s <= SHORT.settle_s)[-1])
    data = mujoco.MjData(model)
    for i in (settle_end, len(traj.t_s) // 2, len(traj.t_s) - 1):
        data.qpos[:], data.qvel[:], data.ctrl[:] = traj.qpos[i], traj.qvel[i], traj.ctrl[i]
        mujoco.mj_forward(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        expected = [
            data.contact[c].pos
            for c in range(data.ncon)
            if (int(data.contact[c].geom[0]) in robot_geoms)
            != (int(data.contact[c].geom[1]) in robot_geoms)
        ]
        assert len(expected) > 0
        np.testing.assert_allclose(points[i][1], expected, rtol=0, atol=F32_M)
        np.testing.assert_allclose(origins[i][1], expected, rtol=0, atol=F32_M)
        total = np.sum(arrows[i][1], axis=0) / FORCE_SCALE_M_PER_N
        np.testing.assert_allclose(
            total, data.cfrc_ext[robot_bodies, 3:].sum(axis=0), rtol=1e-5, atol=1e-3
        )
        if i == settle_end:
            weight = model.body_subtreemass[model.body(ROOT_BODY).id] * GRAVITY
            assert total[2] == pytest.approx(weight, rel=0.05)


def _hold_points(
    rollout: Rollout, sid: int, limbs: list[int], qpos: np.ndarray
) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Oracle: the planned world points of the limbs' holds at stance ``sid``, the robot points
    at ``qpos`` (mj_kinematics), and the number of points per limb."""
    st = rollout.plan.stances
    data = _kinematics(rollout.model, qpos)
    planned, actual, counts = [], [], []
    for limb in limbs:
        mask, body = st.contact_mask[sid, limb], st.body_id[sid, limb]
        planned.append(st.point_world_m[sid, limb][mask])
        actual.append(
            data.xpos[body] + st.point_local_m[sid, limb][mask] @ data.xmat[body].reshape(3, 3).T
        )
        counts.append(int(mask.sum()))
    return np.concatenate(planned), np.concatenate(actual), counts


def _limb_max(values: np.ndarray, counts: list[int]) -> list[float]:
    """Largest value per limb, for points stacked limb after limb."""
    return [float(v.max()) for v in np.split(values, np.cumsum(counts)[:-1])]


def test_rollout_targets_planned_vs_actual(rollout_recorded, rollout: Rollout) -> None:
    """Moving and supporting limbs of the window are the ones the outcome measures; the planned
    points are the destination stance's, the actual ones forward kinematics of the record; the
    distance at the window's end is the outcome's reach error, the motion over it the slip."""
    _, temporal, _ = rollout_recorded
    plan, traj, sch = rollout.plan, rollout.trajectory, rollout.schedule
    prim = rollout.measure(SHORT).primitives[0]
    dest = int(plan.stance_id[np.flatnonzero(np.asarray(plan.primitive_id) == 0)[-1]])
    t = traj.t_s
    window = np.flatnonzero(
        (t >= sch.primitive_start_s[0] - 1e-9) & (t <= sch.primitive_end_s[0] + 1e-9)
    )
    assert len(window) > 10 and prim.reach_error_m and prim.slip_m
    for group, measured in (("moving", prim.reach_error_m), ("support", prim.slip_m)):
        limbs = [LIMBS.index(k) for k in measured]  # LIMBS order, as the outcome's
        planned = temporal[f"/world/targets/{group}/planned"]["Points3D:positions"]
        actual = temporal[f"/world/targets/{group}/actual"]["Points3D:positions"]
        slip = np.zeros(len(limbs))
        for i in window:
            assert planned[i][0] == actual[i][0] == i
            want_planned, want_actual, counts = _hold_points(rollout, dest, limbs, traj.qpos[i])
            np.testing.assert_allclose(planned[i][1], want_planned, rtol=0, atol=F32_M)
            np.testing.assert_allclose(actual[i][1], want_actual, rtol=0, atol=F32_M)
            moved = np.linalg.norm(np.subtract(actual[i][1], actual[window[0]][1]), axis=1)
            slip = np.maximum(slip, _limb_max(moved, counts))
        end = window[-1]
        if group == "moving":
            err = np.linalg.norm(np.subtract(planned[end][1], actual[end][1]), axis=1)
            assert _limb_max(err, counts) == pytest.approx(list(measured.values()), abs=2 * F32_M)
            strips = temporal["/world/targets/moving/error"]["LineStrips3D:strips"]
            assert len(strips[end][1]) == sum(counts)
        else:
            assert list(slip) == pytest.approx(list(measured.values()), abs=2 * F32_M)
    settling = int(np.flatnonzero(t < sch.primitive_start_s[0] - 1e-9)[-1])
    assert not temporal["/world/targets/moving/planned"]["Points3D:positions"][settling][1]


def test_rollout_phase_text(rollout_recorded, rollout: Rollout) -> None:
    _, temporal, static = rollout_recorded
    traj, sch = rollout.trajectory, rollout.schedule
    docs = temporal["/rollout/primitive"]["TextDocument:text"]
    first_in = int(np.flatnonzero(traj.t_s >= sch.primitive_start_s[0] - 1e-9)[0])
    first_after = int(np.flatnonzero(traj.t_s > sch.primitive_end_s[-1] + 1e-9)[0])
    assert [r for r, _ in docs] == [0, first_in, first_after]
    labels = [t[0] for _, t in docs]
    assert labels[0] == "settle" and labels[2] == "after the plan"
    assert labels[1].startswith("placeHands (cycle 0): moving left_hand, right_hand")
    log = temporal["/rollout/log"]["TextLog:text"]
    assert len(log) == 3 and labels[1] in log[1][1][0]
    outcome = rollout.measure(SHORT)
    text = static["/rollout/outcome"]["TextDocument:text"][0]
    assert ("; failed: " in text) != outcome.success
    assert f"{outcome.primitives_completed}/{outcome.n_primitives} primitives completed" in text
    assert outcome.reason.split(";")[0] in text


def test_rollout_diverged_drawn_to_last_finite(place_hands: Plan, tmp_path: Path) -> None:
    settings = PhysicsSettings(timestep_s=0.5, chunk_steps=10, record_every=1)
    bad = rollout_plans([place_hands], None, settings)[0][0]
    traj = bad.trajectory
    n_ok = int(np.flatnonzero(~np.isfinite(traj.qpos).all(axis=1))[0])
    assert 0 < n_ok < len(traj.t_s)
    temporal, _ = _read(record_rollout(bad, tmp_path / "d.rrd", stride=4), "record")
    model = bad.model
    rows = temporal[f"/world/robot/{model.geom(int(subtree_geoms(model, ROOT_BODY)[0])).name}"]
    assert _records(rows, "Transform3D:translation") == _strided(n_ok, 4)
    assert np.isfinite(np.array([v for _, v in rows["Transform3D:translation"]], float)).all()
    (record, text), *_ = temporal["/rollout/log"]["TextLog:text"][-1:]
    assert record == n_ok and "non-finite" in str(text)


def test_validate_command_writes_rrd(
    place_hands: Plan, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``validate PLAN --rrd`` records the whole default rollout (the command's own, repeated
    here as the oracle: the C engine is deterministic); at its end the hands hold the rung, so
    the robot is the first geom of some contacts and the second of others (both force signs),
    and the forces on the robot sum to ``cfrc_ext``."""
    from ladderjax.cli import main

    plan = DATA / "plan_place_hands.json"
    out = tmp_path / "sub" / "rollout.rrd"
    assert main(["validate", str(plan), "--rrd", str(out), "--rrd-stride", "5"]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert out.is_file() and out.stat().st_size > 100_000
    temporal, static = _read(out, "record")
    oracle = rollout_plans([place_hands])[0][0]
    model, traj = oracle.model, oracle.trajectory
    rows = temporal[f"/world/robot/{model.geom(int(subtree_geoms(model, ROOT_BODY)[0])).name}"]
    assert _records(rows, "Transform3D:translation") == _strided(len(traj.t_s), 5)
    assert "1/1 primitives completed" in str(static["/rollout/outcome"]["TextDocument:text"])
    last, vectors = temporal["/world/forces"]["Arrows3D:vectors"][-1]
    assert last == len(traj.t_s) - 1
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:], data.ctrl[:] = traj.qpos[last], traj.qvel[last], traj.ctrl[last]
    mujoco.mj_forward(model, data)
    mujoco.mj_rnePostConstraint(model, data)
    robot_geoms = set(subtree_geoms(model, ROOT_BODY).tolist())
    sides = {tuple(int(g) in robot_geoms for g in data.contact[c].geom) for c in range(data.ncon)}
    assert sides == {(False, True), (True, False)}  # the robot is geom 1 of some contacts
    robot_bodies = np.unique(model.geom_bodyid[list(robot_geoms)])
    np.testing.assert_allclose(
        np.sum(np.asarray(vectors), axis=0) / FORCE_SCALE_M_PER_N,
        data.cfrc_ext[robot_bodies, 3:].sum(axis=0),
        rtol=1e-5,
        atol=1e-3,
    )
    assert main(["validate", str(plan), "--rrd", str(tmp_path / "x.rrd"), "--rrd-stride", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--rrd-stride" in err[0] and not (tmp_path / "x.rrd").exists()
