"""Export the generated models as MJCF (and the ladders as meshes).

``models/mjcf/`` in the repository holds the output of :func:`export_models` for the default
set below; a test checks that the committed files equal what the generator makes now.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ladderjax.ladder.mesh import export_ladder_mesh
from ladderjax.ladder.spec import LadderSpec
from ladderjax.robot.hubo import RobotBuild
from ladderjax.models.scene import robot_spec, scene_spec

DEFAULT_SCENE_INCLINES_DEG = (70.0, 80.0, 90.0)


@dataclass(frozen=True)
class ExportSet:
    """What :func:`export_models` writes.

    Attributes:
        scene_inclines_deg: One scene (stock robot in front of a ladder) per incline.
        scene_ladder: Ladder of the scenes, its incline replaced by each of the above.
        meshes: Also write an STL mesh of each scene's ladder.
    """

    scene_inclines_deg: tuple[float, ...] = DEFAULT_SCENE_INCLINES_DEG
    scene_ladder: LadderSpec = field(default_factory=LadderSpec)
    meshes: bool = False


def model_xmls(export: ExportSet | None = None) -> dict[str, str]:
    """The MJCF text of every exported model, by file name."""
    export = export or ExportSet()
    out = {
        "hubo2plus.xml": robot_spec().to_xml(),
        "hubo2plus_noshell.xml": robot_spec(build=RobotBuild(covers=False)).to_xml(),
    }
    for incline in export.scene_inclines_deg:
        ladder = _with_incline(export.scene_ladder, incline)
        out[f"scene_inc{incline:g}.xml"] = scene_spec(ladder).spec.to_xml()
    return out


def _with_incline(ladder: LadderSpec, incline_deg: float) -> LadderSpec:
    return replace(ladder, incline_deg=incline_deg)


def export_models(out_dir: str | Path, export: ExportSet | None = None) -> list[Path]:
    """Write the models of ``export`` into ``out_dir`` (created if missing).

    Args:
        out_dir: Target directory.
        export: What to write (default: the repository's ``models/mjcf`` set).

    Returns:
        The written paths.
    """
    export = export or ExportSet()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, xml in model_xmls(export).items():
        path = out / name
        path.write_text(xml)
        written.append(path)
    if export.meshes:
        for incline in export.scene_inclines_deg:
            ladder = _with_incline(export.scene_ladder, incline)
            written.append(export_ladder_mesh(ladder, out / f"ladder_inc{incline:g}.stl"))
    return written
