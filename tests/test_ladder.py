"""Tests of ladderjax.ladder: geometry, the MuJoCo model, the mesh and input validation.

Expected values are computed here independently from the spec's definitions (rung ``i`` at
height ``h0 + i * spacing * sin(incline)`` on the line through the foot along the incline).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import jax
import mujoco
import numpy as np
import pytest
import trimesh
from mujoco import mjx

from ladderjax.errors import LadderjaxError, ModelError, SpecError
from ladderjax.ladder import (
    LadderSpec,
    RungSection,
    StringerSection,
    add_ladder,
    export_ladder_mesh,
    ladder_geometry,
    ladder_mesh,
    ladder_names,
    ladder_spec,
)

CIRC = LadderSpec()
RECT = LadderSpec(
    incline_deg=60.0,
    rung_spacing_m=0.30,
    n_rungs=5,
    stringer_width_m=0.45,
    rung=RungSection(shape="rectangular", width_m=0.08, height_m=0.035),
    stringer=StringerSection(width_m=0.04, depth_m=0.10),
    first_rung_height_m=0.2,
    foot_distance_m=0.5,
    friction=0.7,
    extra_length_m=0.4,
)
VERTICAL = LadderSpec(incline_deg=90.0, rung_spacing_m=0.2, n_rungs=4, foot_distance_m=0.3)
LADDERS = [CIRC, RECT, VERTICAL]
IDS = ["circular75", "rect60", "vertical"]


def _expected_centers(ladder: LadderSpec) -> np.ndarray:
    a = math.radians(ladder.incline_deg)
    h0 = ladder.first_rung_height_m
    if h0 is None:
        h0 = ladder.rung_spacing_m * math.sin(a)
    out = []
    for i in range(ladder.n_rungs):
        z = h0 + i * ladder.rung_spacing_m * math.sin(a)
        out.append([ladder.foot_distance_m + z / math.tan(a), 0.0, z])
    return np.array(out)


def _compile(ladder: LadderSpec) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = ladder_spec(ladder).compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


@pytest.mark.parametrize("ladder", LADDERS, ids=IDS)
def test_geometry_matches_independent_values(ladder: LadderSpec) -> None:
    geo = ladder_geometry(ladder)
    a = math.radians(ladder.incline_deg)
    centers = _expected_centers(ladder)
    np.testing.assert_allclose(geo.rungs.center_m, centers, atol=1e-12)
    r = ladder.rung.diameter_m / 2
    hz = r if ladder.rung.shape == "circular" else ladder.rung.height_m / 2
    hx = r if ladder.rung.shape == "circular" else ladder.rung.width_m / 2
    np.testing.assert_allclose(geo.rungs.top_m[:, 2], centers[:, 2] + hz, atol=1e-12)
    np.testing.assert_allclose(geo.rungs.front_m[:, 0], centers[:, 0] - hx, atol=1e-12)
    np.testing.assert_allclose(geo.rungs.back_m[:, 0], centers[:, 0] + hx, atol=1e-12)
    np.testing.assert_allclose(geo.u, [math.cos(a), 0.0, math.sin(a)], atol=1e-12)
    # The stringer runs from the foot to extra_length_m past the top rung along u.
    top_s = centers[-1, 2] / math.sin(a)
    assert geo.stringers.length_m == pytest.approx(top_s + ladder.extra_length_m, abs=1e-12)
    y = ladder.stringer_width_m / 2 + ladder.stringer.width_m / 2
    np.testing.assert_allclose(geo.stringers.y_m, [y, -y], atol=1e-12)
    assert geo.rung_half_length_m == pytest.approx(y, abs=1e-12)
    bottom = geo.stringers.center_m - geo.stringers.length_m / 2 * geo.u
    np.testing.assert_allclose(
        bottom, [[ladder.foot_distance_m, y, 0], [ladder.foot_distance_m, -y, 0]], atol=1e-12
    )


def test_default_ladder_fixed_numbers() -> None:
    geo = ladder_geometry(CIRC)
    # 75 deg, 0.25 m spacing: rung 0 at 0.25 sin75 = 0.241481 m, 3 rungs up at 4x that.
    assert geo.rungs.center_m[0, 2] == pytest.approx(0.2414815, abs=1e-6)
    assert geo.rungs.center_m[3, 2] == pytest.approx(0.9659258, abs=1e-6)
    assert geo.rungs.center_m[0, 0] == pytest.approx(0.35 + 0.0647048, abs=1e-6)
    assert geo.rungs.top_m[0, 2] == pytest.approx(0.2614815, abs=1e-6)
    assert geo.stringers.length_m == pytest.approx(8 * 0.25 + 0.3, abs=1e-9)


@pytest.mark.parametrize("ladder", LADDERS, ids=IDS)
def test_model_geoms_and_sites_match_geometry(ladder: LadderSpec) -> None:
    model, data = _compile(ladder)
    geo = ladder_geometry(ladder)
    names = ladder_names(ladder.n_rungs)
    centers = _expected_centers(ladder)
    r = ladder.rung.diameter_m / 2
    hz = r if ladder.rung.shape == "circular" else ladder.rung.height_m / 2
    assert model.nbody == 2 and model.njnt == 0
    for i, gname in enumerate(names.rung_geoms):
        g = model.geom(gname)
        np.testing.assert_allclose(data.geom_xpos[g.id], centers[i], atol=1e-9)
        # The rung axis is world y whatever the shape (capsule axis = local z).
        axis = data.geom_xmat[g.id].reshape(3, 3)[:, 2 if ladder.rung.shape == "circular" else 1]
        np.testing.assert_allclose(np.abs(axis), [0, 1, 0], atol=1e-9)
        np.testing.assert_allclose(g.friction, [ladder.friction, 0.005, 0.0001])
        assert (g.contype[0], g.conaffinity[0], g.group[0]) == (1, 1, 1)
        site = data.site(names.rung_sites.center[i])
        np.testing.assert_allclose(site.xpos, centers[i], atol=1e-9)
        np.testing.assert_allclose(site.xmat.reshape(3, 3), np.eye(3), atol=1e-12)
        top = data.site(names.rung_sites.top[i]).xpos
        np.testing.assert_allclose(top, centers[i] + [0, 0, hz], atol=1e-9)
        np.testing.assert_allclose(top, geo.rungs.top_m[i], atol=1e-9)
        np.testing.assert_allclose(data.site(names.rung_sites.front[i]).xpos, geo.rungs.front_m[i])
        np.testing.assert_allclose(data.site(names.rung_sites.back[i]).xpos, geo.rungs.back_m[i])
    for k, sname in enumerate(names.stringer_geoms):
        g = model.geom(sname)
        assert g.type[0] == mujoco.mjtGeom.mjGEOM_BOX
        np.testing.assert_allclose(data.geom_xpos[g.id], geo.stringers.center_m[k], atol=1e-9)
        np.testing.assert_allclose(data.geom_xmat[g.id].reshape(3, 3)[:, 2], geo.u, atol=1e-9)
        assert g.size[2] == pytest.approx(geo.stringers.length_m / 2)
    assert data.geom_xpos[model.geom("ladder_stringer_left").id][1] > 0
    floor = model.geom("floor")
    np.testing.assert_allclose(floor.friction, [ladder.friction, 0.005, 0.0001])


def test_site_xpos_equals_geometry_for_all_sites() -> None:
    model, data = _compile(RECT)
    geo = ladder_geometry(RECT)
    names = ladder_names(RECT.n_rungs)
    for group, points in zip(names.rung_sites, geo.rungs, strict=True):
        got = np.array([data.site(n).xpos for n in group])
        np.testing.assert_allclose(got, points, atol=1e-12)
    assert model.nsite == 4 * RECT.n_rungs


@pytest.mark.parametrize("ladder", LADDERS, ids=IDS)
def test_rung_ends_are_buried_in_stringers(ladder: LadderSpec) -> None:
    model, data = _compile(ladder)
    names = ladder_names(ladder.n_rungs)
    boxes = []
    for sname in names.stringer_geoms:
        g = model.geom(sname)
        boxes.append((data.geom_xpos[g.id], data.geom_xmat[g.id].reshape(3, 3), g.size))
    for gname in names.rung_geoms:
        g = model.geom(gname)
        half = g.size[1]
        for sign, (pos, rot, size) in zip((1.0, -1.0), boxes, strict=True):
            end = data.geom_xpos[g.id] + sign * np.array([0.0, half, 0.0])
            local = rot.T @ (end - pos)
            assert np.all(np.abs(local) <= size + 1e-12), (gname, local, size)
        # The full cross-section reaches the stringers' inner faces.
        assert half >= ladder.stringer_width_m / 2


@pytest.mark.parametrize("ladder", [CIRC, RECT], ids=["circular", "rectangular"])
def test_dropped_ball_rests_on_rung(ladder: LadderSpec) -> None:
    spec = ladder_spec(ladder)
    ball_r = 0.025
    geo = ladder_geometry(ladder)
    top = geo.rungs.top_m[2]
    body = spec.worldbody.add_body(name="ball", pos=top + np.array([0, 0.05, ball_r + 0.05]))
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[ball_r, 0, 0], mass=0.2)
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    pos = data.body("ball").xpos
    assert pos[2] == pytest.approx(top[2] + ball_r, abs=3e-3)
    assert abs(pos[0] - top[0]) < 2e-3
    assert np.linalg.norm(data.qvel) < 1e-2
    # Without the ladder it would have fallen to the floor.
    assert pos[2] > 0.1


@pytest.mark.parametrize(
    ("ladder", "dx", "dz"),
    [(CIRC, 0.0, 0.05), (CIRC, 0.03, 0.04), (RECT, 0.01, 0.06), (RECT, 0.07, 0.05)],
    ids=["circ-above", "circ-oblique", "rect-above", "rect-edge"],
)
def test_geom_distance_matches_analytic(ladder: LadderSpec, dx: float, dz: float) -> None:
    spec = ladder_spec(ladder)
    cap_r, cap_half = 0.015, 0.1
    center = ladder_geometry(ladder).rungs.center_m[1]
    # A vertical capsule whose lower segment end is (dx, 0, dz) from the rung axis centre.
    probe = spec.worldbody.add_body(name="probe", pos=center + np.array([dx, 0.0, dz + cap_half]))
    probe.add_freejoint()
    probe.add_geom(name="probe", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[cap_r, cap_half, 0])
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    if ladder.rung.shape == "circular":
        expected = math.hypot(dx, dz) - ladder.rung.diameter_m / 2 - cap_r
    else:
        ex = max(abs(dx) - ladder.rung.width_m / 2, 0.0)
        ez = dz - ladder.rung.height_m / 2
        expected = math.hypot(ex, ez) - cap_r
    got = mujoco.mj_geomDistance(
        model, data, model.geom("ladder_rung1").id, model.geom("probe").id, 1.0, None
    )
    assert expected > 0.005
    assert got == pytest.approx(expected, abs=2e-4)


def _with_free_ball(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    body = spec.worldbody.add_body(name="ball", pos=[0.0, 0.0, 0.5])
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0, 0])
    return spec


def test_same_rung_count_gives_same_structure_and_mjx_accepts() -> None:
    ladders = [
        LadderSpec(n_rungs=6),
        LadderSpec(incline_deg=85, rung_spacing_m=0.3, n_rungs=6, stringer_width_m=0.4),
        LadderSpec(
            incline_deg=50,
            rung_spacing_m=0.2,
            n_rungs=6,
            rung=RungSection(diameter_m=0.03),
            stringer=StringerSection(width_m=0.05, depth_m=0.06),
            friction=1.0,
        ),
    ]
    models = [ladder_spec(ld).compile() for ld in ladders]
    ref = models[0]
    for m in models[1:]:
        assert (m.nbody, m.ngeom, m.nsite, m.njnt) == (ref.nbody, ref.ngeom, ref.nsite, ref.njnt)
        np.testing.assert_array_equal(m.geom_type, ref.geom_type)
        np.testing.assert_array_equal(m.geom_bodyid, ref.geom_bodyid)
        np.testing.assert_array_equal(m.site_bodyid, ref.site_bodyid)
        assert [m.geom(i).name for i in range(m.ngeom)] == [
            ref.geom(i).name for i in range(ref.ngeom)
        ]
        assert not np.allclose(m.geom_pos, ref.geom_pos)
        assert not np.allclose(m.site_pos, ref.site_pos)
    # MJX needs a degree of freedom to run kinematics: add a free ball, as a robot would be.
    models = [_with_free_ball(ladder_spec(ld)).compile() for ld in ladders]
    mx = [mjx.put_model(m) for m in models]
    # mjx keeps a numpy copy of geom_rbound as static data (used only for height fields, of
    # which the ladder has none); a stacker takes it from the reference. Nothing else differs.
    impls: list[Any] = [x._impl for x in mx]  # ModelJAX (pyright sees a Warp/JAX union)
    assert not np.array_equal(impls[1].geom_rbound_hfield, impls[0].geom_rbound_hfield)
    rbound = impls[0].geom_rbound_hfield
    mx = [
        x.replace(_impl=i.replace(geom_rbound_hfield=rbound))
        for x, i in zip(mx, impls, strict=True)
    ]
    assert all(jax.tree.structure(x) == jax.tree.structure(mx[0]) for x in mx)
    shapes = [[np.shape(leaf) for leaf in jax.tree.leaves(x)] for x in mx]
    assert all(s == shapes[0] for s in shapes)
    stacked = jax.tree.map(lambda *xs: jax.numpy.stack(xs), *mx)
    assert stacked.geom_pos.shape == (3, ref.ngeom + 1, 3)
    # One batched MJX kinematics call puts every ladder's sites where its geometry says.
    data = mjx.make_data(mx[0])
    site_xpos = jax.jit(jax.vmap(lambda m: mjx.kinematics(m, data).site_xpos))(stacked)
    for k, ladder in enumerate(ladders):
        top = [site_xpos[k, models[k].site(n).id] for n in ladder_names(6).rung_sites.top]
        np.testing.assert_allclose(top, ladder_geometry(ladder).rungs.top_m, atol=1e-5)


def test_rectangular_and_circular_differ_only_in_rung_type() -> None:
    circ = ladder_spec(LadderSpec(n_rungs=3)).compile()
    rect = ladder_spec(LadderSpec(n_rungs=3, rung=RungSection(shape="rectangular"))).compile()
    assert circ.ngeom == rect.ngeom
    rungs = [circ.geom(f"ladder_rung{i}").id for i in range(3)]
    assert circ.geom_type[rungs].tolist() == [int(mujoco.mjtGeom.mjGEOM_CAPSULE)] * 3
    assert rect.geom_type[rungs].tolist() == [int(mujoco.mjtGeom.mjGEOM_BOX)] * 3


def _model_bounds(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """World AABB of all ladder geoms, from MuJoCo's poses and sizes."""
    points = []
    body = model.body("ladder").id
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body:
            continue
        pos, rot, size = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            for corner in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T:
                points.append(pos + rot @ (corner * size))
        else:  # capsule: segment ends grown by the radius in every direction
            for sign in (-1, 1):
                end = pos + sign * size[1] * rot[:, 2]
                points += [end + size[0] * np.eye(3)[k] * s for k in range(3) for s in (-1, 1)]
    pts = np.array(points)
    return np.stack([pts.min(axis=0), pts.max(axis=0)])


@pytest.mark.parametrize("ladder", LADDERS, ids=IDS)
def test_mesh_bounds_match_model(ladder: LadderSpec) -> None:
    model, data = _compile(ladder)
    expected = _model_bounds(model, data)
    mesh = ladder_mesh(ladder)
    got = np.array(mesh.bounds)
    # x and z agree to tessellation; in y the capsule caps poke out of the stringers by
    # max(0, r - stringer_width/2) while the mesh's cylinders end inside them.
    np.testing.assert_allclose(got[:, [0, 2]], expected[:, [0, 2]], atol=1e-3)
    cap_out = 0.0
    if ladder.rung.shape == "circular":
        cap_out = max(0.0, ladder.rung.diameter_m / 2 - ladder.stringer.width_m / 2)
    np.testing.assert_allclose(got[:, 1], expected[:, 1] + [cap_out, -cap_out], atol=1e-9)
    outer = ladder.stringer_width_m / 2 + ladder.stringer.width_m
    np.testing.assert_allclose(got[:, 1], [-outer, outer], atol=1e-9)
    parts = mesh.split(only_watertight=False)
    assert len(parts) == ladder.n_rungs + 2
    assert all(p.is_watertight for p in parts)


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".STL"])
def test_mesh_export_round_trips(tmp_path: Path, suffix: str) -> None:
    mesh = ladder_mesh(RECT)
    path = export_ladder_mesh(RECT, tmp_path / f"ladder{suffix}")
    loaded = trimesh.load(path, force="mesh")
    assert isinstance(loaded, trimesh.Trimesh)
    np.testing.assert_allclose(loaded.bounds, mesh.bounds, atol=1e-5)
    assert loaded.area == pytest.approx(mesh.area, rel=1e-5)
    assert len(loaded.faces) == len(mesh.faces)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: LadderSpec(rung_spacing_m=-0.1), "rung_spacing_m"),
        (lambda: LadderSpec(incline_deg=120), "incline_deg"),
        (lambda: LadderSpec(rung_spacing_m=0.03), "rung_spacing_m"),
        (lambda: LadderSpec(n_rungs=0), "n_rungs"),
        (lambda: RungSection(shape="oval"), "rung.shape"),  # type: ignore[arg-type]
        (lambda: StringerSection(width_m=0.0), "stringer.width_m"),
    ],
    ids=["negative-spacing", "incline-120", "overlapping", "no-rungs", "shape", "stringer"],
)
def test_bad_specs_raise_naming_the_field(make, field: str) -> None:
    with pytest.raises(LadderjaxError) as err:
        make()
    assert isinstance(err.value, SpecError)
    msg = str(err.value)
    assert msg.startswith(f"{field} = ") and "\n" not in msg


def test_overlapping_rungs_message_says_overlap() -> None:
    with pytest.raises(SpecError, match="overlap"):
        LadderSpec(rung_spacing_m=0.03, rung=RungSection(diameter_m=0.04))


def test_bad_mesh_suffix_raises(tmp_path: Path) -> None:
    path = tmp_path / "ladder.ply"
    with pytest.raises(SpecError, match=r"^path suffix = '\.ply' is not allowed") as err:
        export_ladder_mesh(CIRC, path)
    assert isinstance(err.value, LadderjaxError)
    assert not path.exists()


def test_add_ladder_rejects_duplicate_prefix_and_supports_two_ladders() -> None:
    spec = ladder_spec(CIRC)
    with pytest.raises(ModelError, match="prefix"):
        add_ladder(spec, CIRC)
    names = add_ladder(spec, RECT, prefix="other")
    model = spec.compile()
    assert model.nbody == 3
    assert model.geom(names.rung_geoms[0]).type[0] == mujoco.mjtGeom.mjGEOM_BOX
    with pytest.raises(SpecError, match=r"^ladder = "):
        add_ladder(spec, "not a ladder", prefix="x")  # type: ignore[arg-type]
