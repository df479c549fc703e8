"""Ladder geometry: pure numpy functions of a :class:`LadderSpec` (no MuJoCo here).

All points are in the world frame of :mod:`ladderjax.ladder.spec`: the robot starts at the
origin facing +x, the ladder's foot is at ``(foot_distance_m, 0, 0)`` and the stringers' centre
line rises from it along ``u = (cos(incline), 0, sin(incline))``. Each rung's axis is parallel
to world y and crosses the stringers' centre line (the middle of the stringers' depth).

The stringer frame used for boxes and quaternions is ``x = n = y_world x u`` (the ladder plane's
normal, pointing away from the climber and down), ``y = world y``, ``z = u``; for a vertical
ladder it is the world frame.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ladderjax.ladder.spec import LadderSpec


class RungPoints(NamedTuple):
    """Where each rung can be touched, world frame, metres.

    Attributes:
        center_m: ``(n_rungs, 3)`` centre of each rung's axis (on the stringers' centre line).
        top_m: ``(n_rungs, 3)`` top of each rung, ``center + half_height * z``: where a hand
            pushes down or a foot stands.
        front_m: ``(n_rungs, 3)`` climber side, ``center - half_depth * x``.
        back_m: ``(n_rungs, 3)`` far side, ``center + half_depth * x``: where fingers pull back.
    """

    center_m: np.ndarray
    top_m: np.ndarray
    front_m: np.ndarray
    back_m: np.ndarray


class StringerGeometry(NamedTuple):
    """The two stringers (side rails) as boxes along ``u``.

    Attributes:
        center_m: ``(2, 3)`` box centres, left (+y) first.
        y_m: ``(2,)`` the stringers' centre-plane y, ``±(stringer_width_m/2 + width_m/2)``.
        length_m: Length along ``u``, from the ground to ``extra_length_m`` above the top rung.
        half_size_m: ``(3,)`` box half sizes in the stringer frame ``(n, y, u)``.
        quat_world_stringer: ``(4,)`` (w, x, y, z) rotation from the stringer frame to world.
    """

    center_m: np.ndarray
    y_m: np.ndarray
    length_m: float
    half_size_m: np.ndarray
    quat_world_stringer: np.ndarray


class LadderGeometry(NamedTuple):
    """Everything :func:`ladder_geometry` computes.

    Attributes:
        u: ``(3,)`` unit vector along the stringers, upwards.
        rungs: Rung points, see :class:`RungPoints`.
        rung_half_length_m: Half length of each rung along y (ends at the stringers' centres).
        stringers: See :class:`StringerGeometry`.
    """

    u: np.ndarray
    rungs: RungPoints
    rung_half_length_m: float
    stringers: StringerGeometry


def stringer_axis(ladder: LadderSpec) -> np.ndarray:
    """Unit vector along the stringers, pointing up and away from the climber.

    Args:
        ladder: The ladder.

    Returns:
        ``(3,)`` array ``(cos(incline), 0, sin(incline))``.
    """
    a = ladder.incline_rad
    return np.array([math.cos(a), 0.0, math.sin(a)])


def rung_heights_m(ladder: LadderSpec) -> np.ndarray:
    """Height of each rung's axis above the ground.

    Args:
        ladder: The ladder.

    Returns:
        ``(n_rungs,)`` array ``first_rung_height + i * rung_spacing * sin(incline)``.
    """
    i = np.arange(ladder.n_rungs, dtype=float)
    return ladder.first_rung_height_resolved_m + i * ladder.rung_spacing_m * ladder.sin_incline


def rung_centers_m(ladder: LadderSpec) -> np.ndarray:
    """Centre of each rung's axis, on the stringers' centre line.

    Args:
        ladder: The ladder.

    Returns:
        ``(n_rungs, 3)`` world positions, lowest rung first.
    """
    s_m = rung_heights_m(ladder) / ladder.sin_incline  # distance from the foot along u
    foot = np.array([ladder.foot_distance_m, 0.0, 0.0])
    return foot + s_m[:, None] * stringer_axis(ladder)


def rung_points(ladder: LadderSpec) -> RungPoints:
    """Centre, top, front and back point of every rung.

    Args:
        ladder: The ladder.

    Returns:
        The rung points (world frame).
    """
    center = rung_centers_m(ladder)
    dz = np.array([0.0, 0.0, ladder.rung.half_height_m])
    dx = np.array([ladder.rung.half_depth_m, 0.0, 0.0])
    return RungPoints(center_m=center, top_m=center + dz, front_m=center - dx, back_m=center + dx)


def rung_half_length_m(ladder: LadderSpec) -> float:
    """Half length of a rung along y: its ends lie on the stringers' centre planes.

    For a capsule this is the half length of the cylindrical part; the caps then reach
    ``max(0, diameter/2 - stringer.width_m/2)`` beyond the stringers' outer faces.

    Args:
        ladder: The ladder.

    Returns:
        ``stringer_width_m / 2 + stringer.width_m / 2``.
    """
    return ladder.stringer_width_m / 2 + ladder.stringer.width_m / 2


def stringer_length_m(ladder: LadderSpec) -> float:
    """Stringer length along ``u``: from the ground to ``extra_length_m`` above the top rung.

    Args:
        ladder: The ladder.

    Returns:
        Length in metres.
    """
    top_s_m = float(rung_heights_m(ladder)[-1]) / ladder.sin_incline
    return top_s_m + ladder.extra_length_m


def quat_world_stringer(ladder: LadderSpec) -> np.ndarray:
    """Rotation taking the stringer frame ``(n, y, u)`` to world.

    It is a rotation about world y by ``90 deg - incline``, which takes world z onto ``u``.

    Args:
        ladder: The ladder.

    Returns:
        ``(4,)`` unit quaternion (w, x, y, z).
    """
    half = (math.pi / 2 - ladder.incline_rad) / 2
    return np.array([math.cos(half), 0.0, math.sin(half), 0.0])


def stringer_geometry(ladder: LadderSpec) -> StringerGeometry:
    """Both stringers as boxes.

    The box's bottom face is centred on the ground (the foot at ``y = 0`` or its offset copy), so
    for an inclined ladder one bottom edge dips ``depth/2 * cos(incline)`` below the ground.

    Args:
        ladder: The ladder.

    Returns:
        The stringer geometry, left (+y) first.
    """
    length = stringer_length_m(ladder)
    y_abs = ladder.stringer_width_m / 2 + ladder.stringer.width_m / 2
    y = np.array([y_abs, -y_abs])
    mid = np.array([ladder.foot_distance_m, 0.0, 0.0]) + (length / 2) * stringer_axis(ladder)
    center = np.stack([mid + np.array([0.0, y_k, 0.0]) for y_k in y])
    half = np.array([ladder.stringer.depth_m / 2, ladder.stringer.width_m / 2, length / 2])
    return StringerGeometry(
        center_m=center,
        y_m=y,
        length_m=length,
        half_size_m=half,
        quat_world_stringer=quat_world_stringer(ladder),
    )


def ladder_geometry(ladder: LadderSpec) -> LadderGeometry:
    """All of the ladder's geometry in one call.

    Args:
        ladder: The ladder.

    Returns:
        The ladder geometry (world frame).
    """
    return LadderGeometry(
        u=stringer_axis(ladder),
        rungs=rung_points(ladder),
        rung_half_length_m=rung_half_length_m(ladder),
        stringers=stringer_geometry(ladder),
    )
