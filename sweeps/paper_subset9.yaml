description: Paper grid subset, 9 ladders (spacing 0.20-0.32 m step 0.06, incline 70-86 deg step 8).
base:
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04
incline_deg: {start: 70, stop: 86, step: 8}
rung_spacing_m: {start: 0.20, stop: 0.32, step: 0.06}
