"""The problem-selection flags the per-problem benchmarks share (destinations.py, reach.py):
a ladder grid or incline x spacing lists, and the variants of a hardware YAML."""

from __future__ import annotations

import argparse
from pathlib import Path

from ladderjax.config.grid import load_grid
from ladderjax.config.hardware import load_hardware
from ladderjax.ladder.spec import LadderSpec
from ladderjax.variants.hardware import HardwareVariant


def add_problem_args(ap: argparse.ArgumentParser, incline: float, spacing: float) -> None:
    ap.add_argument("--ladders", type=Path, help="ladder grid YAML (default: --incline/--spacing)")
    ap.add_argument("--incline", type=float, nargs="*", default=[incline])
    ap.add_argument("--spacing", type=float, nargs="*", default=[spacing])
    ap.add_argument("--variants", type=Path, help="hardware YAML (default: stock)")
    ap.add_argument("--only", nargs="*", help="variant names to keep")


def problems_of(a: argparse.Namespace) -> tuple[list[LadderSpec], list[HardwareVariant]]:
    """The ladders and variants the flags of :func:`add_problem_args` name."""
    if a.ladders is not None:
        ladders = list(load_grid(a.ladders).ladders())
    else:
        ladders = [
            LadderSpec(incline_deg=i, rung_spacing_m=s) for i in a.incline for s in a.spacing
        ]
    stock = [HardwareVariant(name="stock")]
    variants = list(load_hardware(a.variants).variants) if a.variants else stock
    if a.only:
        variants = [v for v in variants if v.name in a.only]
    return ladders, variants
