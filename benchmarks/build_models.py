"""Time building, compiling and stacking the paper's grid: 336 ladders x 4 hardware variants.

Prints a table: scenes, MjSpec build + compile time, stacking time (host fill + device put),
and the baseline of stacking through ``mjx.put_model`` for every model (measured on a subset and
extrapolated, since the full run takes minutes).

Run: ``python benchmarks/build_models.py``
"""

from __future__ import annotations

import time
from pathlib import Path

import jax
from mujoco import mjx

from ladderjax.config import load_grid, load_hardware
from ladderjax.models.grid import compile_grid

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    grid = load_grid(ROOT / "sweeps/paper.yaml")
    hardware = load_hardware(ROOT / "configs/hardware.yaml")
    variants = hardware.variants[:4]  # stock, leg pitch +10, knees -1.5 cm, both
    ladders = grid.ladders()
    gm = compile_grid(ladders, variants)
    n = len(gm.models)
    subset = gm.models[:48]
    t0 = time.perf_counter()
    for model in subset:
        jax.block_until_ready(mjx.put_model(model))
    put_each_s = (time.perf_counter() - t0) / len(subset)
    print(f"{'what':<44}{'value':>12}")
    print(f"{'scenes (ladders x variants)':<44}{n:>12d}")
    print(f"{'build + compile with MjSpec (s)':<44}{gm.compile_s:>12.2f}")
    print(f"{'stack into one mjx.Model (s)':<44}{gm.stack_s:>12.2f}")
    print(f"{'baseline: mjx.put_model per model (s)':<44}{put_each_s:>12.4f}")
    print(f"{'baseline extrapolated to all scenes (s)':<44}{put_each_s * n:>12.2f}")
    print(f"{'speed-up of stacking over the baseline':<44}{put_each_s * n / gm.stack_s:>12.1f}x")


if __name__ == "__main__":
    main()
