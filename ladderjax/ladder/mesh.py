"""A triangle mesh of a ladder, for visualisation and export (STL, OBJ).

The mesh shows the ladder as built: circular rungs are cylinders of the true diameter (not the
capsules MuJoCo collides with, whose caps are buried in the stringers), rectangular rungs and
stringers are boxes. Parts are concatenated, not merged by a boolean union, so they overlap
where rungs enter the stringers. Positions are world positions, see
:mod:`ladderjax.ladder.geometry`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
import trimesh

from ladderjax.errors import SpecError, field_error
from ladderjax.ladder.geometry import ladder_geometry
from ladderjax.ladder.spec import LadderSpec

MeshFormat = Literal["stl", "obj"]
CYLINDER_SECTIONS = 48

# Rotation of -90 deg about x: takes a cylinder's local z onto world y.
_ROT_Z_TO_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def _transform(rot: np.ndarray, pos_m: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = pos_m
    return t


def ladder_mesh(ladder: LadderSpec) -> trimesh.Trimesh:
    """Triangle mesh of the ladder, world frame, metres.

    Args:
        ladder: The ladder.

    Returns:
        One mesh: the rungs (lowest first), then the left and right stringer.
    """
    geo = ladder_geometry(ladder)
    length_m = 2 * geo.rung_half_length_m
    parts: list[trimesh.Trimesh] = []
    for center in geo.rungs.center_m:
        if ladder.rung.shape == "circular":
            part = trimesh.creation.cylinder(
                radius=ladder.rung.diameter_m / 2,
                height=length_m,
                sections=CYLINDER_SECTIONS,
                transform=_transform(_ROT_Z_TO_Y, center),
            )
        else:
            extents = [2 * ladder.rung.half_depth_m, length_m, 2 * ladder.rung.half_height_m]
            part = trimesh.creation.box(extents=extents, transform=_transform(np.eye(3), center))
        parts.append(part)
    st = geo.stringers
    rot = trimesh.transformations.quaternion_matrix(st.quat_world_stringer)[:3, :3]
    for center in st.center_m:
        parts.append(
            trimesh.creation.box(extents=2 * st.half_size_m, transform=_transform(rot, center))
        )
    mesh = trimesh.util.concatenate(parts)
    assert isinstance(mesh, trimesh.Trimesh)  # concatenate of Trimeshes is a Trimesh
    return mesh


def mesh_format(path: str | Path) -> MeshFormat:
    """The export format a path's suffix asks for.

    Args:
        path: Output file path.

    Returns:
        ``"stl"`` or ``"obj"`` (suffix compared case-insensitively).

    Raises:
        SpecError: The suffix is neither ``.stl`` nor ``.obj``.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".stl":
        return "stl"
    if suffix == ".obj":
        return "obj"
    raise field_error(SpecError, "path suffix", Path(path).suffix, "'.stl' or '.obj'")


def export_ladder_mesh(ladder: LadderSpec, path: str | Path) -> Path:
    """Write the ladder's mesh to ``path`` as STL or OBJ, chosen by the suffix.

    Args:
        ladder: The ladder.
        path: Output file; its parent folder must exist.

    Returns:
        The path written.

    Raises:
        SpecError: The suffix is neither ``.stl`` nor ``.obj``.
    """
    fmt = mesh_format(path)
    out = Path(path)
    ladder_mesh(ladder).export(out, file_type=fmt)
    return out
