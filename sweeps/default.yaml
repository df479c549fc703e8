# A small grid for a few-minute laptop run: 2 inclines x 2 spacings = 4 ladders (same base as paper.yaml),
# ladders of the paper's grid where (seed 0, the default budget) the stock robot climbs 78 deg / 0.20 m
# and only the modified robot (leg pitch +10 deg, shins 1.5 cm thinner) mounts 70 deg / 0.26 m.
# Loaded by ladderjax.config.load_grid; ladders are listed incline-major.
description: Quick check, 4 ladders.

base:
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04

incline_deg: [70, 78]
rung_spacing_m: [0.20, 0.26]
