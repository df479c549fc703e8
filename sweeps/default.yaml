# A small grid for a few-minute laptop run: 1 incline x 2 spacings = 2 ladders (same base as
# paper.yaml), ladders of the paper's grid where (seed 0, the default budget, session 24) both
# robots climb 74 deg / 0.23 m (all 7 primitives) and, on 74 deg / 0.20 m, the modified robot
# (leg pitch +10 deg, shins 1.5 cm thinner) mounts and plans 6 primitives where the stock one
# finds no left-foot hold on rung 1 (placeLFoot, contact): one seed each, a difference of one
# search, which --seeds K firms up. The previous default (78 deg x 0.20, 0.23 m) was fully solved
# by both robots once the path repair's IK kept the robot clear (session 24), so it showed no
# hardware difference. Chosen for time: these 4 problems plan in about 2-3 minutes on 2 cores
# (README.md).
# Loaded by ladderjax.config.load_grid; ladders are listed incline-major.
description: Quick check, 2 ladders.

base:
  n_rungs: 8
  rung:
    shape: circular
    diameter_m: 0.04

incline_deg: [74]
rung_spacing_m: [0.20, 0.23]
