"""From a heatmap cell to its run (issue 22, item 5): the report's links to each cell's plan
and recording (``report/drilldown.py``), and a cell's plan recorded in rerun
(``viz/cell.py``), on a results folder built here from the stored plan of ``tests/data``."""

from __future__ import annotations

import re
import shutil
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest

from ladderjax.errors import ConfigError
from ladderjax.physics.model import ladder_from_dict
from ladderjax.planner.plan_file import load_plan
from ladderjax.report import write_report
from ladderjax.report.drilldown import runs_markdown
from ladderjax.report.results_file import read_results, write_results
from ladderjax.sweep.rows import result_row
from ladderjax.variants.hardware import HardwareVariant
from ladderjax.viz import record_cell

DATA = Path(__file__).parent / "data"
LINK = re.compile(r"\[([^\]]+)\]\(([^)]+)\)")


def _copy_plan(folder: Path, rel: str) -> None:
    target = folder / rel
    target.parent.mkdir(parents=True, exist_ok=True)
    for suffix in (".json", ".npz"):
        shutil.copy(DATA / f"plan_place_hands{suffix}", target.with_suffix(suffix))


@pytest.fixture()
def results(tmp_path: Path) -> Path:
    """A results folder: the stored plan as stock seeds 0 and 1 on its own ladder (75 deg /
    0.25 m) and as legpitch+10 seed 0 on 80 deg / 0.25 m; stock has no run on 80 deg."""
    plan = load_plan(DATA / "plan_place_hands.json")
    own = ladder_from_dict(plan.ladder)
    steep = replace(own, incline_deg=80.0)
    stock, legpitch = HardwareVariant(), HardwareVariant(name="legpitch+10", leg_pitch_extra_deg=10)
    runs = [
        (stock, own, 0, "plans/stock/000_seed0.json"),
        (stock, own, 1, "plans/stock/000_seed1.json"),
        (legpitch, steep, 0, "plans/legpitch+10/001_seed0.json"),
    ]
    rows = []
    for variant, ladder, seed, rel in runs:
        _copy_plan(tmp_path, rel)
        rows.append(result_row(plan, variant, ladder, seed, rel))
    write_results(pd.DataFrame(rows), tmp_path / "results.parquet")
    return tmp_path


def _cells(markdown: str, variant: str) -> dict[str, list[str]]:
    """The variant's table: incline label -> its cells."""
    section = markdown.split(f"### {variant}\n")[1].split("###")[0]
    rows = [r for r in section.splitlines() if r.startswith("| ") and "deg" in r.split("|")[1]]
    return {r.split("|")[1].strip(): [c.strip() for c in r.split("|")[2:-1]] for r in rows}


def test_each_cell_links_its_runs_plans_and_recordings(results: Path) -> None:
    table = read_results(results / "results.parquet")
    n = int(table["n_planned"].iloc[0])
    report = results / "report"
    report.mkdir()
    before = runs_markdown(table, results, report)
    stock = _cells(before, "stock")
    assert list(stock) == ["80 deg", "75 deg"]  # steepest first, as the heatmaps
    assert stock["80 deg"] == ["-"]  # no stock run there
    assert stock["75 deg"] == [
        f"[{n}](../plans/stock/000_seed0.json) [{n}](../plans/stock/000_seed1.json)"
    ]
    assert _cells(before, "legpitch+10") == {
        "80 deg": [f"[{n}](../plans/legpitch+10/001_seed0.json)"],
        "75 deg": ["-"],
    }
    # A recording written beside seed 1's plan is linked from its cell, and only there.
    rrd = record_cell(results, "stock", 75, 0.25, seed=1)
    assert rrd == results / "plans/stock/000_seed1.rrd"
    after = runs_markdown(table, results, report)
    assert _cells(after, "stock")["75 deg"] == [
        f"[{n}](../plans/stock/000_seed0.json) [{n}](../plans/stock/000_seed1.json)"
        " [rrd](../plans/stock/000_seed1.rrd)"
    ]
    links = [target for _, target in LINK.findall(after)]
    assert len(links) == 4 and all((report / t).is_file() for t in links)


def test_record_cell_writes_the_plan_recording(results: Path, tmp_path: Path) -> None:
    path = record_cell(results, "legpitch+10", 80, 0.25, out=tmp_path / "cell.rrd", stride=4)
    assert path == tmp_path / "cell.rrd" and path.stat().st_size > 10_000
    assert not (results / "plans/legpitch+10/001_seed0.rrd").exists()  # out= was honoured
    # The default seed is the cell's lowest: seed 0's plan gets the recording.
    assert record_cell(results, "stock", 75, 0.25, stride=8).name == "000_seed0.rrd"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("nope", 75, 0.25), "--variant"),
        (("stock", 80, 0.25), "--incline/--spacing"),
        (("stock", 75, 0.25, 7), "--seed"),
    ],
)
def test_record_cell_of_a_missing_run_is_one_line(results: Path, args: tuple, needle: str) -> None:
    with pytest.raises(ConfigError, match=re.escape(needle)) as info:
        record_cell(results, *args)
    assert "\n" not in str(info.value)


def test_record_cell_needs_the_plan_file(results: Path) -> None:
    (results / "plans/stock/000_seed0.json").unlink()
    with pytest.raises(ConfigError, match="plan_path"):
        record_cell(results, "stock", 75, 0.25, seed=0)


def test_report_of_a_results_file_has_the_runs_section(results: Path) -> None:
    written = write_report(results / "results.parquet", results / "report")
    text = written[-1].read_text()
    assert "## Runs: plans and recordings per cell" in text
    assert "](../plans/stock/000_seed0.json)" in text
    # A table given as a frame has no folder, so no links (nothing to point at).
    frame = read_results(results / "results.parquet")
    text = write_report(frame, results / "report2")[-1].read_text()
    assert "## Runs" not in text
