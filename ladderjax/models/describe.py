"""``ladderjax summary``: build, stack and describe the models of a hardware file x a ladder grid.

For every (hardware variant, ladder) of a hardware file and a ladder grid it builds the scene
with MjSpec, compiles it, stacks all scenes into one batched ``mjx.Model``, runs one batched
forward-kinematics call over the stack as a check that the batch is usable, and reports the
model facts, the variants' effective parameters and the timings. (A results table's summary
is :mod:`ladderjax.report.summary`.)
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import jax
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.models.grid import compile_grid
from ladderjax.config.grid import LadderGrid
from ladderjax.config.hardware import HardwareConfig
from ladderjax.robot.hubo import RobotBuild
from ladderjax.robot.names import (
    FINGER_ACTUATORS,
    HEAD_BODY,
    SHIN_GEOMS,
    SIDES,
    foot_site,
)


@dataclass(frozen=True)
class VariantRow:
    """Effective parameters of one variant's compiled robot."""

    name: str
    mass_kg: float
    hip_pitch_deg: tuple[float, float]
    knee_pitch_deg: tuple[float, float]
    ankle_pitch_deg: tuple[float, float]
    shin_front_x_m: float
    finger_torque_nm: float
    thumb_torque_nm: float


@dataclass(frozen=True)
class Summary:
    """What the default job reports."""

    n_ladders: int
    n_variants: int
    nq: int
    nv: int
    nu: int
    ngeom: int
    nsite: int
    head_top_ref_m: float
    variants: tuple[VariantRow, ...]
    batched_fields: tuple[str, ...]
    compile_s: float
    stack_s: float
    fk_compile_s: float
    fk_run_s: float
    max_rung_height_m: float


def _deg_range(model: mujoco.MjModel, joint: str) -> tuple[float, float]:
    lo, hi = model.joint(joint).range
    return (math.degrees(lo), math.degrees(hi))


def head_top_ref_m(model: mujoco.MjModel) -> float:
    """Top of the head's collision box above the soles in the CAD reference pose.

    The reference pose (every joint at its ``ref``: legs straight, arms down) is ``qpos0``; the
    root is lowered so the lowest sole corner is on z = 0.
    """
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    sole_z = min(data.site(foot_site(s, i)).xpos[2] for s in SIDES for i in range(4))
    head = model.body(HEAD_BODY).id
    tops = [
        data.geom_xpos[g][2] + (np.abs(data.geom_xmat[g].reshape(3, 3)) @ model.geom_size[g])[2]
        for g in range(model.ngeom)
        if model.geom_bodyid[g] == head
    ]
    return float(max(tops) - sole_z)


def _variant_row(name: str, model: mujoco.MjModel) -> VariantRow:
    shin_front = max(model.geom(g).pos[0] + model.geom(g).size[0] for g in SHIN_GEOMS)
    fingers = [float(model.actuator(a).forcerange[1]) for a in FINGER_ACTUATORS["R"]]
    return VariantRow(
        name=name,
        mass_kg=float(model.body_subtreemass[model.body("Body_Torso").id]),
        hip_pitch_deg=_deg_range(model, "RHP"),
        knee_pitch_deg=_deg_range(model, "RKP"),
        ankle_pitch_deg=_deg_range(model, "RAP"),
        shin_front_x_m=float(shin_front),
        finger_torque_nm=fingers[0],
        thumb_torque_nm=fingers[-1],
    )


def run_summary(
    grid: LadderGrid,
    hardware: HardwareConfig,
    build: RobotBuild | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Summary:
    """Build and stack every scene of ``grid`` x ``hardware`` and describe them.

    Args:
        grid: The ladders.
        hardware: The hardware variants.
        build: Robot build options.
        progress: Called as ``progress(done, total)`` while scenes compile.

    Returns:
        The summary.
    """
    ladders = grid.ladders()
    gm = compile_grid(ladders, hardware.variants, build, progress)
    n_l = len(ladders)
    first = gm.models[0]
    rows = tuple(_variant_row(v.name, gm.models[i * n_l]) for i, v in enumerate(hardware.variants))
    fk = jax.jit(
        jax.vmap(
            lambda m: mjx.kinematics(m, mjx.make_data(m)).site_xpos, in_axes=(gm.stacked.in_axes,)
        )
    )
    t0 = time.perf_counter()
    compiled = fk.lower(gm.stacked.model).compile()
    t1 = time.perf_counter()
    site_xpos = np.asarray(jax.block_until_ready(compiled(gm.stacked.model)))
    t2 = time.perf_counter()
    tops = [first.site(f"ladder_rung{i}_top").id for i in range(ladders[0].n_rungs)]
    return Summary(
        n_ladders=n_l,
        n_variants=len(hardware.variants),
        nq=first.nq,
        nv=first.nv,
        nu=first.nu,
        ngeom=first.ngeom,
        nsite=first.nsite,
        head_top_ref_m=head_top_ref_m(first),
        variants=rows,
        batched_fields=tuple(
            jax.tree_util.keystr(p)
            for p, a in jax.tree_util.tree_leaves_with_path(gm.stacked.in_axes)
            if a == 0
        ),
        compile_s=gm.compile_s,
        stack_s=gm.stack_s,
        fk_compile_s=t1 - t0,
        fk_run_s=t2 - t1,
        max_rung_height_m=float(site_xpos[:, tops, 2].max()),
    )


def format_summary(s: Summary) -> str:
    """A one-screen text rendering of :class:`Summary`."""
    lines = [
        f"ladders: {s.n_ladders}   variants: {s.n_variants}   scenes: {s.n_ladders * s.n_variants}",
        f"scene model: nq={s.nq} nv={s.nv} nu={s.nu} ngeom={s.ngeom} nsite={s.nsite}",
        f"robot head top (reference pose): {s.head_top_ref_m:.3f} m",
        "",
        f"{'variant':<26}{'mass kg':>8}{'hip pitch deg':>16}{'knee deg':>14}{'ankle deg':>14}"
        f"{'shin x m':>10}{'fing Nm':>9}{'thumb':>7}",
    ]
    for r in s.variants:
        lines.append(
            f"{r.name:<26}{r.mass_kg:>8.2f}"
            f"{r.hip_pitch_deg[0]:>8.1f}{r.hip_pitch_deg[1]:>8.1f}"
            f"{r.knee_pitch_deg[0]:>7.1f}{r.knee_pitch_deg[1]:>7.1f}"
            f"{r.ankle_pitch_deg[0]:>7.1f}{r.ankle_pitch_deg[1]:>7.1f}"
            f"{r.shin_front_x_m:>10.4f}{r.finger_torque_nm:>9.2f}{r.thumb_torque_nm:>7.2f}"
        )
    lines += [
        "",
        f"batched model fields: {', '.join(f.lstrip('.') for f in s.batched_fields)}",
        f"highest rung top over the batch (batched MJX kinematics): {s.max_rung_height_m:.3f} m",
        f"build+compile {s.compile_s:.1f} s   stack {s.stack_s:.1f} s   "
        f"batched FK: compile {s.fk_compile_s:.1f} s, run {s.fk_run_s * 1e3:.1f} ms",
    ]
    return "\n".join(lines)
