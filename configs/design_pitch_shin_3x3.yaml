# A 3 x 3 design map of the Hubo-II+ (ladderjax.config.load_hardware): the leg pitch limits
# widened 0 / 10 / 20 deg x the lower legs 0 / 1.5 / 3 cm thinner, real hand. Its four corners
# at 0..10 deg and 0..1.5 cm are the paper's variants (configs/hardware.yaml: stock,
# legpitch+10, knees-1.5cm, legpitch+10_knees-1.5cm); docs/design_map/ plans the other five on
# a GPU and joins the paper subset's rows of the four (docs/paper_subset36_gpu_s21/).
# Format: README.md ("Design axes") and ladderjax/config/design_axes.py.
description: >-
  Leg pitch limits widened 0 / 10 / 20 deg x lower legs 0 / 1.5 / 3 cm thinner: 9 variants, on
  otherwise stock hardware with the real hand.

defaults:
  finger_torque_nm: 0.8        # the real hand
  thumb_torque_nm: 1.6
  friction: 0.4                # planning friction, as in the paper's batch planning

axes:                          # the first axis varies slowest
  leg_pitch_extra_deg: [0, 10, 20]
  shin_thickness_delta_m: [0, -0.015, -0.03]
