"""Tiny sweep inputs shared by the sweep and scale-out tests (``test_sweep``, ``test_scaleout``).

2 ladders (90 deg, 0.30 and 0.35 m, 6 rungs) x 2 variants (stock, leg pitch +10 deg), and tiny
planner settings that keep rows deterministic: 4 samples, mount only, one attempt, a time limit
that never binds (``max_attempts`` bounds the work).
"""

from __future__ import annotations

from pathlib import Path

from ladderjax.planner.settings import PlannerSettings

GRID_YAML = "base: {n_rungs: 6}\nincline_deg: [90]\nrung_spacing_m: [0.30, 0.35]\n"
HARDWARE_YAML = "variants:\n  - name: stock\n  - name: legpitch+10\n    leg_pitch_extra_deg: 10.0\n"
TINY = (
    *("--mode", "batched", "--samples", "4", "--rungs", "0", "--max-attempts", "1"),
    *("--time-limit", "900"),
)
TINY_SETTINGS = PlannerSettings(n_samples=4, time_limit_s=900.0, rungs=0, max_attempts=1)
TIMING_COLUMNS = ["plan_time_s"]


def write_inputs(folder: Path) -> Path:
    """``folder`` with ``grid.yaml`` and ``hw.yaml`` written into it."""
    (folder / "grid.yaml").write_text(GRID_YAML)
    (folder / "hw.yaml").write_text(HARDWARE_YAML)
    return folder


def sweep_args(inputs: Path, out: Path, tiny: tuple[str, ...], *extra: str) -> list[str]:
    """``ladderjax sweep`` arguments on the inputs in ``inputs`` into ``out``."""
    return [
        "sweep",
        "--variants",
        str(inputs / "hw.yaml"),
        "--ladders",
        str(inputs / "grid.yaml"),
        "--out",
        str(out),
        *tiny,
        *extra,
    ]
