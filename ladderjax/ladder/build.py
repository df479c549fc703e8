"""Add a ladder to a :class:`mujoco.MjSpec`.

The ladder is one static body (no joint, welded to the world) whose frame is the world frame, so
every geom and site position below is a world position from :mod:`ladderjax.ladder.geometry`.

Structure depends only on ``n_rungs`` and ``rung.shape``: the body, geoms and sites are always
the same list in the same order, and every other field of :class:`LadderSpec` only changes
``geom_pos``, ``geom_size``, ``geom_quat``, ``site_pos`` and friction. Many ladders of one rung
count and shape therefore compile to models that stack into one batched ``mjx.Model``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from ladderjax.errors import ModelError, SpecError, field_error
from ladderjax.ladder.geometry import ladder_geometry
from ladderjax.ladder.spec import LadderSpec

# Collision bits: ladder geoms have contype = conaffinity = 1, so they collide with every robot
# geom that has bit 0 set in its contype or conaffinity (MuJoCo's default for both is 1). The
# ladder never collides with the floor or itself: MuJoCo skips pairs of static bodies.
LADDER_CONTYPE = 1
LADDER_CONAFFINITY = 1
# Geom group of the ladder (robot visuals/collisions can use other groups to toggle them).
LADDER_GROUP = 1
RUNG_RGBA = (0.76, 0.57, 0.36, 1.0)  # light wood
STRINGER_RGBA = (0.55, 0.38, 0.22, 1.0)  # darker wood
SITE_RGBA = (0.9, 0.1, 0.1, 0.5)
SITE_RADIUS_M = 0.006
FLOOR_HALF_SIZE_M = 5.0
# Torsional and rolling friction, MuJoCo's defaults; the sliding one comes from the spec.
TORSIONAL_FRICTION = 0.005
ROLLING_FRICTION = 0.0001

# A capsule's axis is its local z; rotating -90 deg about x lays it along world y.
_QUAT_Z_TO_Y = np.array([math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0])


class RungSites(NamedTuple):
    """Site names of every rung, lowest rung first.

    Attributes:
        center: ``f"{prefix}_rung{i}"``: the axis centre; site frame = world frame, i.e.
            x = world x (away from the climber), y = rung axis (world y), z = world z.
        top: ``f"{prefix}_rung{i}_top"``: top of the rung (hand pushes down, foot stands).
        front: ``f"{prefix}_rung{i}_front"``: climber side (-x).
        back: ``f"{prefix}_rung{i}_back"``: far side (+x), where fingers pull back.
    """

    center: tuple[str, ...]
    top: tuple[str, ...]
    front: tuple[str, ...]
    back: tuple[str, ...]


class LadderNames(NamedTuple):
    """Names of the elements :func:`add_ladder` created.

    Attributes:
        body: The ladder's static body.
        rung_geoms: ``f"{prefix}_rung{i}"`` for each rung, lowest first.
        stringer_geoms: ``(f"{prefix}_stringer_left", f"{prefix}_stringer_right")``; left = +y.
        rung_sites: The rung sites.
    """

    body: str
    rung_geoms: tuple[str, ...]
    stringer_geoms: tuple[str, str]
    rung_sites: RungSites


def ladder_names(n_rungs: int, prefix: str = "ladder") -> LadderNames:
    """Names :func:`add_ladder` gives, without building anything.

    Args:
        n_rungs: Number of rungs.
        prefix: Name prefix.

    Returns:
        The names.
    """
    rungs = tuple(f"{prefix}_rung{i}" for i in range(n_rungs))
    return LadderNames(
        body=prefix,
        rung_geoms=rungs,
        stringer_geoms=(f"{prefix}_stringer_left", f"{prefix}_stringer_right"),
        rung_sites=RungSites(
            center=rungs,
            top=tuple(f"{r}_top" for r in rungs),
            front=tuple(f"{r}_front" for r in rungs),
            back=tuple(f"{r}_back" for r in rungs),
        ),
    )


def _friction(ladder: LadderSpec) -> list[float]:
    return [float(ladder.friction), TORSIONAL_FRICTION, ROLLING_FRICTION]


def add_ladder(spec: mujoco.MjSpec, ladder: LadderSpec, prefix: str = "ladder") -> LadderNames:
    """Add ``ladder`` to ``spec.worldbody`` as one static body named ``prefix``.

    Circular rungs are capsules (MJX has no cylinder-box collision) whose cylindrical part ends
    on the stringers' centre planes; rectangular rungs are boxes with level faces; stringers are
    boxes along the stringer axis. All geoms get the ladder's friction, ``contype = conaffinity
    = 1`` (they collide with robot geoms of default collision bits) and geom group 1. Each rung
    gets four sites with world-aligned frames, see :class:`RungSites`.

    Args:
        spec: The spec to edit in place.
        ladder: The ladder.
        prefix: Name of the body and prefix of every geom and site name.

    Returns:
        The names of the created body, geoms and sites.

    Raises:
        SpecError: ``ladder`` is not a LadderSpec or ``prefix`` is not a non-empty string.
        ModelError: ``spec`` already has a body named ``prefix``.
    """
    if not isinstance(ladder, LadderSpec):
        raise field_error(SpecError, "ladder", ladder, "a LadderSpec")
    if not isinstance(prefix, str) or not prefix:
        raise field_error(SpecError, "prefix", prefix, "a non-empty string")
    if spec.body(prefix) is not None:
        raise ModelError(f"prefix = {prefix!r} is not allowed; the spec already has that body")

    geo = ladder_geometry(ladder)
    names = ladder_names(ladder.n_rungs, prefix)
    friction = _friction(ladder)
    body = spec.worldbody.add_body(name=names.body)

    def add_geom(name: str, **kwargs) -> None:
        body.add_geom(
            name=name,
            friction=friction,
            contype=LADDER_CONTYPE,
            conaffinity=LADDER_CONAFFINITY,
            group=LADDER_GROUP,
            **kwargs,
        )

    half_len = geo.rung_half_length_m
    for i, center in enumerate(geo.rungs.center_m):
        if ladder.rung.shape == "circular":
            add_geom(
                names.rung_geoms[i],
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[ladder.rung.diameter_m / 2, half_len, 0.0],
                pos=center,
                quat=_QUAT_Z_TO_Y,
                rgba=RUNG_RGBA,
            )
        else:
            add_geom(
                names.rung_geoms[i],
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[ladder.rung.half_depth_m, half_len, ladder.rung.half_height_m],
                pos=center,
                rgba=RUNG_RGBA,
            )
    st = geo.stringers
    for name, center in zip(names.stringer_geoms, st.center_m, strict=True):
        add_geom(
            name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=st.half_size_m,
            pos=center,
            quat=st.quat_world_stringer,
            rgba=STRINGER_RGBA,
        )

    sites = names.rung_sites
    points = geo.rungs
    for group_names, group_points in (
        (sites.center, points.center_m),
        (sites.top, points.top_m),
        (sites.front, points.front_m),
        (sites.back, points.back_m),
    ):
        for name, pos in zip(group_names, group_points, strict=True):
            body.add_site(name=name, pos=pos, size=[SITE_RADIUS_M, 0, 0], rgba=SITE_RGBA)
    return names


def ladder_spec(ladder: LadderSpec, prefix: str = "ladder") -> mujoco.MjSpec:
    """A standalone spec of the ladder on a floor, for viewing and tests.

    Args:
        ladder: The ladder.
        prefix: Passed to :func:`add_ladder`.

    Returns:
        A new spec holding a light, a floor plane named ``"floor"`` (with the ladder's friction
        and the ladder's collision bits) and the ladder.
    """
    spec = mujoco.MjSpec()
    # One model name for every ladder: mjx.Model keeps the names as static (hashed) data, so a
    # name per ladder would give batches of ladders different tree structures.
    spec.modelname = "ladder"
    spec.worldbody.add_light(name="light", pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0])
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[FLOOR_HALF_SIZE_M, FLOOR_HALF_SIZE_M, 0.05],
        friction=_friction(ladder),
        contype=LADDER_CONTYPE,
        conaffinity=LADDER_CONAFFINITY,
        rgba=[0.5, 0.5, 0.5, 1.0],
    )
    add_ladder(spec, ladder, prefix)
    return spec
