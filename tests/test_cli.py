"""The command line: the default job on a tiny grid, and one-line errors on bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ladderjax.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_summary_writes_summary_models_and_resolved_config(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    grid = tmp_path / "grid.yaml"
    grid.write_text("base: {n_rungs: 4}\nincline_deg: [80]\nrung_spacing_m: [0.25, 0.3]\n")
    hw = tmp_path / "hw.yaml"
    hw.write_text(
        "variants:\n  - name: stock\n  - name: thin\n    shin_thickness_delta_m: -0.015\n"
    )
    out = tmp_path / "out"
    assert main(["summary", "--variants", str(hw), "--ladders", str(grid), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "ladders: 2   variants: 2   scenes: 4" in text
    assert "Failed to import" not in text
    lines = {
        line.split()[0]: line for line in text.splitlines() if line.startswith(("stock", "thin"))
    }
    assert lines["stock"] != lines["thin"]
    assert (out / "summary.txt").read_text().strip() in text
    assert (out / "mjcf" / "hubo2plus.xml").exists()
    resolved = json.loads((out / "resolved_config.json").read_text())
    assert [v["name"] for v in resolved["config"]["hardware"]["variants"]] == ["stock", "thin"]
    assert resolved["versions"]["mujoco"] == "3.17.0"


@pytest.mark.parametrize(
    ("yaml_text", "needle"),
    [
        ("variants:\n  - name: stock\n    legpitch: 3\n", "legpitch"),
        ("variants: []\n", "variants"),
    ],
)
def test_bad_hardware_file_is_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], yaml_text: str, needle: str
) -> None:
    hw = tmp_path / "hw.yaml"
    hw.write_text(yaml_text)
    status = main(
        ["summary", "--variants", str(hw), "--ladders", str(ROOT / "sweeps/default.yaml")]
    )
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert err.startswith("ladderjax: error:") and needle in err and str(hw) in err
    assert "\n" not in err and "Traceback" not in err


def test_missing_file_and_bad_grid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["summary", "--variants", str(tmp_path / "none.yaml")]) == 2
    assert "none.yaml" in capsys.readouterr().err
    grid = tmp_path / "grid.yaml"
    grid.write_text("incline_deg: [120]\nrung_spacing_m: [0.25]\n")
    hw = ROOT / "configs/hardware.yaml"
    assert main(["summary", "--variants", str(hw), "--ladders", str(grid)]) == 2
    err = capsys.readouterr().err
    assert "incline_deg" in err and "120" in err and err.count("\n") == 1
