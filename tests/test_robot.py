"""Tests of ladderjax.robot: the Hubo-II+ model generated with MjSpec from the facts file.

Oracles are independent of the library's own arithmetic: the facts file is parsed here with
``yaml`` (never through ``ladderjax.robot.facts``), expected names and counts are written out,
lengths are measured by MuJoCo C forward kinematics, standing and grasping are simulated with
MuJoCo C, and MJX kinematics is compared with MuJoCo C.

Two library bugs were found by these tests and fixed: the left palm's grasping face (the
mirrored plate's local y flips) and the finger coupling giving way under grip load.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any, NamedTuple

import jax
import mujoco
import numpy as np
import pytest
import yaml
from mujoco import mjx

import ladderjax
from ladderjax.ladder import LadderSpec
from ladderjax.models.describe import head_top_ref_m
from ladderjax.models.scene import scene_spec
from ladderjax.robot.hubo import RobotBuild, build_hubo_spec
from ladderjax.robot.root import ROOT_POS, ROOT_QPOS, ROOT_QUAT, blend_quat
from ladderjax.variants.apply import apply_variant
from ladderjax.variants.hardware import HardwareVariant

FACTS: dict[str, Any] = yaml.safe_load(
    (Path(ladderjax.__file__).parent / "data" / "hubo2plus.yaml").read_text()
)
SIDES = ("R", "L")
MIRROR = np.array([1.0, -1.0, 1.0])  # y -> -y
# Written out here, not taken from ladderjax.robot.names.
BODY_HINGES = (
    "TSY",
    *(f"{s}{j}" for s in SIDES for j in ("HY", "HR", "HP", "KP", "AP", "AR")),
    *(f"{s}{j}" for s in SIDES for j in ("SP", "SR", "SY", "EP", "WY", "WP")),
    "NK1",
    "NK2",
)
FINGER_IDS = tuple(FACTS["hands"]["finger_motor_mapping_openhubo"])  # F1..F5
FINGER_MOTORS = tuple(f"{s}{f}" for s in SIDES for f in FINGER_IDS)
FINGER_HINGES = tuple(f"{m}{k}" for m in FINGER_MOTORS for k in ("", "_2", "_3"))
HAND_SITES = tuple(f"{s}hand_{w}" for s in "rl" for w in ("push", "grasp", "pull"))
FOOT_SITES = tuple(
    f"{s}foot_{w}"
    for s in "rl"
    for w in ("corner0", "corner1", "corner2", "corner3", "mid", "sole")
)
SOLE_CORNERS = tuple(f"{s}foot_corner{i}" for s in "rl" for i in range(4))
MASS_SCALE = 42.0 / float(FACTS["summary"]["total_mass"])
RUNG_RADIUS_M = 0.02  # the paper's 4 cm rung, RobotBuild's default grasp diameter
FINGER_LIMIT_RAD = float(FACTS["finger_segments"]["joint_range"][1])  # 91 deg
GRIP_TORQUE_NM = 10.0


def _left(name: str) -> str:
    """Left twin of a right-side element name."""
    for r, lft in (
        ("Body_R", "Body_L"),
        ("rightFoot", "leftFoot"),
        ("rightPalm", "leftPalm"),
        ("RF", "LF"),
        ("rhand", "lhand"),
        ("rfoot", "lfoot"),
    ):
        if name.startswith(r):
            return lft + name[len(r) :]
    raise AssertionError(f"{name} is not a right-side name")


def _is_right(name: str) -> bool:
    return name.startswith(("Body_R", "rightFoot", "rightPalm", "RF", "rhand", "rfoot"))


def _kinematics(model: mujoco.MjModel, qpos: np.ndarray | None = None) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0 if qpos is None else qpos
    mujoco.mj_kinematics(model, data)
    return data


def _hinge_names(model: mujoco.MjModel) -> list[str]:
    return [
        model.joint(j).name
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    ]


def _random_hinges(model: mujoco.MjModel, rng: np.random.Generator, qpos: np.ndarray) -> None:
    """Every hinge uniformly within its range (in place)."""
    for name in _hinge_names(model):
        j = model.joint(name)
        lo, hi = j.range
        qpos[j.qposadr[0]] = rng.uniform(lo, hi)


def _perp(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Component of ``v`` perpendicular to the unit vector ``axis``."""
    return v - np.dot(v, axis) * axis


def _site_frame(data: mujoco.MjData, site: str) -> tuple[np.ndarray, np.ndarray]:
    """World position (3,) and rotation (3, 3) (columns = site axes) of a site."""
    return data.site(site).xpos.copy(), data.site(site).xmat.reshape(3, 3).copy()


@pytest.fixture(scope="module")
def stock() -> mujoco.MjModel:
    return build_hubo_spec().compile()


@pytest.fixture(scope="module")
def noshell() -> mujoco.MjModel:
    return build_hubo_spec(RobotBuild(covers=False)).compile()


@pytest.fixture(scope="module")
def cad_mass() -> mujoco.MjModel:
    return build_hubo_spec(RobotBuild(total_mass_kg=None)).compile()


@pytest.fixture(scope="module")
def floor_scene() -> mujoco.MjModel:
    return scene_spec(None).spec.compile()


# ---------------------------------------------------------------------------------------------
# 1. Counts and names


def test_joint_counts_and_names(stock: mujoco.MjModel) -> None:
    assert stock.njnt == 58
    free = [j for j in range(stock.njnt) if stock.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    assert [stock.joint(j).name for j in free] == ["root"]
    assert stock.body(stock.jnt_bodyid[free[0]]).name == "Body_Torso"
    # ladderjax.robot.root's slices: the free joint's 7 qpos come first.
    assert stock.jnt_qposadr[free[0]] == ROOT_QPOS.start == ROOT_POS.start == 0
    assert (ROOT_POS.stop, ROOT_QUAT.start, ROOT_QUAT.stop) == (3, 3, ROOT_QPOS.stop) == (3, 3, 7)
    hinges = _hinge_names(stock)
    assert len(hinges) == 57
    assert len(BODY_HINGES) == 27 and len(FINGER_HINGES) == 30
    assert sorted(hinges) == sorted(BODY_HINGES + FINGER_HINGES)
    # The body joints are exactly the facts file's `joints` keys.
    assert set(FACTS["joints"]) == set(BODY_HINGES)
    assert set(hinges) == set(FACTS["joints"]) | set(FINGER_HINGES)
    assert (stock.nq, stock.nv) == (7 + 57, 6 + 57)
    for name, j in FACTS["joints"].items():
        assert stock.body(stock.joint(name).bodyid[0]).name == j["child"], name


def test_blend_quat_matches_mujoco_slerp_at_the_ends_and_stays_unit() -> None:
    rng = np.random.default_rng(0)
    qa, qb = (q / np.linalg.norm(q) for q in rng.normal(size=(2, 4)))
    np.testing.assert_allclose(blend_quat(qa, qb, 0.0), qa, atol=1e-12)
    # qb or -qb (the same rotation), whichever lies in qa's hemisphere.
    end = blend_quat(qa, qb, 1.0)
    np.testing.assert_allclose(end, qb if np.dot(qa, qb) >= 0 else -qb, atol=1e-12)
    mid = blend_quat(qa, qb, 0.5)
    assert abs(np.linalg.norm(mid) - 1.0) < 1e-12
    # The midpoint of nlerp is the midpoint of slerp (both bisect the arc).
    dq = np.zeros(3)
    qb_h = qb if np.dot(qa, qb) >= 0 else -qb
    mujoco.mju_subQuat(dq, qb_h, qa)
    slerp = np.zeros(4)
    mujoco.mju_copy(slerp, qa)
    mujoco.mju_quatIntegrate(slerp, dq, 0.5)
    np.testing.assert_allclose(mid, slerp, atol=1e-9)


def test_actuators(stock: mujoco.MjModel) -> None:
    assert stock.nu == 37
    names = [stock.actuator(a).name for a in range(stock.nu)]
    assert sorted(names) == sorted(BODY_HINGES + FINGER_MOTORS)
    for a in range(stock.nu):
        act = stock.actuator(a)
        assert act.trntype[0] == mujoco.mjtTrn.mjTRN_JOINT
        assert stock.joint(act.trnid[0]).name == act.name  # one servo per joint, same name
        assert act.gear[0] == 1.0


def test_finger_couplings(stock: mujoco.MjModel) -> None:
    assert stock.neq == 20
    pairs = set()
    for e in range(stock.neq):
        assert stock.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT
        follower = stock.joint(stock.eq_obj1id[e]).name
        leader = stock.joint(stock.eq_obj2id[e]).name
        pairs.add((follower, leader))
        # q_follower = 0 + 1 * q_leader: ratio 1, no offset, no higher terms.
        np.testing.assert_array_equal(stock.eq_data[e, :5], [0.0, 1.0, 0.0, 0.0, 0.0])
        assert stock.eq_active0[e]
    assert pairs == {(f"{m}_{k}", m) for m in FINGER_MOTORS for k in (2, 3)}


def test_site_names(stock: mujoco.MjModel) -> None:
    names = {stock.site(i).name for i in range(stock.nsite)}
    assert set(HAND_SITES) | set(FOOT_SITES) <= names
    assert len(HAND_SITES) == 6 and len(FOOT_SITES) == 12
    for s, palm, foot in (("r", "rightPalm", "rightFoot"), ("l", "leftPalm", "leftFoot")):
        for w in ("push", "grasp", "pull"):
            assert stock.body(stock.site(f"{s}hand_{w}").bodyid[0]).name == palm
        for w in ("corner0", "corner1", "corner2", "corner3", "mid", "sole"):
            assert stock.body(stock.site(f"{s}foot_{w}").bodyid[0]).name == foot


# ---------------------------------------------------------------------------------------------
# 2. Mass and inertia


def test_facts_total_mass_is_sum_of_bodies() -> None:
    # Facts self-consistency: 32 bodies + 10 fingers x 3 segments = summary.total_mass.
    seg = FACTS["finger_segments"]
    fingers = 10 * sum(float(seg[k]["mass"]) for k in ("proximal", "medial", "distal"))
    bodies = sum(float(b["mass"]) for b in FACTS["bodies"].values())
    assert bodies == pytest.approx(FACTS["summary"]["total_mass_without_fingers"], rel=1e-5)
    assert bodies + fingers == pytest.approx(FACTS["summary"]["total_mass"], rel=1e-5)


def test_total_mass(stock: mujoco.MjModel, cad_mass: mujoco.MjModel) -> None:
    assert stock.body_subtreemass[0] == pytest.approx(42.0, rel=0.02)
    assert stock.body_subtreemass[stock.body("Body_Torso").id] == pytest.approx(42.0, rel=1e-4)
    assert cad_mass.body_subtreemass[0] == pytest.approx(FACTS["summary"]["total_mass"], rel=1e-3)
    assert stock.nbody == 1 + len(FACTS["bodies"]) + 30


def test_body_masses(stock: mujoco.MjModel, cad_mass: mujoco.MjModel) -> None:
    for name, body in FACTS["bodies"].items():
        mass = float(body["mass"])
        assert cad_mass.body(name).mass[0] == pytest.approx(mass, rel=1e-9), name
        assert stock.body(name).mass[0] == pytest.approx(mass * MASS_SCALE, rel=1e-9), name
    seg = FACTS["finger_segments"]
    for motor in FINGER_MOTORS:
        for segment in ("proximal", "medial", "distal"):
            name = f"{motor}_{segment}"
            mass = float(seg[segment]["mass"])
            assert cad_mass.body(name).mass[0] == pytest.approx(mass, rel=1e-9), name
            assert stock.body(name).mass[0] == pytest.approx(mass * MASS_SCALE, rel=1e-9), name


def test_inertias_scaled(stock: mujoco.MjModel, cad_mass: mujoco.MjModel) -> None:
    # Every body: principal inertia scaled by the mass factor, centre of mass unchanged.
    np.testing.assert_allclose(stock.body_inertia, cad_mass.body_inertia * MASS_SCALE, rtol=1e-9)
    np.testing.assert_allclose(stock.body_ipos, cad_mass.body_ipos, atol=1e-12)
    # CAD bodies: eigenvalues of the facts' full inertia tensor x scale, COM = facts com.
    n_checked = 0
    for name, body in FACTS["bodies"].items():
        if body.get("inertia") is None:
            continue
        ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in body["inertia"])
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        expected = np.sort(np.linalg.eigvalsh(tensor)) * MASS_SCALE
        np.testing.assert_allclose(np.sort(stock.body(name).inertia), expected, rtol=1e-6)
        np.testing.assert_allclose(stock.body(name).ipos, body["com"], atol=1e-9)
        n_checked += 1
    assert n_checked == 27
    # A finger segment is a solid box of the facts' box_half (hand computation).
    seg = FACTS["finger_segments"]["proximal"]
    hx, hy, hz = (2 * float(v) for v in seg["box_half"])
    m = float(seg["mass"]) * MASS_SCALE
    box = m / 12 * np.array([hy**2 + hz**2, hx**2 + hz**2, hx**2 + hy**2])
    np.testing.assert_allclose(np.sort(stock.body("RF1_proximal").inertia), np.sort(box), rtol=1e-6)


# ---------------------------------------------------------------------------------------------
# 3./4. Heights and segment lengths (MuJoCo C forward kinematics)


def test_reference_pose_soles_on_ground(stock: mujoco.MjModel) -> None:
    data = _kinematics(stock)
    for site in SOLE_CORNERS:
        assert data.site(site).xpos[2] == pytest.approx(0.0, abs=1e-6), site
    torso = data.body("Body_Torso").xpos[2]
    assert torso == pytest.approx(FACTS["summary"]["torso_origin_height"], abs=1e-6)


def test_head_height(stock: mujoco.MjModel) -> None:
    data = _kinematics(stock)
    sole_z = min(data.site(s).xpos[2] for s in SOLE_CORNERS)
    head = stock.body("Body_NK2").id
    geoms = [g for g in range(stock.ngeom) if stock.geom_bodyid[g] == head]
    assert geoms
    tops = []
    for g in geoms:
        assert stock.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        # Box corners' highest z: centre + sum_i |R[2, i]| * half_i.
        rot = data.geom_xmat[g].reshape(3, 3)
        tops.append(data.geom_xpos[g][2] + np.abs(rot[2]) @ stock.geom_size[g])
    top = max(tops) - sole_z
    assert top == pytest.approx(FACTS["summary"]["head_top_height"], rel=0.02)
    assert top == pytest.approx(1.30, rel=0.02)  # the spec sheet's ~1.30 m
    # The head box is the facts' hull AABB on the neck joint: exact to the AABB's top.
    aabb_top = FACTS["bodies"]["Body_NK2"]["world_pos_ref"][2]
    aabb_top += FACTS["collision"]["Body_NK2"]["shell_aabb"]["max"][2]
    assert top == pytest.approx(aabb_top, abs=1e-5)
    assert head_top_ref_m(stock) == pytest.approx(top, abs=1e-9)


def test_reference_pose_heights(stock: mujoco.MjModel) -> None:
    data = _kinematics(stock)
    h = FACTS["summary"]["heights_above_sole_ref"]
    for s in SIDES:
        assert data.body(f"Body_{s}AP").xpos[2] == pytest.approx(h["ankle_axes"], abs=1e-5)
        assert data.body(f"Body_{s}KP").xpos[2] == pytest.approx(h["knee_axis"], abs=1e-5)
        assert data.body(f"Body_{s}HP").xpos[2] == pytest.approx(h["hip_pitch_roll_axes"], abs=1e-5)
        assert data.body(f"Body_{s}EP").xpos[2] == pytest.approx(h["elbow_axis"], abs=1e-5)
        assert data.body(f"Body_{s}WP").xpos[2] == pytest.approx(h["wrist_pitch_axis"], abs=1e-5)
        drop = data.body(f"Body_{s}SP").xpos[2] - data.body(f"Body_{s}WP").xpos[2]
        assert drop == pytest.approx(
            FACTS["summary"]["lengths"]["shoulder_to_wrist_pitch_z"], abs=1e-5
        )
    assert data.body("Body_NK1").xpos[2] == pytest.approx(h["neck_joints"], abs=1e-5)


def _bent_leg_qpos(model: mujoco.MjModel, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    qpos = model.qpos0.copy()
    _random_hinges(model, rng, qpos)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)  # root: joint "root" is the first joint
    assert model.jnt_qposadr[model.joint("root").id] == 0
    qpos[0:3] = rng.uniform(-0.5, 0.5, size=3)
    for s in SIDES:  # make the knee clearly bent
        qpos[model.joint(f"{s}KP").qposadr[0]] = rng.uniform(0.5, 2.0)
    return qpos


@pytest.mark.parametrize("pose", ["qpos0", "bent0", "bent1"])
@pytest.mark.parametrize("side", SIDES)
def test_leg_segment_lengths(stock: mujoco.MjModel, side: str, pose: str) -> None:
    qpos = stock.qpos0 if pose == "qpos0" else _bent_leg_qpos(stock, int(pose[-1]))
    data = _kinematics(stock, qpos)
    lengths = FACTS["summary"]["lengths"]
    thigh, shin = float(lengths["thigh_hip_to_knee"]), float(lengths["shin_knee_to_ankle"])
    assert thigh == pytest.approx(0.280, abs=1e-3) and shin == pytest.approx(0.280, abs=1e-3)
    hip, knee, ankle = (data.body(f"Body_{side}{j}").xpos for j in ("HP", "KP", "AP"))
    pitch_axis = data.xaxis[stock.joint(f"{side}HP").id]
    # Hip, knee and ankle pitch axes are parallel: measure distances across them.
    np.testing.assert_allclose(data.xaxis[stock.joint(f"{side}KP").id], pitch_axis, atol=1e-9)
    np.testing.assert_allclose(data.xaxis[stock.joint(f"{side}AP").id], pitch_axis, atol=1e-9)
    assert np.linalg.norm(_perp(knee - hip, pitch_axis)) == pytest.approx(thigh, abs=1e-6)
    assert np.linalg.norm(_perp(ankle - knee, pitch_axis)) == pytest.approx(shin, abs=1e-6)
    # Law of cosines across the knee (straight leg: KP = 0, hip-ankle = thigh + shin).
    kp = qpos[stock.joint(f"{side}KP").qposadr[0]]
    hip_ankle = math.sqrt(thigh**2 + shin**2 + 2 * thigh * shin * math.cos(kp))
    assert np.linalg.norm(_perp(ankle - hip, pitch_axis)) == pytest.approx(hip_ankle, abs=1e-6)
    # Ankle roll axis (Body_?AR origin) above the sole plane, along the sole's normal.
    sole_pos, sole_rot = _site_frame(data, f"{side.lower()}foot_sole")
    ankle_roll = data.body(f"Body_{side}AR").xpos
    height = float(np.dot(ankle_roll - sole_pos, sole_rot[:, 2]))
    assert height == pytest.approx(lengths["ankle_to_sole"], abs=1e-6)
    if pose == "qpos0":  # ankle pitch axis too (it is offset from the roll axis in y only)
        assert np.dot(ankle - sole_pos, sole_rot[:, 2]) == pytest.approx(
            lengths["ankle_to_sole"], abs=1e-6
        )


# ---------------------------------------------------------------------------------------------
# 5. Joint limits and actuators


def _expected_range(name: str, covers: bool) -> list[float]:
    j = FACTS["joints"][name]
    key = "range_stock" if covers else "range_noshell"
    return [float(v) for v in j.get(key, j["range"])]


@pytest.mark.parametrize("covers", [True, False], ids=["stock", "noshell"])
def test_joint_limits(stock: mujoco.MjModel, noshell: mujoco.MjModel, covers: bool) -> None:
    model = stock if covers else noshell
    for name in FACTS["joints"]:
        j = model.joint(name)
        assert j.limited[0], name
        np.testing.assert_allclose(j.range, _expected_range(name, covers), atol=1e-9, err_msg=name)
    finger_range = FACTS["finger_segments"]["joint_range"]
    for name in FINGER_HINGES:
        np.testing.assert_allclose(model.joint(name).range, finger_range, atol=1e-9)
    assert math.degrees(finger_range[0]) == pytest.approx(-1.0, abs=1e-3)
    assert math.degrees(finger_range[1]) == pytest.approx(91.0, abs=1e-3)


def test_leg_pitch_limits_stock(stock: mujoco.MjModel) -> None:
    comparison = FACTS["leg_pitch_limits_comparison"]
    degrees = {"HP": (-85.0, 92.0), "KP": (-4.0, 149.0), "AP": (-74.0, 97.0)}
    keys = {"HP": "hip_pitch", "KP": "knee_pitch", "AP": "ankle_pitch"}
    for s in SIDES:
        for j, (lo_deg, hi_deg) in degrees.items():
            rng = stock.joint(f"{s}{j}").range
            np.testing.assert_allclose(rng, comparison[keys[j]]["stock"], atol=1e-9)
            np.testing.assert_allclose(np.degrees(rng), [lo_deg, hi_deg], atol=0.01)


def test_leg_pitch_limits_noshell(noshell: mujoco.MjModel) -> None:
    comparison = FACTS["leg_pitch_limits_comparison"]
    for s, side in (("R", "right"), ("L", "left")):
        np.testing.assert_allclose(
            noshell.joint(f"{s}HP").range, comparison["hip_pitch"]["noshell"], atol=1e-9
        )
        np.testing.assert_allclose(
            noshell.joint(f"{s}KP").range, comparison["knee_pitch"][f"noshell_{side}"], atol=1e-9
        )
        np.testing.assert_allclose(
            noshell.joint(f"{s}AP").range, comparison["ankle_pitch"]["noshell"], atol=1e-9
        )


@pytest.mark.parametrize("covers", [True, False], ids=["stock", "noshell"])
def test_actuator_limits(stock: mujoco.MjModel, noshell: mujoco.MjModel, covers: bool) -> None:
    model = stock if covers else noshell
    saturation = RobotBuild().servo_saturation_rad
    for name, j in FACTS["joints"].items():
        act = model.actuator(name)
        torque = float(j["maxtorque"])
        assert act.forcelimited[0] and act.ctrllimited[0], name
        np.testing.assert_allclose(act.forcerange, [-torque, torque], rtol=1e-12, err_msg=name)
        np.testing.assert_allclose(act.ctrlrange, model.joint(name).range, atol=1e-12)
        # Position servo: force = kp * (ctrl - q); kp reaches maxtorque at the saturation error.
        assert act.gainprm[0] * saturation == pytest.approx(torque, rel=1e-9), name
        assert act.biasprm[1] == pytest.approx(-act.gainprm[0], rel=1e-12), name
    for name in FINGER_MOTORS:
        act = model.actuator(name)
        np.testing.assert_allclose(act.ctrlrange, FACTS["finger_segments"]["joint_range"])
        nominal = HardwareVariant()
        torque = (
            nominal.thumb_torque_resolved_nm if name.endswith("F5") else nominal.finger_torque_nm
        )
        np.testing.assert_allclose(act.forcerange, [-torque, torque], rtol=1e-12, err_msg=name)


# ---------------------------------------------------------------------------------------------
# 6. Standing keyframe, held by the servos on a floor (MuJoCo C)


def test_stand_keyframe_static(stock: mujoco.MjModel) -> None:
    key = stock.key("stand")
    data = _kinematics(stock, key.qpos)
    for site in SOLE_CORNERS:
        assert data.site(site).xpos[2] == pytest.approx(0.0, abs=1e-3), site
    for s in "rl":  # feet flat: sole normal vertical
        assert data.site(f"{s}foot_sole").xmat[8] == pytest.approx(1.0, abs=1e-9)
    for name in _hinge_names(stock):
        j = stock.joint(name)
        q = key.qpos[j.qposadr[0]]
        assert j.range[0] <= q <= j.range[1], name
    # The servo targets are the pose itself.
    for a in range(stock.nu):
        joint = stock.actuator_trnid[a, 0]
        assert key.ctrl[a] == pytest.approx(key.qpos[stock.jnt_qposadr[joint]], abs=1e-12)
    np.testing.assert_allclose(data.body("Body_Torso").xmat, np.eye(3).ravel(), atol=1e-12)


class StandRun(NamedTuple):
    max_drop_m: float
    max_tilt_deg: float
    foot_slide_m: float
    finite: bool


def _simulate_stand(model: mujoco.MjModel, duration_s: float = 2.0) -> StandRun:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_forward(model, data)
    torso = model.body("Body_Torso").id
    z0 = data.xpos[torso][2]
    feet0 = {s: data.site(f"{s}foot_sole").xpos.copy() for s in "rl"}
    max_drop, max_tilt, slide = 0.0, 0.0, 0.0
    for _ in range(round(duration_s / model.opt.timestep)):
        mujoco.mj_step(model, data)
        if not np.all(np.isfinite(data.qpos)):
            return StandRun(math.inf, math.inf, math.inf, False)
        max_drop = max(max_drop, z0 - data.xpos[torso][2])
        cos_tilt = float(np.clip(data.xmat[torso][8], -1.0, 1.0))  # torso z . world z
        max_tilt = max(max_tilt, math.degrees(math.acos(cos_tilt)))
        for s, p0 in feet0.items():
            slide = max(slide, float(np.linalg.norm((data.site(f"{s}foot_sole").xpos - p0)[:2])))
    return StandRun(max_drop, max_tilt, slide, True)


def test_stand_held_by_servos(floor_scene: mujoco.MjModel) -> None:
    run = _simulate_stand(floor_scene)
    assert run.finite
    assert run.max_drop_m < 0.02
    assert run.max_tilt_deg < 3.0
    assert run.foot_slide_m < 0.01


def test_stand_falls_without_actuators() -> None:
    # Negative control: the same check fails when the servos are switched off.
    model = scene_spec(None).spec.compile()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION
    run = _simulate_stand(model)
    assert run.finite
    assert run.max_drop_m > 0.2


# ---------------------------------------------------------------------------------------------
# 7. Left/right mirror symmetry (reference pose)


def _assert_sites_mirror(model: mujoco.MjModel, sites: tuple[str, ...]) -> None:
    data = _kinematics(model)
    for right in (s for s in sites if _is_right(s)):
        np.testing.assert_allclose(
            data.site(right).xpos * MIRROR, data.site(_left(right)).xpos, atol=1e-3, err_msg=right
        )


def test_mirror_foot_sites(stock: mujoco.MjModel) -> None:
    _assert_sites_mirror(stock, FOOT_SITES)


def test_mirror_hand_sites(stock: mujoco.MjModel) -> None:
    _assert_sites_mirror(stock, HAND_SITES)


def _right_geoms(model: mujoco.MjModel, hand_housing: bool) -> list[str]:
    names = [model.geom(g).name for g in range(model.ngeom)]
    right = [n for n in names if _is_right(n)]
    return [n for n in right if (n == "Body_RWP_hull") == hand_housing]


def _assert_geoms_mirror(model: mujoco.MjModel, right: list[str]) -> None:
    data = _kinematics(model)
    for name in right:
        left = _left(name)
        assert model.geom(left).type[0] == model.geom(name).type[0], name
        np.testing.assert_allclose(model.geom(left).size, model.geom(name).size, atol=1e-9)
        np.testing.assert_allclose(
            data.geom(name).xpos * MIRROR, data.geom(left).xpos, atol=1e-3, err_msg=name
        )
        # Mirrored orientation (S R S, S = diag(1, -1, 1)) up to the box axes' signs.
        rot_r = data.geom(name).xmat.reshape(3, 3)
        rot_l = data.geom(left).xmat.reshape(3, 3)
        mirrored = MIRROR[:, None] * rot_r * MIRROR[None, :]
        np.testing.assert_allclose(np.abs(mirrored), np.abs(rot_l), atol=1e-6, err_msg=name)


@pytest.mark.parametrize("covers", [True, False], ids=["stock", "noshell"])
def test_mirror_collision_geoms(
    stock: mujoco.MjModel, noshell: mujoco.MjModel, covers: bool
) -> None:
    model = stock if covers else noshell
    right = _right_geoms(model, hand_housing=False)
    assert len(right) >= 30  # legs, arm, palm, 20 finger geoms, sole
    _assert_geoms_mirror(model, right)


@pytest.mark.parametrize("covers", [True, False], ids=["stock", "noshell"])
def test_mirror_hand_housing(stock: mujoco.MjModel, noshell: mujoco.MjModel, covers: bool) -> None:
    model = stock if covers else noshell
    _assert_geoms_mirror(model, _right_geoms(model, hand_housing=True))


# ---------------------------------------------------------------------------------------------
# 8. Hands: sites, palm contact, fingers closing on a rung


def _closing_direction(side: str) -> np.ndarray:
    """Where the index fingertip moves on closing, in the reference pose (facts only)."""
    finger = FACTS["fingers"][f"{'right' if side == 'R' else 'left'}Index"]
    direction = np.cross(finger["flex_axis"], finger["finger_dir"])  # omega x r
    return direction / np.linalg.norm(direction)


@pytest.mark.parametrize("side", ["R", "L"])
def test_hand_site_frame_axes(stock: mujoco.MjModel, side: str) -> None:
    # In the reference pose every main body is axis-aligned with the world, so facts vectors
    # given in the wrist frame are world vectors. Site x = finger direction; the palm (-z) faces
    # the side the fingers close towards, i.e. the rung.
    data = _kinematics(stock)
    _, rot = _site_frame(data, f"{side.lower()}hand_grasp")
    finger = FACTS["fingers"][f"{'right' if side == 'R' else 'left'}Index"]["finger_dir"]
    np.testing.assert_allclose(rot[:, 0], np.array(finger) / np.linalg.norm(finger), atol=1e-3)
    np.testing.assert_allclose(-rot[:, 2], _closing_direction(side), atol=1e-3)


@pytest.mark.parametrize("side", SIDES)
def test_hand_site_spacing(stock: mujoco.MjModel, side: str) -> None:
    data = _kinematics(stock)
    s = side.lower()
    grasp, rot = _site_frame(data, f"{s}hand_grasp")
    for which in ("push", "pull"):  # one shared frame
        np.testing.assert_allclose(
            data.site(f"{s}hand_{which}").xmat.reshape(3, 3), rot, atol=1e-12
        )
    push_local = rot.T @ (data.site(f"{s}hand_push").xpos - grasp)
    pull_local = rot.T @ (data.site(f"{s}hand_pull").xpos - grasp)
    # Pull: one rung radius beyond the rung axis along the fingers (site x).
    np.testing.assert_allclose(pull_local, [RUNG_RADIUS_M, 0, 0], atol=1e-6)
    # Push: on the palm surface, one radius from the axis along site z. The palm faces -z
    # (hands.py), so the rung axis (grasp) is 0.02 m below the push site along the site's z.
    np.testing.assert_allclose(push_local, [0, 0, RUNG_RADIUS_M], atol=1e-6)


def _add_rung(spec: mujoco.MjSpec, centre: np.ndarray, axis: np.ndarray) -> None:
    half_length = 0.1
    spec.worldbody.add_geom(
        name="rung",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=np.concatenate([centre - half_length * axis, centre + half_length * axis]),
        size=[RUNG_RADIUS_M, 0, 0],
        contype=1,
        conaffinity=1,
    )


@functools.cache
def _rung_distances(side: str, covers: bool) -> dict[str, float]:
    """Signed distances (MuJoCo C) from a 4 cm rung lying at the grasp site along the site's y
    axis to the hand's geoms, in the reference pose (fingers open)."""
    build = RobotBuild(covers=covers)
    centre, rot = _site_frame(
        _kinematics(build_hubo_spec(build).compile()), f"{side.lower()}hand_grasp"
    )
    spec = build_hubo_spec(build)
    _add_rung(spec, centre, rot[:, 1])
    model = spec.compile()
    data = _kinematics(model)
    rung = model.geom("rung").id
    palm = "rightPalm" if side == "R" else "leftPalm"
    hand = [
        model.geom(g).name
        for g in range(model.ngeom)
        if model.geom(g).name.startswith((f"{side}F", palm, f"Body_{side}WP"))
    ]
    return {
        name: mujoco.mj_geomDistance(model, data, model.geom(name).id, rung, 1.0, None)
        for name in hand
    }


@pytest.mark.parametrize("covers", [True, False], ids=["stock", "noshell"])
@pytest.mark.parametrize("side", SIDES)
def test_rung_at_grasp_site_touches_palm(side: str, covers: bool) -> None:
    distances = _rung_distances(side, covers)
    palm = "rightPalm" if side == "R" else "leftPalm"
    assert distances[f"{palm}_plate"] == pytest.approx(0.0, abs=2e-3)
    assert distances[f"Body_{side}WP_hull"] >= 0.0  # no penetration of the hand housing


@pytest.mark.parametrize("covers", [True, False], ids=["stock", "noshell"])
@pytest.mark.parametrize("side", ["R", "L"])
def test_rung_at_grasp_site_clear_of_open_fingers(side: str, covers: bool) -> None:
    fingers = {n: d for n, d in _rung_distances(side, covers).items() if n.startswith(side)}
    assert len(fingers) == 20
    for name, distance in fingers.items():
        assert distance > 1e-3, name


class GripResult(NamedTuple):
    knuckles_rad: dict[str, tuple[float, float, float]]  # finger motor -> knuckles 1..3
    fingers_touching: frozenset[str]
    hand_drift_m: float
    finite: bool


@functools.cache
def _grip(side: str, rung: bool, target_rad: float = FINGER_LIMIT_RAD) -> GripResult:
    """Torso fixed in the air, arm forward, fingers servoed to ``target_rad`` for 1 s."""
    spec = build_hubo_spec()
    apply_variant(spec, HardwareVariant(finger_torque_nm=GRIP_TORQUE_NM, thumb_torque_nm=10.0))
    spec.delete(spec.joint("root"))  # the torso is welded to the world
    spec.delete(spec.key("stand"))  # its qpos has the free joint's 7 numbers
    pose = spec.copy().compile()
    qpos = pose.qpos0.copy()
    qpos[pose.joint(f"{side}SP").qposadr[0]] = -1.57  # arm points forward
    site = f"{side.lower()}hand_grasp"
    centre, rot = _site_frame(_kinematics(pose, qpos), site)
    if rung:
        _add_rung(spec, centre, rot[:, 1])
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    for a in range(model.nu):  # hold the pose
        data.ctrl[a] = qpos[model.jnt_qposadr[model.actuator_trnid[a, 0]]]
    motors = [f"{side}{f}" for f in FINGER_IDS]
    for name in motors:
        act = model.actuator(name)
        np.testing.assert_allclose(act.forcerange, [-GRIP_TORQUE_NM, GRIP_TORQUE_NM])
        data.ctrl[act.id] = target_rad
    for _ in range(round(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    touching: set[str] = set()
    if rung:
        rung_id = model.geom("rung").id
        for c in data.contact[: data.ncon]:
            if rung_id in (c.geom1, c.geom2):
                other = model.geom(c.geom2 if c.geom1 == rung_id else c.geom1).name
                touching.update(m for m in motors if other.startswith(f"{m}_"))

    def angle(joint: str) -> float:
        return float(data.joint(joint).qpos[0])

    knuckles = {m: (angle(m), angle(f"{m}_2"), angle(f"{m}_3")) for m in motors}
    drift = float(np.linalg.norm(data.site(site).xpos - centre))
    finite = bool(np.all(np.isfinite(data.qpos)))
    return GripResult(knuckles, frozenset(touching), drift, finite)


@pytest.mark.parametrize("side", ["R", "L"])
def test_fingers_close_on_rung(side: str) -> None:
    held = _grip(side, rung=True)
    assert held.finite
    assert held.hand_drift_m < 0.01  # the rung stays in the hand
    assert len(held.fingers_touching) >= 3, held.fingers_touching
    blocked_below = FINGER_LIMIT_RAD - math.radians(10.0)
    for motor in held.fingers_touching:
        assert held.knuckles_rad[motor][0] < blocked_below, (motor, held.knuckles_rad[motor])


@pytest.mark.parametrize("side", SIDES)
def test_fingers_close_fully_without_rung(side: str) -> None:
    free = _grip(side, rung=False)
    assert free.finite
    assert not free.fingers_touching
    for motor, knuckles in free.knuckles_rad.items():
        assert knuckles[0] > FINGER_LIMIT_RAD - math.radians(3.0), (motor, knuckles)


def test_finger_coupling_unloaded() -> None:
    # Half-closed without a rung: knuckles 2 and 3 have no motor and follow knuckle 1 1:1.
    target = math.radians(45.0)
    free = _grip("R", rung=False, target_rad=target)
    for motor, (k1, k2, k3) in free.knuckles_rad.items():
        assert k1 == pytest.approx(target, abs=math.radians(2.0)), motor
        assert k2 == pytest.approx(k1, abs=math.radians(1.0)), motor
        assert k3 == pytest.approx(k1, abs=math.radians(1.0)), motor


def test_finger_coupling_under_grip_load() -> None:
    held = _grip("R", rung=True)
    for motor, (k1, k2, k3) in held.knuckles_rad.items():
        assert k2 == pytest.approx(k1, abs=math.radians(5.0)), motor
        assert k3 == pytest.approx(k1, abs=math.radians(5.0)), motor


# ---------------------------------------------------------------------------------------------
# 9. MJX against MuJoCo C


def test_mjx_put_model(stock: mujoco.MjModel, noshell: mujoco.MjModel) -> None:
    scene = scene_spec(LadderSpec()).spec.compile()
    for model in (stock, noshell, scene):
        mx = mjx.put_model(model)
        assert (mx.nq, mx.nv, mx.nu, mx.nbody, mx.ngeom) == (
            model.nq,
            model.nv,
            model.nu,
            model.nbody,
            model.ngeom,
        )
    assert scene.ngeom > stock.ngeom  # floor and ladder are in the scene


def test_mjx_kinematics_matches_c(stock: mujoco.MjModel) -> None:
    rng = np.random.default_rng(7)
    qposes = []
    for _ in range(3):
        qpos = stock.qpos0.copy()
        _random_hinges(stock, rng, qpos)
        quat = rng.normal(size=4)
        qpos[0:3] = rng.uniform(-1.0, 1.0, size=3)
        qpos[3:7] = quat / np.linalg.norm(quat)
        qposes.append(qpos)
    batch = np.stack(qposes)
    with jax.enable_x64(True):
        mx = mjx.put_model(stock)

        def fk(q: jax.Array) -> tuple[jax.Array, jax.Array, jax.Array, jax.Array]:
            d = mjx.kinematics(mx, mjx.make_data(mx).replace(qpos=q))
            d = mjx.com_pos(mx, d)
            return d.site_xpos, d.xpos, d.xmat, d.subtree_com

        site_xpos, xpos, xmat, subtree_com = (np.asarray(a) for a in jax.jit(jax.vmap(fk))(batch))
    assert site_xpos.dtype == np.float64
    for i, qpos in enumerate(qposes):
        data = _kinematics(stock, qpos)
        mujoco.mj_comPos(stock, data)
        np.testing.assert_allclose(site_xpos[i], data.site_xpos, atol=1e-5)
        np.testing.assert_allclose(xpos[i], data.xpos, atol=1e-5)
        np.testing.assert_allclose(xmat[i].reshape(-1, 9), data.xmat, atol=1e-5)
        np.testing.assert_allclose(subtree_com[i], data.subtree_com, atol=1e-5)
    # The configurations differ from each other (the comparison is not of one pose).
    assert np.abs(site_xpos[0] - site_xpos[1]).max() > 0.05


# ---------------------------------------------------------------------------------------------
# 10. Feet


def _point_in_convex_polygon(p: np.ndarray, poly: np.ndarray, tol: float = 1e-9) -> bool:
    n = len(poly)
    signs = []
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        signs.append((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]))
    return all(s >= -tol for s in signs) or all(s <= tol for s in signs)


@pytest.mark.parametrize("side", SIDES)
def test_sole_corners_inside_sole_polygon(stock: mujoco.MjModel, side: str) -> None:
    feet = FACTS["feet"]
    ankle = np.array(feet["ankle_centre_in_foot_frame"], dtype=float)
    poly = np.array(feet["right_sole_polygon_rel_ankle_centre"], dtype=float) + ankle[:2]
    if side == "L":
        poly = poly * [1.0, -1.0]
    foot = "rightFoot" if side == "R" else "leftFoot"
    corners = []
    for i in range(4):
        site = stock.site(f"{side.lower()}foot_corner{i}")
        assert stock.body(site.bodyid[0]).name == foot
        pos = np.array(site.pos)  # in the foot frame: z = 0 is the sole plane
        assert pos[2] == pytest.approx(0.0, abs=1e-12)
        assert _point_in_convex_polygon(pos[:2], poly), (i, pos)
        corners.append(pos[:2])
    # A real support rectangle: distinct heel/toe and inner/outer corners.
    c = np.array(corners)
    assert np.ptp(c[:, 0]) > 0.15 and np.ptp(c[:, 1]) > 0.10


@pytest.mark.parametrize("side", SIDES)
def test_mid_foot_at_sole_box_centre(stock: mujoco.MjModel, side: str) -> None:
    feet = FACTS["feet"]
    ankle = np.array(feet["ankle_centre_in_foot_frame"], dtype=float)
    box = feet["equivalent_single_box_right"]
    centre = ankle + np.array(box["centre_rel_ankle_centre"], dtype=float)
    extent = feet["right_sole_extent_rel_ankle_centre"]
    extent_centre = ankle[:2] + np.array([np.mean(extent["x"]), np.mean(extent["y"])])
    np.testing.assert_allclose(centre[:2], extent_centre, atol=1e-4)  # facts consistency
    if side == "L":
        centre = centre * MIRROR
    s = side.lower()
    mid = np.array(stock.site(f"{s}foot_mid").pos)
    np.testing.assert_allclose(mid[:2], centre[:2], atol=1e-9)
    assert mid[2] == pytest.approx(0.0, abs=1e-12)
    # The sole geom is that box, its bottom face on the foot frame's z = 0.
    sole = stock.geom(f"{'right' if side == 'R' else 'left'}Foot_sole")
    np.testing.assert_allclose(sole.pos, centre, atol=1e-9)
    np.testing.assert_allclose(sole.size, box["half"], atol=1e-12)
    assert sole.pos[2] - sole.size[2] == pytest.approx(0.0, abs=1e-6)
