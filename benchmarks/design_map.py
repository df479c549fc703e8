"""Join sweeps of one design map into one table, and print the map's table.

A design map over hardware axes can be planned in parts (on a GPU whose time runs out, the
corner a previous sweep already planned): this joins the parts' result tables into one, after
checking that they can be joined, i.e. that every part ran the same ladders, seed(s), planner
settings and execution mode (their ``resolved_config.json``; timing and execution size may
differ: rows do not depend on the batch, chunk or window, tests/test_sweep.py), and that no
(variant parameters, ladder, seed) is planned twice. Each row's variant is renamed to the name
the design config gives its parameters (``configs/design_pitch_shin_3x3.yaml``: ``stock`` is
``legpitch+0_knees+0cm``), so that the report's heatmaps follow the axes. Then
``ladderjax report OUT/results.csv`` draws the design maps (the axes are read from the table).

    python benchmarks/design_map.py OUT CONFIG RUN [RUN ...]

RUN: a folder holding ``results.csv`` and ``resolved_config.json``. Prints, per variant, the
fully solved and mounted counts, and per (axis value pair) the fully solved share.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pandas as pd

from ladderjax.config import load_hardware
from ladderjax.report.results_file import read_results
from ladderjax.report.table import VARIANT_COLUMNS

# resolved_config.json keys that may differ between the parts (how, not what, was run).
EXECUTION_KEYS = ("batch", "chunk", "window", "workers", "devices")


def _what_was_run(run: Path) -> dict:
    config = json.loads((run / "resolved_config.json").read_text())["config"]
    inputs = dict(config["inputs"])
    inputs.pop("variants", None)  # the parts plan different variants
    execution = {k: v for k, v in config["execution"].items() if k not in EXECUTION_KEYS}
    return {"inputs": inputs, "execution": execution}


def join(out: Path, config: Path, runs: list[Path]) -> pd.DataFrame:
    """The joined, renamed table, written to OUT/results.csv (and each part's config)."""
    first = _what_was_run(runs[0])
    for run in runs[1:]:
        other = _what_was_run(run)
        if other != first:
            diff = [
                k
                for k in set(first["inputs"]) | set(other["inputs"])
                if first["inputs"].get(k) != other["inputs"].get(k)
            ]
            raise SystemExit(
                f"{run} ran other inputs than {runs[0]}: {sorted(diff)} "
                f"or execution {other['execution']} vs {first['execution']}"
            )
    params = [c for c in VARIANT_COLUMNS if c != "variant"]
    names = {
        tuple(round(float(getattr(v, p)), 9) for p in params): v.name
        for v in load_hardware(config).variants
    }
    parts = []
    for run in runs:
        table = read_results(run / "results.csv")
        key = table[params].astype(float).round(9).apply(tuple, axis=1)
        unknown = sorted(set(key) - set(names))
        if unknown:
            raise SystemExit(f"{run}: variant parameters {unknown} are not in {config}")
        table["variant"] = [names[k] for k in key]
        table["plan_path"] = [f"{run.name}/{p}" for p in table["plan_path"]]
        parts.append(table)
    joined = pd.concat(parts, ignore_index=True)
    dup = joined.duplicated(["variant", "incline_deg", "rung_spacing_m", "seed"])
    if dup.any():
        raise SystemExit(f"{int(dup.sum())} (variant, ladder, seed) planned twice")
    joined = joined.sort_values(["variant", "incline_deg", "rung_spacing_m", "seed"])
    out.mkdir(parents=True, exist_ok=True)
    joined.to_csv(out / "results.csv", index=False)
    for run in runs:
        shutil.copy(run / "resolved_config.json", out / f"resolved_config_{run.name}.json")
    return read_results(out / "results.csv")


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__)
        return 2
    out, config, runs = Path(argv[0]), Path(argv[1]), [Path(a) for a in argv[2:]]
    table = join(out, config, runs)
    counts = table.groupby("variant")[["fully_solved", "mounted"]].sum().astype(int)
    counts["problems"] = table.groupby("variant").size()
    print(counts.to_string())
    share = table.pivot_table(
        index="leg_pitch_extra_deg",
        columns="shin_thickness_delta_m",
        values="fully_solved",
        aggfunc="mean",
    )
    print("\nfully solved share (rows: leg pitch extra deg, columns: shin delta m)")
    print(share.round(3).to_string())
    print(f"\nwrote {out / 'results.csv'} ({len(table)} rows)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
