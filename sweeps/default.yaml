# A small grid for a few-minute laptop run: 2 inclines x 2 spacings = 4 ladders (same base as paper.yaml).
# Loaded by ladderjax.config.load_grid; ladders are listed incline-major.
description: Quick check, 4 ladders.

base:
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04

incline_deg: [75, 90]
rung_spacing_m: [0.25, 0.30]
