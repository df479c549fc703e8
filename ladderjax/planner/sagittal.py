"""Leg poses in the sagittal plane: where the hips go so that both legs clear the rungs.

The stepping shin (or thigh) meeting the rung above the foot is what blocks a foot hold on a
ladder: the arms keep the shoulders near the ladder, the torso cannot lean far forward without
the hip pitch reaching its flexion limit, and a folded leg pushes the knee into the next rung.
Differential IK started from a standing pose finds the leg folded through that rung and stays
there (a collision limit forbids getting deeper, not coming out). This module searches the
sagittal plane directly: the torso pitch and the hip centre on a grid, each leg a two-link chain
(thigh, shin) from the hip to its ankle (the foot level on its hold), the joint limits of the
model, the shoulders within reach of the hands' rung, and the clearance of the legs and trunk
to the ladder measured by MuJoCo (``mj_geomDistance``). The best pose seeds the primitives'
destinations; its clearance says, before any sampling, whether the legs can clear the ladder
at all in the plane (hip roll and pelvis roll, which the full IK may still use, are held at 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from ladderjax.feasibility.holds import Limb, limb_side
from ladderjax.feasibility.pairs import subtree_bodies
from ladderjax.ladder.geometry import rung_points
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.holdspec import HoldSpec
from ladderjax.robot.names import ROOT_BODY, foot_site
from ladderjax.robot.root import ROOT_POS, ROOT_QUAT

# Our choices: the search grid (torso pitch about +y, hip centre x and z) and the reach from the
# shoulder pitch axis to the hand's push point (the arm is 0.424 m from the shoulder to the palm
# centre fully stretched; 2 cm are left for the wrist and the grasp).
PITCH_RANGE_RAD = (-0.6, 1.0)
GRID = (17, 24, 24)
ROLLS_RAD = (-0.4, -0.2, 0.0, 0.2, 0.4)  # pelvis roll (a hip hike), undone by the hip rolls
REFINE_ROUNDS = 24
REACH_MAX_M = 0.40
REACH_MIN_M = 0.20  # closer folds the arms into the chest
CLEARANCE_PROBE_M = 0.2  # distances beyond this are not resolved


@dataclass(frozen=True)
class SagittalPose:
    """A pose found by :func:`search`.

    Attributes:
        clearance_m: Smallest distance from the legs and trunk to the ladder (negative:
            penetration; -1 when no pose meets the joint limits and the reach).
        qpos: The configuration (root and leg pitch joints set; the rest as the start).
        pitch_rad: Torso pitch (about +y; positive leans toward the ladder).
        roll_rad: Pelvis roll (about the torso's x; the hip rolls undo it in the legs).
        hip_xz_m: Hip centre (world x, z).
        closest: (robot geom, ladder geom) names of the closest pair.
    """

    clearance_m: float
    qpos: np.ndarray
    pitch_rad: float
    roll_rad: float
    hip_xz_m: tuple[float, float]
    closest: tuple[str, str]


class Search:
    """The sagittal search of one scene (robot + ladder); reusable for many stances."""

    def __init__(self, model: mujoco.MjModel, ladder: LadderSpec, q_stand: np.ndarray):
        self.model = model
        self.ladder = ladder
        self.q_stand = np.array(q_stand)
        self.data = mujoco.MjData(model)
        d = self.data
        d.qpos[:] = q_stand
        mujoco.mj_kinematics(model, d)
        jid = {name: model.joint(name).id for name in ("LHP", "LKP", "LAP", "LSP")}
        hip, knee, ankle = (d.xanchor[jid[n]].copy() for n in ("LHP", "LKP", "LAP"))
        hips = {s: d.xanchor[model.joint(f"{s}HP").id].copy() for s in "LR"}
        centre = (hips["L"] + hips["R"]) / 2
        self.thigh_m = float(np.linalg.norm(hip - knee))
        self.shin_m = float(np.linalg.norm(knee - ankle))
        self.root0 = np.array(q_stand[ROOT_POS])
        self.hip_from_root = centre - self.root0
        # Hip roll axis points, and the hip pitch points from them (the pelvis roll turns the
        # first, the hip roll that undoes it leaves the second as in the pitched pelvis).
        roll_axes = {s: d.xanchor[model.joint(f"{s}HR").id].copy() for s in "LR"}
        self.roll_from_centre = {s: roll_axes[s] - centre for s in "LR"}
        self.pitch_from_roll = {s: hips[s] - roll_axes[s] for s in "LR"}
        self.shoulder_from_centre = {
            side: d.xanchor[model.joint(f"{side}SP").id] - centre for side in "LR"
        }
        self.centre_y = float(centre[1])
        self.ankle_from_site = {
            kind: ankle - d.site(foot_site("L", kind)).xpos for kind in ("ball", "sole")
        }
        self.points = rung_points(ladder)
        self.qadr = {
            f"{s}{j}": int(model.joint(f"{s}{j}").qposadr[0])
            for s in "LR"
            for j in ("HR", "HP", "KP", "AP")
        }
        self.range = {
            f"{s}{j}": model.jnt_range[model.joint(f"{s}{j}").id].copy()
            for s in "LR"
            for j in ("HR", "HP", "KP", "AP")
        }
        robot = subtree_bodies(model, model.body(ROOT_BODY).id)
        body_name = [model.body(int(b)).name for b in model.geom_bodyid]
        leg_bodies = {s: {f"Body_{s}{p}" for p in ("HP", "KP", "AP", "AR")} for s in "LR"}
        foot_bodies = {s: {f"Body_{s}AP", f"Body_{s}AR"} for s in "LR"}
        self.leg_geoms = {
            s: [g for g in range(model.ngeom) if body_name[g] in leg_bodies[s]] for s in "LR"
        }
        self.foot_geoms = {
            s: {g for g in range(model.ngeom) if body_name[g] in foot_bodies[s]} for s in "LR"
        }
        self.trunk_geoms = [
            g
            for g in range(model.ngeom)
            if int(model.geom_bodyid[g]) in robot and body_name[g] in ("Body_Hip", ROOT_BODY)
        ]
        names = [model.geom(g).name for g in range(model.ngeom)]
        self.ladder_geoms = [g for g in range(model.ngeom) if names[g].startswith("ladder")]
        self.rung_geom = {
            i: model.geom(f"ladder_rung{i}").id for i in range(len(self.points.top_m))
        }

    def ankle_xz(self, spec: HoldSpec) -> np.ndarray:
        """Ankle centre (x, z) with the foot level on its hold."""
        if spec.kind == "ground":
            target, offset = np.array([spec.x_m, 0.0, 0.0]), self.ankle_from_site["sole"]
        else:
            target, offset = self.points.top_m[spec.rung], self.ankle_from_site["ball"]
        p = target + offset
        return np.array([p[0], p[2]])

    def _legs(self, hips: np.ndarray, ankle: np.ndarray, pitch: np.ndarray, side: str):
        """Two-link IK (knee forward) for arrays of hips (n, 2) and pitches (n,): joint angles
        (n, 3) as (HP, KP, AP) and a validity mask (reach and joint limits)."""
        v = ankle[None] - hips
        dist = np.linalg.norm(v, axis=1)
        a, b = self.thigh_m, self.shin_m
        ok = (dist < a + b - 1e-3) & (dist > abs(a - b) + 0.05)
        cos_in = np.clip((a**2 + dist**2 - b**2) / (2 * a * np.maximum(dist, 1e-9)), -1, 1)
        toward = np.arctan2(v[:, 0], -v[:, 1])  # hip -> ankle, from straight down, + forward
        thigh = toward + np.arccos(cos_in)
        knee = hips + a * np.stack([np.sin(thigh), -np.cos(thigh)], axis=1)
        shin = np.arctan2(knee[:, 0] - ankle[0], knee[:, 1] - ankle[1])  # ankle -> knee lean
        joints = np.stack([-thigh - pitch, thigh + shin, -shin], axis=1)
        for k, name in enumerate(("HP", "KP", "AP")):
            lo, hi = self.range[f"{side}{name}"]
            ok &= (joints[:, k] >= lo) & (joints[:, k] <= hi)
        return joints, ok

    def _qpos(
        self, pitch: float, roll: float, hip: np.ndarray, joints: Mapping[str, np.ndarray]
    ) -> np.ndarray:
        q = self.q_stand.copy()
        rot = _rot(pitch, roll)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rot.ravel())
        q[ROOT_QUAT] = quat
        off = rot @ self.hip_from_root
        q[0] = hip[0] - off[0]
        q[1] = self.root0[1] + self.hip_from_root[1] - off[1]  # the hip centre keeps its y
        q[2] = hip[1] - off[2]
        for side in "LR":
            q[self.qadr[f"{side}HR"]] = -roll
        for side, jnt in joints.items():
            for k, name in enumerate(("HP", "KP", "AP")):
                q[self.qadr[f"{side}{name}"]] = jnt[k]
        return q

    def clearance(
        self, q: np.ndarray, stance: Mapping[Limb, HoldSpec]
    ) -> tuple[float, tuple[str, str]]:
        """Smallest distance from the legs and the trunk to the ladder at ``q`` (a foot's own
        rung is its intended contact)."""
        m, d = self.model, self.data
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        fromto = np.zeros(6)
        best, pair = CLEARANCE_PROBE_M, ("", "")
        for side in "LR":
            spec = stance.get("left_foot" if side == "L" else "right_foot")
            own = (
                self.rung_geom.get(spec.rung) if spec is not None and spec.kind == "rung" else None
            )
            for g1 in self.leg_geoms[side] + (self.trunk_geoms if side == "L" else []):
                for g2 in self.ladder_geoms:
                    if g2 == own and g1 in self.foot_geoms[side]:
                        continue
                    dist = mujoco.mj_geomDistance(m, d, g1, g2, CLEARANCE_PROBE_M, fromto)
                    if dist < best:
                        best, pair = dist, (m.geom(g1).name, m.geom(g2).name)
        return float(best), pair

    def search(
        self,
        stance: Mapping[Limb, HoldSpec],
        grid: tuple[int, int, int] = GRID,
        refine_rounds: int = REFINE_ROUNDS,
    ) -> SagittalPose:
        """The pose of best clearance for ``stance`` (both feet held; hands on rungs): the
        best point of a (pitch, roll, hip x, hip z) grid, then ``refine_rounds`` rounds of a
        pattern search around it."""
        feet = {limb_side(limb): spec for limb, spec in stance.items() if limb.endswith("foot")}
        hands = {
            limb: spec
            for limb, spec in stance.items()
            if limb.endswith("hand") and spec.kind == "rung"
        }
        ankles = {side: self.ankle_xz(spec) for side, spec in feet.items()}
        lo = np.min(list(ankles.values()), axis=0)
        hi = np.max(list(ankles.values()), axis=0)
        span = self.thigh_m + self.shin_m
        pitch, roll, hx, hz = np.meshgrid(
            np.linspace(*PITCH_RANGE_RAD, grid[0]),
            np.asarray(ROLLS_RAD),
            np.linspace(hi[0] - span, lo[0] + 0.3, grid[1]),
            np.linspace(hi[1] + 0.05, lo[1] + span, grid[2]),
            indexing="ij",
        )
        pitch, roll = pitch.ravel(), roll.ravel()
        hips = np.stack([hx.ravel(), hz.ravel()], axis=1)
        ok = np.ones(len(pitch), dtype=bool)
        for side in "LR":
            lo_r, hi_r = self.range[f"{side}HR"]
            ok &= (-roll >= lo_r) & (-roll <= hi_r)
        for side, ankle in ankles.items():
            _, ok_side = self._legs(self._side_hips(hips, pitch, roll, side), ankle, pitch, side)
            ok &= ok_side
        ok &= self._reach_ok(hips, pitch, roll, hands)
        best: SagittalPose | None = None
        for i in np.flatnonzero(ok):
            pose = self._pose(stance, ankles, hands, pitch[i], roll[i], hips[i])
            if pose is not None and (best is None or pose.clearance_m > best.clearance_m):
                best = pose
        if best is None:
            return SagittalPose(-1.0, self.q_stand.copy(), 0.0, 0.0, (0.0, 0.0), ("", ""))
        # Pattern search around the best grid point (the grid is a few cm coarse).
        step = np.array([0.05, 0.05, 0.01, 0.01])
        for _ in range(refine_rounds):
            improved = False
            for k in range(4):
                for sign in (1.0, -1.0):
                    x = np.array([best.pitch_rad, best.roll_rad, *best.hip_xz_m])
                    x[k] += sign * step[k]
                    pose = self._pose(stance, ankles, hands, x[0:1], x[1:2], x[2:4][None])
                    if pose is not None and pose.clearance_m > best.clearance_m:
                        best, improved = pose, True
            if not improved:
                step = step / 2
        return best

    def _pose(self, stance, ankles, hands, pitch, roll, hips) -> SagittalPose | None:
        """The pose at one (pitch, roll, hip) if it meets the limits and the reach."""
        pitch, roll = np.atleast_1d(pitch), np.atleast_1d(roll)
        hips = np.atleast_2d(hips)
        ok = np.ones(1, dtype=bool)
        for side in "LR":
            lo_r, hi_r = self.range[f"{side}HR"]
            ok &= (-roll >= lo_r) & (-roll <= hi_r)
        joints = {}
        for side, ankle in ankles.items():
            joints[side], ok_side = self._legs(
                self._side_hips(hips, pitch, roll, side), ankle, pitch, side
            )
            ok &= ok_side
        ok &= self._reach_ok(hips, pitch, roll, hands)
        if not ok[0]:
            return None
        q = self._qpos(
            float(pitch[0]), float(roll[0]), hips[0], {s: j[0] for s, j in joints.items()}
        )
        clear, pair = self.clearance(q, stance)
        return SagittalPose(
            clear, q, float(pitch[0]), float(roll[0]), (float(hips[0, 0]), float(hips[0, 1])), pair
        )

    def _side_hips(self, hips, pitch, roll, side):
        """The side's hip: the pelvis pitched and rolled about the hip centre (x, z)."""
        a, b = self.roll_from_centre[side], self.pitch_from_roll[side]
        offset = _rotated(pitch, roll, a) + _rotated(pitch, np.zeros_like(roll), b)
        return hips + offset[:, [0, 2]]

    def _reach_ok(self, hips, pitch, roll, hands):
        """Each hand's push point within [REACH_MIN_M, REACH_MAX_M] of its shoulder."""
        ok = np.ones(len(pitch), dtype=bool)
        centre = np.stack([hips[:, 0], np.full(len(hips), self.centre_y), hips[:, 1]], axis=1)
        for limb, spec in hands.items():
            shoulder = centre + _rotated(pitch, roll, self.shoulder_from_centre[limb_side(limb)])
            target = self.points.top_m[spec.rung] + np.array([0.0, spec.y_m, 0.0])
            dist = np.linalg.norm(shoulder - target[None], axis=1)
            ok &= (dist <= REACH_MAX_M) & (dist >= REACH_MIN_M)
        return ok


def _rotated(pitch: np.ndarray, roll: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``_rot(pitch, roll) @ v`` for arrays of angles (n,): (n, 3)."""
    cp, sp, cr, sr = np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    y = v[1] * cr - v[2] * sr
    z = v[1] * sr + v[2] * cr
    return np.stack([cp * v[0] + sp * z, np.broadcast_to(y, cp.shape), -sp * v[0] + cp * z], axis=1)


def _rot(pitch: float, roll: float) -> np.ndarray:
    """Root rotation: pitch about world +y, then roll about the body's x."""
    cp, sp, cr, sr = np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return ry @ rx
