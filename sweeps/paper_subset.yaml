# A stratified subset of the paper's grid (sweeps/paper.yaml): every 4th incline and every 3rd
# rung spacing, 6 x 6 = 36 of its 336 ladders, corners included (same base as paper.yaml).
# Loaded by ladderjax.config.load_grid; ladders are listed incline-major.
description: Paper grid subset, 36 ladders (spacing 0.20-0.35 m step 0.03, incline 70-90 deg step 4).

base:
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04

incline_deg: {start: 70, stop: 90, step: 4}
rung_spacing_m: {start: 0.20, stop: 0.35, step: 0.03}
