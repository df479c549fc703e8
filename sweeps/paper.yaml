# The paper's batch-planning grid (../shared/method.md, "Experiments to reproduce"):
# rung spacing 20-35 cm in 1 cm steps x inclination 70-90 deg in 1 deg steps = 16 x 21 = 336 ladders.
# Loaded by ladderjax.config.load_grid; ladders are listed incline-major.
description: Paper grid, 336 ladders (spacing 0.20-0.35 m step 0.01, incline 70-90 deg step 1).

base:              # other LadderSpec fields keep their defaults
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04   # 4 cm cylindrical rungs, as in the paper's physics validation

incline_deg: {start: 70, stop: 90, step: 1}
rung_spacing_m: {start: 0.20, stop: 0.35, step: 0.01}
