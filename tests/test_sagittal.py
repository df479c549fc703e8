"""The sagittal leg-pose search: poses meet their foot holds and the joint limits (MuJoCo's
forward kinematics is the oracle), the clearance it reports is what MuJoCo measures, wider leg
pitch limits never lose clearance, and an unreachable stance says so."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.models.scene import scene_spec
from ladderjax.planner import seed_setup as run
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.planner.sagittal import Search
from ladderjax.robot.names import ROOT_BODY
from ladderjax.variants.apply import apply_variant
from ladderjax.variants.hardware import HardwareVariant

LADDER = LadderSpec(incline_deg=75.0, rung_spacing_m=0.25)
GRID = (9, 14, 14)  # coarse: enough for the properties, fast


def _scene(variant: HardwareVariant | None = None) -> mujoco.MjModel:
    spec = scene_spec(LADDER).spec
    if variant is not None:
        spec = apply_variant(spec, variant)
    return spec.compile()


@pytest.fixture(scope="module")
def stock() -> tuple[mujoco.MjModel, np.ndarray, Search]:
    model = _scene()
    q0 = run.start_qpos(model, LADDER)
    return model, q0, Search(model, LADDER, q0)


def _stance(q0: np.ndarray, model: mujoco.MjModel, hands: int, left: str) -> dict:
    start = run.start_holds(model, q0)
    feet = {
        "left_foot": HoldSpec("rung", rung=0, y_m=0.10) if left == "rung" else start["left_foot"],
        "right_foot": HoldSpec("rung", rung=0, y_m=-0.10),
    }
    hand = {
        "left_hand": HoldSpec("rung", rung=hands, y_m=0.17),
        "right_hand": HoldSpec("rung", rung=hands, y_m=-0.17),
    }
    return feet | hand


def _foot_errors_m(model: mujoco.MjModel, q: np.ndarray, stance: dict) -> list[float]:
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_kinematics(model, d)
    tops = rung_points(LADDER).top_m
    out = []
    for limb, side in (("left_foot", "l"), ("right_foot", "r")):
        spec = stance[limb]
        if spec.kind == "rung":
            site, target = d.site(f"{side}foot_ball"), tops[spec.rung]
        else:
            site, target = d.site(f"{side}foot_sole"), np.array([spec.x_m, 0.0, 0.0])
        # Fore-aft and height (the search works in the sagittal plane), and the sole level.
        out.append(float(np.abs((site.xpos - target)[[0, 2]]).max()))
        out.append(float(1.0 - site.xmat.reshape(3, 3)[2, 2]))
    return out


def test_pose_meets_its_feet_holds_and_limits(stock):
    model, q0, search = stock
    stance = _stance(q0, model, hands=2, left="rung")
    pose = search.search(stance, grid=GRID)
    assert pose.clearance_m > 0.0, pose
    errors = _foot_errors_m(model, pose.qpos, stance)
    assert max(errors[0::2]) < 0.008, errors  # millimetres off: the planner's IK closes them
    assert max(errors[1::2]) < 1e-6, errors  # soles level
    for j in range(1, model.njnt):
        if model.jnt_limited[j]:
            value = pose.qpos[model.jnt_qposadr[j]]
            lo, hi = model.jnt_range[j]
            assert lo - 1e-9 <= value <= hi + 1e-9, model.joint(j).name


def test_reported_clearance_is_what_mujoco_measures(stock):
    model, q0, search = stock
    stance = _stance(q0, model, hands=2, left="rung")
    pose = search.search(stance, grid=GRID)
    d = mujoco.MjData(model)
    d.qpos[:] = pose.qpos
    mujoco.mj_forward(model, d)
    # Brute force over every leg and trunk geom against every ladder geom (the feet on their
    # own rung are the intended contact), geoms chosen by name here, not by the search's lists.
    robot = subtree_bodies(model, model.body(ROOT_BODY).id)
    names = [model.body(int(b)).name for b in model.geom_bodyid]
    legs = {
        g
        for g in range(model.ngeom)
        if int(model.geom_bodyid[g]) in robot
        and any(k in names[g] for k in ("HP", "KP", "AP", "AR", "Body_Hip", "Torso"))
    }
    feet = {g for g in legs if names[g].endswith(("AP", "AR"))}
    ladder = {g for g in range(model.ngeom) if model.geom(g).name.startswith("ladder")}
    rung0 = model.geom("ladder_rung0").id
    fromto = np.zeros(6)
    closest = min(
        mujoco.mj_geomDistance(model, d, g1, g2, 0.2, fromto)
        for g1 in legs
        for g2 in ladder
        if not (g1 in feet and g2 == rung0)
    )
    assert closest == pytest.approx(pose.clearance_m, abs=1e-9)
    names_pair = pose.closest
    assert names_pair[1].startswith("ladder"), names_pair


def test_wider_leg_pitch_never_loses_clearance(stock):
    model, q0, search = stock
    stance = _stance(q0, model, hands=2, left="ground")
    wide_model = _scene(HardwareVariant(name="wide", leg_pitch_extra_deg=10.0))
    wide = Search(wide_model, LADDER, q0)
    base = search.search(stance, grid=GRID, refine_rounds=0)
    more = wide.search(stance, grid=GRID, refine_rounds=0)
    # The wide robot's grid holds every pose the stock robot's does (same geometry).
    assert more.clearance_m >= base.clearance_m - 1e-12


def test_unreachable_stance_reports_no_pose(stock):
    model, q0, search = stock
    stance = _stance(q0, model, hands=LADDER.n_rungs - 1, left="rung")  # hands far above
    pose = search.search(stance, grid=GRID)
    assert pose.clearance_m == -1.0
    assert pose.closest == ("", "")
