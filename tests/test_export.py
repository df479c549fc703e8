"""The committed models/mjcf files are what the generator makes now, and they load."""

from __future__ import annotations

from pathlib import Path

import mujoco
import pytest
from mujoco import mjx

from ladderjax.models.export import export_models, model_xmls

MJCF_DIR = Path(__file__).resolve().parents[1] / "models" / "mjcf"


@pytest.fixture(scope="module")
def xmls() -> dict[str, str]:
    return model_xmls()


def test_committed_files_equal_generator(xmls: dict[str, str]) -> None:
    committed = {p.name for p in MJCF_DIR.glob("*.xml")}
    assert committed == set(xmls), "run `make export` to refresh models/mjcf"
    for name, text in xmls.items():
        assert (MJCF_DIR / name).read_text() == text, f"{name} is stale: run `make export`"


def test_files_load_in_mujoco_and_mjx(xmls: dict[str, str]) -> None:
    for name in xmls:
        model = mujoco.MjModel.from_xml_path(str(MJCF_DIR / name))
        assert model.nkey == 1, name
        mjx.put_model(model)
    scene = mujoco.MjModel.from_xml_path(str(MJCF_DIR / "scene_inc90.xml"))
    assert scene.geom("ladder_rung0").id >= 0 and scene.geom("floor").id >= 0


def test_export_writes_meshes(tmp_path: Path) -> None:
    from ladderjax.models.export import ExportSet

    paths = export_models(tmp_path, ExportSet(scene_inclines_deg=(75.0,), meshes=True))
    names = sorted(p.name for p in paths)
    assert names == [
        "hubo2plus.xml",
        "hubo2plus_noshell.xml",
        "ladder_inc75.stl",
        "scene_inc75.xml",
    ]
    assert (tmp_path / "ladder_inc75.stl").stat().st_size > 1000
