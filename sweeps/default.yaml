# A small grid for a few-minute laptop run: 1 incline x 2 spacings = 2 ladders (same base as
# paper.yaml), ladders of the paper's grid where (seed 0, the default budget) both robots climb
# 78 deg / 0.20 m (all 7 primitives) and, on 78 deg / 0.23 m, the stock robot climbs and the
# modified one (leg pitch +10 deg, shins 1.5 cm thinner) stops at moveLFoot with its thigh
# against rung 2 (benchmarks/RESULTS.md, session 20: one seed each, a difference of one search,
# which --seeds K firms up). Chosen for time: these 4 problems plan in about 4 minutes on 2 cores
# (README.md).
# Loaded by ladderjax.config.load_grid; ladders are listed incline-major.
description: Quick check, 2 ladders.

base:
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04

incline_deg: [78]
rung_spacing_m: [0.20, 0.23]
